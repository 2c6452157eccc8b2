"""Tests of the periodic cell: `fdm.scene.Periodic` / `fdm.periodic`, the boundary-fitted
`bfm_reference.periodic` and the square-array case (`cases/periodic_array.py`).

Expected values are the published drags of Sangani & Acrivos (1982, Table 1; `cases.periodic_array.
SANGANI_ACRIVOS`) or a reference solved at test time; tolerances are set from what was measured
(reports/periodic_array.md), said in each test.
"""
import numpy as np
import pytest

import fdm
from bfm_reference import periodic as bp
from cases.periodic_array import SANGANI_ACRIVOS, observed_order, rounding
from fdm.cli import main
from fdm.errors import SceneError
from fdm.scene import Particle, Periodic, Scene
from fdm.scenes import periodic_array as _periodic_array


def periodic_array(*args, **kw):
    """The square-array cell with the paper's ring (Eq. 18): this module gates the paper's method."""
    return _periodic_array(*args, description="ring", **kw)


def _drag(scene):
    return float(fdm.solve(scene).force[0, 0])


@pytest.fixture(scope="module")
def ref():
    """Reference drags (P3, default mesh; P3 -> P4 changes them by < 1e-6 relative)."""
    return {phi: float(bp.solve(periodic_array(phi, grid=50), order=3).force[0, 0]) for phi in (0.05, 0.2, 0.5)}


# ---------------------------------------------------------------------------- the reference
@pytest.mark.parametrize("phi", [0.05, 0.2, 0.5])
def test_reference_against_the_boundary_integral(ref, phi):
    """Two independent methods (finite elements P3 on the default mesh; the boundary integral of
    `bfm_reference.periodic_bie`, spectrally converged at 256 points): measured 1.3e-7, 7.5e-8 and
    8.2e-7 apart (P4 halves the last to 1e-9, reports/periodic_array.md)."""
    from bfm_reference.periodic_bie import drag

    assert abs(drag(phi, 256)[0] / ref[phi] - 1) < 2e-6


@pytest.mark.parametrize("phi", [0.2, 0.5])
def test_reference_against_published(ref, phi):
    """The published 51.53 and 532.55 are printed to 2 decimals: the reference must lie within half
    a unit of the last digit (measured 51.52695 and 532.5486)."""
    assert abs(ref[phi] - SANGANI_ACRIVOS[phi]) <= rounding(phi), (phi, ref[phi], rounding(phi))


def test_reference_order_convergence():
    """P2, P3 against P4 on the default mesh at phi = 0.2: P2 within 1e-4, P3 at least 100 times
    closer (measured 2.7e-5 and 7.6e-8; P4 -> P5 changes the drag by 9e-10, reports/periodic_array.md),
    and the force balance sum F = -A G holds to the geometry's area error (< 1e-6)."""
    sc = periodic_array(0.2, grid=50)
    res = {k: bp.solve(sc, order=k) for k in (2, 3, 4)}
    d = [abs(res[k].force[0, 0] / res[4].force[0, 0] - 1) for k in (2, 3)]
    assert d[0] < 1e-4 and d[1] < d[0] / 100, d
    assert all(r.info["balance_error"] < 1e-6 for r in res.values())


@pytest.mark.slow
def test_reference_mesh_convergence():
    """P2 on the default mesh and refined by 1/2, 1/4 at phi = 0.2: error against P4 (refined 1/2)
    falls with an observed order above 3 (measured 2.7e-5 -> 2.0e-6, i.e. ~3.8: the traction
    functional superconverges beyond the P2 energy rate 2)."""
    sc = periodic_array(0.2, grid=50)
    hs, hf = bp.resolve_sizes(sc)
    best = bp.solve(sc, order=4, h_surface=hs / 2, h_far=hf / 2).force[0, 0]
    errs = [abs(bp.solve(sc, order=2, h_surface=hs / s, h_far=hf / s).force[0, 0] / best - 1) for s in (1, 2, 4)]
    rate = np.polyfit(np.log([1, 0.5, 0.25]), np.log(errs), 1)[0]
    assert rate > 3.0, (rate, errs)


