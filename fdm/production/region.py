"""Measurements in the sample region A of the three-layer domain (Section 6.2, Section 7).

- `clipped_area`: exact area of disks clipped by an axis-aligned rectangle (closed form;
  the paper used geometric rules for edges and Monte Carlo for corners).
- `area_fraction`: Eq. (27).
- `region_stress`: the bulk stress of the extended A-domain, Eq. (28), with the effective
  elongation rate and the relative viscosity of Eqs. (29)-(30).
- `neighbour_distances`: mean horizontal / vertical distance to the closest particle within
  +-45 degrees of the x / y axis (Fig. 21, after Hwang and Hulsen).

For a `Box` domain region A is the whole box (every element is tagged 'A'), so Eq. (28) with
all particles inside reduces to Eq. (25): `result.bulk_stress`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from skfem import Basis, LinearForm, asm

from ..quadrature import disk_rule, evaluate
from ..rheology import centre_in, eps_eff, newtonian_stress, relative_viscosity
from ..stress import multiplier_moment


def half_A(domain):
    """Half-widths (ax, ay) of region A (the whole box for a `Box`)."""
    return domain.half_A if hasattr(domain, "half_A") else domain.half


# ---------------------------------------------------------------------------- Eq. (27)
def _lower_left(a, b, R):
    """Area of {x^2 + y^2 < R^2, x < a, y < b} (vectorised, closed form)."""
    a = np.clip(a, -R, R)
    b = np.asarray(b, float)
    bc = np.clip(b, -R, R)

    def S(x):  # antiderivative of sqrt(R^2 - x^2)
        x = np.clip(x, -R, R)
        return 0.5 * (x * np.sqrt(np.maximum(R * R - x * x, 0.0)) + R * R * np.arcsin(x / R))

    xb = np.sqrt(np.maximum(R * R - bc * bc, 0.0))      # where the circle meets y = b
    # |x| < xb: integrand b + s(x) (the chord is cut by y = b)
    lo, hi = -xb, np.minimum(a, xb)
    mid = np.where(hi > lo, bc * (hi - lo) + S(hi) - S(lo), 0.0)
    # |x| > xb: the full chord 2 s(x) when b > 0, nothing when b < 0
    left = 2.0 * (S(np.minimum(a, -xb)) - S(-R))
    right = np.where(a > xb, 2.0 * (S(a) - S(xb)), 0.0)
    out = mid + np.where(bc > 0, left + right, 0.0)
    return np.where(b >= R, 2.0 * (S(a) - S(-R)), np.where(b <= -R, 0.0, out))


def clipped_area(centres, radii, half):
    """Exact area of each disk inside the rectangle [-hx, hx] x [-hy, hy].

    Inclusion-exclusion over the four corners of the rectangle of the closed-form
    lower-left-quadrant area (edges and corners alike, no Monte Carlo).

    Parameters
    ----------
    centres : (n, 2)
    radii : (n,) or float
    half : (hx, hy)

    Returns
    -------
    (n,) areas
    """
    c = np.asarray(centres, float).reshape(-1, 2)
    R = np.broadcast_to(np.asarray(radii, float), (c.shape[0],))
    hx, hy = half
    x0, x1 = -hx - c[:, 0], hx - c[:, 0]
    y0, y1 = -hy - c[:, 1], hy - c[:, 1]
    out = np.empty(c.shape[0])
    for r in np.unique(R):
        m = R == r
        out[m] = (_lower_left(x1[m], y1[m], r) - _lower_left(x0[m], y1[m], r)
                  - _lower_left(x1[m], y0[m], r) + _lower_left(x0[m], y0[m], r))
    return np.clip(out, 0.0, np.pi * R * R)


def area_fraction(centres, radii, half):
    """Particle area fraction in region A, Eq. (27): sum of the disk areas inside A / |A|."""
    hx, hy = half
    return float(clipped_area(centres, radii, half).sum() / (4.0 * hx * hy))


# ---------------------------------------------------------------------------- Eq. (28)
@dataclass(frozen=True, eq=False)
class RegionFunctionals:
    """int_A phi_p dA (Np,) and int_A d(phi_u)_i/dx_j dA (2, 2, Nu): region-A restrictions of
    `FixedSystem.int_p` / `int_grad`, assembled once per mesh."""

    int_p: np.ndarray
    int_grad: np.ndarray
    area: float
    half: tuple


def region_functionals(fs, half):
    """The region-A functionals of a `FixedSystem` (assembled on first use, kept in
    ``fs.derived``)."""
    key = ("region_functionals", tuple(half))
    if key not in fs.derived:
        fs.derived[key] = _region_functionals(fs, half)
    return fs.derived[key]


def _region_functionals(fs, half):
    elems = np.flatnonzero(fs.grid.region == "A")
    bu = Basis(fs.basis_u.mesh, fs.basis_u.elem, intorder=4, elements=elems)
    bp = bu.with_element(fs.basis_p.elem)
    int_p = asm(LinearForm(lambda q, w: q), bp)
    int_grad = np.array([[asm(LinearForm(lambda v, w, i=i, j=j: v.grad[i][j]), bu) for j in range(2)]
                         for i in range(2)])
    hx, hy = half
    return RegionFunctionals(int_p=int_p, int_grad=int_grad, area=4.0 * hx * hy, half=tuple(half))


def extended_domain(centres, radii, half):
    """The disks' roles in the extended A-domain of Eq. (28): (centre in A (n,), crossing (n,),
    area inside A (n,), area of the extended domain, (n_int, n_cint, n_cext)). Shared with the
    boundary-fitted reference (`bfm_reference.solver`)."""
    c, r = np.asarray(centres, float).reshape(-1, 2), np.asarray(radii, float).reshape(-1)
    area = 4.0 * half[0] * half[1]
    if not len(r):
        z = np.zeros(0, bool)
        return z, z, np.zeros(0), area, (0, 0, 0)
    cin = centre_in(c, half)
    a_in = clipped_area(c, r, half)
    full = (np.abs(c[:, 0]) + r <= half[0]) & (np.abs(c[:, 1]) + r <= half[1])
    cross = ~full & (a_in > 0.0)
    area += (np.pi * r ** 2 - a_in)[cross & cin].sum() - a_in[cross & ~cin].sum()
    return cin, cross, a_in, float(area), (int(full.sum()), int((cross & cin).sum()), int((cross & ~cin).sum()))


@dataclass
class RegionStress:
    """Eq. (28)-(29) quantities of one configuration.

    Attributes
    ----------
    stress : (2, 2) bulk stress of the extended A-domain, Eq. (28)
    D : (2, 2) <D> over region A (per unit area of A)
    eps_eff : (<D_xx> - <D_yy>) / 2
    eta_r : (sigma_xx - sigma_yy) / (4 eta eps_eff), Eq. (29)
    p_mean : <p> over region A (the pressure gauge level)
    area : area of the extended domain (denominator of Eq. 28)
    n_int, n_cint, n_cext : particles fully inside A, crossing with centre inside, crossing with
        centre outside
    """

    stress: np.ndarray
    D: np.ndarray
    eps_eff: float
    eta_r: float
    p_mean: float
    area: float
    n_int: int
    n_cint: int
    n_cext: int


def _split_integrals(fs, u, p, centres, radii, half, n_outer=6):
    """int sigma_hat over the parts of each disk inside and outside A, each (n, 2, 2).

    `disk_rule` splits at every grid line and A's boundary is a grid line, so each quadrature
    point lies strictly inside one element, wholly in or out of A: the split is exact."""
    eta = fs.eta
    n = len(radii)
    if n == 0:
        z = np.zeros((0, 2, 2))
        return z, z
    pts, wts, own = [], [], []
    for i in range(n):
        P, W = disk_rule(fs.grid.xlines, fs.grid.ylines, centres[i], radii[i], n_outer=n_outer)
        pts.append(P)
        wts.append(W)
        own.append(np.full(W.size, i))
    P, W, own = np.concatenate(pts), np.concatenate(wts), np.concatenate(own)
    pv, g = evaluate(fs, u, p, P)
    D = 0.5 * (g + g.transpose(1, 0, 2))
    sig = newtonian_stress(pv, D, eta)                                    # (2, 2, m)
    inside = centre_in(P, half)
    out = []
    for m in (inside, ~inside):
        out.append(np.stack([[np.bincount(own[m], weights=(W * sig[a, b])[m], minlength=n) for b in range(2)]
                             for a in range(2)]).transpose(2, 0, 1))
    return out[0], out[1]


def region_stress(result, pressure_only=False):
    """Bulk stress of the extended A-domain, Eq. (28), and eps_eff, eta_r (Eq. 29).

    sigma = [int_A sigma_hat + sum_{c-int} int_{A_c-int} sigma_hat - sum_{c-ext} int_{A_c-ext}
    sigma_hat + sum_{centre in A} <lambda, x>_i] / (|A| + sum A_c-int - sum A_c-ext),
    with A_c-int the part outside A of a crossing particle whose centre is inside A and
    A_c-ext the part inside A of one whose centre is outside. With a lubrication correction, a
    disk's moment also holds its pairs' unresolved gap tractions at their contact points
    (`fdm.lubrication.pair_tractions`; they cancel in pairs with both disks counted, and are what
    keeps a pair that straddles A's side from adding F_lub times its distance from the origin).
    The paper keeps only -p I in
    the two crossing integrals (remark iii; D ~ 0 inside the rings); we integrate the full
    sigma_hat = -p I + 2 eta D by default (`pressure_only=True` gives the paper's form).

    Parameters
    ----------
    result : fdm.result.Result with fields (solve(..., keep_fields=True))

    Returns
    -------
    RegionStress
    """
    scene = result.scene
    fs = result.fields["fixed"]
    u, p, lam = result.fields["u"], result.fields["p"], result.fields["lam"]
    pts, owner = result.fields["points"], result.fields["owner"]
    half = tuple(float(h) for h in half_A(scene.domain))
    rf = region_functionals(fs, half)
    P = rf.int_p @ p
    G = rf.int_grad @ u
    D = 0.5 * (G + G.T)
    num = -P * np.eye(2) + 2.0 * fs.eta * D
    c, r = scene.centres, scene.radii
    cin, cross, _, area, (n_int, n_cint, n_cext) = extended_domain(c, r, half)
    if len(r):
        ci = np.flatnonzero(cross)
        s_in, s_out = _split_integrals(fs, u, p, c[ci], r[ci], half)
        if pressure_only:
            s_in = np.trace(s_in, axis1=1, axis2=2)[:, None, None] / 2 * np.eye(2)
            s_out = np.trace(s_out, axis1=1, axis2=2)[:, None, None] / 2 * np.eye(2)
        ci_in = cin[ci]
        num = num + s_out[ci_in].sum(axis=0) - s_in[~ci_in].sum(axis=0)
        sel = cin[owner]
        num = num + multiplier_moment(lam[sel], pts[sel])
        lt = result.fields.get("lubrication_tractions")
        if lt is not None:          # gap tractions of corrected pairs at their contact points
            for side in ("i", "j"):
                m = cin[lt[side]]
                num = num + np.einsum("mi,mj->ij", lt["force_" + side][m], lt["contact"][m])
    sigma = num / area
    Dm = D / rf.area
    e = eps_eff(Dm)
    return RegionStress(stress=sigma, D=Dm, eps_eff=e, eta_r=relative_viscosity(sigma, scene.eta, e), p_mean=float(P / rf.area),
                        area=float(area), n_int=n_int, n_cint=n_cint, n_cext=n_cext)


# ---------------------------------------------------------------------------- Fig. 21
#: definitions of the closest-neighbour distances of Fig. 21 (`neighbour_distances`)
DISTANCE_DEFINITIONS = ("two-sided", "one-sided", "component", "one-sided component")


def neighbour_distances(centres, half, definition="two-sided"):
    """Mean horizontal and vertical closest-neighbour distances (Fig. 21).

    For each particle with its centre in A, the horizontal distance is that to the closest
    other particle (anywhere in A+B) inside a 90-degree window about the x-axis; the vertical
    one uses the window about the y-axis. Both are averaged over the particles in A that have
    such a neighbour. The paper does not define the window exactly, so four definitions:

    - 'two-sided' (the series' d_h, d_v): window |dy| <= |dx| on either side, centre distance;
    - 'one-sided': only the neighbours to the right (dx > 0, |dy| <= dx) / above;
    - 'component': two-sided window, the x (y) component |dx| (|dy|) instead of the centre
      distance, minimised over the window;
    - 'one-sided component': both.

    Returns
    -------
    (d_h, d_v) : floats (nan when undefined)
    """
    if definition not in DISTANCE_DEFINITIONS:
        raise ValueError(f"definition must be one of {DISTANCE_DEFINITIONS}, got {definition!r}")
    c = np.asarray(centres, float).reshape(-1, 2)
    cin = centre_in(c, half)
    if cin.sum() == 0 or len(c) < 2:
        return float("nan"), float("nan")
    d = c[None, :, :] - c[cin][:, None, :]               # (n_in, n, 2)
    dist = np.hypot(d[..., 0], d[..., 1])
    self_ = dist == 0.0                                  # self (and exact coincidence)
    one = definition.startswith("one-sided")
    comp = definition.endswith("component")
    out = []
    for a, b in ((0, 1), (1, 0)):                        # (along, across): horizontal, vertical
        along, across = d[..., a], d[..., b]
        win = (np.abs(across) <= along) if one else (np.abs(across) <= np.abs(along))
        val = np.abs(along) if comp else dist
        m = np.where(win & ~self_, val, np.inf).min(axis=1)
        m = m[np.isfinite(m)]
        out.append(float(m.mean()) if m.size else float("nan"))
    return out[0], out[1]
