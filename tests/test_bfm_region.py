"""The reference's Eq. (28) region integrals (`bfm_reference.solve(..., region=)`) against the
exact cylinder-in-strain solution (`fdm.exact`).

The expected values are computed here without the finite-element fields and without
`fdm.production.region`:

- int_{A \\ P} p dA by Gauss-Legendre in x (the x-range that meets the disk in the variable
  theta of x = c_x - a cos(theta), so that the chord ends are smooth) times Gauss-Legendre in y
  on the one or two intervals outside the disk;
- int_{A \\ P} grad u dA = the line integral of u n^T over the sides of A outside the disk
  (u = 0 on the fixed disk), by Gauss-Legendre;
- the disk's traction moment: the stresslet S = 4 pi eta a^2 E of the exact solution, minus
  p_c pi a^2 I for the pressure gauge (the solvers pin p = 0 at a corner, the exact p is 0 at
  infinity: the discrete p is p_exact - p_exact(corner));
- the crossing part of the disk inside A by the same quadrature.

Two placements: a disk centred in a narrow A, crossing both vertical sides (centre inside:
its traction moment counts and its outer parts join the domain), and a disk crossing a side of A
with its centre outside (its inner part leaves the domain and its moment does not count).
"""
import numpy as np
import pytest

import bfm_reference
import fdm.exact as exact
from fdm.errors import SceneError
from fdm.scene import Box, Particle, Scene, ThreeLayer

A, EPS, ETA = 0.05, 0.5, 1.0
GL = np.polynomial.legendre.leggauss(40)


def _gl(lo, hi):
    x, w = GL
    return 0.5 * (hi - lo) * x + 0.5 * (hi + lo), 0.5 * (hi - lo) * w


def _area_integral(f, half, centre):
    """int over the rectangle |x| < ax, |y| < ay minus the disk (radius A, `centre`, whose
    y-range lies inside the rectangle) of f(x, y), vectorised."""
    ax, ay = half
    cx, cy = centre
    lo, hi = max(-ax, cx - A), min(ax, cx + A)
    total = 0.0
    for a, b in ((-ax, lo), (hi, ax)):                  # x-strips that miss the disk
        if b > a:
            x, wx = _gl(a, b)
            y, wy = _gl(-ay, ay)
            total += np.einsum("i,j,ij->", wx, wy, f(x[:, None], y[None, :]))
    t, wt = _gl(np.arccos((cx - lo) / A), np.arccos((cx - hi) / A))   # x = cx - A cos t
    x, half_chord = cx - A * np.cos(t), A * np.sin(t)
    wx = wt * A * np.sin(t)
    for sgn in (-1.0, 1.0):                             # below and above the disk
        u, wu = GL
        ya, yb = (-ay, cy - half_chord) if sgn < 0 else (cy + half_chord, ay)
        y = 0.5 * (yb - ya)[:, None] * u[None, :] + 0.5 * (yb + ya)[:, None]
        total += np.einsum("i,ij,ij->", wx, 0.5 * (yb - ya)[:, None] * wu[None, :], f(x[:, None], y))
    return total


def _grad_integral(half, centre):
    """int_{A \\ P} du_i/dx_j dA = sum over the sides of A of int u_i n_j ds (u = 0 on P)."""
    ax, ay = half
    G = np.zeros((2, 2))
    for side, (n, fixed) in enumerate((((1, 0), ax), ((-1, 0), -ax), ((0, 1), ay), ((0, -1), -ay))):
        s, w = _gl(-(ay if side < 2 else ax), ay if side < 2 else ax)
        x, y = (np.full_like(s, fixed), s) if side < 2 else (s, np.full_like(s, fixed))
        inside = np.hypot(x - centre[0], y - centre[1]) < A
        if inside.any():                               # a side cut by the disk: split at the arc
            d = np.sqrt(A ** 2 - (fixed - centre[0 if side < 2 else 1]) ** 2)
            c = centre[1 if side < 2 else 0]
            lim = ay if side < 2 else ax
            parts = [_gl(-lim, c - d), _gl(c + d, lim)]
        else:
            parts = [(s, w)]
        for s, w in parts:
            x, y = (np.full_like(s, fixed), s) if side < 2 else (s, np.full_like(s, fixed))
            u, v = exact.velocity(x, y, EPS, A, centre)
            G += np.outer([w @ u, w @ v], n)
    return G


def _expected(scene, half, centre):
    pc = exact.pressure(*scene.pressure_point, EPS, A, ETA, centre)
    P = _area_integral(lambda x, y: exact.pressure(x, y, EPS, A, ETA, centre) - pc, half, centre)
    G = _grad_integral(half, centre)
    D = 0.5 * (G + G.T)
    num = -P * np.eye(2) + 2.0 * ETA * D
    fluid_area = _area_integral(lambda x, y: np.ones(np.broadcast(x, y).shape), half, centre)
    a_in = 4.0 * half[0] * half[1] - fluid_area
    c_in = abs(centre[0]) < half[0] and abs(centre[1]) < half[1]
    if c_in:
        num = num + exact.stresslet(EPS, A, ETA) - pc * np.pi * A ** 2 * np.eye(2)
        area = 4.0 * half[0] * half[1] + np.pi * A ** 2 - a_in
    else:
        area = 4.0 * half[0] * half[1] - a_in
    sigma = num / area
    eps_eff = 0.5 * (D[0, 0] - D[1, 1]) / (4.0 * half[0] * half[1])
    return sigma, eps_eff, (sigma[0, 0] - sigma[1, 1]) / (4.0 * ETA * eps_eff)


