"""Nothing accepted that fails later, nothing written that is not whole: entry points refuse a
wrong type or an unsupported scene, sweep settings and output paths are checked before any work,
a refused start leaves the disk as it was, every file is written whole (a full disk, simulated by
an injected ENOSPC, keeps the old file and ends in one line), and damaged stored data is one line
naming the file. Through the CLI (`fdm.cli.main`) and the API, as a user calls them."""
import builtins
import contextlib
import errno
import hashlib
import os
import time
from unittest import mock

import numpy as np
import pytest

import bfm_reference
import bfm_reference.periodic
import fdm
from fdm import SceneError, scenes
from fdm.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENE = '[domain]\nkind = "box"\nn = 10\n[[particles]]\ncentre = [0.0, 0.0]\nradius = 0.1\n'


def fails(capsys, argv, *expect, code=2):
    """Run the CLI; assert exit `code`, one stderr line with every `expect` in it, no traceback."""
    rc = main(argv)
    out = capsys.readouterr()
    lines = out.err.strip().splitlines()
    assert rc == code and len(lines) == 1 and "Traceback" not in out.err, (rc, out.err[:2000])
    for e in expect:
        assert e in lines[0], (e, lines[0])
    return lines[0], out.out


def write(folder, text, name="s.toml"):
    p = folder / name
    p.write_bytes(text) if isinstance(text, bytes) else p.write_text(text)
    return str(p)


def snapshot(folder):
    """{relative path: sha1} of every file under `folder` (and every folder, as None)."""
    out = {}
    for dirpath, dirs, files in os.walk(folder):
        for d in dirs:
            out[os.path.relpath(os.path.join(dirpath, d), folder)] = None
        for f in files:
            p = os.path.join(dirpath, f)
            with open(p, "rb") as fh:
                out[os.path.relpath(p, folder)] = hashlib.sha1(fh.read()).hexdigest()
    return out


def case(run_dir, **run):
    """The smoke case with its [run] keys replaced or added (output in `run_dir`, no plots)."""
    from test_cli_errors import case_with

    return case_with(**{"output": f'"{run_dir}"', "snapshots": '""', "snapshot_every": "0", "plots": "false", **run})


# ------------------------------------------------------------------ a full disk, simulated
class _Filling:
    """A file opened for writing on a disk with `budget[0]` bytes left: the write that does not
    fit writes what fits and raises ENOSPC, as a real full disk does."""

    def __init__(self, f, budget, path):
        self._f, self._budget, self._path = f, budget, path

    def write(self, data):
        left = self._budget[0]
        if len(data) > left:
            self._f.write(data[:left])
            self._budget[0] = 0
            raise OSError(errno.ENOSPC, "No space left on device", self._path)
        self._budget[0] -= len(data)
        return self._f.write(data)

    def __getattr__(self, name):
        return getattr(self._f, name)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self._f.close()
        return False


@pytest.fixture
def full_disk(monkeypatch):
    """``full_disk(folder, budget, name=None)``: from now on, files opened for writing under
    `folder` (only those called `name`, if given) share `budget` bytes (the disk is full after)."""
    real = builtins.open

    def install(folder, budget=0, name=None):
        left = [int(budget)]
        folder = os.path.abspath(folder)

        def fake(file, mode="r", *a, **kw):
            f = real(file, mode, *a, **kw)
            if isinstance(file, (str, os.PathLike)) and any(c in mode for c in "wax+") \
                    and os.path.abspath(file).startswith(folder + os.sep) \
                    and name in (None, os.path.basename(file)):
                return _Filling(f, left, str(file))
            return f
        monkeypatch.setattr(builtins, "open", fake)
    return install


# ------------------------------------------------------------------ entry points
def test_the_walled_reference_refuses_a_periodic_cell():
    """`bfm_reference.solve` of a periodic scene solved the walled box (force None, no word):
    now refused before any meshing, naming the periodic reference."""
    cell = scenes.periodic_array(0.1, grid=10)
    with mock.patch("bfm_reference.solver.build_mesh", side_effect=AssertionError("meshed")):
        for solve, name in ((bfm_reference.solve, "bfm_reference.solve"),
                            (bfm_reference.solve_fields, "bfm_reference.solve_fields")):
            with pytest.raises(SceneError, match=f"^{name} solves walled domains .*Periodic cell: its reference is "
                                                 "bfm_reference.periodic.solve"):
                solve(cell)


