"""Suspension dynamics (Section 7): integrator, relocation, Eq. (27)/(28) measurements,
statistics, overlap handling, kill-and-resume of `fdm run`."""
import os
import shutil

import numpy as np
import pytest

import fdm
from fdm import Particle, Scene, SceneError, ThreeLayer
from fdm.production.dynamics import Dynamics, State, advance, integrate, relocate
from fdm.production.region import area_fraction, clipped_area, neighbour_distances, region_stress
from fdm.production.run import COLUMNS, TIMING, case_from_dict, read_case, read_series, run_case
from fdm.production.statistics import block_se, mser_truncation

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SMALL = ThreeLayer(nxA=20, nyA=20, nxB=5, nyB=5, nxC=2, nyC=2)


# ------------------------------------------------------------------ time integration
def test_euler_then_ab2_on_known_field():
    """dx/dt = a x: Euler is first order, AB2 (Eq. 20 after one Euler step) second order."""
    a, T = -0.7, 2.0

    def run(dt):
        x, v_prev, euler = np.array([[1.0, 2.0]]), np.zeros((1, 2)), np.array([True])
        for _ in range(int(round(T / dt))):
            v = a * x
            x, v_prev, euler = integrate(x, v, v_prev, euler, dt), v, np.array([False])
        return x

    exact = np.exp(a * T) * np.array([1.0, 2.0])
    e1, e2 = np.abs(run(0.02) - exact).max(), np.abs(run(0.01) - exact).max()
    assert 3.6 < e1 / e2 < 4.4, (e1, e2)          # second order
    # first step is exactly Euler, per particle
    x = integrate(np.zeros((2, 2)), np.ones((2, 2)), 5 * np.ones((2, 2)), np.array([True, False]), 0.1)
    assert np.allclose(x, [[0.1, 0.1], [0.1 * (1.5 - 2.5)] * 2])


def test_advance_moves_and_rotates_then_switches_to_ab2():
    st = State.initial([[0.0, 0.0], [0.1, 0.2]], seed=0)
    rig = np.array([[1.0, 2.0, 3.0], [0.0, -1.0, 0.5]])
    s1 = advance(st, rig, 0.1)
    assert np.allclose(s1.centres, [[0.1, 0.2], [0.1, 0.1]]) and np.allclose(s1.theta, [0.3, 0.05])
    assert not s1.euler.any() and s1.step == 1 and np.isclose(s1.t, 0.1)
    s2 = advance(s1, 2 * rig, 0.1)
    assert np.allclose(s2.centres - s1.centres, 0.1 * (1.5 * 2 - 0.5) * rig[:, :2])


# ------------------------------------------------------------------ relocation
def _crowd():
    dom = ThreeLayer()
    bx, by = dom.particle_half
    c = np.array([[bx - 0.02, 0.0], [0.0, 0.0], [0.3, -0.2], [-bx + 0.01, 0.3]])  # 0 and 3 past outflow
    return dom, c


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_relocation_to_inflow_side(seed):
    dom, c = _crowd()
    R = np.full(len(c), 0.03)
    bx, by = dom.particle_half
    st = State.initial(c, seed=seed)
    st.euler[:] = False
    moved = relocate(st, R, dom.particle_half, eps=0.5)
    assert list(moved) == [0, 3] and st.relocations == 2
    for i in moved:
        x, y = st.centres[i]
        assert np.isclose(abs(y), by - 0.03) and abs(x) + 0.03 <= bx      # tangent inside an inflow side
    assert st.euler.tolist() == [True, False, False, True]                 # Euler after relocation
    d = np.hypot(*(st.centres[:, None] - st.centres[None]).transpose(2, 0, 1)) + 2 * np.eye(len(c))
    assert d.min() >= 0.06
    Scene(domain=dom, particles=tuple(Particle(tuple(p), 0.03, free=True) for p in st.centres))  # C empty
    st2 = State.initial(c, seed=seed)
    relocate(st2, R, dom.particle_half, eps=0.5)
    assert np.array_equal(st.centres, st2.centres)                          # seeded reproducibility


def test_tangent_position_never_overshoots():
    from fdm.production.dynamics import tangent

    rng = np.random.default_rng(0)
    b, r = rng.uniform(0.1, 2, 20000), rng.uniform(0.001, 0.09, 20000)
    assert ((b - r) + r > b).any()                     # the naive placement does overshoot
    c = tangent(b, r)
    assert np.all(c + r <= b) and np.all(b - r - c <= 4e-16 * b)


