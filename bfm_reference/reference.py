"""Verification helpers for the boundary-fitted reference (split from `solver`).

- `exact_errors`: L2 errors of a solution against the exact cylinder-in-strain solution of
  `fdm.exact` (velocity; pressure up to a constant, i.e. both mean-free over the fluid).
- `converged_paper_reference`: the paper's Section 5 test (Eq. 5 BC, one fixed disk) on the
  mesh level that `reports/bfm_convergence.py` shows converged to better than 5 digits in the
  particle contribution (Eqs. 21-22).
"""
from __future__ import annotations

import functools

import numpy as np


def exact_cf(eps, a, eta, centre=(0.0, 0.0)):
    """NGSolve coefficient functions (u, p) of `fdm.exact.velocity` / `fdm.exact.pressure`."""
    import ngsolve as ng

    x = ng.x - centre[0]
    y = ng.y - centre[1]
    s = x * x + y * y
    f = 1.0 - 2.0 * a ** 2 / s + a ** 4 / (s * s)
    fp = 2.0 * a ** 2 / (s * s) - 2.0 * a ** 4 / (s * s * s)
    u = ng.CF((eps * x * (f + 2.0 * y * y * fp), -eps * y * (f + 2.0 * x * x * fp)))
    p = -4.0 * eta * eps * a ** 2 * (x * x - y * y) / (s * s)
    return u, p


def exact_errors(solution, eps, a, eta=1.0, centre=(0.0, 0.0)):
    """L2 errors of `solution` (a `bfm_reference.Solution`) against the exact solution.

    Returns
    -------
    dict
        ``u_l2``, ``p_l2`` (mean-free pressures), ``u_l2_rel``, ``p_l2_rel``.
    """
    import ngsolve as ng

    mesh = solution.bmesh.mesh
    order = solution.result.info["order"]
    qo = 2 * order + 4
    ue, pe = exact_cf(eps, a, eta, centre)
    area = ng.Integrate(ng.CF(1.0), mesh, order=qo)
    ph_m = ng.Integrate(solution.p, mesh, order=qo) / area
    pe_m = ng.Integrate(pe, mesh, order=qo) / area
    du = solution.u - ue
    dp = (solution.p - ph_m) - (pe - pe_m)
    eu = np.sqrt(ng.Integrate(ng.InnerProduct(du, du), mesh, order=qo))
    ep = np.sqrt(ng.Integrate(dp * dp, mesh, order=qo))
    nu = np.sqrt(ng.Integrate(ng.InnerProduct(ue, ue), mesh, order=qo))
    npe = np.sqrt(ng.Integrate((pe - pe_m) ** 2, mesh, order=qo))
    return {"u_l2": float(eu), "p_l2": float(ep), "u_l2_rel": float(eu / nu), "p_l2_rel": float(ep / npe)}


#: converged level of the paper test (see reports/bfm_reference.md)
PAPER_LEVEL = {"order": 4, "h_surface_over_R": 1.0 / 8.0, "h_far_over_h_surface": 10.0}


@functools.lru_cache(maxsize=8)
def converged_paper_reference(L=1.0, radius=0.05, eps=0.5, eta=1.0, pressure_corner="bottom-left",
                              order=PAPER_LEVEL["order"], h_surface=None, h_far=None):
    """Converged boundary-fitted reference of the paper's Section 5 test (cached).

    Parameters
    ----------
    L, radius, eps, eta, pressure_corner
        The test (defaults: the paper's L = 1, R = 0.05, eps = 0.5, eta = 1, p = 0 bottom-left).
    order, h_surface, h_far
        Discretisation; defaults are the level found converged by `reports/bfm_convergence.py`
        (P4-P3, h_surface = R/8, h_far = 10 h_surface: particle xx to ~2e-8 relative,
        bulk xx to ~3e-7, about 1.5 s).

    Returns
    -------
    fdm.result.Result
    """
    from fdm.scene import Box, Particle, Scene

    from .solver import solve

    scene = Scene(domain=Box(lx=L, ly=L), particles=(Particle(centre=(0.0, 0.0), radius=radius),),
                  eta=eta, eps=eps, pressure_corner=pressure_corner, compute=("bulk", "split"))
    hs = radius * PAPER_LEVEL["h_surface_over_R"] if h_surface is None else h_surface
    hf = PAPER_LEVEL["h_far_over_h_surface"] * hs if h_far is None else h_far
    return solve(scene, h_surface=hs, h_far=hf, order=order)
