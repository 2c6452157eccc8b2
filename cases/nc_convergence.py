"""Fig. 4: bulk stress sigma_xx and |sigma_yy| versus the number of collocation points N_c on
50x50 and 100x100 grids (and 200x200, coarser N_c sampling), with the boundary-fitted reference
line; N_c,opt per grid (paper: ~15 and ~28) and the error of the particle contribution at large
N_c (paper: ~6% and ~2%). Plus the preliminary N_c,opt(R, h) analysis of Section 5.2 for
R = 0.02, 0.03, 0.04, 0.05 (the reference for each R from bfm_reference).

Caption parameters: one fixed disk R = 0.05 at the centre of the unit box, eps = 0.5, eta = 1.
"""
from __future__ import annotations

import math

import numpy as np

from . import _common as C

GRIDS = {50: range(8, 45), 100: range(12, 73, 2), 200: range(40, 101, 4)}
QUICK_GRIDS = {100: (24, 28, 32, 34, 36, 48, 56)}
RADII = (0.02, 0.03, 0.04, 0.05)
RADII_GRIDS = (50, 100)
#: "large N_c": at least PLATEAU points per element along the circumference
PLATEAU = 1.5
#: what the page quotes (`reporting.registry`)
QUOTED = {"plateau": PLATEAU}


def n_one(radius, grid):
    """2 pi R / h: N_c of one point per element."""
    return 2.0 * math.pi * radius * grid / C.PAPER["L"]


def scan_window(radius, grid):
    """The even N_c of the paper's N_c,opt scan (Section 5.2): 0.6 to 1.7 points per element along
    the circumference, at least `fdm.scene.MIN_NC`, at most `fdm.scene.max_nc`."""
    from fdm.scene import MIN_NC, max_nc

    n1 = n_one(radius, grid)
    lo, hi = max(MIN_NC, int(0.6 * n1)), min(max_nc(radius, 1.0 / grid), int(math.ceil(1.7 * n1)))
    return range(lo + lo % 2, hi + 1, 2)


def scan(grid, ncs, radius=C.PAPER["radius"]):
    rows = []
    for nc in ncs:
        res, wall = C.fdm_paper(grid, nc, radius)
        rows.append(dict(C.row_of(res, radius), nc=int(nc), wall=wall))
    return rows


def analyse(rows, radius, grid):
    """N_c,opt (smallest |err|), the first sign change of err, and the large-N_c plateau, over
    even N_c only: an even ring (first point at the top) has both mirror symmetries of the flow
    (bulk xy = 0); an odd one lacks the y -> -y mirror and its error jumps by up to +-25%
    (50x50, N_c = 9), which would make the optimum a lottery (see the full tables)."""
    rows = [r for r in rows if r["nc"] % 2 == 0]
    nc = np.array([r["nc"] for r in rows])
    err = np.array([r["err"] for r in rows])
    k = int(np.argmin(np.abs(err)))
    up = np.flatnonzero((err[:-1] < 0) & (err[1:] >= 0))
    big = nc >= PLATEAU * n_one(radius, grid)
    plateau = err[big] if big.any() else np.array([np.nan])
    return {"grid": grid, "radius": radius, "n_one": n_one(radius, grid), "nc_opt": int(nc[k]),
            "err_opt": float(err[k]), "crossing": int(nc[up[0] + 1]) if up.size else None,
            "plateau_mean": float(np.mean(plateau)), "plateau_min": float(np.min(plateau)),
            "plateau_max": float(np.max(plateau)), "plateau_from": int(math.ceil(PLATEAU * n_one(radius, grid)))}


def run(quick=False):
    grids = QUICK_GRIDS if quick else GRIDS
    data = {"ref": C.ref_values(), "scans": {}, "summary": {}, "radii": []}
    for g, ncs in grids.items():
        data["scans"][g] = scan(g, ncs)
        data["summary"][g] = analyse(data["scans"][g], C.PAPER["radius"], g)
    if not quick:
        for R in RADII:
            for g in RADII_GRIDS:
                rows = scan(g, scan_window(R, g), R)
                dflt = scan(g, [_default(R, g)], R)[0]
                data["radii"].append(dict(analyse(rows, R, g), ref=C.ref_values(R)["particle_xx"], rows=rows,
                                          err_default=dflt["err"]))
    return data


def proposed_nc(radius, grid):
    """The rule this scan suggests: the smallest even N_c of at least one point per element."""
    return 2 * math.ceil(0.5 * n_one(radius, grid))


def _default(radius, grid):
    from fdm.scene import default_nc

    return default_nc(radius, 1.0 / grid)
