"""Tests of the boundary-fitted reference solver `bfm_reference` (paper Eqs. 1-5, 21-22).

- exact cylinder-in-strain solution (`fdm.exact`): observed L2 orders of P2-P1 and P3-P2,
  the variational traction reproducing the stresslet S = 4 pi eta a^2 E, and the bulk stress
  and its fluid part against the exact values computed here from the box boundary;
- the paper's Section 5 test (Eq. 5 boundary data);
- a free disk off-centre (force- and torque-free, Eqs. 13-14);
- bad input.
"""
import numpy as np
import pytest

import bfm_reference
import fdm.exact as exact
from fdm.errors import SceneError
from fdm.io import read_result, write_result
from fdm.scene import Box, Particle, Scene, ThreeLayer
from fdm.scenes import paper_single

A_RAD = 0.05
EPS = 0.5


def _exact_scene():
    return Scene(domain=Box(lx=1.0, ly=1.0), particles=(Particle(centre=(0.0, 0.0), radius=A_RAD),),
                 eps=EPS, eta=1.0, boundary_velocity=exact.ExactStrainBC(eps=EPS, a=A_RAD))


def _study(order, divisors):
    sc = _exact_scene()
    rows = []
    for d in divisors:
        hs = A_RAD / d
        sol = bfm_reference.solve_fields(sc, h_surface=hs, h_far=4 * hs, order=order)
        rows.append((hs, bfm_reference.exact_errors(sol, EPS, A_RAD, 1.0), sol.result))
    return rows


def _rate(rows, key):
    h = np.array([r[0] for r in rows])
    e = np.array([r[1][key] for r in rows])
    return np.polyfit(np.log(h), np.log(e), 1)[0]


def _dev(s):
    return s - 0.5 * np.trace(s) * np.eye(2)


#: default studies on h_surface = a/2, a/4, a/8 (P2 3.4 s, P3 5.2 s on 2 cores); the slow test
#: repeats them on a/4, a/8, a/16 (P3 alone 27 s there)
DIVISORS, SLOW_DIVISORS = (2, 4, 8), (4, 8, 16)


@pytest.fixture(scope="module")
def p2_study():
    return _study(2, DIVISORS)


@pytest.fixture(scope="module")
def p3_study():
    return _study(3, DIVISORS)


def _assert_order(rate, measured, expected, what):
    """Observed order within [measured - 0.3, expected + 0.3]: the lower gate sits 0.3 below
    the order measured on these meshes (deterministic: gmsh meshes and direct solves), the upper
    one 0.3 above the textbook order (a faster rate means a broken error measure)."""
    assert measured - 0.3 < rate < expected + 0.3, f"{what}: observed order {rate:.3f}, measured " \
        f"{measured} when the gate was set, textbook {expected}"


def test_p2_orders(p2_study):
    """Taylor-Hood P2-P1: velocity L2 O(h^3), pressure L2 O(h^2). Measured on a/2, a/4, a/8:
    2.92 and 1.92 (pre-asymptotic on a/2; 2.99 / 1.95 on a/4..a/16, the slow test)."""
    _assert_order(_rate(p2_study, "u_l2"), 2.92, 3.0, "P2-P1 velocity L2")
    _assert_order(_rate(p2_study, "p_l2"), 1.92, 2.0, "P2-P1 pressure L2")


def test_p3_orders(p3_study):
    """P3-P2: velocity L2 O(h^4), pressure L2 O(h^3). Measured on a/2, a/4, a/8: 3.73 and 2.87
    (3.86 / 2.92 on a/4..a/16, the slow test)."""
    _assert_order(_rate(p3_study, "u_l2"), 3.73, 4.0, "P3-P2 velocity L2")
    _assert_order(_rate(p3_study, "p_l2"), 2.87, 3.0, "P3-P2 pressure L2")


