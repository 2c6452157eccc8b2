"""Free pair in elongation at six grid alignments (issue 15): separation velocity error of fdm
without correction, with the cutoff model, with the table model and with the table model without
its drive term, against the boundary-fitted reference (P3, R/10). Alignments 15 degrees offset
(0.23, -0.31) h and 60 degrees offset (0.4, 0.1) h are not in the near-contact table.

    .venv/bin/python reports/near_contact_alignments.py 0.03 100 4,2,1,0.5,0.25,0.1   (R/h = 3)
    .venv/bin/python reports/near_contact_alignments.py 0.05 100 4,2,1,0.5,0.25,0.1   (R/h = 5)

Prints one line per (gap, alignment); about 3 minutes each on 2 cores.
"""
import sys, numpy as np, fdm, bfm_reference
from fdm.scene import Box, Particle, Scene
from fdm.lubrication import Lubrication
R=float(sys.argv[1]); grid=int(sys.argv[2]); h=1/grid
alns=[(15,(0.23,-0.31)),(60,(0.4,0.1)),(0,(0,0)),(90,(0,0))]
for g in [float(x) for x in sys.argv[3].split(',')]:
  for ang,off in alns:
    n=np.array([np.cos(np.radians(ang)),np.sin(np.radians(ang))]); m=np.array(off)*h; d=R+0.5*g*h
    def sc(lub): return Scene(domain=Box(nx=grid,ny=grid), eps=0.5, lubrication=lub, particles=(Particle(centre=tuple(m-d*n),radius=R,free=True),Particle(centre=tuple(m+d*n),radius=R,free=True)))
    v=lambda r: float((r.rigid[1,:2]-r.rigid[0,:2])@n)
    vr=v(bfm_reference.solve(sc(None),h_surface=R/10,order=3,estimate=False))
    out=[]
    for lub in (None, True, Lubrication(model="table"), Lubrication(model="table",drive=False)):
        out.append(v(fdm.solve(sc(lub)))/vr-1)
    print(f"R/h {R/h:g} gap {g} ang {ang} off {off}: off {out[0]:+.3f} cutoff {out[1]:+.3f} table {out[2]:+.3f} table-nodrive {out[3]:+.3f}", flush=True)