def test_relocation_overlap_retries_then_clear_error():
    dom = ThreeLayer(lxB=0.1, lyB=0.1)
    bx, by = dom.particle_half
    R = 0.05
    # fill both inflow rows completely: no free spot for the relocated particle
    xs = np.arange(-bx + R, bx - R + 1e-9, 2 * R)
    c = np.vstack([[[bx - 0.01, 0.0]], np.column_stack([xs, np.full_like(xs, by - R)]),
                   np.column_stack([xs, np.full_like(xs, -by + R)])])
    st = State.initial(c, seed=0)
    with pytest.raises(SceneError, match="relocation of particle 0 .* 50 random positions"):
        relocate(st, np.full(len(c), R), dom.particle_half, eps=0.5, max_draws=50)


# ------------------------------------------------------------------ Eq. (27)
@pytest.mark.parametrize("centre", [(0.0, 0.0), (0.47, 0.1), (0.5, -0.2), (0.55, 0.0), (0.46, 0.47),
                                    (0.5, 0.5), (-0.53, -0.54), (0.2, 0.58), (0.7, 0.0), (0.58, 0.58)])
def test_clipped_area_exact_vs_brute_force(centre):
    R, n = 0.1, 2000
    g = (np.arange(n) + 0.5) / n * 2 * R - R
    X, Y = np.meshgrid(g + centre[0], g + centre[1])
    inside = ((X - centre[0]) ** 2 + (Y - centre[1]) ** 2 < R * R) & (np.abs(X) < 0.5) & (np.abs(Y) < 0.5)
    brute = inside.sum() * (2 * R / n) ** 2
    a = clipped_area([centre], R, (0.5, 0.5))[0]
    assert abs(a - brute) < 1e-4 * np.pi * R * R, (a, brute)      # pixel-count error ~ 3e-5 relative


def test_area_fraction_half_and_quarter_disks():
    R = 0.1
    c = [(0.0, 0.0), (0.5, 0.0), (0.5, 0.5), (0.8, 0.0)]
    assert np.isclose(area_fraction(c, R, (0.5, 0.5)), np.pi * R * R * (1 + 0.5 + 0.25))


# ------------------------------------------------------------------ Eq. (28)
def test_region_stress_is_eq25_when_A_is_the_whole_domain():
    sc = fdm.scenes.box([(0.1, 0.05), (-0.2, -0.1), (0.15, -0.25)], radius=0.06, grid=24, compute=("bulk",))
    r = fdm.solve(sc)
    rs = region_stress(r)
    assert np.allclose(rs.stress, r.bulk_stress, atol=1e-12)
    assert np.isclose(rs.eps_eff, 0.5) and rs.n_int == 3 and rs.n_cint == rs.n_cext == 0


def test_region_stress_crossing_split_is_exact_and_continuous():
    """A crossing particle's interior integral splits exactly at A's boundary (in + out = whole
    disk), and moving the centre across the boundary changes Eq. (28) by a small jump only."""
    from fdm.production.region import _split_integrals
    from fdm.stress import interior_integrals

    def scene(x):
        return Scene(domain=SMALL, particles=(Particle((x, 0.05), 0.08, free=True),
                                              Particle((-0.1, -0.1), 0.08, free=True)))
    r = fdm.solve(scene(0.49))
    fs = r.fields["fixed"]
    s_in, s_out = _split_integrals(fs, r.fields["u"], r.fields["p"], r.scene.centres[:1], r.scene.radii[:1], (0.5, 0.5))
    ip, iD = interior_integrals(fs, r.scene, r.fields["u"], r.fields["p"])
    whole = -ip[0] * np.eye(2) + 2 * iD[0]
    assert np.allclose(s_in[0] + s_out[0], whole, atol=1e-12)
    a_in = clipped_area(r.scene.centres[:1], r.scene.radii[:1], (0.5, 0.5))
    assert 0.5 * np.pi * 0.08 ** 2 < a_in[0] < np.pi * 0.08 ** 2
    rs1, rs2 = region_stress(r), region_stress(fdm.solve(scene(0.51)))
    assert (rs1.n_cint, rs1.n_cext, rs2.n_cint, rs2.n_cext) == (1, 0, 0, 1)
    assert abs(rs1.stress[0, 0] - rs2.stress[0, 0]) < 0.05 * abs(rs1.stress[0, 0])


def test_neighbour_distances_lattice():
    xs = np.arange(-2, 3) * 0.1
    X, Y = np.meshgrid(xs, 1.5 * xs)
    dh, dv = neighbour_distances(np.column_stack([X.ravel(), Y.ravel()]), (0.5, 0.5))
    assert np.isclose(dh, 0.1) and np.isclose(dv, 0.15)