@pytest.mark.slow
def test_orders_on_finer_meshes():
    """The same studies on a/4, a/8, a/16 (~40 s). Measured: P2 2.99 / 1.95, P3 3.86 / 2.92."""
    p2, p3 = _study(2, SLOW_DIVISORS), _study(3, SLOW_DIVISORS)
    _assert_order(_rate(p2, "u_l2"), 2.99, 3.0, "P2-P1 velocity L2")
    _assert_order(_rate(p2, "p_l2"), 1.95, 2.0, "P2-P1 pressure L2")
    _assert_order(_rate(p3, "u_l2"), 3.86, 4.0, "P3-P2 velocity L2")
    _assert_order(_rate(p3, "p_l2"), 2.92, 3.0, "P3-P2 pressure L2")


def test_stresslet_variational_traction(p3_study):
    S = exact.stresslet(EPS, A_RAD, 1.0)  # A = 1
    res = p3_study[-1][2]
    err_var = np.max(np.abs(_dev(res.particle_stress) - S)) / np.max(np.abs(S))
    err_dir = np.max(np.abs(_dev(res.info["particle_stress_direct"]) - S)) / np.max(np.abs(S))
    assert err_var < 1e-6, f"deviatoric particle stress error {err_var:.2e} (direct: {err_dir:.2e})"
    assert err_var < err_dir, f"variational {err_var:.2e} not better than direct {err_dir:.2e}"


def test_variational_traction_converges(p2_study, p3_study):
    S = exact.stresslet(EPS, A_RAD, 1.0)
    for rows in (p2_study, p3_study):
        errs = [np.max(np.abs(_dev(r[2].particle_stress) - S)) for r in rows]
        assert all(a > b for a, b in zip(errs, errs[1:])), errs


def _exact_box_stresses(n_panels=16, n_gauss=64, fd=1e-5):
    """Exact <sigma> and <sigma>_f of the exact-BC scene on the unit box (A = 1), from the box
    boundary only, independently of either solver:

    - fluid part (Eq. 22): 2 eta <D> = 2 eta (1/A) int_box sym(u n) ds (divergence theorem;
      D = 0 in the disk) and <p>_f = 0 (p ~ (x^2 - y^2)/r^4 is odd under the 90 degree
      rotation that maps the box minus the disk onto itself);
    - bulk (Eq. 21): (1/A) int_box (sigma.n) x^T ds, the moment of the box traction
      (div sigma = 0 in the fluid, the disk traction moment is the stresslet), sigma from the
      exact pressure and central differences (step fd) of the exact velocity.
    """
    g, w = np.polynomial.legendre.leggauss(n_gauss)
    edges = np.linspace(-0.5, 0.5, n_panels + 1)
    s = (0.5 * (edges[1:] - edges[:-1])[:, None] * g + 0.5 * (edges[1:] + edges[:-1])[:, None]).ravel()
    ws = np.tile(0.5 * (edges[1] - edges[0]) * w, n_panels)
    pts, nrm = [], []
    for n in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        side = 0.5 * (n[0] + n[1]) * np.ones_like(s)
        pts.append(np.stack([side, s]) if n[0] else np.stack([s, side]))
        nrm.append(np.tile(np.array(n, float)[:, None], (1, s.size)))
    X, N, W = np.concatenate(pts, 1), np.concatenate(nrm, 1), np.tile(ws, 4)
    u = np.array(exact.velocity(X[0], X[1], EPS, A_RAD))
    un = np.einsum("ik,jk,k->ij", u, N, W)
    fluid = un + un.T                                       # 2 eta <D>, eta = 1
    G = np.empty((2, 2, X.shape[1]))
    for j, (dx, dy) in enumerate(((fd, 0.0), (0.0, fd))):
        G[:, j] = (np.array(exact.velocity(X[0] + dx, X[1] + dy, EPS, A_RAD))
                   - np.array(exact.velocity(X[0] - dx, X[1] - dy, EPS, A_RAD))) / (2 * fd)
    sig = -exact.pressure(X[0], X[1], EPS, A_RAD, 1.0) * np.eye(2)[:, :, None] + (G + G.transpose(1, 0, 2))
    t = np.einsum("ijk,jk->ik", sig, N)
    bulk = np.einsum("ik,jk,k->ij", t, X, W)
    return bulk, fluid


