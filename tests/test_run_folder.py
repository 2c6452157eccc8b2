"""A run folder owns its run: no silent start over an existing run, one writer at a
time (run.lock, stale locks taken over), resume only with the same physics (and the key that
changed named), one-line errors for damaged checkpoints and series, old (version 1)
checkpoints still resumable, the positions log and the recorded case file.

Each refusal is checked through the API and through the CLI in-process (`fdm.cli.main`):
non-zero exit, one line on stderr, no traceback, and the folder's files unchanged byte for
byte. The run is a tiny three-layer case (A 20x20, 4 disks, 3 steps, checkpoints every 2):
a refused resume solves nothing, so most tests cost only the copy of one finished folder."""
import json
import logging
import os
import shutil
import socket
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from fdm.production import checkpoint
from fdm.cli import main
from fdm.errors import SceneError
from fdm.production.run import _start, case_from_dict, read_case, read_series, run_case
from fdm.production.run_folder import LOCK, RunLock
from fdm.production.sweep import read_sweep

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SMALL = {"kind": "three_layer", "nxA": 20, "nyA": 20, "nxB": 5, "nyB": 5, "nxC": 2, "nyC": 2}
FILES = ("series.csv", "checkpoint.npz", "positions.npz", "case.toml")


def _dict(out, random=None, flow=None, lubrication=None, domain=None, **run):
    d = {"domain": {**SMALL, **(domain or {})}, "flow": {"eps": 0.5, **(flow or {})},
         "random": {"n_particles": 4, "radius": 0.08, "seed": 3, **(random or {})},
         "run": {"name": "tiny", "dt": 0.05, "n_steps": 3, "checkpoint_every": 2, "seed": 1, "output": str(out),
                 "plots": False, "report": "", "snapshots": ""}}
    if lubrication is not None:
        d["lubrication"] = lubrication
    d["run"].update(run)
    return d


def _toml(d):
    def val(v):
        return json.dumps(v) if isinstance(v, str) else str(v).lower() if isinstance(v, bool) else repr(v)

    return "".join(f"[{sec}]\n" + "".join(f"{k} = {val(v)}\n" for k, v in tab.items()) for sec, tab in d.items())


def _write_case(tmp_path, out, name="case.toml", **kw):
    p = tmp_path / name
    p.write_text(_toml(_dict(out, **kw)))
    return str(p)


def _snapshot(folder):
    return {f: (folder / f).read_bytes() for f in FILES if (folder / f).is_file()}


def _cli(capsys, *argv):
    """Run `fdm run ...` in-process; returns (exit status, stderr lines)."""
    capsys.readouterr()
    rc = main(["run", *map(str, argv), "-q"])
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return rc, err.strip().splitlines()


