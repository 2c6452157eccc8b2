"""Regression gates of the fdm solver for one configuration."""
import numpy as np
import pytest
from skfem import Basis, ElementQuad2, ElementVector, Functional

import fdm
from fdm import backends, exact
from fdm.assemble import collocation_rows, fixed_system
from fdm.description import held_points as ring


def test_no_particles_reproduces_linear_flow_box_and_three_layer():
    for dom in (fdm.Box(nx=12, ny=10, lx=1.2), fdm.ThreeLayer(nxA=10, nyA=10, nxB=3, nyB=3, nxC=2, nyC=2)):
        r = fdm.solve(fdm.Scene(domain=dom, eta=2.0, eps=0.5))
        fs = r.fields["fixed"]
        x, y = fs.basis_u.doflocs
        comp = np.zeros(fs.basis_u.N, int)
        comp[fs.vec_of_scalar[1]] = 1
        exact_u = np.where(comp == 0, 0.5 * x, -0.5 * y)
        assert np.abs(r.fields["u"] - exact_u).max() < 1e-12
        assert np.abs(r.fields["p"]).max() < 1e-11
        assert np.allclose(r.bulk_stress, 2 * 2.0 * np.diag([0.5, -0.5]), atol=1e-12, rtol=0)


def _fluid_velocity_error(r, rmin, a, eps):
    fs = r.fields["fixed"]
    m = fs.grid.mesh
    ok = np.flatnonzero(np.all(np.hypot(*m.p)[m.t] > rmin, axis=0))
    b = Basis(m, ElementVector(ElementQuad2()), intorder=6, elements=ok)

    @Functional
    def err(w):
        ue, ve = exact.velocity(w.x[0], w.x[1], eps, a)
        return (w["uh"][0] - ue) ** 2 + (w["uh"][1] - ve) ** 2

    return np.sqrt(err.assemble(b, uh=b.interpolate(r.fields["u"])))


def _exact_bc_errors(grids, a=0.05, eps=0.5):
    """Fixed disk (R = a) with the exact unbounded solution as outer Dirichlet data, default
    N_c: h, fluid velocity L2 error over r > 2a, and the relative error of the deviatoric
    particle contribution (Eqs. 23, 25) against S/A, S = 4 pi eta a^2 E (A = 1)."""
    bc = exact.ExactStrainBC(eps=eps, a=a)
    S = exact.stresslet(eps, a)
    hs, vel, sts = [], [], []
    for g in grids:
        r = fdm.solve(fdm.scenes.paper_single(grid=g, nc=None, radius=a, boundary_velocity=bc))
        P = r.particle_stress
        hs.append(1.0 / g)
        vel.append(_fluid_velocity_error(r, 2 * a, a, eps))
        sts.append(np.abs(P - 0.5 * np.trace(P) * np.eye(2) - S).max() / S[0, 0])
    return np.array(hs), np.array(vel), np.array(sts)


@pytest.fixture(scope="module")
def exact_bc_study():
    """Grids 20, 40, 80 (default N_c 8, 14, 26), shared by the two convergence tests (~5 s)."""
    return _exact_bc_errors((20, 40, 80))


def _order(h, err):
    return np.polyfit(np.log(h), np.log(err), 1)[0]


def test_exact_solution_velocity_converges(exact_bc_study):
    """Fluid velocity error (r > 2R) on grids 20, 40, 80.

    Expected order: the interface is not resolved by the fixed grid, so the extended solution
    has a gradient jump inside cut elements and the L2 velocity error of a fictitious-domain
    method is O(h) to O(h^1.5) (Girault & Glowinski 1995), not the Q2 optimum h^3. Away from
    the disk (r > 2R) it is faster: measured 7.5e-4, 1.5e-4, 2.8e-5, fitted order 2.37 (this
    range is pre-asymptotic and the far-field error follows the stresslet error; on 120x120 the
    error is 3.9e-5 again, so the fit is not extended there). Gate: the measured order minus
    0.3, and a cap on the finest error (measured 2.8e-5).
    """
    h, errs, _ = exact_bc_study
    rate = _order(h, errs)
    assert rate > 2.37 - 0.3, f"observed velocity order {rate:.2f} (measured 2.37), errors {errs}"
    assert errs[-1] < 6e-5, errs