def test_stresses_and_forces_match_the_exact_solution(p3_study):
    """Bulk stress and fluid part of P3 on a/8 against `_exact_box_stresses`, and the force and
    torque on the fixed disk against the exact zero (the exact flow is symmetric).

    The two exact values obey Eq. (21) with the stresslet of `fdm.exact` (checked first, to
    1e-9: quadrature and finite-difference error). Measured errors of the solver: bulk 7e-9
    (1.9e-5, 4.3e-7, 7.4e-9 on a/2, a/4, a/8: it converges like the particle part), fluid 3e-11
    (the interpolated boundary data and the pressure mean of a not exactly symmetric mesh),
    force 2e-9 and torque 3e-11 (scales 4 eta eps 2 pi a = 0.63 and 0.63 a); gated about ten
    times above. A wrong area, a missing factor 2 eta, a particle part left out of the bulk
    stress or a sign error in the traction moment all fail by 1e-2 or more."""
    bulk_ex, fluid_ex = _exact_box_stresses()
    S = exact.stresslet(EPS, A_RAD, 1.0)
    assert np.abs(bulk_ex - fluid_ex - S).max() < 1e-9, bulk_ex - fluid_ex - S
    assert abs(fluid_ex[0, 0] - 2 * EPS) > 5e-3            # the exact box data are not eps x
    res = p3_study[-1][2]
    assert np.abs(res.fluid_stress - fluid_ex).max() < 1e-9, res.fluid_stress - fluid_ex
    assert np.abs(res.bulk_stress - bulk_ex).max() < 1e-7, res.bulk_stress - bulk_ex
    assert np.abs(res.info["particle_forces"]).max() < 1e-7, res.info["particle_forces"]
    assert np.abs(res.info["particle_torques"]).max() < 1e-9, res.info["particle_torques"]
    assert res.residual < 1e-10


def test_timings_are_positive_and_add_up_to_the_total(p2_study):
    for _, _, res in p2_study:
        t = dict(res.timings)
        total = t.pop("total")
        assert t and all(v >= 0 for v in t.values()), res.timings
        # the stages are disjoint parts of the total (only a few lines between them are untimed)
        assert 0.8 * total <= sum(t.values()) <= total, res.timings


def test_result_summary_round_trips_through_json(p2_study, tmp_path):
    """`fdm.io.write_result` writes `Result.summary()` as JSON and `read_result` reads it back:
    every number comes back exactly (JSON floats are written with repr, which round-trips)."""
    res = p2_study[0][2]
    path = tmp_path / "result.json"
    write_result(res, str(path))
    back = read_result(str(path))
    for key in ("bulk_stress", "fluid_stress", "particle_stress", "rigid"):
        assert np.array_equal(np.array(back[key]), getattr(res, key)), key
    assert back["lubrication_stress"] is None
    assert back["backend"] == res.backend and back["residual"] == res.residual
    assert back["timings"] == res.timings
    assert back["info"]["order"] == 2 and back["info"]["ndof"] == res.info["ndof"]
    assert np.array_equal(np.array(back["info"]["particle_forces"]), res.info["particle_forces"])
    assert np.array_equal(np.array(back["info"]["particle_stress_direct"]), res.info["particle_stress_direct"])


@pytest.fixture(scope="module")
def paper():
    return bfm_reference.solve(paper_single(), order=2)


def test_paper_single(paper):
    r = paper
    E = np.diag([0.5, -0.5])
    # 2 eta <D> = 2 eta E exactly (D = 0 inside the rigid disk; divergence theorem)
    np.testing.assert_allclose(r.info["two_eta_D"], 2.0 * E, atol=1e-10)
    assert r.info["two_eta_D_minus_two_eta_E"] < 1e-10
    # particle part: Einstein 4 pi a^2 eps / A = 0.0157, walls raise it ~3 %
    assert 0.0157 < r.particle_stress[0, 0] < 0.0167
    assert -0.0167 < r.particle_stress[1, 1] < -0.0157
    assert abs(r.bulk_stress[0, 1]) < 1e-5 and abs(r.bulk_stress[1, 0]) < 1e-5
    # fluid part (Eq. 22, its own integral of sigma over the fluid): deviatoric part 2 eta E exactly
    # (the divergence theorem above), isotropic part -<p>_f = 0 by the antisymmetry of p under the
    # 90 degree rotation, up to the mesh asymmetry (measured 1.2e-6)
    assert np.abs(_dev(r.fluid_stress) - 2.0 * E).max() < 1e-10, r.fluid_stress
    assert abs(0.5 * np.trace(r.fluid_stress)) < 1e-5, r.fluid_stress
    # the bulk stress (fluid + traction moment) is symmetric and traceless by the same symmetry
    assert abs(np.trace(r.bulk_stress)) < 1e-5, r.bulk_stress
    # the direct boundary quadrature agrees to a few digits
    assert r.info["direct_minus_variational"] < 1e-4
    # a fixed centred disk: zero force by symmetry, up to the unstructured mesh asymmetry
    assert np.all(np.abs(r.info["particle_forces"]) < 1e-5)


