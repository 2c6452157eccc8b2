"""Figs. 5-6: bulk stress versus the phase shift theta of the collocation points, N_c = 30 on
the 100x100 grid, theta in [0, pi/15] (for N_c = 30 the configuration repeats with period
2 pi / 30 = pi/15, so theta = pi/15 must reproduce theta = 0), with the reference line; the
spread (max - min) relative to the particle contribution. The page: `reporting.pages.rotation_invariance`.

Caption parameters: one fixed disk R = 0.05 at the centre of the unit box, eps = 0.5, eta = 1.
"""
from __future__ import annotations

import numpy as np

from . import _common as C

GRID, NC = 100, 30
#: what the page quotes (`reporting.registry`)
QUOTED = {"grid": GRID, "nc": NC}
THETAS = tuple(np.linspace(0.0, np.pi / 15, 11))
QUICK_THETAS = tuple(np.linspace(0.0, np.pi / 15, 4)[:3]) + (np.pi / 15,)


def sweep(thetas, grid=GRID, nc=NC):
    rows = []
    for th in thetas:
        res, wall = C.fdm_paper(grid, nc, theta=th)
        rows.append(dict(C.row_of(res), theta=float(th), wall=wall, info=res.info))
    return rows


def run(quick=False):
    rows = sweep(QUICK_THETAS if quick else THETAS)
    ref = C.ref_values()
    xx = [r["bulk_xx"] for r in rows]
    yy = [r["bulk_yy"] for r in rows]
    return {"ref": ref, "rows": rows,
            "spread_xx": C.spread(xx) / ref["particle_xx"], "spread_yy": C.spread(yy) / ref["particle_xx"],
            "mean_err": float(np.mean([r["err"] for r in rows])),
            "period_diff": abs(rows[-1]["bulk_xx"] - rows[0]["bulk_xx"]) / ref["particle_xx"]}