def test_exact_solution_stresslet_converges(exact_bc_study):
    """Deviatoric particle contribution from the multipliers (Eqs. 23, 25) -> S/A.

    Expected ~2: the multipliers represent the traction to O(h) pointwise but the moment of a
    smooth traction density converges at second order. Measured relative errors on grids 20,
    40, 80: 22.9%, 5.8%, 1.14%, fitted order 2.16 (the N_c rounding makes the sequence
    irregular: 1.99 then 2.34 pairwise). Gate: within 0.3 of the measured order, and the finest
    error below 1.5%. The slow test repeats it on 30, 60, 120.
    """
    h, _, errs = exact_bc_study
    rate = _order(h, errs)
    assert abs(rate - 2.16) < 0.3, f"observed stresslet order {rate:.2f} (measured 2.16), relative errors {errs}"
    assert errs[-1] < 0.015, errs


@pytest.mark.slow
def test_exact_solution_stresslet_converges_fine():
    """As above on grids 30, 60, 120 (default N_c 10, 20, 38; ~13 s): measured 9.2%, 2.8%,
    0.37%, fitted order 2.31. Gate: within 0.3 of it, and < 0.5% on 120x120."""
    h, _, errs = _exact_bc_errors((30, 60, 120))
    rate = _order(h, errs)
    assert abs(rate - 2.31) < 0.3, f"observed stresslet order {rate:.2f} (measured 2.31), relative errors {errs}"
    assert errs[-1] < 5e-3, errs


def test_symmetry_centred_particle_fixed_and_free():
    fixed = fdm.solve(fdm.scenes.paper_single(grid=40, nc=16))
    assert abs(fixed.bulk_stress[0, 1]) < 1e-12 and abs(fixed.bulk_stress[1, 0]) < 1e-12
    assert np.abs(fixed.fields["lam"].sum(axis=0)).max() < 1e-12
    free = fdm.solve(fdm.scenes.paper_single(grid=40, nc=16, free=True))
    assert np.abs(free.rigid).max() < 1e-12
    assert np.allclose(free.bulk_stress, fixed.bulk_stress, atol=1e-12)


def test_free_particle_follows_local_flow_closer_in_larger_box():
    """An off-centre free disk translates with the local imposed velocity (eps X, -eps Y);
    the walls perturb it, less so in a larger box (same h = 0.02)."""
    X = (0.1, 0.05)
    errs, oms = [], []
    for L, g in ((0.6, 30), (1.2, 60)):
        r = fdm.solve(fdm.scenes.box([X], radius=0.05, grid=g, L=L, free=True))
        U, V, om = r.rigid[0]
        errs.append(np.hypot(U - 0.5 * X[0], V + 0.5 * X[1]) / np.hypot(0.5 * X[0], 0.5 * X[1]))
        oms.append(abs(om))
        assert np.abs(r.fields["forces"]).max() < 1e-10  # force-free (Eq. 13)
    # measured: 4.7% / 0.81% and |omega| 2.7e-3 / 2.2e-4 (L = 2.4 gives 0.18%, 1.4e-5)
    assert errs[1] < errs[0] / 3 and errs[1] < 0.015, errs
    assert oms[1] < oms[0] / 3 and oms[1] < 1e-3, oms