def test_free_disk_off_centre():
    X, Y = 0.1, 0.05
    sc = Scene(domain=Box(), particles=(Particle(centre=(X, Y), radius=0.05, free=True),), eps=EPS)
    r = bfm_reference.solve(sc, order=2)
    U, V, om = r.rigid[0]
    assert abs(om) < 2e-3 * EPS, f"omega = {om}"  # measured -4.2e-4: the walls break the symmetry
    assert abs(U - EPS * X) < 0.05 * EPS * X, f"U = {U}, affine {EPS * X}"
    assert abs(V + EPS * Y) < 0.05 * EPS * Y, f"V = {V}, affine {-EPS * Y}"
    assert np.all(np.abs(r.info["particle_forces"]) < 1e-10)
    assert abs(r.info["particle_torques"][0]) < 1e-10
    # direct sigma.n quadrature: only approximately force-free (scale 4 eta eps 2 pi R = 0.63)
    assert np.all(np.abs(r.info["particle_forces_direct"]) < 1e-3)
    # fluid part: deviatoric part 2 eta E exactly (divergence theorem; a rigid motion has D = 0)
    assert np.abs(_dev(r.fluid_stress) - np.diag([EPS, -EPS]) * 2.0).max() < 1e-10, r.fluid_stress


def test_fixed_moving_particle_and_three_layer():
    """Prescribed rigid motion and a ThreeLayer outer boundary (only the outer box matters).

    The disk at X = (0.05, 0) is held at rest, moved with the local imposed velocity
    U = eps X = 0.025, and left free. Stokes flow is linear in the prescribed velocity, so the
    x-force is F(U) = F(0) (1 - U / U_free), with U_free the velocity at which it vanishes
    (the free solve): the prescribed motion must reach the boundary condition for this to hold.
    Measured: F(0) = 0.198, F(0.025) = 1.264e-3, prediction 1.264e-3 (2e-4 apart; the free disk
    also has V, omega ~ 1e-5 that couple weakly). Gate 1% of F(0.025); ignoring the prescribed
    velocity gives F(0.025) = F(0) and fails by a factor 150."""
    dom = ThreeLayer(lxA=0.5, lyA=0.5, lxB=0.125, lyB=0.125, lxC=0.125, lyC=0.125)

    def solve(**kw):
        sc = Scene(domain=dom, particles=(Particle(centre=(0.05, 0.0), radius=0.04, **kw),), eps=EPS)
        return bfm_reference.solve(sc, order=2)

    moving, held, free = solve(velocity=(0.025, 0.0), omega=0.0), solve(), solve(free=True)
    u_free = free.rigid[0, 0]
    assert abs(u_free - 0.025) < 0.05 * 0.025, free.rigid        # close to the affine velocity
    f_moving, f_held = moving.info["particle_forces"][0][0], held.info["particle_forces"][0][0]
    assert f_held > 0.1, f_held                                    # the held disk feels the strain
    predicted = f_held * (1.0 - 0.025 / u_free)
    assert abs(f_moving - predicted) < 0.01 * abs(f_moving), (f_moving, predicted, f_held)
    assert moving.info["two_eta_D_minus_two_eta_E"] < 1e-10
    assert np.all(np.isfinite(moving.bulk_stress))


