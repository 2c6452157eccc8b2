"""The solver object: one `fdm.Solver` per domain / fluid / flow, the fixed fluid ordering
against METIS of the whole matrix every solve, reproducibility, and the system as data."""
import subprocess
import sys

import numpy as np
import pytest
import scipy.io
import scipy.sparse.linalg as spla

import fdm
from fdm import Box, Particle, Scene, SceneError, ThreeLayer
from fdm.solver import Solver

SMALL = ThreeLayer(nxA=20, nyA=20, nxB=5, nyB=5, nxC=2, nyC=2)


def _scene(n=8, seed=3, domain=SMALL, **kw):
    from fdm.scenes import random_centres

    c = random_centres(n, 0.06, domain.particle_half, seed=seed, min_gap=0.01)
    return Scene(domain=domain, particles=tuple(Particle(centre=tuple(x), radius=0.06, free=True) for x in c), **kw)


def test_held_solver_solves_other_configurations_and_refuses_other_meshes():
    sc = _scene()
    s = Solver(sc)
    r1 = s.solve(sc)
    moved = sc.with_particles([Particle(centre=(p.centre[0] * 0.98, p.centre[1] * 1.01), radius=p.radius, free=True)
                               for p in sc.particles])
    r2 = s.solve(moved)
    # the same answer as a fresh one-shot solve of the moved scene (own solver, own fixed blocks)
    fdm.solver.clear_cache()
    r3 = fdm.solve(moved)
    assert np.allclose(r2.rigid, r3.rigid, rtol=0, atol=1e-10 * np.abs(r3.rigid).max())
    assert not np.allclose(r1.rigid, r2.rigid)
    for other, what in ((sc.replace(eta=2.0), "viscosity"), (sc.replace(eps=0.4), "boundary"),
                        (sc.replace(pressure_corner="top-right"), "pressure corner"),
                        (_scene(domain=ThreeLayer(nxA=22, nyA=22, nxB=5, nyB=5, nxC=2, nyC=2)), "domain")):
        with pytest.raises(SceneError, match=what):
            s.solve(other)
    with pytest.raises(SceneError, match="ordering"):
        Solver(sc, ordering="random")


def test_fixed_fluid_ordering_matches_metis_each_solve():
    """Rigid velocities, multipliers and the deviatoric bulk stress agree to 1e-9 between the
    two orderings; the isotropic part (pressure level pinned at one corner, a gauge) to 1e-6."""
    sc = _scene(n=10).replace(allow_overlap=True)
    s = Solver(sc)
    out = {}
    for o in ("fixed-fluid", "metis-each-step", "amd-each-step"):
        s.ordering = o
        out[o] = s.solve(sc)
        assert out[o].info["ordering"] == o and out[o].residual < 1e-12
    new, old = out["fixed-fluid"], out["metis-each-step"]

    def rel(a, b):
        return np.abs(a - b).max() / np.abs(b).max()

    assert rel(new.rigid, old.rigid) < 1e-9
    assert rel(new.fields["lam"], old.fields["lam"]) < 1e-9
    dev = [0.5 * (r.bulk_stress[0, 0] - r.bulk_stress[1, 1]) for r in (new, old)]
    assert abs(dev[0] - dev[1]) < 1e-9 * abs(dev[1])
    assert rel(new.bulk_stress, old.bulk_stress) < 1e-6
    # far fewer perturbed pivots: the multipliers sit after their fluid neighbours
    assert new.info["perturbed_pivots"] * 5 < old.info["perturbed_pivots"]


def test_two_solves_of_one_configuration_are_bit_identical():
    """The code guarantees it (`fdm.backends.REPRODUCIBLE`: fixed ordering + MKL CNR mode)."""
    sc = _scene(n=10)
    s = Solver(sc)
    a, b = s.solve(sc), s.solve(sc)
    for x, y in ((a.bulk_stress, b.bulk_stress), (a.rigid, b.rigid), (a.fields["lam"], b.fields["lam"]),
                 (a.fields["u"], b.fields["u"])):
        assert np.array_equal(x, y)


def test_system_as_data_and_matrix_market_solved_independently(tmp_path):
    """`fdm matrix` writes the real system; scipy's SuperLU on the file gives fdm's answer."""
    from fdm.cli import main

    sc = Scene(domain=Box(nx=20, ny=20), particles=(Particle(centre=(0.05, -0.02), radius=0.1, free=True),))
    d = fdm.system(sc)
    lay = d.layout
    assert lay["n_unknowns"] == d.U.shape[0] == (lay["n_lambda"] + lay["n_rigid"] + lay["n_velocity_free"]
                                                 + lay["n_pressure_free"])
    assert lay["n_lambda"] == 2 * sc.nc_of(0) and lay["n_rigid"] == 3
    toml = tmp_path / "s.toml"
    toml.write_text('[domain]\nkind = "box"\nnx = 20\nny = 20\n[[particles]]\ncentre = [0.05, -0.02]\n'
                    'radius = 0.1\nfree = true\n')
    out = tmp_path / "s.mtx"
    assert main(["matrix", str(toml), str(out)]) == 0
    A = scipy.io.mmread(str(out)).tocsc()
    b = scipy.io.mmread(str(tmp_path / "s.rhs.mtx")).ravel()
    x = spla.splu(A).solve(b)
    r = fdm.solve(sc)
    n0 = lay["n_lambda"]
    assert np.allclose(x[:n0].reshape(-1, 2), r.fields["lam"], rtol=0, atol=1e-8 * np.abs(r.fields["lam"]).max())
    assert np.allclose(x[n0:n0 + 3], r.rigid[0], rtol=0, atol=1e-8 * np.abs(r.rigid).max())


def test_fdm_package_import_loads_no_solver_libraries():
    """`import fdm` (scene building, CLI errors) must not pull in the solver stack or the
    reference/cases/reports packages."""
    code = ("import sys, fdm, fdm.io; bad = [m for m in ('skfem', 'pypardiso', 'ngsolve', 'bfm_reference', 'cases', "
            "'reports') if m in sys.modules]; print(bad); sys.exit(1 if bad else 0)")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr


@pytest.mark.slow
def test_ten_disk_plateau_was_the_linear_solver():
    """The 10-disk `speed_vs_error` case (fixed disks moving with the flow) on 200x200: METIS of
    the whole matrix every solve stops at a residual above 1e-12 after refinement (many perturbed
    pivots) and its particle stress is off; AMD and the fixed fluid ordering reach ~1e-14. With
    RTOL = 1e-12 the METIS path falls back to the next pivoting variant and every path agrees."""
    from cases.speed_vs_error import multi_scenes

    base = multi_scenes()[1]["moving with the imposed flow"]
    sc = base.replace(domain=Box(nx=200, ny=200))
    s = Solver(sc)
    out = {}
    for o in ("fixed-fluid", "amd-each-step", "metis-each-step"):
        s.ordering = o
        out[o] = s.solve(sc, split=False, keep_fields=False)
        assert out[o].residual <= 1e-12
    particle = 0.232   # particle xx of the converged reference (reports/speed_vs_error.md), a scale only
    # measured: amd 1e-6, metis (after falling back to variant 2) 1.7e-5 of the particle part;
    # without the fallback the metis path is 4e-3 off
    assert abs(out["amd-each-step"].bulk_stress[0, 0] - out["fixed-fluid"].bulk_stress[0, 0]) < 1e-5 * particle
    assert abs(out["metis-each-step"].bulk_stress[0, 0] - out["fixed-fluid"].bulk_stress[0, 0]) < 1e-4 * particle
