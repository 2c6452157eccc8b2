"""Fig. 3: velocity magnitude and pressure along the positive x-axis, fdm (100x100, N_c = 28)
against the boundary-fitted reference (solid line); CSV + plot; the distance from the particle
surface at which the fdm pressure departs from the reference (paper: about 0.01).

Caption parameters: one fixed disk R = 0.05 at the centre of the unit box, eps = 0.5, eta = 1,
p = 0 at the bottom-left corner (both solvers).

Departure distance: the outermost x at which |p_fdm - p_ref| exceeds a fraction (TOLS) of the
reference surface pressure |p_ref(R)|, minus R.
"""
from __future__ import annotations


import numpy as np

from . import _common as C

GRID, NC = 100, 28
N_POINTS, QUICK_POINTS = 1001, 201
TOLS = (0.02, 0.05, 0.10)
MAIN_TOL = 0.05
#: what the page quotes (`reporting.registry`)
QUOTED = {"grid": GRID, "nc": NC, "tols": TOLS, "main_tol": MAIN_TOL, "radius": C.PAPER["radius"]}


def reference_fields(x):
    """|u| and p of the converged boundary-fitted reference at (x, 0), x >= R (NaN inside)."""
    import bfm_reference
    from bfm_reference.reference import PAPER_LEVEL
    from fdm.scenes import paper_single

    R = C.PAPER["radius"]
    hs = R * PAPER_LEVEL["h_surface_over_R"]
    sol = bfm_reference.solve_fields(paper_single(), h_surface=hs, h_far=PAPER_LEVEL["h_far_over_h_surface"] * hs,
                                     order=PAPER_LEVEL["order"])
    m = sol.bmesh.mesh
    out = x >= R
    xs = np.clip(x[out], R, None)
    mp = m(xs, np.zeros_like(xs))
    speed, p = np.full(x.shape, np.nan), np.full(x.shape, np.nan)
    uv = np.asarray(sol.u(mp)).reshape(-1, 2)
    speed[out] = np.hypot(uv[:, 0], uv[:, 1])
    p[out] = np.asarray(sol.p(mp)).ravel()
    return speed, p


def fdm_fields(x):
    from fdm.quadrature import evaluate

    res, _ = C.fdm_paper(GRID, NC)
    fs = res.fields["fixed"]
    pts = np.stack([x, np.zeros_like(x)], axis=1)
    p, _ = evaluate(fs, res.fields["u"], res.fields["p"], pts)
    P = fs.basis_u.probes(pts.T) @ res.fields["u"]
    return np.hypot(P[: len(x)], P[len(x):]), p


def departure(x, p_f, p_r, tol):
    R = C.PAPER["radius"]
    ok = np.isfinite(p_r)
    bad = ok & (np.abs(p_f - p_r) > tol * np.abs(p_r[ok][0]))
    return float(x[bad].max() - R) if bad.any() else 0.0


def run(quick=False):
    x = np.linspace(0.0, 0.5, QUICK_POINTS if quick else N_POINTS)[:-1]
    sf, pf = fdm_fields(x)
    sr, pr = reference_fields(x)
    R, h = C.PAPER["radius"], C.PAPER["L"] / GRID
    out = np.isfinite(pr)
    inside = x < R
    return {"x": x, "speed_fdm": sf, "p_fdm": pf, "speed_ref": sr, "p_ref": pr, "h": h,
            "departure": {t: departure(x, pf, pr, t) for t in TOLS},
            "speed_err_max": float(np.max(np.abs(sf[out] - sr[out])) / np.max(sr[out])),
            "p_surface_ref": float(pr[out][0]), "p_surface_fdm": float(pf[out][0]),
            "speed_inside_max": float(np.max(sf[inside])),
            "p_inside_range": (float(pf[inside].min()), float(pf[inside].max())),
            "far": float(np.max(np.abs(pf[x > 0.2] - pr[x > 0.2])))}
