"""Exact cylinder-in-strain solution (`fdm.exact`): both solvers with the exact velocity as
Dirichlet data on the unit box (scene boundary_velocity = fdm.exact.ExactStrainBC), error
versus h with observed orders, one table, one log-log plot.

Parameters: fixed disk a = 0.05 at the origin, eps = 0.5, eta = 1. fdm: grids GRIDS with the
default N_c (one point per element); reference: Taylor-Hood P2, h_surface = a/d, h_far = 4 h_surface.

Errors: velocity L2 over the fluid (absolute); pressure L2 over the fluid, both pressures made
mean-free there; bulk deviatoric stress (sigma_xx - sigma_yy)/2 against the exact value
2 eta E_bc + S/A (E_bc = (1/A) int_box sym(u n) of the exact velocity, S = 4 pi eta a^2 E the
stresslet), relative to S_xx/A.
"""
from __future__ import annotations

import time

import numpy as np


A_R, EPS, ETA = 0.05, 0.5, 1.0
GRIDS, QUICK_GRIDS = (25, 50, 100, 200), (25, 50, 100)
BFM_DIVS, QUICK_BFM_DIVS = (2, 4, 8, 16), (2, 4)
BFM_FAR = 4.0


def scene(grid=100):
    from fdm import exact
    from fdm.scenes import paper_single

    return paper_single(grid=grid, nc=None, radius=A_R, eps=EPS, eta=ETA,
                        boundary_velocity=exact.ExactStrainBC(eps=EPS, a=A_R))


def exact_bulk_dev():
    """Exact (sigma_xx - sigma_yy)/2 of the bulk stress on the unit box (Gauss quadrature of
    the box boundary term) and the stresslet part S_xx/A."""
    from fdm import exact

    g, w = np.polynomial.legendre.leggauss(200)
    s, w = 0.5 * g, 0.5 * w
    E = np.zeros((2, 2))
    one = np.ones_like(s)
    for x, y, n in ((0.5 * one, s, (1, 0)), (-0.5 * one, s, (-1, 0)), (s, 0.5 * one, (0, 1)), (s, -0.5 * one, (0, -1))):
        u, v = exact.velocity(x, y, EPS, A_R)
        un = np.array([[w @ (u * n[0]), w @ (u * n[1])], [w @ (v * n[0]), w @ (v * n[1])]])
        E += 0.5 * (un + un.T)
    S = exact.stresslet(EPS, A_R, ETA)
    bulk = 2.0 * ETA * E + S          # A = 1
    return 0.5 * (bulk[0, 0] - bulk[1, 1]), S[0, 0]


def fdm_errors(grid):
    import fdm
    from fdm import exact

    t0 = time.perf_counter()
    res = fdm.solve(scene(grid), split=False)
    wall = time.perf_counter() - t0
    fs, u, p = res.fields["fixed"], res.fields["u"], res.fields["p"]
    # the element quadrature of the velocity basis (degree 4), kept where r > a (the fluid)
    bu, bp = fs.basis_u, fs.basis_p
    X, Y = bu.global_coordinates().value
    keep = np.hypot(X, Y) > A_R
    W = bu.dx[keep]
    uh = bu.interpolate(u).value
    ph = bp.interpolate(p).value[keep]
    ue, ve = exact.velocity(X[keep], Y[keep], EPS, A_R)
    eu = np.sqrt(W @ ((uh[0][keep] - ue) ** 2 + (uh[1][keep] - ve) ** 2))
    pe = exact.pressure(X[keep], Y[keep], EPS, A_R, ETA)
    area = W.sum()
    dp = (ph - W @ ph / area) - (pe - W @ pe / area)
    ep = np.sqrt(W @ dp**2)
    b = res.bulk_stress
    return {"h": 1.0 / grid, "label": f"{grid}x{grid}, N_c = {res.scene.nc_of(0)}", "u_l2": float(eu),
            "p_l2": float(ep), "bulk_dev": 0.5 * (b[0, 0] - b[1, 1]), "wall": wall}


def bfm_errors(div):
    import bfm_reference

    h = A_R / div
    t0 = time.perf_counter()
    sol = bfm_reference.solve_fields(scene(), h_surface=h, h_far=BFM_FAR * h, order=2)
    wall = time.perf_counter() - t0
    e = bfm_reference.exact_errors(sol, EPS, A_R, ETA)
    b = sol.result.bulk_stress
    return {"h": h, "label": f"P2, h_surface = a/{div}", "u_l2": e["u_l2"], "p_l2": e["p_l2"],
            "bulk_dev": 0.5 * (b[0, 0] - b[1, 1]), "wall": wall, "ndof": sol.result.info["ndof"]}


def orders(rows, key):
    h = np.array([r["h"] for r in rows])
    e = np.array([r[key] for r in rows])
    loc = [None] + list(np.log(e[:-1] / e[1:]) / np.log(h[:-1] / h[1:]))
    fit = float(np.polyfit(np.log(h), np.log(e), 1)[0]) if len(h) > 1 else None
    return loc, fit


def run(quick=False):
    dev, S = exact_bulk_dev()
    out = {"exact_dev": dev, "S": S}
    for name, fn, hs in (("fdm", fdm_errors, QUICK_GRIDS if quick else GRIDS),
                         ("bfm", bfm_errors, QUICK_BFM_DIVS if quick else BFM_DIVS)):
        rows = [fn(x) for x in hs]
        for r in rows:
            r["bulk_err"] = abs(r["bulk_dev"] - dev) / abs(S)
        out[name] = {"rows": rows, "orders": {k: orders(rows, k) for k in ("u_l2", "p_l2", "bulk_err")}}
    return out
