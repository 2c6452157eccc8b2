"""Deterministic quadrature over disks cut by the fixed grid, for the interior integrals of
Eqs. (23)-(24), (26) and (28).

The fdm fields are polynomials on each element but only C0 (p) or discontinuous (grad u)
across element edges, so a plain polar Gauss rule converges slowly. Here the disk is
parametrised as x = X + R sin t, |y - Y| <= R cos t. The t-axis is split at every t where x
crosses a vertical grid line or the circle crosses a horizontal one; between those breaks the
integrand of the outer integral is analytic, so Gauss-Legendre converges exponentially. The
inner y-integral is split at the horizontal grid lines and done with Gauss-Legendre that is
exact for the polynomial degree of the fields. No such rule exists in scikit-fem or scipy
(they integrate over whole elements), hence this module.

The paper used 10,000-point Monte Carlo instead (Section 5.3); `monte_carlo_rule` is kept for
that comparison.
"""
from __future__ import annotations

import numpy as np


def disk_rule(xlines, ylines, centre, radius, n_outer=6, n_inner=3):
    """Quadrature points and weights for int over the disk, split by the tensor grid.

    Parameters
    ----------
    xlines, ylines : sorted grid lines (the disk must lie inside them)
    centre, radius : the disk
    n_outer : Gauss points per t-segment (the outer integrand is analytic on each)
    n_inner : Gauss points per element row in y (exact for degree 2 n_inner - 1)

    Returns
    -------
    points : (n, 2), weights : (n,)
    """
    X, Y = centre
    R = float(radius)
    vx = xlines[(xlines > X - R) & (xlines < X + R)]
    hy = ylines[(ylines > Y - R) & (ylines < Y + R)]
    tb = [np.arcsin((vx - X) / R)]
    c = np.abs(hy - Y) / R
    tb += [np.arccos(c), -np.arccos(c)]
    t = np.unique(np.concatenate([[-0.5 * np.pi, 0.5 * np.pi], *tb]))
    go, wo = np.polynomial.legendre.leggauss(n_outer)
    a, b = t[:-1], t[1:]
    tt = (0.5 * (a + b)[:, None] + 0.5 * (b - a)[:, None] * go).ravel()
    wt = (0.5 * (b - a)[:, None] * wo).ravel()
    xs = X + R * np.sin(tt)
    half = R * np.cos(tt)
    wx = wt * R * np.cos(tt)                       # dx = R cos t dt
    # inner: rows of the grid between the lines bracketing the disk
    j0 = max(np.searchsorted(ylines, Y - R) - 1, 0)
    j1 = min(np.searchsorted(ylines, Y + R), len(ylines) - 1)
    lines = ylines[j0:j1 + 1]
    lo = np.clip(lines[:-1][None, :], (Y - half)[:, None], (Y + half)[:, None])
    hi = np.clip(lines[1:][None, :], (Y - half)[:, None], (Y + half)[:, None])
    gi, wi = np.polynomial.legendre.leggauss(n_inner)
    ys = 0.5 * (lo + hi)[:, :, None] + 0.5 * (hi - lo)[:, :, None] * gi
    wy = 0.5 * (hi - lo)[:, :, None] * wi
    keep = (hi > lo)[:, :, None] & np.ones_like(gi, dtype=bool)
    W = (wx[:, None, None] * wy)[keep]
    P = np.stack([np.broadcast_to(xs[:, None, None], ys.shape)[keep], ys[keep]], axis=1)
    return P, W


def monte_carlo_rule(centre, radius, n=10_000, seed=0):
    """Uniform random points in the disk with equal weights (the paper's Monte Carlo)."""
    rng = np.random.default_rng(seed)
    r = radius * np.sqrt(rng.uniform(size=n))
    a = rng.uniform(0, 2 * np.pi, size=n)
    pts = np.asarray(centre) + np.stack([r * np.cos(a), r * np.sin(a)], axis=1)
    return pts, np.full(n, np.pi * radius**2 / n)


def evaluate(fs, u, p, points):
    """Pressure and velocity gradient of the fdm solution at `points` (n, 2).

    Returns p (n,) and grad (2, 2, n) with grad[i, j] = du_i/dx_j.
    """
    from .mesh import reference_coords

    bs, bp = fs.basis_s, fs.basis_p
    cells, loc = reference_coords(fs.grid, bs, points)
    pv = np.zeros(points.shape[0])
    for k in range(bp.Nbfun):
        pv += bp.elem.gbasis(bp.mapping, loc, k, tind=cells)[0].value[:, 0] * p[bp.element_dofs[k, cells]]
    grad = np.zeros((2, 2, points.shape[0]))
    for k in range(bs.Nbfun):
        gk = bs.elem.gbasis(bs.mapping, loc, k, tind=cells)[0].grad[:, :, 0]   # (2, n)
        sd = bs.element_dofs[k, cells]
        for i in range(2):
            grad[i] += gk * u[fs.vec_of_scalar[i][sd]]
    return pv, grad