def test_reference_crossing_disk():
    """A disk crossing two sides of the cell (its arcs in four pieces) has the drag of the same disk
    at the centre (same geometry, another mesh; measured difference 4e-9 at P3)."""
    centred = bp.solve(periodic_array(0.2, grid=50), order=3).force[0, 0]
    crossing = bp.solve(periodic_array(0.2, grid=50, centre=(0.45, -0.4)), order=3).force[0, 0]
    assert abs(crossing / centred - 1) < 1e-6, (crossing, centred)


# ---------------------------------------------------------------------------- fdm
@pytest.mark.parametrize("phi, tol", [(0.05, 0.012), (0.2, 0.02)])
def test_fdm_against_published(phi, tol):
    """fdm on 50x50 (default N_c) against the published drag. Measured: -0.79% at phi = 0.05 and
    -1.41% at phi = 0.2 (the ring leaks, so fdm is low; -0.17% and -0.76% on 100x100,
    reports/periodic_array.md); gates |err| < 1.2% and < 2% and err < 0."""
    err = _drag(periodic_array(phi, grid=50)) / SANGANI_ACRIVOS[phi] - 1
    assert -tol < err < 0, (phi, err)


def test_fdm_observed_order(ref):
    """phi = 0.5 on 25, 50, 100: errors against the reference -23%, -18%, -10.5%, observed order
    0.57 (gate 0.57 +- 0.2) and the finest error below 12%. A rigid ring holds the fluid only at its
    points, so the drag converges at most like O(h) (the fictitious-domain rate, below the
    Taylor-Hood optimum); here it is pre-asymptotic (the gap 0.2 holds 5-20 elements)."""
    grids = (25, 50, 100)
    errs = [_drag(periodic_array(0.5, grid=g)) / ref[0.5] - 1 for g in grids]
    rate = observed_order(grids, errs)
    assert 0.37 < rate < 0.77, (rate, errs)
    assert -0.12 < errs[-1] < 0, errs


def test_fdm_at_production_resolution():
    """phi = 0.2 at R/h = 3 and 6 (grids 12 and 24, `cases.periodic_array.by_resolution`) against
    the published 51.53: measured -5.89% and -2.50%, order 1.23 between them
    (reports/periodic_array.md). Gates each error within 0.6 points of that and the order in
    1.0-1.5 (O(h), the fictitious-domain rate)."""
    from cases.periodic_array import by_resolution

    a, b = by_resolution(0.2, SANGANI_ACRIVOS[0.2])
    assert (a["grid"], b["grid"]) == (12, 24) and abs(a["r_over_h"] - 3.03) < 0.01
    assert abs(a["err"] + 0.0589) < 0.006 and abs(b["err"] + 0.0250) < 0.006, (a["err"], b["err"])
    rate = np.log(a["err"] / b["err"]) / np.log(2.0)
    assert 1.0 < rate < 1.5, rate


def test_fdm_force_balance():
    """The force on the disks (the multipliers) balances the mean pressure gradient, sum F = -A G
    (Eq. 15' tested with a constant velocity), for a crossing disk in a 2 x 1 cell."""
    sc = Scene(description="ring", domain=Periodic(lx=2.0, ly=1.0, nx=24, ny=12, mean_velocity=(1.0, 0.5)),
               particles=(Particle(centre=(0.98, 0.1), radius=0.2), Particle(centre=(-0.3, 0.2), radius=0.1)))
    res = fdm.solve(sc)
    assert np.allclose(res.force.sum(axis=0), -2.0 * res.mean_pressure_gradient, rtol=1e-9, atol=0)
    assert res.residual < 1e-10