def test_neighbour_distance_definitions_by_hand():
    """One particle in A at the origin; right (0.1, 0.05), left (-0.09, 0), above (0.02, 0.2),
    below (0, -0.15): the four definitions of `neighbour_distances` computed by hand."""
    c = [(0, 0), (0.1, 0.05), (-0.09, 0), (0.02, 0.2), (0, -0.15)]
    expect = {"two-sided": (0.09, 0.15), "one-sided": (np.hypot(0.1, 0.05), np.hypot(0.02, 0.2)),
              "component": (0.09, 0.15), "one-sided component": (0.1, 0.2)}
    for d, (h, v) in expect.items():
        assert np.allclose(neighbour_distances(c, (0.01, 0.01), definition=d), (h, v)), d


# ------------------------------------------------------------------ contact
def test_overlapping_pair_solves_and_drops_covered_points():
    ps = (Particle((0.0, 0.0), 0.08, free=True), Particle((0.15, 0.02), 0.08, free=True))
    r = fdm.solve(Scene(domain=SMALL, particles=ps, allow_overlap=True))
    assert r.residual < 1e-10 and np.all(np.isfinite(r.rigid))
    assert r.info["n_dropped"] > 0
    # the same treatment on a pair overlapping symmetrically about the origin along x: the mirror
    # symmetries of the elongation (x -> -x, y -> -y) make the two disks move apart along x with
    # opposite velocities, no vertical motion and no spin, and the elongation pulls them apart
    sym = (Particle((-0.075, 0.0), 0.08, free=True), Particle((0.075, 0.0), 0.08, free=True))
    rs = fdm.solve(Scene(domain=SMALL, particles=sym, allow_overlap=True)).rigid
    assert rs[1, 0] > 0 and abs(rs[0, 0] + rs[1, 0]) < 1e-8 * abs(rs[1, 0])
    assert np.abs(rs[:, 1:]).max() < 1e-8 * abs(rs[1, 0])
    r0 = fdm.solve(Scene(domain=SMALL, particles=ps, allow_overlap=True), drop_covered=False)
    assert r0.info["n_dropped"] == 0
    # a scene without overlaps is unchanged by the treatment: the same linear system. Two PARDISO
    # solves of it are bit-identical only in MKL's reproducible mode (fdm.backends.REPRODUCIBLE;
    # FDM_REPRODUCIBLE=0 or a user MKL_CBWR turns it off, and then one solve may take another
    # number of refinement steps), so the gate is round-off: 1e-10 of the stress scale
    ps = (Particle((0.0, 0.0), 0.08, free=True), Particle((0.25, 0.02), 0.08, free=True))
    a = fdm.solve(Scene(domain=SMALL, particles=ps, allow_overlap=True))
    b = fdm.solve(Scene(domain=SMALL, particles=ps), drop_covered=False)
    assert a.info["n_dropped"] == 0 and a.info["nc"] == b.info["nc"]
    diff = np.abs(a.bulk_stress - b.bulk_stress).max()
    assert diff <= 1e-10 * np.abs(b.bulk_stress).max(), diff
    assert np.allclose(a.rigid, b.rigid, rtol=0, atol=1e-10 * np.abs(b.rigid).max())


def test_repulsion_pushes_close_particles_apart():
    from fdm.production.dynamics import repulsion

    c = np.array([[0.0, 0.0], [0.165, 0.0], [0.5, 0.5]])
    f = repulsion(c, np.full(3, 0.08), 0.01, 2.0)
    assert f[0, 0] < 0 < f[1, 0] and np.allclose(f[0], -f[1]) and np.allclose(f[2], 0)
    assert np.isclose(f[1, 0], 2.0 * 0.5 ** 2)                   # gap 0.005 = rho / 2
    ps = tuple(Particle(tuple(x), 0.08, free=True) for x in c[:2])
    sc = Scene(domain=SMALL, particles=ps, eps=0.0)
    r = fdm.solve(sc, external_force=f[:2])
    assert r.rigid[0, 0] < 0 < r.rigid[1, 0]                      # force +x -> velocity +x
    assert np.allclose(fdm.solve(sc).rigid, 0, atol=1e-12)       # no force, no flow, no motion