BOX10 = scenes.paper_single(grid=10, nc=8)


@pytest.mark.parametrize("call, expect", [
    (lambda: fdm.solve("scene.toml"), "needs an fdm.Scene, got str"),
    (lambda: fdm.Solver("scene.toml"), "needs an fdm.Scene, got str"),
    (lambda: fdm.system("scene.toml"), "fdm.system needs an fdm.Scene, got str"),
    (lambda: fdm.system(BOX10, solver="pardiso"), "fdm.system: solver must be an fdm.Solver or None, got str"),
    (lambda: bfm_reference.solve("scene.toml"), "bfm_reference.solve needs an fdm.Scene, got str"),
    (lambda: bfm_reference.solve_fields({"domain": {}}), "bfm_reference.solve_fields needs an fdm.Scene, got dict"),
    (lambda: bfm_reference.periodic.solve("cell.toml"), "bfm_reference.periodic.solve needs an fdm.Scene, got str"),
    (lambda: bfm_reference.periodic.solve(BOX10), "needs a Periodic domain, got Box"),
    (lambda: scenes.box("centres.txt"), "box: centres must be a list of (x, y) pairs, got str 'centres.txt'"),
    (lambda: scenes.box(5), "box: centres must be a list of (x, y) pairs, got int 5"),
    (lambda: scenes.box([0.1, 0.2]), "box: centres must be a list of (x, y) pairs, got an array of shape (2,)"),
    (lambda: scenes.box([(0.0, 0.0)], radius="0.05"), "box: radius must be a number or one number per particle, got str"),
    (lambda: scenes.three_layer(n_particles="150"), "three_layer: n_particles must be an integer >= 0, got '150'"),
    (lambda: scenes.three_layer(n_particles=3, seed="a"), "three_layer: seed must be an integer >= 0, got 'a'"),
    (lambda: scenes.random_centres("3", 0.05, (0.4, 0.4)), "random_centres: n must be an integer >= 0, got '3'"),
    (lambda: scenes.paper_single(compute="bulk"), "paper_single: compute must be a tuple of names"),
    (lambda: scenes.periodic_array("0.1"), "periodic_array: phi must be a number"),
])
def test_entry_points_refuse_a_wrong_type_by_name(call, expect):
    with pytest.raises(SceneError) as e:
        call()
    msg = str(e.value)
    assert expect in msg and "\n" not in msg, msg


def test_solver_solve_refuses_a_path():
    with pytest.raises(SceneError, match="needs an fdm.Scene, got str"):
        fdm.Solver(BOX10).solve("scene.toml")


def test_scene_refuses_a_string_for_compute():
    with pytest.raises(SceneError, match="compute must be a tuple"):
        fdm.Scene(compute="bulk")


def test_builders_still_take_what_they_took():
    assert scenes.box([]).particles == ()
    assert len(scenes.box(np.array([[0.1, 0.0], [-0.2, 0.1]]), radius=[0.05, 0.06]).particles) == 2
    assert scenes.random_centres(np.int64(3), 0.05, np.array([0.4, 0.4]), seed=np.int64(2)).shape == (3, 2)


# ------------------------------------------------------------------ sweep settings
def _sweep(tmp_path, body='[[points]]\nn_particles = 4\n', **sweep):
    keys = {"name": '"t"', "base": f'"{ROOT}/cases/suspension_smoke.toml"', "output": f'"{tmp_path}/runs"',
            "n_steps": "1", **sweep}
    return write(tmp_path, "[sweep]\n" + "".join(f"{k} = {v}\n" for k, v in keys.items()) + body, "sw.toml")


@pytest.fixture
def no_dask(monkeypatch):
    """A sweep that gets as far as starting dask fails the test."""
    monkeypatch.setattr("fdm.production.sweep._client", mock.Mock(side_effect=AssertionError("dask started")))


