"""Free pair in elongation at four grid alignments: separation velocity error of fdm
without correction, with the cutoff model, with the table model and with the table model without
its drive term, against the boundary-fitted reference (P3, R/10). Alignments 15 degrees offset
(0.23, -0.31) h and 60 degrees offset (0.4, 0.1) h are not in the near-contact table.

    .venv/bin/fdm report near_contact_alignments [--solve]   (R/h = 3: radius 0.03 on 100x100)

Writes reports/near_contact_alignments_r<R/h>.md (one row per gap and alignment); about
3 minutes per gap on 2 cores. ``analyse(radius, grid, gaps) -> data`` solves (numbers only),
its page (`reporting.pages.near_contact_alignments`)
writes; the registry keeps the data in
runs/reports/near_contact_alignments_r<R/h>.json and renders it again without solving.
"""

import numpy as np

from . import _common as C

NAME = "near_contact_alignments"
#: (angle of the line of centres in degrees, offset of the pair's midpoint in h)
ALIGNMENTS = ((15, (0.23, -0.31)), (60, (0.4, 0.1)), (0, (0.0, 0.0)), (90, (0.0, 0.0)))
#: what the page quotes (`reporting.registry`): its introduction, the first paragraph above
QUOTED = {"intro": __doc__.split("\n\n")[0]}


def settings():
    from fdm.lubrication import Lubrication

    return (("off", None), ("cutoff", Lubrication(model="cutoff")), ("table", Lubrication(model="table")),
            ("table-nodrive", Lubrication(model="table", drive=False)))


def one(R, grid, gap_h, angle, offset):
    """{setting: relative error of the separation velocity} of the pair at gap `gap_h` h."""
    import bfm_reference
    import fdm
    from fdm.scene import Box, Particle, Scene

    h = 1.0 / grid
    n = np.array([np.cos(np.radians(angle)), np.sin(np.radians(angle))])
    m, d = np.array(offset) * h, R + 0.5 * gap_h * h

    def scene(lub):
        return Scene(domain=Box(nx=grid, ny=grid), eps=0.5, lubrication=lub,
                     particles=(Particle(centre=tuple(m - d * n), radius=R, free=True),
                                Particle(centre=tuple(m + d * n), radius=R, free=True)),
                     description=C.RING)

    def v(r):
        return float((r.rigid[1, :2] - r.rigid[0, :2]) @ n)

    vr = v(bfm_reference.solve(scene(None), h_surface=R / 10, order=3, estimate=False))
    return {name: v(fdm.solve(scene(lub))) / vr - 1 for name, lub in settings()}


def analyse(radius, grid, gaps):
    """{"radius", "grid", "names": the settings, "rows": [{"gap", "angle", "offset", "errors":
    {setting: relative error of the separation velocity}} per gap (in h) and alignment]}."""
    names = [n for n, _ in settings()]
    rows = []
    for g in map(float, gaps):
        for ang, off in ALIGNMENTS:
            e = one(radius, grid, g, ang, off)
            rows.append({"gap": g, "angle": ang, "offset": off, "errors": {n: float(e[n]) for n in names}})
            print(f"gap {g:g} h, angle {ang}: " + ", ".join(f"{n} {100 * e[n]:+.1f}%" for n in names), flush=True)
    return {"radius": radius, "grid": grid, "names": names, "rows": rows}
