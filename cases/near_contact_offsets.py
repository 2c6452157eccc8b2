"""Grid-offset scan of the free pair in elongation: the R/h = 10 row of the near-contact
targets (R = 0.05 on 200x200, line of centres along x) at gap 4 h, with the pair's midpoint moved
off the node it sits on in `cases/near_contact` by fractions of h along x and y. Separation
velocity error of fdm, the paper's method and the table model, against the boundary-fitted
reference (P3, h_surface = R/10) solved once at the centred position (the walls change it by
< 0.5% for shifts of a few h: cases/near_contact_table.py).

Why: the 4 h error of `reports/near_contact.md` at R/h = 10 (the table model against its
target, `cases.near_contact.TARGETS`) is measured at the node-centred alignment only. This shows how much of it is the grid offset (which no
(gap, R/h) table can hold) and what the table gives over the offsets.

    .venv/bin/fdm report near_contact_offsets        (about 3 minutes on 2 cores)

Writes reports/near_contact_offsets.md and .png. ``analyse() -> data`` solves (numbers only),
its page (`reporting.pages.near_contact_offsets`)
writes; the registry keeps the data in
runs/reports/near_contact_offsets.json and renders it again without solving.
"""
from __future__ import annotations


import numpy as np


from . import _common as C

NAME = "near_contact_offsets"

R, GRID, GAP = 0.05, 200, 4.0           # R/h = 10, gap in h
#: a uniform 3x3 grid over half an element (the mirror symmetries of the pair and of the grid
#: about a node make it cover every offset): its cell average has trapezoid weights 1/4, 1/2, 1/4
CELL = (0.0, 0.25, 0.5)
WEIGHTS = (0.25, 0.5, 0.25)
#: extra offsets near the node (in h), to show the error is continuous there
NEAR = ((0.02, 0.0), (0.05, 0.0), (0.1, 0.0), (0.0, 0.02), (0.0, 0.1))
CMD = ".venv/bin/fdm report near_contact_offsets"
#: what the page quotes (`reporting.registry`)
QUOTED = {"radius": R, "grid": GRID, "gap": GAP, "cell": CELL, "weights": WEIGHTS, "eps": C.PAPER["eps"]}


def scene(offset, lubrication=None):
    from fdm.scene import Box, Particle, Scene

    h = 1.0 / GRID
    m = np.asarray(offset, float) * h
    d = np.array([R + 0.5 * GAP * h, 0.0])
    return Scene(domain=Box(nx=GRID, ny=GRID), eps=C.PAPER["eps"], eta=C.PAPER["eta"], lubrication=lubrication,
                 particles=(Particle(centre=tuple(m - d), radius=R, free=True),
                            Particle(centre=tuple(m + d), radius=R, free=True)),
                 description=C.RING)


def separation(res):
    return float(res.rigid[1, 0] - res.rigid[0, 0])


def analyse():
    """{"v_ref": reference separation velocity, "rows": [{"offset": (x, y), "off": error of the
    paper's method, "table": error of the table model}]}."""
    import bfm_reference
    import fdm
    from fdm.lubrication import Lubrication

    v_ref = separation(bfm_reference.solve(scene((0.0, 0.0)), h_surface=R / 10, order=3, estimate=False))
    offsets = sorted([(x, y) for x in CELL for y in CELL] + list(NEAR), key=lambda o: (o[1], o[0]))
    rows = []
    for off in offsets:
        e = [separation(fdm.solve(scene(off, lub), keep_fields=False)) / v_ref - 1.0
             for lub in (None, Lubrication(model="table"))]
        rows.append({"offset": off, "off": e[0], "table": e[1]})
        print(f"offset {off}: paper's method {e[0]:+.4f}, table {e[1]:+.4f}", flush=True)
    return {"v_ref": v_ref, "rows": rows}