@pytest.mark.parametrize("workers", ["0", "-1"])
def test_sweep_workers_below_one_are_refused(tmp_path, capsys, no_dask, workers):
    """--workers -1 hung with no output and 0 meant the default: both refused at once."""
    sw = _sweep(tmp_path)
    t0 = time.perf_counter()
    fails(capsys, ["sweep", sw, "--workers", workers, "-q"], f"--workers must be an integer >= 1", f"got {workers}")
    fails(capsys, ["sweep", sw, "--status", "--workers", workers], "--workers must be an integer >= 1")
    assert time.perf_counter() - t0 < 5
    from fdm.production.sweep import read_sweep, run_sweep

    with pytest.raises(SceneError, match="--workers must be an integer >= 1"):
        run_sweep(read_sweep(sw), workers=int(workers), progress=False)
    fails(capsys, ["sweep", _sweep(tmp_path, workers=workers)], "[sweep] workers must be a positive integer")
    fails(capsys, ["sweep", sw, "--steps", "0"], "--steps must be an integer >= 1, got 0")
    assert not os.path.exists(tmp_path / "runs")


def test_sweep_points_that_share_a_run_folder_are_refused(tmp_path, capsys, no_dask):
    """Two points on one run folder both 'finished' and the second reported the first's eta_r."""
    shared = tmp_path / "shared"
    a = write(tmp_path, case(shared, name='"a"'), "a.toml")
    b = write(tmp_path, case(shared, name='"b"'), "b.toml")
    sw = _sweep(tmp_path, body=f'[[points]]\ncase = "{a}"\n[[points]]\ncase = "{b}"\n')
    fails(capsys, ["sweep", sw, "-q"], "runs a and b share the run folder", str(shared))
    # a generated point whose folder is a case point's folder too
    c = write(tmp_path, case(tmp_path / "runs" / "n_particles4", name='"c"'), "c.toml")
    sw = _sweep(tmp_path, body=f'[[points]]\nn_particles = 4\n[[points]]\ncase = "{c}"\n')
    fails(capsys, ["sweep", sw, "-q"], "runs n_particles4 and c share the run folder")
    assert not shared.exists() and not (tmp_path / "runs").exists()


@pytest.mark.parametrize("body, expect", [
    ("[grid]\n", "[grid] is empty"),
    ("[grid]\nn_particles = []\nradius = [0.05]\n[[points]]\nn_particles = 4\n", "[grid] n_particles = [] is empty"),
])
def test_empty_grids_are_refused(tmp_path, capsys, no_dask, body, expect):
    """An empty [grid] ran the base case alone; an empty axis dropped the whole grid silently."""
    fails(capsys, ["sweep", _sweep(tmp_path, body=body), "-q"], expect)


def test_sweep_outputs_are_checked_before_any_run(tmp_path, capsys, no_dask):
    (tmp_path / "report_dir").mkdir()
    fails(capsys, ["sweep", _sweep(tmp_path, report=f'"{tmp_path}/report_dir"'), "-q"],
          "[sweep] report", "is a directory")
    fails(capsys, ["sweep", _sweep(tmp_path, report=f'"{tmp_path}/sw.toml"'), "-q"],
          "[sweep] report", "is an input of the command")
    (tmp_path / "afile").write_text("mine")
    fails(capsys, ["sweep", _sweep(tmp_path, output=f'"{tmp_path}/afile"'), "-q"],
          "[sweep] output", "is a file, not a folder")
    fails(capsys, ["sweep", _sweep(tmp_path, report=f'"{tmp_path}/report_dir"'), "--report-only"],
          "[sweep] report", "is a directory")
    assert (tmp_path / "afile").read_text() == "mine" and not (tmp_path / "runs").exists()


# ------------------------------------------------------------------ output paths
def test_solve_output_that_is_the_scene_is_refused(tmp_path, capsys, monkeypatch):
    """`fdm solve S.toml -o S.toml` replaced the scene with JSON, exit 0."""
    scene = write(tmp_path, SCENE)
    os.symlink(scene, tmp_path / "link.toml")
    monkeypatch.chdir(tmp_path)
    with mock.patch("fdm.solve", side_effect=AssertionError("solved before the check")):
        for out in (scene, "./s.toml", str(tmp_path / "link.toml")):
            fails(capsys, ["solve", scene, "-o", out], "-o", "is an input of the command")
    assert open(scene).read() == SCENE


