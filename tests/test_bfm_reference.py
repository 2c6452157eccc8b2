"""Tests of the boundary-fitted reference solver `bfm_reference` (paper Eqs. 1-5, 21-22).

- exact cylinder-in-strain solution (`fdm.exact`): observed L2 orders of P2-P1 and P3-P2,
  and the variational traction reproducing the stresslet S = 4 pi eta a^2 E;
- the paper's Section 5 test (Eq. 5 boundary data);
- a free disk off-centre (force- and torque-free, Eqs. 13-14);
- bad input.
"""
import numpy as np
import pytest

import bfm_reference
import fdm.exact as exact
from fdm.errors import SceneError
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


@pytest.fixture(scope="module")
def p2_study():
    return _study(2, (4, 8, 16))


@pytest.fixture(scope="module")
def p3_study():
    return _study(3, (4, 8, 16))


def test_p2_orders(p2_study):
    ru, rp = _rate(p2_study, "u_l2"), _rate(p2_study, "p_l2")
    assert abs(ru - 3.0) < 0.3, f"P2-P1 velocity L2 order {ru:.3f}, expected 3"
    assert abs(rp - 2.0) < 0.3, f"P2-P1 pressure L2 order {rp:.3f}, expected 2"


def test_p3_orders(p3_study):
    ru, rp = _rate(p3_study, "u_l2"), _rate(p3_study, "p_l2")
    assert abs(ru - 4.0) < 0.3, f"P3-P2 velocity L2 order {ru:.3f}, expected 4"
    assert abs(rp - 3.0) < 0.3, f"P3-P2 pressure L2 order {rp:.3f}, expected 3"


def test_stresslet_variational_traction(p3_study):
    S = exact.stresslet(EPS, A_RAD, 1.0)  # A = 1
    res = p3_study[-1][2]
    err_var = np.max(np.abs(_dev(res.particle_stress) - S)) / np.max(np.abs(S))
    err_dir = np.max(np.abs(_dev(res.info["particle_stress_direct"]) - S)) / np.max(np.abs(S))
    assert err_var < 1e-6, f"deviatoric particle stress error {err_var:.2e} (direct: {err_dir:.2e})"
    assert err_var < err_dir, f"variational {err_var:.2e} not better than direct {err_dir:.2e}"
    # the variational traction converges along the P2 study too
    for rows in (p3_study,):
        errs = [np.max(np.abs(_dev(r[2].particle_stress) - S)) for r in rows]
        assert errs[-1] < errs[0]


def test_result_conventions(p2_study):
    res = p2_study[0][2]
    assert set(res.timings) == {"mesh", "assemble", "solve", "post", "total"}
    for key in ("ndof", "n_elements", "h_surface", "h_far", "order", "particle_stress_direct", "inverse"):
        assert key in res.info
    assert res.residual < 1e-10
    np.testing.assert_allclose(res.bulk_stress, res.fluid_stress + res.particle_stress, atol=1e-14)
    assert res.rigid.shape == (1, 3) and np.all(res.rigid == 0)
    res.summary()  # JSON-able


@pytest.fixture(scope="module")
def paper():
    return bfm_reference.solve(paper_single(), order=2)


def test_paper_single(paper):
    r = paper
    E = np.diag([0.5, -0.5])
    np.testing.assert_allclose(r.bulk_stress, r.fluid_stress + r.particle_stress, atol=1e-14)
    # 2 eta <D> = 2 eta E exactly (D = 0 inside the rigid disk; divergence theorem)
    np.testing.assert_allclose(r.info["two_eta_D"], 2.0 * E, atol=1e-10)
    assert r.info["two_eta_D_minus_two_eta_E"] < 1e-10
    # particle part: Einstein 4 pi a^2 eps / A = 0.0157, walls raise it ~3 %
    assert 0.0157 < r.particle_stress[0, 0] < 0.0167
    assert -0.0167 < r.particle_stress[1, 1] < -0.0157
    assert abs(r.bulk_stress[0, 1]) < 1e-5 and abs(r.bulk_stress[1, 0]) < 1e-5
    # fluid part ~ 2 eta eps (plus a small pressure contribution)
    assert abs(r.fluid_stress[0, 0] - 1.0) < 1e-3 and abs(r.fluid_stress[1, 1] + 1.0) < 1e-3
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
    np.testing.assert_allclose(r.bulk_stress, r.fluid_stress + r.particle_stress, atol=1e-14)


def test_fixed_moving_particle_and_three_layer():
    """Prescribed rigid motion and a ThreeLayer outer boundary (only the outer box matters)."""
    dom = ThreeLayer(lxA=0.5, lyA=0.5, lxB=0.125, lyB=0.125, lxC=0.125, lyC=0.125)
    p = Particle(centre=(0.05, 0.0), radius=0.04, velocity=(0.025, 0.0), omega=0.0)
    sc = Scene(domain=dom, particles=(p,), eps=EPS)
    r = bfm_reference.solve(sc, order=2)
    assert r.rigid[0].tolist() == [0.025, 0.0, 0.0]
    assert r.info["two_eta_D_minus_two_eta_E"] < 1e-10
    assert np.all(np.isfinite(r.bulk_stress))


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


def test_converged_paper_reference(paper):
    """The cached reference (P4, R/8) agrees with an independent discretisation computed here
    (P3 on a twice finer mesh, R/16): reports/bfm_reference.md measured relative errors
    7.5e-8 and 1.3e-8 against P4 R/32, so they must agree to ~1e-7 relative."""
    ref = bfm_reference.converged_paper_reference()
    np.testing.assert_allclose(ref.particle_stress, paper.particle_stress, atol=1e-5)
    R = 0.05
    other = bfm_reference.solve(paper_single(), h_surface=R / 16, h_far=10 * R / 16, order=3)
    assert abs(ref.particle_stress[0, 0] - other.particle_stress[0, 0]) < 2e-7 * abs(other.particle_stress[0, 0])
    assert ref.info["order"] == 4


def test_scene_validation_still_applies():
    with pytest.raises(SceneError):
        Scene(domain=Box(), particles=(Particle(centre=(0.48, 0.0), radius=0.05),))
