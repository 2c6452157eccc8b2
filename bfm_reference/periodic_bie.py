"""A second, independent reference for the square array of cylinders: a boundary
integral equation, spectrally accurate, sharing no code with the finite-element references.

One fixed disk of radius R = sqrt(phi / pi) at the centre of the unit periodic cell, superficial
velocity U (the cell mean, disk included), viscosity eta. The velocity is the single layer of
Hasimoto's (1959) periodic Stokeslet G, the flow of a point force per cell balanced by a mean
pressure gradient, with zero cell mean:

    u(x) = U + int_Gamma G(x - y) f(y) ds_y,     u = 0 on Gamma  (so u = 0 inside the disk too),

f the force density of the disk on the fluid; the drag (fluid on disk) is F = -int_Gamma f ds.
The density is unique up to c n (a single layer of the normal is pure pressure), fixed here by
int f . n ds = 0, which does not change F.

G by Ewald summation, tau = 1 / (4 xi^2) (derived from 1/k^4 = int_0^inf t e^(-k^2 t) dt split at
tau; the real-space part is the heat-kernel integral (1/4 pi) int_0^tau e^(-r^2/4t) dt, whose
Stokes operator gives, with a = xi^2 r^2,

    G_ij = (1/eta) sum_n [ d_ij (E1(a)/(8 pi) - e^-a/(4 pi)) + x_i x_j e^-a / (4 pi r^2) ](x + n)
         + (1/(eta A)) sum_{k != 0} (d_ij - k_i k_j / k^2) (1 + k^2/(4 xi^2)) e^(-k^2/(4 xi^2)) / k^2 e^(i k.x),

independent of xi (`tests/test_periodic_bie.py`). Its n = 0 term is the free-space Stokeslet
(1/(4 pi eta)) (-d_ij ln r + x_i x_j / r^2) plus a smooth remainder. On the circle
|x(t) - x(s)| = 2 R |sin((t - s)/2)| and x_i x_j / r^2 is the chord direction squared (smooth), so
the only singular piece is -(1/2) ln(4 sin^2((t-s)/2)) / (4 pi eta), integrated with Kress's (1991)
product weights; everything else by the trapezoid rule. Both converge exponentially in the
number of points (the nearest image of the boundary is 1 - 2R away: phi 0.75 needs ~1000 points).

Written by hand: no maintained Python package solves periodic 2D Stokes boundary integral
equations (the 3D Stokesian-dynamics codes do not apply).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.special import exp1

from fdm.errors import SceneError

#: Ewald splitting parameter (cell side 1), images |n_i| <= N_IMAGES, modes |m_i| <= N_MODES, for
#: any separation: e^(-xi^2 r^2) of the first image left out and e^(-(2 pi N_MODES)^2 / 4 xi^2)
#: are below 1e-16 for |dx|, |dy| <= 1
XI, N_IMAGES, N_MODES = 3.0, 3, 7
#: the split `drag` uses (separations on one circle, |dx|, |dy| < 1): the real-space sum needs
#: only the nearest images (e^(-36 (2 - 0.98)^2) ~ 1e-16) and the modes are one matrix product
BIE_SPLIT = {"xi": 6.0, "n_images": 1, "n_modes": 12}


def _modes(xi, n_modes):
    """Wave vectors k != 0 (|m_i| <= n_modes) and the Fourier weights of G (without d_ij - k k / k^2)."""
    m = np.arange(-n_modes, n_modes + 1)
    kx, ky = np.meshgrid(2.0 * math.pi * m, 2.0 * math.pi * m, indexing="ij")
    keep = (kx != 0) | (ky != 0)
    kx, ky = kx[keep], ky[keep]
    k2 = kx * kx + ky * ky
    return kx, ky, k2, (1.0 + k2 / (4.0 * xi * xi)) * np.exp(-k2 / (4.0 * xi * xi)) / k2


def stokeslet(dx, dy, xi=XI, n_images=N_IMAGES, n_modes=N_MODES, minus_free=False):
    """(Gxx, Gxy, Gyy) of the zero-mean periodic Stokeslet (unit cell, eta = 1) at separations
    (dx, dy) (arrays). `minus_free`: the free-space Stokeslet subtracted (smooth, finite at 0).
    n_modes = 0: the real-space sum only (`_fourier_between` adds the rest for point sets)."""
    dx, dy = np.asarray(dx, float), np.asarray(dy, float)
    g = [np.zeros(np.broadcast(dx, dy).shape) for _ in range(3)]
    four_pi = 4.0 * math.pi
    for n1 in range(-n_images, n_images + 1):
        for n2 in range(-n_images, n_images + 1):
            x, y = dx + n1, dy + n2
            r2 = x * x + y * y
            if minus_free and n1 == 0 and n2 == 0:
                zero = r2 < 1e-24
                r2s = np.where(zero, 1.0, r2)
                a = xi * xi * r2s
                # E1(a) + ln r^2 -> -gamma - 2 ln xi; (e^-a - 1) / r^2 x_i x_j -> 0
                e1 = np.where(zero, -np.euler_gamma - 2.0 * math.log(xi), exp1(a) + np.log(r2s))
                diag = e1 / (2.0 * four_pi) - np.where(zero, 1.0, np.exp(-a)) / four_pi
                c = np.where(zero, 0.0, np.expm1(-a) / r2s) / four_pi
            else:
                a = xi * xi * r2
                ea = np.exp(-a)
                diag = exp1(a) / (2.0 * four_pi) - ea / four_pi
                c = ea / (four_pi * r2)
            g[0] += diag + x * x * c
            g[1] += x * y * c
            g[2] += diag + y * y * c
    kx, ky, k2, w = _modes(xi, n_modes)
    for j in range(kx.size if n_modes else 0):
        c = np.cos(kx[j] * dx + ky[j] * dy) * w[j]
        g[0] += (1.0 - kx[j] ** 2 / k2[j]) * c
        g[1] += (-kx[j] * ky[j] / k2[j]) * c
        g[2] += (1.0 - ky[j] ** 2 / k2[j]) * c
    return tuple(g)


def _fourier_between(x, y, xi=XI, n_modes=N_MODES):
    """The Fourier part of G for every pair (x_i - x_j) of one point set, as products of
    e^(i k . x_i) (one matrix product per component instead of a cosine per pair and mode)."""
    kx, ky, k2, w = _modes(xi, n_modes)
    e = np.exp(1j * (np.outer(x, kx) + np.outer(y, ky)))         # (n, modes)
    return tuple(((e * (w * c)) @ e.conj().T).real for c in (1.0 - kx * kx / k2, -kx * ky / k2, 1.0 - ky * ky / k2))


def _kress(n):
    """Kress's weights of int_0^2pi ln(4 sin^2((t - s)/2)) phi(s) ds for the trapezoid points
    s_j = 2 pi j / n (n even), as the circulant's first column (lag t_i - s_j = 2 pi l / n)."""
    lag = 2.0 * math.pi * np.arange(n) / n
    m = np.arange(1, n // 2)
    return -(4.0 * math.pi / n) * (np.cos(np.outer(lag, m)) / m).sum(axis=1) - (4.0 * math.pi / n ** 2) * np.cos(n / 2 * lag)


def drag(phi, n_points=512, eta=1.0):
    """F / (eta U) per unit length of the square array at area fraction `phi` (0 < phi < pi/4),
    with `n_points` (even) on the circle. Returns (drag, info) with the residual of the solve."""
    if not (isinstance(phi, (int, float)) and 0.0 < phi < math.pi / 4):
        raise SceneError(f"periodic_bie: phi must be in (0, pi/4) (disks touch at pi/4), got {phi!r}")
    if not (isinstance(n_points, int) and n_points >= 8 and n_points % 2 == 0):
        raise SceneError(f"periodic_bie: n_points must be an even integer >= 8, got {n_points!r}")
    n, R = n_points, math.sqrt(phi / math.pi)
    t = 2.0 * math.pi * np.arange(n) / n
    x, y = R * np.cos(t), R * np.sin(t)
    sp = BIE_SPLIT
    real = stokeslet(x[:, None] - x[None, :], y[:, None] - y[None, :], xi=sp["xi"], n_images=sp["n_images"],
                     n_modes=0, minus_free=True)
    sxx, sxy, syy = (r + f for r, f in zip(real, _fourier_between(x, y, sp["xi"], sp["n_modes"])))
    # free-space Stokeslet on the circle without its log singularity: -ln R I + d d, d the chord direction
    mid = (t[:, None] + t[None, :]) / 2.0
    d1, d2 = -np.sin(mid), np.cos(mid)
    w = 2.0 * math.pi * R / n                                    # trapezoid weight of ds
    lag = (np.arange(n)[:, None] - np.arange(n)[None, :]) % n
    log_part = -0.5 * _kress(n)[lag] * R / (4.0 * math.pi)         # -(1/2) ln(4 sin^2) / (4 pi), ds = R dt
    fxx = (sxx + (-math.log(R) + d1 * d1) / (4.0 * math.pi)) * w + log_part
    fyy = (syy + (-math.log(R) + d2 * d2) / (4.0 * math.pi)) * w + log_part
    fxy = (sxy + d1 * d2 / (4.0 * math.pi)) * w
    A = np.block([[fxx, fxy], [fxy, fyy]]) / eta
    # A is symmetric with the null vector f = n: bordered by int f . n ds = 0 (multiplier lam,
    # which comes out 0: the data -U has no normal flux) the system is regular
    nrm = np.concatenate([np.cos(t), np.sin(t)])
    B = np.block([[A, nrm[:, None]], [nrm[None, :], np.zeros((1, 1))]])
    rhs = np.concatenate([-np.ones(n), np.zeros(n), [0.0]])        # u = 0 on Gamma, U = (1, 0)
    sol = np.linalg.solve(B, rhs)
    residual = float(np.linalg.norm(B @ sol - rhs) / np.linalg.norm(rhs))
    f = sol[:-1]
    return float(-f[:n].sum() * w), {"n_points": n, "residual": residual, "radius": R, "multiplier": float(sol[-1])}


def converged_drag(phi, n_points=(128, 256, 512), tol=1e-9):
    """`drag` on successively doubled point counts until two agree to `tol` (relative); returns
    (drag, {'n_points', 'change', 'history'}). Raises SceneError if none do."""
    hist = []
    n = n_points[0]
    while True:
        hist.append((n, drag(phi, n)[0]))
        if len(hist) > 1:
            change = abs(hist[-1][1] / hist[-2][1] - 1.0)
            if change <= tol:
                return hist[-1][1], {"n_points": n, "change": change, "history": hist}
        if n >= n_points[-1]:
            raise SceneError(f"periodic_bie: phi {phi}: not converged to {tol:g} with {n} points "
                             f"(history {hist}); raise n_points")
        n *= 2