def test_matrix_outputs_are_checked_before_assembly(tmp_path, capsys):
    scene = write(tmp_path, SCENE)
    (tmp_path / "m.rhs.mtx").mkdir()
    with mock.patch("fdm.matrix.system", side_effect=AssertionError("assembled before the check")):
        fails(capsys, ["matrix", scene, scene], "matrix file", "is an input of the command")
        fails(capsys, ["matrix", scene, str(tmp_path)], "matrix file", "is a directory")
        fails(capsys, ["matrix", scene, str(tmp_path / "m.mtx")], "right-hand side file", "m.rhs.mtx' is a directory")
        fails(capsys, ["matrix", scene, str(tmp_path / "no" / "m.mtx")], "does not exist")
    assert open(scene).read() == SCENE and not (tmp_path / "m.mtx").exists()


@pytest.mark.parametrize("what", ["report is a directory", "report is the case file", "report is the run's series",
                                  "output is a file", "snapshots is a file", "report under a file"])
def test_run_outputs_are_checked_before_the_first_step(tmp_path, capsys, monkeypatch, what):
    """A [run] report path that could not be written was found after the last step, hours in."""
    monkeypatch.setattr("fdm.production.run.make_dynamics", mock.Mock(side_effect=AssertionError("work started")))
    run, mine = tmp_path / "run", tmp_path / "mine.txt"
    mine.write_text("the user's file")
    (tmp_path / "reports").mkdir()
    path = str(tmp_path / "case.toml")
    keys, expect = {
        "report is a directory": ({"report": f'"{tmp_path}/reports"'}, ("[run] report", "is a directory")),
        "report is the case file": ({"report": f'"{path}"'}, ("[run] report", "is the case file")),
        "report is the run's series": ({"report": f'"{run}/series.csv"'}, ("[run] report", "the run's own series.csv")),
        "output is a file": ({"output": f'"{mine}"'}, ("[run] output", "is a file, not a folder")),
        "snapshots is a file": ({"snapshots": f'"{mine}"', "snapshot_every": "1"}, ("[run] snapshots", "is a file")),
        "report under a file": ({"report": f'"{mine}/r.md"'}, ("[run] report", "is a file, not a folder")),
    }[what]
    write(tmp_path, case(run, **keys), "case.toml")
    before = snapshot(tmp_path)
    fails(capsys, ["run", path, "-q"], *expect)
    assert snapshot(tmp_path) == before


def test_a_refused_start_leaves_nothing_and_the_corrected_start_runs(tmp_path, capsys, monkeypatch):
    """A refusal after the run folder's checks left a header-only series.csv, and the corrected
    start was then refused as 'already holds a run'."""
    import fdm.production.run as run_mod

    real = run_mod.make_dynamics
    monkeypatch.setattr(run_mod, "make_dynamics", mock.Mock(side_effect=SceneError("refused while building")))
    run = tmp_path / "a" / "run"
    path = write(tmp_path, case(run, report=f'"{tmp_path}/reports/r.md"'), "case.toml")
    fails(capsys, ["run", path, "-q"], "refused while building")
    assert not (tmp_path / "a").exists() and not (tmp_path / "reports").exists()
    run.mkdir(parents=True)
    (run / "notes.txt").write_text("kept")
    before = snapshot(tmp_path)
    fails(capsys, ["run", path, "-q"], "refused while building")
    fails(capsys, ["run", path, "-q", "--overwrite"], "refused while building")
    assert snapshot(tmp_path) == before
    monkeypatch.setattr(run_mod, "make_dynamics", real)
    assert main(["run", path, "-q", "--steps", "1"]) == 0, capsys.readouterr().err
    rows = open(run / "series.csv").read().splitlines()
    assert len(rows) == 2 and rows[1].startswith("0,")
    assert (tmp_path / "reports" / "r.md").exists()


# ------------------------------------------------------------------ whole files
def _leftovers(folder):
    return sorted(f for f in os.listdir(folder) if f.endswith(".tmp"))


def test_solve_output_on_a_full_disk_keeps_the_old_file(tmp_path, capsys, full_disk):
    """`fdm solve -o` onto a full disk ended in a traceback."""
    scene = write(tmp_path, SCENE)
    out = tmp_path / "out"
    out.mkdir()
    (out / "r.json").write_text("old result")
    full_disk(out, budget=100)
    line, _ = fails(capsys, ["solve", scene, "-o", str(out / "r.json")], f"'{out / 'r.json'}'", "No space left on device")
    assert "what was there before is kept" in line
    assert (out / "r.json").read_text() == "old result" and _leftovers(out) == []