# ------------------------------------------------------------------ statistics
def test_block_se_on_ar1_series():
    rho, n = 0.9, 2 ** 16
    rng = np.random.default_rng(0)
    e = rng.normal(size=n)
    x = np.empty(n)
    x[0] = e[0] / np.sqrt(1 - rho ** 2)
    for i in range(1, n):
        x[i] = rho * x[i - 1] + e[i]
    sigma = 1 / np.sqrt(1 - rho ** 2)
    true = sigma / np.sqrt(n) * np.sqrt((1 + rho) / (1 - rho))
    se, block, _ = block_se(x)
    assert 0.8 * true < se < 1.25 * true, (se, true)
    assert block >= 16
    assert se > 3 * np.std(x) / np.sqrt(n)            # the naive SE is far too small


def test_mser_detects_a_transient():
    rng = np.random.default_rng(1)
    x = rng.normal(size=600) * 0.1
    x[:100] += np.linspace(3.0, 0.0, 100)
    d = mser_truncation(x)
    assert 60 <= d <= 140, d
    assert mser_truncation(rng.normal(size=600)) < 100


# ------------------------------------------------------------------ production runs
def _case(tmp, **run):
    d = read_case_dict()
    d["run"].update({"output": str(tmp / "out"), "snapshots": str(tmp / "vtk"), "report": "", "plots": False,
                     **run})
    return case_from_dict(d, "suspension_smoke.toml")


def read_case_dict():
    import tomllib

    with open(os.path.join(ROOT, "cases", "suspension_smoke.toml"), "rb") as f:
        return tomllib.load(f)


def _physical(cols):
    return np.column_stack([cols[c] for c in COLUMNS if c not in TIMING])


def _assert_same_series(a, b, rtol=1e-8, atol=1e-10):
    """Column-wise comparison that names the column and the largest difference.

    The checkpoint itself restores the state bit for bit (test_checkpoint_roundtrip_is_bit_
    identical), but PARDISO is not bit-reproducible between calls (~1e-15; under machine load
    MKL may also pick another thread count), and ten steps of the dynamics amplify that. A
    resume bug (lost Adams-Bashforth history, wrong RNG state) shows up at 1e-3 or more."""
    for c in COLUMNS:
        if c in TIMING:
            continue
        d = np.abs(a[c] - b[c])
        assert np.all(d <= atol + rtol * np.abs(b[c])), f"column {c}: max difference {d.max():.3e}"