def _refused(capsys, match, *argv):
    rc, err = _cli(capsys, *argv)
    assert rc != 0 and len(err) == 1, err
    assert match in err[0], err[0]
    return err[0]


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished 3-step run folder (checkpoint at step 3), copied by each test."""
    out = tmp_path_factory.mktemp("finished") / "run"
    run_case(case_from_dict(_dict(out)), progress=False)
    return out


@pytest.fixture
def run_dir(finished, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(finished, out)
    return out


# ------------------------------------------------------------------ no silent start over
def test_start_over_an_existing_run_is_refused(run_dir, tmp_path, capsys):
    before = _snapshot(run_dir)
    assert set(before) == set(FILES)
    case = case_from_dict(_dict(run_dir))
    for steps in (None, 3):
        with pytest.raises(SceneError, match=r"already holds a run \(series.csv, checkpoint.npz, positions.npz\): "
                                             r"continue it with --resume or start over with --overwrite"):
            run_case(case, steps=steps, progress=False)
    path = _write_case(tmp_path, run_dir)
    _refused(capsys, f"run folder {str(run_dir)!r} already holds a run", path)
    _refused(capsys, "already holds a run", path, "--steps", 3)
    assert _snapshot(run_dir) == before
    assert not (run_dir / LOCK).exists()
    # a series alone (first chunk killed before its first checkpoint) is a run too
    (run_dir / "checkpoint.npz").unlink()
    (run_dir / "positions.npz").unlink()
    _refused(capsys, "already holds a run (series.csv)", path)


def test_overwrite_starts_over(run_dir, tmp_path, capsys):
    path = _write_case(tmp_path, run_dir)
    rc, err = _cli(capsys, path, "--overwrite", "--steps", 1)
    assert rc == 0, err
    assert list(read_series(str(run_dir / "series.csv"))["step"]) == [0]
    st, _ = checkpoint.load(str(run_dir / "checkpoint.npz"))
    assert st.step == 1
    assert list(checkpoint.load_positions(str(run_dir))["steps"]) == [1]
    with pytest.raises(SceneError, match="--resume and --overwrite exclude each other"):
        run_case(case_from_dict(_dict(run_dir)), resume=True, overwrite=True, progress=False)
    before = _snapshot(run_dir)
    _refused(capsys, "--resume and --overwrite exclude each other", path, "--resume", "--overwrite")
    assert _snapshot(run_dir) == before


# ------------------------------------------------------------------ one writer at a time
def _lock(folder, pid, host=None, **extra):
    (folder / LOCK).write_text(json.dumps({"pid": pid, "host": host or socket.gethostname(), "started": "then",
                                           **extra}))


def test_second_writer_is_refused_while_a_live_run_holds_the_folder(run_dir, tmp_path, capsys):
    path = _write_case(tmp_path, run_dir)
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        _lock(run_dir, sleeper.pid)
        before = _snapshot(run_dir)
        lock = (run_dir / LOCK).read_bytes()
        msg = _refused(capsys, f"is in use by another run (pid {sleeper.pid} on", path, "--resume")
        assert "two writers would corrupt the series" in msg
        with pytest.raises(SceneError, match=f"in use by another run \\(pid {sleeper.pid} on"):
            run_case(case_from_dict(_dict(run_dir)), resume=True, progress=False)
        assert _snapshot(run_dir) == before and (run_dir / LOCK).read_bytes() == lock
    finally:
        sleeper.kill()
        sleeper.wait()
    _lock(run_dir, 12345, host="elsewhere.example")
    _refused(capsys, "is locked by pid 12345 on host 'elsewhere.example'", path, "--resume")


def test_a_running_run_holds_the_lock_and_removes_it_on_exceptions(tmp_path):
    out = tmp_path / "run"
    case = case_from_dict(_dict(out))
    seen = []

    class Stop(Exception):
        pass

    def second_writer(step, row):
        rec = json.loads((out / LOCK).read_text())
        assert rec["pid"] == os.getpid() and rec["host"] == socket.gethostname()
        with pytest.raises(SceneError, match=f"in use by another run \\(pid {os.getpid()} on"):
            run_case(case, resume=True, progress=False)
        seen.append(step)
        raise Stop

    with pytest.raises(Stop):
        run_case(case, progress=False, on_step=second_writer)
    assert seen == [0] and not (out / LOCK).exists()
    assert len(read_series(str(out / "series.csv"))["step"]) == 1      # the second writer wrote nothing


def test_stale_lock_is_reported_and_taken_over(run_dir, tmp_path, caplog):
    done = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    dead = int(done.stdout)
    _lock(run_dir, dead)
    with caplog.at_level(logging.WARNING, logger="fdm"):
        st, _ = run_case(case_from_dict(_dict(run_dir)), resume=True, progress=False)
    assert st.step == 3
    assert any(f"stale lock of pid {dead}" in r.getMessage() and "taking it over" in r.getMessage()
               for r in caplog.records), caplog.text
    assert not (run_dir / LOCK).exists()
    # a live pid that is not the process that wrote the lock (pid reused: other start time)
    from fdm.production.run_folder import _start_ticks

    _lock(run_dir, os.getpid(), pid_start=_start_ticks(os.getpid()) - 1)
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="fdm"):
        run_case(case_from_dict(_dict(run_dir)), resume=True, progress=False)
    assert "its pid now belongs to another process" in caplog.text and not (run_dir / LOCK).exists()
    _lock(run_dir, os.getpid(), pid_start=_start_ticks(os.getpid()))
    with pytest.raises(SceneError, match="in use by another run"):
        run_case(case_from_dict(_dict(run_dir)), resume=True, progress=False)
    (run_dir / LOCK).unlink()
    # an empty lock file (a writer killed between creating and filling it) is stale after a grace time
    (run_dir / LOCK).write_text("")
    with pytest.raises(SceneError, match="is being claimed by another run"):
        RunLock(str(run_dir)).acquire()
    os.utime(run_dir / LOCK, (0, 0))
    with RunLock(str(run_dir)):
        assert json.loads((run_dir / LOCK).read_text())["pid"] == os.getpid()
    assert not (run_dir / LOCK).exists()


# ------------------------------------------------------------------ resume only with the same physics
@pytest.mark.parametrize("change, message", [
    ({"random": {"radius": 0.07}}, "radius: 0.08 -> 0.07"),
    ({"flow": {"eps": 0.6}}, "eps: 0.5 -> 0.6"),
    ({"dt": 0.04}, "run.dt: 0.05 -> 0.04"),
    ({"seed": 2}, "run.seed: 1 -> 2"),
    ({"random": {"seed": 4}}, "initial_centres: 'sha256:"),
    ({"repulsion_range": 0.01}, "run.repulsion_range: 0.0 -> 0.01"),
    ({"max_draws": 10}, "run.max_draws: 1000 -> 10"),
    ({"domain": {"nxA": 24}}, "domain.nxA: 20 -> 24"),
    ({"lubrication": {"enabled": True}}, "lubrication: None -> {'model': 'table'"),
])
def test_resume_refuses_changed_physics_and_names_the_key(run_dir, tmp_path, capsys, change, message):
    before = _snapshot(run_dir)
    with pytest.raises(SceneError, match="was written for other physics: ") as exc:
        run_case(case_from_dict(_dict(run_dir, **change)), resume=True, progress=False)
    assert message in str(exc.value) and "start over with --overwrite" in str(exc.value)
    _refused(capsys, message, _write_case(tmp_path, run_dir, **change), "--resume")
    assert _snapshot(run_dir) == before


def test_physics_changes_are_named_key_by_key_and_capped():
    a = case_from_dict(_dict("x", lubrication={"enabled": True, "model": "cutoff", "cutoff": 2.0}))
    b = case_from_dict(_dict("y", lubrication={"enabled": True, "model": "cutoff", "cutoff": 2.0}, n_steps=50, checkpoint_every=7,
                             plots=True, report="r.md", snapshots="vtk", snapshot_every=1))
    ra, rb = (checkpoint.physics_record(c.scene, c.run) for c in (a, b))
    assert ra == rb and checkpoint.physics_hash(ra) == checkpoint.physics_hash(rb)   # outputs are not physics
    rb = checkpoint.physics_record(b.scene, {**b.run, "dt": 0.1})
    assert checkpoint.changes(ra, rb) == ["run.dt: 0.05 -> 0.1"]
    c = case_from_dict(_dict("z", lubrication={"enabled": True, "model": "cutoff", "cutoff": 3.0}))
    assert checkpoint.changes(ra, checkpoint.physics_record(c.scene, c.run)) == ["lubrication.cutoff: 2.0 -> 3.0"]
    many = checkpoint.changes({f"k{i}": i for i in range(9)}, {f"k{i}": -i for i in range(9)})
    assert len(many) == 7 and many[-1] == "... 2 more"
    big = checkpoint.changes({"radius": list(range(1000))}, {"radius": 0.1})[0]
    assert len(big) < 100 and "chars)" in big
    assert checkpoint.physics_hash({"x": 1}) == checkpoint.physics_hash({"x": 1.0})   # TOML 1 == 1.0


def test_resume_accepts_changes_outside_the_physics(run_dir, tmp_path, capsys):
    """n_steps, checkpoint/snapshot intervals, plots and the backend do not change the trajectory.
    (One step is run: a resume with nothing to run writes nothing, the record included.)"""
    path = _write_case(tmp_path, run_dir, n_steps=4, checkpoint_every=5, backend="superlu")
    rc, err = _cli(capsys, path, "--resume", "--steps", 3)
    assert rc == 0 and (run_dir / "case.toml").read_text() != open(path).read(), err
    rc, err = _cli(capsys, path, "--resume", "--steps", 4)
    assert rc == 0, err
    assert (run_dir / "case.toml").read_text() == open(path).read()   # the record follows the case


# ------------------------------------------------------------------ damaged checkpoints and series
def _no_rng(p):
    with np.load(p) as z:
        arrays = {k: z[k] for k in z.files}
    info = json.loads(str(arrays["info"]))
    del info["rng"]
    arrays["info"] = np.array(json.dumps(info))
    np.savez(p, **arrays)


DAMAGE = {
    "random bytes": (lambda p: p.write_bytes(np.random.default_rng(0).bytes(5000)), "is not an .npz archive"),
    "truncated": (lambda p: p.write_bytes(p.read_bytes()[: p.stat().st_size // 2]), "is truncated or corrupt"),
    "empty": (lambda p: p.write_bytes(b""), "is empty (0 bytes)"),
    "missing arrays": (lambda p: np.savez(p, centres=np.zeros((4, 2))), "lacks the arrays ['theta', 'prev', "),
    "missing entries": (_no_rng, "lacks the entries ['rng'] in its info record"),
    "directory": (lambda p: (p.unlink(), p.mkdir()), "is a directory"),
}


@pytest.mark.parametrize("kind", list(DAMAGE))
def test_damaged_checkpoint_is_one_line(run_dir, tmp_path, capsys, kind):
    damage, message = DAMAGE[kind]
    ck = run_dir / "checkpoint.npz"
    damage(ck)
    before = _snapshot(run_dir)
    with pytest.raises(SceneError, match="checkpoint '") as exc:
        run_case(case_from_dict(_dict(run_dir)), resume=True, progress=False)
    assert message in str(exc.value) and "\n" not in str(exc.value)
    _refused(capsys, message, _write_case(tmp_path, run_dir), "--resume")
    assert _snapshot(run_dir) == before and not (run_dir / LOCK).exists()


@pytest.mark.parametrize("kind, message", [
    ("missing", "series.csv' is missing: cannot resume from checkpoint step 3"),
    ("empty", "series.csv' is empty: cannot resume from checkpoint step 3"),
    ("short", "series.csv' has 2 rows before checkpoint step 3, expected steps 0..2"),
    ("gap", "series.csv' has 2 rows before checkpoint step 3, expected steps 0..2"),
])
def test_missing_empty_or_short_series_refuses_the_resume(run_dir, tmp_path, capsys, kind, message):
    csv = run_dir / "series.csv"
    lines = csv.read_text().splitlines(keepends=True)
    if kind == "missing":
        csv.unlink()
    elif kind == "empty":
        csv.write_text("")
    elif kind == "short":
        csv.write_text("".join(lines[:-1]))
    else:
        csv.write_text("".join(lines[:2] + lines[3:]))
    before = _snapshot(run_dir)
    with pytest.raises(SceneError, match="restore it or start over with --overwrite") as exc:
        run_case(case_from_dict(_dict(run_dir)), resume=True, progress=False)
    assert message in str(exc.value)
    _refused(capsys, message, _write_case(tmp_path, run_dir), "--resume")
    assert _snapshot(run_dir) == before


def test_unwritable_output_folder_is_one_line(tmp_path, capsys):
    (tmp_path / "file").write_text("")
    _refused(capsys, "cannot be created", _write_case(tmp_path, tmp_path / "file" / "run"))


# ------------------------------------------------------------------ old checkpoints
def _as_version_1(ck):
    """Rewrite a checkpoint in format version 1 (no physics record in its meta)."""
    with np.load(ck) as z:
        arrays = {k: z[k] for k in z.files}
    info = json.loads(str(arrays["info"]))
    info["version"] = 1
    info["meta"] = {k: info["meta"][k] for k in ("name", "n_particles", "dt", "case")}
    arrays["info"] = np.array(json.dumps(info))
    np.savez(ck, **arrays)


def test_version_1_checkpoint_resumes_with_a_warning_and_gets_the_record(run_dir, caplog):
    ck = run_dir / "checkpoint.npz"
    _as_version_1(ck)
    (run_dir / "positions.npz").unlink()                   # old runs have no positions log either
    with caplog.at_level(logging.WARNING, logger="fdm"):
        st, _ = run_case(case_from_dict(_dict(run_dir)), resume=True, steps=4, progress=False)
    assert st.step == 4
    assert "the rest of the physics could not be verified" in caplog.text
    _, info = checkpoint.load_info(str(ck))
    assert info["version"] == checkpoint.VERSION == 2
    case = case_from_dict(_dict(run_dir))
    assert info["meta"]["physics"] == checkpoint.physics_record(case.scene, case.run)
    assert list(checkpoint.load_positions(str(run_dir))["steps"]) == [4]
    # what a version-1 checkpoint holds is still checked
    _as_version_1(ck)
    with pytest.raises(SceneError, match=r"run.dt: 0.05 -> 0.04"):
        run_case(case_from_dict(_dict(run_dir, dt=0.04)), resume=True, progress=False)
    with pytest.raises(SceneError, match="holds 4 particles, the case has 5"):
        run_case(case_from_dict(_dict(run_dir, random={"n_particles": 5})), resume=True, progress=False)


def test_committed_version_1_runs_pass_the_resume_checks(tmp_path, caplog):
    """runs/suspension_150, runs/viscosity_curve and a frozen copy of one of its version-1
    checkpoints against their case files, on copies and without solving (the checks of a resume:
    checkpoint, physics, series)."""
    points = [(read_case(os.path.join(ROOT, "cases", "suspension_150.toml")),
               os.path.join(ROOT, "runs", "suspension_150"))]
    sweep_file = os.path.join(ROOT, "cases", "viscosity_curve.toml")
    cwd = os.getcwd()
    os.chdir(ROOT)                                         # the sweep names its base case relative to the root
    try:
        sweep = read_sweep(sweep_file)
    finally:
        os.chdir(cwd)
    for _, d in sweep.runs:
        case = case_from_dict(d)
        points.append((case, os.path.join(ROOT, case.run["output"])))
        if case.run["output"].endswith("n_particles40_radius0.03"):
            # a frozen copy of this point's version-1 checkpoint (step 80): the sweep resumes the run
            # itself with today's code, which rewrites its checkpoint as version 2
            points.append((case, os.path.join(ROOT, "tests", "data", "version1_n40")))
    checked = 0
    for i, (case, folder) in enumerate(points):
        if not os.path.exists(os.path.join(folder, "checkpoint.npz")):
            continue
        copy = tmp_path / f"p{i}"
        copy.mkdir()
        for f in ("checkpoint.npz", "series.csv"):
            shutil.copy(os.path.join(folder, f), copy / f)
        case.run["output"] = str(copy)
        version = checkpoint.load_info(str(copy / "checkpoint.npz"))[1]["version"]
        if version != 1:   # a committed run resumed with today's code has its physics record
            continue
        caplog.clear()
        with caplog.at_level(logging.WARNING, logger="fdm"):
            state, positions = _start(case, resume=True, overwrite=False)
        assert "could not be verified" in caplog.text
        assert len(read_series(str(copy / "series.csv"))["step"]) == state.step > 0
        assert positions.steps == []
        checked += 1
    assert checked >= 2   # suspension_150 (finished) and the frozen n40 copy, and any dilute point not yet resumed


# ------------------------------------------------------------------ positions log, case record, fsync
def test_positions_log_follows_the_checkpoints_across_a_kill(tmp_path):
    out = tmp_path / "run"
    case = case_from_dict(_dict(out, n_steps=5))

    class Kill(Exception):
        pass

    def kill(step, row):
        if step == 3:           # checkpoint at 2 written, row 3 written, kill before checkpoint 4
            raise Kill

    with pytest.raises(Kill):
        run_case(case, progress=False, on_step=kill)
    assert list(checkpoint.load_positions(str(out))["steps"]) == [2]
    # a log entry ahead of the checkpoint (killed between the two writes) is dropped on resume
    log = checkpoint.PositionLog.resume(str(out), 4, 2)
    st2, _ = checkpoint.load(str(out / "checkpoint.npz"))
    st2.step = 4
    log.add(st2)
    st, _ = run_case(case, resume=True, progress=False)
    pos = checkpoint.load_positions(str(out))
    assert list(pos["steps"]) == [2, 4, 5]
    assert pos["centres"].shape == (3, 4, 2) and pos["centres"].dtype == np.float32
    assert pos["theta"].shape == (3, 4) and pos["theta"].dtype == np.float32
    assert np.allclose(pos["centres"][-1], st.centres, atol=1e-6) and np.allclose(pos["theta"][-1], st.theta, atol=1e-6)
    with zipfile.ZipFile(out / "positions.npz") as z:
        assert sorted(z.namelist()) == ["centres.npy", "steps.npy", "theta.npy"]
    with pytest.raises(SceneError, match="positions log .* not found"):
        checkpoint.load_positions(str(tmp_path))


def test_run_folder_records_its_case(run_dir, tmp_path, capsys):
    # a case built in Python: written out as TOML, which reads back to the same physics
    rec = read_case(str(run_dir / "case.toml"))
    case = case_from_dict(_dict(run_dir))
    assert checkpoint.physics_record(rec.scene, rec.run) == checkpoint.physics_record(case.scene, case.run)
    # a case file: copied as it is
    out = tmp_path / "fromfile"
    path = _write_case(tmp_path, out, n_steps=1)
    assert _cli(capsys, path)[0] == 0
    assert (out / "case.toml").read_text() == open(path).read()


def test_checkpoint_is_fsynced_before_the_rename(tmp_path, monkeypatch):
    calls = []
    real_fsync, real_replace = os.fsync, os.replace
    monkeypatch.setattr(os, "fsync", lambda fd: (calls.append(("fsync", os.path.isdir(f"/proc/self/fd/{fd}"))),
                                                 real_fsync(fd)))
    monkeypatch.setattr(os, "replace", lambda a, b: (calls.append(("replace", None)), real_replace(a, b)))
    from fdm.production.dynamics import State

    checkpoint.save(str(tmp_path / "c.npz"), State.initial(np.zeros((2, 2))), {})
    assert calls == [("fsync", False), ("replace", None), ("fsync", True)]