@pytest.mark.parametrize("err, text", [(errno.EROFS, "Read-only file system"), (errno.EACCES, "Permission denied")])
def test_read_only_and_permission_errors_are_one_line(tmp_path, capsys, monkeypatch, err, text):
    scene = write(tmp_path, SCENE)
    (tmp_path / "r.json").write_text("old result")
    monkeypatch.setattr("fdm.outputs.tempfile.mkstemp", mock.Mock(side_effect=OSError(err, text)))
    fails(capsys, ["solve", scene, "-o", str(tmp_path / "r.json")], "cannot write", "r.json", text)
    assert (tmp_path / "r.json").read_text() == "old result"


def test_matrix_on_a_full_disk_writes_both_files_or_neither(tmp_path, capsys, full_disk):
    """`fdm matrix` onto a full disk printed 'wrote', exit 0, with a truncated matrix and an empty
    right-hand side. Now: neither old file is touched, even when only the second one does not fit."""
    import scipy.io

    scene = write(tmp_path, SCENE)
    good, full = tmp_path / "good", tmp_path / "full"
    good.mkdir(), full.mkdir()
    assert main(["matrix", scene, str(good / "m.mtx")]) == 0
    capsys.readouterr()
    size = (good / "m.mtx").stat().st_size
    U = scipy.io.mmread(str(good / "m.mtx"))
    assert U.shape[0] == U.shape[1] == scipy.io.mmread(str(good / "m.rhs.mtx")).shape[0]
    (full / "m.mtx").write_text("old matrix")
    (full / "m.rhs.mtx").write_text("old rhs")
    for budget in (0, size // 2, size + 10):        # the matrix, half of it, all of it but the rhs
        full_disk(full, budget)
        line, out = fails(capsys, ["matrix", scene, str(full / "m.mtx")], "cannot write", "No space left on device",
                          "m.rhs.mtx" if budget > size else "m.mtx")
        assert "wrote" not in out
        assert (full / "m.mtx").read_text() == "old matrix" and (full / "m.rhs.mtx").read_text() == "old rhs"
        assert _leftovers(full) == []


def test_store_and_checkpoint_on_a_full_disk_keep_what_was_there(tmp_path, full_disk):
    from fdm.production import checkpoint
    from fdm.production.dynamics import State
    from reporting import store

    store.save("rep", {"x": 1.0}, 2.0, "old", folder=str(tmp_path))
    ck = str(tmp_path / "checkpoint.npz")
    checkpoint.save(ck, State.initial(np.zeros((2, 2)), [0.0, 0.0], seed=1))
    before = snapshot(tmp_path)
    full_disk(tmp_path, budget=10)
    with pytest.raises(SceneError, match="rep.json.*No space left on device"):
        store.save("rep", {"x": np.arange(1000.0)}, 3.0, "new", folder=str(tmp_path))
    state = State.initial(np.ones((2, 2)), [0.0, 0.0], seed=1)
    state.step = 7
    with pytest.raises(SceneError, match="checkpoint.npz.*No space left on device"):
        checkpoint.save(ck, state)
    assert snapshot(tmp_path) == before
    assert store.load("rep", folder=str(tmp_path))[2] == "old" and checkpoint.load(ck)[0].step == 0


def test_a_run_on_a_full_disk_ends_in_one_line(tmp_path, capsys, monkeypatch, full_disk):
    """A series row that does not fit ends the run in one line naming the series (no traceback,
    the lock released); the run can then be started over."""
    run = tmp_path / "run"
    path = write(tmp_path, case(run), "case.toml")
    full_disk(run.parent, budget=0, name="series.csv")
    fails(capsys, ["run", path, "-q", "--steps", "2"], "cannot append to", "series.csv'", "No space left on device",
          "--resume")
    assert not (run / "run.lock").exists() and open(run / "series.csv").read().count("\n") == 1
    monkeypatch.undo()                                  # room again
    assert main(["run", path, "-q", "--steps", "1", "--overwrite"]) == 0, capsys.readouterr().err
    assert open(run / "series.csv").read().count("\n") == 2


def test_a_disk_error_that_names_no_path_is_one_line(tmp_path, capsys):
    """ENOSPC, EROFS, EACCES raised without a file name (a write deep in a library) are one line,
    exit 4; an OSError that is no file-system failure is still a bug and is not hidden."""
    with mock.patch("fdm.cli.cmd_backends", side_effect=OSError(errno.ENOSPC, "No space left on device")):
        fails(capsys, ["backends"], "fdm: file system error: No space left on device", code=4)
    with mock.patch("fdm.cli.cmd_backends", side_effect=OSError(errno.ECONNRESET, "reset")):
        with pytest.raises(OSError):
            main(["backends"])


def test_results_csv_keeps_its_bytes():
    """results.csv is written whole now, with the same bytes as before (csv's CRLF rows)."""
    from fdm.production.sweep import read_sweep, write_results

    sw = read_sweep(os.path.join(ROOT, "cases", "viscosity_curve.toml"))
    committed = os.path.join(ROOT, sw.output, "results.csv")
    if not os.path.exists(committed):
        pytest.fail(f"{committed} is committed with the sweep")
    import csv

    with open(committed, newline="") as f:
        rows = list(csv.DictReader(f))
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        sw.output, sw.report = d, ""
        path = write_results(sw, rows)
        assert open(path, "rb").read() == open(committed, "rb").read()


# ------------------------------------------------------------------ damaged stored data
@pytest.mark.parametrize("content", [
    b"{not json", b'{"report": "x", "data": {"a": [1, 2', b"[]", b"\xff\xfe\x00garbage",
    b'{"data": {"__ndarray__": [1, 2], "dtype": "nope", "shape": [2]}, "elapsed_s": 1, "command": "c"}',
    b'{"data": {"__ndarray__": [1, 2], "dtype": "float64", "shape": [3]}, "elapsed_s": 1, "command": "c"}',
    b'{"data": {"__tuple__": 5}, "elapsed_s": 1, "command": "c"}',
])
def test_a_damaged_stored_report_is_one_line_naming_the_file(tmp_path, capsys, monkeypatch, content):
    from reporting import store

    (tmp_path / "nc_opt_fig23.json").write_bytes(content)
    with pytest.raises(store.StoreError) as e:
        store.load("nc_opt_fig23", folder=str(tmp_path))
    assert "nc_opt_fig23.json is not a stored report" in str(e.value) and "\n" not in str(e.value)
    report = os.path.join(ROOT, "reports", "nc_opt_fig23.md")
    before = open(report, "rb").read()
    monkeypatch.setattr(store, "STORE", str(tmp_path))
    fails(capsys, ["report", "nc_opt_fig23"], "nc_opt_fig23.json is not a stored report",
          "fdm report nc_opt_fig23 --solve")
    assert open(report, "rb").read() == before


# ------------------------------------------------------------------ --steps, plots and snapshots whole
@pytest.mark.parametrize("steps", ["0", "-3"])
def test_run_steps_below_one_are_refused_before_any_work(tmp_path, capsys, monkeypatch, steps):
    """`fdm run CASE --steps 0` (or negative) was accepted."""
    import fdm.production.run as run_mod

    monkeypatch.setattr(run_mod, "make_dynamics", mock.Mock(side_effect=AssertionError("work started")))
    path = write(tmp_path, case(tmp_path / "run"), "case.toml")
    before = snapshot(tmp_path)
    fails(capsys, ["run", path, "-q", "--steps", steps], "number of steps", ">= 1", steps)
    for more in (["--resume"], ["--overwrite"]):
        fails(capsys, ["run", path, "-q", "--steps", steps, *more], "number of steps", ">= 1")
    assert snapshot(tmp_path) == before
    for bad in (0, -1, 2.5, True, "3"):
        with pytest.raises(SceneError, match="number of steps"):
            run_mod.run_case(path, steps=bad, progress=False)
    assert snapshot(tmp_path) == before


def test_report_plots_on_a_full_disk_keep_the_old_png(tmp_path, full_disk):
    """The run and sweep reports' PNGs were written by path (`savefig(path)`): a full disk left a
    truncated plot. Now the old plot is kept and the error is one line naming it."""
    from types import SimpleNamespace

    from reporting.pages import _common, suspension_run, viscosity_sweep

    n = 20
    cols = {k: np.linspace(1.0, 2.0, n) for k in ["strain", "phi", "sxx", "syy", "sxy", "d_h", "d_v", "eta_r",
                                                  "eps_eff"]}
    line = SimpleNamespace(curve=lambda x: 0.5 + 0 * np.asarray(x), chi2_dof=1.0)
    plots = {
        "series.png": lambda p: suspension_run.plot_series(cols, p),
        "eps.png": lambda p: viscosity_sweep.plot_eps_eff(_common.pyplot(), p, {}, {}, [],
                                                          np.linspace(0.1, 0.5, 5), line, None, 0.5),
    }
    for name, plot in plots.items():
        png = tmp_path / name
        plot(str(png))
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        png.write_bytes(b"old plot")
        with disk_full_during(full_disk, tmp_path, 1000):
            with pytest.raises(SceneError, match="No space left on device") as e:
                plot(str(png))
        msg = str(e.value)
        assert "\n" not in msg and name in msg and "what was there before is kept" in msg
        assert png.read_bytes() == b"old plot" and _leftovers(tmp_path) == []


@contextlib.contextmanager
def disk_full_during(full_disk, folder, budget, name=None):
    """``with disk_full_during(full_disk, folder, budget):`` the disk under `folder` is full for
    the block only (the `full_disk` fixture's patch of `open`, undone after)."""
    real = builtins.open
    full_disk(folder, budget, name)
    try:
        yield
    finally:
        builtins.open = real


def test_vtk_snapshot_on_a_full_disk_keeps_the_old_snapshot(tmp_path, capsys, full_disk):
    """VTK snapshots were written by path (meshio): a full disk left a truncated .vtu. Now it is
    written to a temporary .vtu in the same folder and moved into place; the error is one line."""
    import meshio

    run, snaps = tmp_path / "run", tmp_path / "snaps"
    path = write(tmp_path, case(run, snapshots=f'"{snaps}"', snapshot_every="1"), "case.toml")
    assert main(["run", path, "-q", "--steps", "1"]) == 0, capsys.readouterr().err
    capsys.readouterr()
    vtu = snaps / "step_000000.vtu"
    mesh = meshio.read(str(vtu))
    assert {"velocity", "pressure"} <= set(mesh.point_data) and os.listdir(snaps) == ["step_000000.vtu"]
    vtu.write_text("old snapshot")
    with disk_full_during(full_disk, snaps, 1000):
        line, _ = fails(capsys, ["run", path, "-q", "--steps", "1", "--overwrite"], "cannot write",
                        "step_000000.vtu'", "No space left on device")
    assert vtu.read_text() == "old snapshot" and os.listdir(snaps) == ["step_000000.vtu"]
    assert not (run / "run.lock").exists()


def test_case_and_report_scripts_end_in_one_line_not_a_traceback(tmp_path):
    """`python -m cases.X` / `reporting.X` run under `fdm.cli.script`: bad input and a failing
    file system are one line on stderr and a non-zero exit, as for `fdm`."""
    import subprocess
    import sys

    from fdm.cli import guarded

    r = subprocess.run([sys.executable, "-m", "cases.particle_description", "--layouts", "nosuch"], cwd=ROOT,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "unknown layouts ['nosuch']" in r.stderr

    def full():
        raise OSError(errno.ENOSPC, "No space left on device")
    assert guarded(full) == 4


def test_case_and_report_outputs_are_checked_before_the_work(tmp_path, capsys, monkeypatch):
    """`fdm case NAME --out FILE` is refused before the case computes; `fdm report` refuses a
    page that cannot be written (here: a directory in its place) before it makes any report."""
    from reporting import case_command as cases

    afile = tmp_path / "afile"
    afile.write_text("x")
    monkeypatch.setattr(cases, "run_case", lambda *a, **k: pytest.fail("the case ran before its --out was checked"))
    assert main(["case", "exact_strain", "--quick", "--out", str(afile)]) == 2
    assert "is a file, not a folder" in capsys.readouterr().err
    from reporting import registry

    fake = registry.Report("fake", "a page in the way", (str(tmp_path / "page.md"),),
                           load="reporting.registry:no_such_function", render="reporting.registry:no_such_function")
    (tmp_path / "page.md").mkdir()
    monkeypatch.setattr(registry, "BY_NAME", {**registry.BY_NAME, "fake": fake})
    monkeypatch.setattr(registry, "make", lambda *a, **k: pytest.fail("a report was made before the outputs were checked"))
    assert main(["report", "fake"]) == 2
    assert "is a directory" in capsys.readouterr().err