def test_sigkill_and_resume(tmp_path):
    """Kill a real `fdm run` process (SIGKILL, between checkpoints) and resume it: the resumed
    run has every step once, the trajectory, relocations, Euler/AB history and VTK snapshots of
    an uninterrupted run. Same trajectory to round-off: PARDISO (threaded MKL) is not bitwise
    reproducible from one call to the next (~1e-15 even for the same matrix), so neither would two
    uninterrupted runs be; the checkpoint itself restores bit-identical state (next test)."""
    import signal
    import subprocess
    import sys
    import time

    n = 10
    d = read_case_dict()
    d["run"].update({"output": str(tmp_path / "k"), "snapshots": str(tmp_path / "kvtk"), "snapshot_every": 4,
                     "report": "", "plots": False, "checkpoint_every": 3, "n_steps": 200})
    path = tmp_path / "k.toml"
    path.write_text(_to_toml(d))
    env = {**os.environ, "PYTHONPATH": ROOT}
    proc = subprocess.Popen([sys.executable, "-m", "fdm", "run", str(path), "-q"], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    csv = tmp_path / "k" / "series.csv"
    t0 = time.time()
    try:
        while time.time() - t0 < 60:
            if csv.exists() and len(csv.read_text().splitlines()) >= 6:   # header + 5 rows: past checkpoint 3
                break
            time.sleep(0.05)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    from fdm.production import checkpoint

    st, _ = checkpoint.load(str(tmp_path / "k" / "checkpoint.npz"))
    assert st.step % 3 == 0 and st.step >= 3
    assert (tmp_path / "k" / "run.lock").exists()          # the killed run's lock: stale, taken over
    case = read_case(str(path))
    resumed, _ = run_case(case, resume=True, steps=n, progress=False)
    assert not (tmp_path / "k" / "run.lock").exists()
    straight, _ = run_case(_case(tmp_path / "s", snapshot_every=0), steps=n, progress=False)
    b = read_series(str(csv))
    a = read_series(str(tmp_path / "s" / "out" / "series.csv"))
    assert list(b["step"]) == list(range(n))
    assert np.allclose(straight.centres, resumed.centres, rtol=0, atol=1e-10)
    assert np.allclose(straight.prev, resumed.prev, rtol=0, atol=1e-10)
    assert straight.relocations == resumed.relocations and np.array_equal(straight.euler, resumed.euler)
    _assert_same_series(a, b)
    assert np.array_equal(a["relocations"], b["relocations"])
    # the killed run may have gone on, and may have left the temporary file of a snapshot it was writing
    snaps = sorted(f for f in os.listdir(tmp_path / "kvtk") if f.startswith("step_") and int(f[5:11]) < n)
    assert snaps == ["step_000000.vtu", "step_000004.vtu", "step_000008.vtu"]


def test_checkpoint_roundtrip_is_bit_identical(tmp_path):
    from fdm.production import checkpoint

    st = State.initial(np.random.default_rng(5).uniform(-0.5, 0.5, (7, 2)), seed=11)
    st.rng.uniform(size=3)
    st.prev = np.random.default_rng(6).normal(size=(7, 3))
    st.euler[2:] = False
    st.relocations, st.step, st.t = 4, 13, 0.65
    checkpoint.save(str(tmp_path / "c.npz"), st, {"k": 1})
    back, meta = checkpoint.load(str(tmp_path / "c.npz"))
    for k in ("centres", "theta", "prev", "euler"):
        assert np.array_equal(getattr(st, k), getattr(back, k))
    assert (back.step, back.t, back.relocations, meta) == (13, 0.65, 4, {"k": 1})
    assert np.array_equal(st.rng.uniform(size=5), back.rng.uniform(size=5))
    with pytest.raises(SceneError, match="not found"):
        checkpoint.load(str(tmp_path / "none.npz"))


def test_smoke_case_cli_writes_outputs(tmp_path):
    from fdm.cli import main

    d = read_case_dict()
    d["run"].update({"output": str(tmp_path / "o"), "snapshots": "", "snapshot_every": 0,
                     "report": str(tmp_path / "o" / "r.md"), "n_steps": 3})
    import tomllib  # noqa: F401  (the case is re-written as TOML below)

    path = tmp_path / "c.toml"
    path.write_text(_to_toml(d))
    assert main(["run", str(path), "-q"]) == 0
    cols = read_series(str(tmp_path / "o" / "series.csv"))
    assert len(cols["step"]) == 3 and np.all(cols["phi"] > 0) and np.all(cols["eta_r"] > 1.0)
    assert np.all(np.abs(cols["eps_eff"] - 0.5) < 0.05)
    text = (tmp_path / "o" / "r.md").read_text()
    assert "(PARTIAL)" not in text and "sigma_xx" in text
    assert {"series.png", "fields.png", "checkpoint.npz"} <= set(os.listdir(tmp_path / "o"))
    assert main(["run", str(tmp_path / "missing.toml")]) == 2


def _to_toml(d):
    out = []
    for sec, tab in d.items():
        out.append(f"[{sec}]")
        for k, v in tab.items():
            out.append(f"{k} = " + (f'"{v}"' if isinstance(v, str) else str(v).lower() if isinstance(v, bool) else repr(v)))
    return "\n".join(out) + "\n"


def test_case_files_parse():
    for name in ("suspension_smoke", "suspension_150", "suspension_225", "suspension_150_lub"):
        c = read_case(os.path.join(ROOT, "cases", f"{name}.toml"))
        assert c.run["name"] == name and all(p.free for p in c.scene.particles)
        assert (c.scene.lubrication is not None) == name.endswith("_lub")
    with pytest.raises(SceneError, match=r"unknown key\(s\) \['dtt'\] in \[run\]"):
        case_from_dict({"run": {"dtt": 1}})
    with pytest.raises(SceneError, match="needs particles"):
        Dynamics(Scene(domain=SMALL), 0.05)


def test_case_file_switches_on_lubrication_for_the_dynamics(tmp_path):
    """`[lubrication]` in a case file reaches every step's solve."""
    d = read_case_dict()
    d["run"].update({"output": str(tmp_path / "out"), "snapshots": "", "report": "", "plots": False})
    d["lubrication"] = {"enabled": True, "model": "cutoff", "cutoff": 3.0, "min_gap": 0.02}
    case = case_from_dict(d, "suspension_smoke.toml")
    assert case.scene.lubrication == fdm.lubrication.Lubrication(model="cutoff", cutoff=3.0, min_gap=0.02)
    dyn = Dynamics(case.scene, 0.05)
    state = State.initial(case.scene.centres, seed=1)
    n_pairs = []
    for _ in range(3):
        state, res = dyn.step(state)
        assert res.scene.lubrication == case.scene.lubrication
        n_pairs.append(res.info["n_lubrication_pairs"])
    assert max(n_pairs) > 0, n_pairs        # the smoke case has pairs closer than the cut-off
    final, csv = run_case(case, steps=3, progress=False)
    assert len(read_series(csv)["step"]) == 3