def _scene(centre):
    return Scene(domain=Box(lx=1.0, ly=1.0), particles=(Particle(centre=centre, radius=A),), eps=EPS, eta=ETA,
                 boundary_velocity=exact.ExactStrainBC(eps=EPS, a=A, centre=centre))


@pytest.mark.parametrize("centre, half, counts", [
    ((0.0, 0.0), (0.03, 0.2), (0, 1, 0)),        # crossing both vertical sides, centre inside
    ((0.25, 0.0), (0.22, 0.2), (0, 0, 1)),       # crossing the right side, centre outside
])
def test_region_stress_matches_exact_solution(centre, half, counts):
    """Eq. (28) deviatoric stress, eps_eff and eta_r of P4 on h_surface = a/8 within 1e-6 of the
    exact values (measured when the gate was set: 4.7e-8 / 1.5e-8 deviatoric, eps_eff 9.9e-8 /
    1.5e-8, eta_r 5.2e-8 / 1e-15; P3 on the same mesh is at 1e-5). The isotropic part is the
    pressure level, which the corner pin fixes only to the accuracy of the corner pressure
    (2.8e-4 off here), so it is not compared. With the centre outside A, eta_r is |A| / |A_ext|
    whatever the fields: that case checks the areas, eps_eff and the deviatoric stress the fields."""
    sc = _scene(centre)
    res = bfm_reference.solve(sc, h_surface=A / 8, h_far=A, order=4, estimate=False, region=half)
    reg = res.info["region"]
    sigma, eps_eff, eta_r = _expected(sc, half, centre)
    assert (reg["n_int"], reg["n_cint"], reg["n_cext"]) == counts
    assert abs(reg["fluid_area_error"]) < 1e-9
    dev = np.array([[1.0, 0.0], [0.0, -1.0]]) * 0.5 * (sigma[0, 0] - sigma[1, 1])
    got = reg["stress"] - 0.5 * np.trace(reg["stress"]) * np.eye(2)
    assert np.abs(got - dev).max() / np.abs(dev).max() < 1e-6, (got, dev)
    assert abs(reg["eps_eff"] / eps_eff - 1) < 1e-6, (reg["eps_eff"], eps_eff)
    assert abs(reg["eta_r"] / eta_r - 1) < 1e-6, (reg["eta_r"], eta_r)


def test_region_of_the_whole_box_is_the_bulk_stress():
    """region=True on a Box is the whole box (as in `fdm.production.region`): Eq. (28) is Eq. (21)."""
    sc = Scene(domain=Box(lx=1.0, ly=1.0), particles=(Particle(centre=(0.1, -0.05), radius=A, free=True),),
               eps=EPS, eta=ETA)
    res = bfm_reference.solve(sc, order=2, estimate=False, region=True)
    assert np.abs(res.info["region"]["stress"] - res.bulk_stress).max() < 1e-10 * np.abs(res.bulk_stress).max()


@pytest.mark.slow
def test_embedding_region_a_leaves_the_solution_unchanged_within_its_error():
    """The sides of A become mesh edges on a three-layer domain: a different mesh of the same
    problem, so the whole-domain particle stress moves by no more than the P2-P3 estimate."""
    dom = ThreeLayer(lxA=0.5, lyA=0.5, lxB=0.25, lyB=0.25, lxC=0.1, lyC=0.1, nxA=20, nyA=20, nxB=5, nyB=5,
                     nxC=2, nyC=2)
    parts = (Particle(centre=(0.24, 0.05), radius=A, free=True), Particle(centre=(-0.1, -0.2), radius=A, free=True))
    sc = Scene(domain=dom, particles=parts, eps=EPS, eta=ETA)
    plain = bfm_reference.solve(sc, order=2)
    embedded = bfm_reference.solve(sc, order=2, region=True)
    d = np.abs(plain.particle_stress - embedded.particle_stress).max() / np.abs(plain.particle_stress).max()
    assert d < plain.info["error_estimate"], (d, plain.info["error_estimate"])
    assert embedded.info["region"]["n_cint"] == 1 and embedded.info["region"]["n_int"] == 1


@pytest.mark.parametrize("region", [(0.0, 0.2), (0.2, 0.7), "A", (0.1,)])
def test_bad_region_is_refused(region):
    with pytest.raises(SceneError, match="region"):
        bfm_reference.solve(_scene((0.0, 0.0)), h_surface=A / 2, order=2, estimate=False, region=region)