@pytest.mark.parametrize("other", [b for b in backends.available() if b != "pardiso"])
def test_backends_agree(other):
    s = fdm.scenes.box([(0.1, 0.0), (-0.12, 0.1)], radius=0.05, grid=30, free=True)
    a = fdm.solve(s, backend="pardiso")
    b = fdm.solve(s, backend=other)
    for k in ("u", "lam"):
        assert np.linalg.norm(a.fields[k] - b.fields[k]) / np.linalg.norm(a.fields[k]) < 1e-8, k
    assert np.allclose(a.rigid, b.rigid, rtol=1e-8, atol=1e-12)
    # The pressure level inside a rigid ring is not determined by the continuous problem
    # (Section 2.2); discretely it is a near-null mode, so backends differ there (~1e-6).
    # Outside the particles (beyond one element from the surface) they must agree.
    fs = a.fields["fixed"]
    P = fs.grid.mesh.p
    d = np.min([np.hypot(P[0] - c[0], P[1] - c[1]) - 0.05 for c in s.centres], axis=0)
    out = d > 1.0 / 30
    assert np.linalg.norm(a.fields["p"][out] - b.fields["p"][out]) / np.linalg.norm(a.fields["p"][out]) < 1e-8
    assert np.allclose(a.bulk_stress, b.bulk_stress, rtol=1e-8, atol=1e-12)
    assert a.backend == "pardiso" and b.backend == other


def test_collocation_rows_match_scikit_fem_probes():
    """The fast tensor-grid point location gives the same rows as scikit-fem's probes."""
    s = fdm.scenes.three_layer(n_particles=6, radius=0.05, seed=3, nxA=20, nyA=20, nxB=5, nyB=5, nxC=2, nyC=2)
    fs = fixed_system(s)
    pts = ring(s).points
    r, c, v = collocation_rows(fs, pts)
    import scipy.sparse as sp

    C = sp.csr_matrix((v, (r, c)), shape=(2 * len(pts), fs.basis_u.N)).toarray()
    P = fs.basis_u.probes(pts.T).toarray()
    # probes: rows are component-major (all x, then all y)
    n = len(pts)
    assert np.allclose(C[0::2], P[:n], atol=1e-12) and np.allclose(C[1::2], P[n:], atol=1e-12)


def test_pardiso_survives_points_on_grid_vertices():
    """N_c = 12 on 80x80 puts points exactly on vertices (0.05, 0), (0, 0.05): with weighted
    matching PARDISO returned garbage (residual 1e10); the variant fallback must fix it."""
    r = fdm.solve(fdm.scenes.paper_single(grid=80, nc=12, boundary_velocity=exact.ExactStrainBC()))
    assert r.residual < 1e-10


def test_one_shot_cache_follows_the_backend_asked_for():
    """The one-shot cache is keyed on the solver path: a solve on SuperLU (by the
    scene's backend or the call's) never leaves a later default solve on the same mesh on it,
    and the two answers agree."""
    from fdm.solver import clear_cache

    clear_cache()
    s = fdm.scenes.paper_single(grid=16, nc=8)
    slu = fdm.solve(s.replace(backend="superlu"))
    default = fdm.solve(s)
    by_call = fdm.solve(s, backend="superlu")
    again = fdm.solve(s)
    assert (slu.backend, default.backend, by_call.backend, again.backend) == ("superlu", "pardiso", "superlu", "pardiso")
    assert default.timings["fixed_blocks"] == 0.0          # the fixed blocks were shared, not rebuilt
    np.testing.assert_allclose(default.bulk_stress, slu.bulk_stress, rtol=1e-8, atol=1e-10)
    clear_cache()


def test_solver_memory_stays_bounded_over_configurations():
    """scikit-fem caches every Jacobian evaluation of the mesh mapping keyed on the points; the
    collocation points move each step, so left alone the cache (and the RSS) grows every solve.
    A Solver keeps one configuration's entries at most."""
    s = fdm.scenes.paper_single(grid=16, nc=8)
    solver = fdm.Solver(s)
    cache = solver.fixed.grid.mesh._cached_mapping._cache
    sizes = []
    for k in range(6):
        solver.solve(fdm.scenes.paper_single(grid=16, nc=8, theta=0.1 * k + 0.05))
        sizes.append(len(cache))
    # one configuration's entries (24-28 here, by how many cells the ring cuts), not a sum over
    # the six (before the fix: 28, 52, 76, ...)
    assert max(sizes) < 1.5 * min(sizes), sizes