def test_fdm_free_disk_exact():
    """A free disk (crossing a side) in mean flow U: the exact solution u = U, p = 0, G = 0,
    particle velocity U, no rotation lies in the discrete space, so fdm must reproduce it to
    round-off (a sign error in the mean-velocity rows or a dropped ring point fails it)."""
    U = (0.7, -0.3)
    sc = Scene(description="ring", domain=Periodic(nx=16, ny=16, mean_velocity=U), particles=(Particle(centre=(0.43, 0.2), radius=0.15,
                                                                                   free=True),))
    res = fdm.solve(sc)
    assert np.allclose(res.rigid[0], (*U, 0.0), atol=1e-10), res.rigid
    assert np.allclose(res.mean_pressure_gradient, 0.0, atol=1e-9) and np.allclose(res.force, 0.0, atol=1e-9)


def test_fdm_periodicity():
    """A disk crossing the right side gives the force of the same disk shifted by a whole period
    (the same scene: to round-off) and of the same disk moved inside by a whole number of elements
    (the grid is translation invariant by elements: to round-off). A wrong identification of the
    periodic dofs or an unwrapped ring point fails the second."""
    def force(c):
        sc = Scene(description="ring", domain=Periodic(nx=20, ny=20), particles=(Particle(centre=c, radius=0.15, nc=32),))
        return fdm.solve(sc).force[0]

    crossing = force((0.48, 0.1))
    assert np.allclose(force((-0.52, 1.1)), crossing, rtol=1e-9, atol=1e-9)
    assert np.allclose(force((0.08, 0.1)), crossing, rtol=1e-8, atol=1e-8)       # 8 elements to the left
    assert abs(crossing[0]) > 1.0


# ---------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("kw, match", [
    (dict(lx=0.0), "periodic lx must be positive"),
    (dict(ly=-1.0), "periodic ly must be positive"),
    (dict(nx=1), "at least 2 elements"),
    (dict(ny=2.5), "positive integer"),
    (dict(mean_velocity=(1.0, float("nan"))), "finite"),
])
def test_bad_cell(kw, match):
    with pytest.raises(SceneError, match=match):
        Periodic(**kw)


def test_bad_particles():
    cell = Periodic(nx=20, ny=20)
    with pytest.raises(SceneError, match="own periodic image"):
        Scene(description="ring", domain=cell, particles=(Particle(centre=(0.0, 0.0), radius=0.5),))
    with pytest.raises(SceneError, match="overlap across the periodic cell"):   # 0.1 apart across the side
        Scene(description="ring", domain=cell, particles=(Particle(centre=(0.45, 0.0), radius=0.06),
                                      Particle(centre=(-0.45, 0.0), radius=0.06)))
    with pytest.raises(SceneError, match="not implemented for a Periodic domain"):
        periodic_array(0.7, grid=20, lubrication=True)
    with pytest.raises(SceneError, match="phi must be"):
        periodic_array(0.8)
    with pytest.raises(SceneError, match="fixed particles only"):
        bp.solve(Scene(description="ring", domain=cell, particles=(Particle(centre=(0.0, 0.0), radius=0.1, free=True),)))


def test_scene_file_errors(tmp_path, capsys):
    """`fdm solve` on periodic scene files: a bad one is one line on stderr, exit status 2."""
    bad = {"size": ("lx = -1.0", "[domain] lx must be a positive number"),
           "grid": ("n = 1", "at least 2 elements"),
           "disk": ("n = 10\n[[particles]]\ncentre = [0.0, 0.0]\nradius = 0.6", "own periodic image"),
           "key": ("n = 10\nnx_typo = 3", "unknown key")}
    for name, (body, match) in bad.items():
        path = tmp_path / f"{name}.toml"
        path.write_text(f'[domain]\nkind = "periodic"\n{body}\n')
        assert main(["solve", str(path)]) == 2
        err = capsys.readouterr().err.strip()
        assert match in err and "\n" not in err, err


def test_time_stepping_refused():
    """`fdm run` on a periodic case is refused with a one-line SceneError (not implemented)."""
    from fdm.production.run import case_from_dict

    with pytest.raises(SceneError, match="periodic cell is not implemented"):
        case_from_dict({"domain": {"kind": "periodic", "n": 10}, "run": {}})