@pytest.mark.parametrize("kw, match", [
    ({"h_surface": 0.0}, "h_surface"),
    ({"h_surface": -1e-3}, "h_surface"),
    ({"h_far": 0.0}, "h_far"),
    ({"h_far": float("nan")}, "h_far"),
    ({"order": 1}, "order"),
    ({"order": 2.5}, "order"),
    ({"inverse": "sparsecholesky"}, "sparsecholesky"),
    ({"inverse": "nonexistent_solver"}, "nonexistent_solver"),
])
def test_bad_input(kw, match):
    with pytest.raises(SceneError, match=match):
        bfm_reference.solve(paper_single(), **kw)


def test_too_fine_mesh_refused():
    with pytest.raises(SceneError, match="too many"):
        bfm_reference.solve(paper_single(), h_surface=1e-9, h_far=1e-7)


def test_gmsh_failure_is_scene_error(monkeypatch):
    import gmsh

    def boom(*args, **kw):
        raise Exception("simulated gmsh meshing failure")

    monkeypatch.setattr(gmsh.model.mesh, "generate", boom)
    with pytest.raises(SceneError, match="gmsh failed.*simulated gmsh meshing failure"):
        bfm_reference.solve(paper_single())
    assert not gmsh.isInitialized()


def test_net_flux_refused():
    sc = Scene(domain=Box(), particles=(Particle(centre=(0.0, 0.0), radius=0.05),),
               boundary_velocity=_Source())
    with pytest.raises(SceneError, match="net flux"):
        bfm_reference.solve(sc)


class _Source:
    """Radial outflow u = x, v = y: net flux 2 per unit area, incompatible with div u = 0."""

    def __call__(self, x, y):
        return np.asarray(x, float), np.asarray(y, float)

    def __hash__(self):
        return 1


@pytest.mark.slow
def test_converged_paper_reference(paper):
    """The cached reference (P4, R/8) agrees with an independent discretisation computed here
    (P3 on a twice finer mesh, R/16): reports/bfm_reference.md measured relative errors
    7.5e-8 and 1.3e-8 against P4 R/32, so they must agree to ~1e-7 relative."""
    ref = bfm_reference.converged_paper_reference()
    np.testing.assert_allclose(ref.particle_stress, paper.particle_stress, atol=1e-5)
    R = 0.05
    other = bfm_reference.solve(paper_single(), h_surface=R / 16, h_far=10 * R / 16, order=3, estimate=False)
    assert abs(ref.particle_stress[0, 0] - other.particle_stress[0, 0]) < 2e-7 * abs(other.particle_stress[0, 0])
    assert ref.info["order"] == 4


def test_scene_validation_still_applies():
    with pytest.raises(SceneError):
        Scene(domain=Box(), particles=(Particle(centre=(0.48, 0.0), radius=0.05),))


# ------------------------------------------------------------------ error estimate and tol
def test_error_estimate_matches_the_true_error(paper):
    """P2 at R/10: its estimate (difference to P3 on the same mesh) against its true error
    (against the converged P4 R/8 reference, another mesh and order): measured 2.67e-4 vs
    2.70e-4."""
    true = abs(paper.particle_stress[0, 0] / bfm_reference.converged_paper_reference().particle_stress[0, 0] - 1)
    est = paper.info["error_estimate"]
    assert 0.5 * true < est < 2.0 * true, (est, true)
    assert bfm_reference.solve(paper_single(), order=2, estimate=False).info["error_estimate"] is None


def test_default_meets_its_tolerance_on_the_paper_test():
    """Default (adaptive, tol 1e-5): P2 -> P3 -> P4 on the paper test; the returned P4 result's
    true error against the converged reference is below the tolerance as well."""
    res = bfm_reference.solve(paper_single())
    assert res.info["tol_met"] and res.info["error_estimate"] <= bfm_reference.solver.DEFAULT_TOL
    ref = bfm_reference.converged_paper_reference().particle_stress[0, 0]
    assert abs(res.particle_stress[0, 0] / ref - 1) < bfm_reference.solver.DEFAULT_TOL
    assert res.info["order"] == 4   # measured: P2 vs P3 2.7e-4, P3 vs P4 2.4e-6
    for bad in (0, -1e-3, 2.0, "small", True):
        with pytest.raises(SceneError, match="tol"):
            bfm_reference.solve(paper_single(), tol=bad)
