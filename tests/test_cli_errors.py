"""Every CLI failure ends in one line on stderr and a non-zero exit: one test per class
of failure (file, TOML types, values, output path, scheduler), run in-process through
`fdm.cli.main`. All of them are refused before any solve."""
import os
import time
import tomllib
from unittest import mock

import numpy as np
import pytest

import bfm_reference
import fdm
import fdm.production.run
from fdm import Box, Particle, Scene, SceneError
from fdm.cli import main
from fdm.io import load_toml
from fdm.validate import MAX_UNKNOWNS, estimate_size, max_time_step, show

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BOX = '[domain]\nkind = "box"\nn = 10\n'
DISK = '[[particles]]\ncentre = [0.0, 0.0]\nradius = 0.1\n'
SMOKE = open(os.path.join(ROOT, "cases", "suspension_smoke.toml")).read()


def fails(capsys, argv, *expect, code=2):
    """Run the CLI; assert exit `code`, one stderr line with every `expect` in it; return it."""
    rc = main(argv)
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert rc == code and len(lines) == 1 and "Traceback" not in err, (rc, err[:2000])
    for e in expect:
        assert e in lines[0], (e, lines[0])
    return lines[0]


def write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_bytes(text) if isinstance(text, bytes) else p.write_text(text)
    return str(p)


# ------------------------------------------------------------------ file
@pytest.mark.parametrize("content, expect", [
    (None, "not found"),
    ("dir", "is a directory"),
    (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR" + bytes(range(256)), "not a text (UTF-8) file"),
    ('[fluid]\neta = 1.0\n# caf\xe9\n'.encode("latin-1"), "not a text (UTF-8) file"),
    ("", "is empty"),
    ("# only a comment\n", "is empty"),
    ("[fluid]\neta = 2.0\n", "the scene is empty"),
    ("[domain\nkind = 'box'\n", "is not valid TOML"),
])
def test_bad_files(tmp_path, capsys, content, expect):
    if content is None:
        path = str(tmp_path / "missing.toml")
    elif content == "dir":
        path = str(tmp_path)
    else:
        path = write(tmp_path, content)
    fails(capsys, ["solve", path], expect)


def test_unreadable_file(tmp_path, capsys):
    """Root reads everything, so the permission error is simulated."""
    path = write(tmp_path, BOX)
    with mock.patch("builtins.open", side_effect=PermissionError(13, "Permission denied", path)):
        with pytest.raises(SceneError, match="is not readable"):
            load_toml(path)
    if os.geteuid() != 0:
        os.chmod(path, 0)
        fails(capsys, ["solve", path], "is not readable")


def test_a_particle_free_box_is_still_a_scene(tmp_path):
    assert fdm.io.read_scene(write(tmp_path, BOX)).particles == ()


# ------------------------------------------------------------------ TOML types
@pytest.mark.parametrize("text, expect", [
    (BOX + DISK + 'free = "false"\n', "[[particles]] #0 free must be true or false"),
    (BOX + '[compute]\nallow_overlap = "false"\n', "[compute] allow_overlap must be true or false"),
    (BOX + '[lubrication]\nenabled = "false"\n', "[lubrication] enabled must be true or false"),
    (BOX + '[random]\nn_particles = 2.7\nradius = 0.05\n', "[random] n_particles must be an integer >= 0, got 2.7"),
    (BOX + '[random]\nn_particles = 3\nradius = 0.05\nfree = "false"\n', "[random] free must be true or false"),
    ('[domain]\nkind = "box"\nn = 10.0\n', "[domain] n must be a positive integer, got 10.0"),
    (BOX + DISK.replace("0.1\n", '"big"\n'), "[[particles]] #0 radius must be a positive number, got 'big'"),
    (BOX + '[fluid]\neta = "1"\n', "[fluid] eta must be a positive number, got '1'"),
    (BOX + '[flow]\neps = [0.5]\n', "[flow] eps must be a finite number, got [0.5]"),
    (BOX + DISK + "centre2 = 1\n", "unknown key(s) ['centre2'] in [[particles]] #0"),
    (BOX + '[[particles]]\nradius = 0.1\n', "[[particles]] #0 needs ['centre']"),
    ('particles = 3\n', "[[particles]] must be an array of tables"),
])
def test_toml_types(tmp_path, capsys, text, expect):
    fails(capsys, ["solve", write(tmp_path, text)], expect)


def case_with(**run):
    """The smoke case with [run] keys replaced or added (keys that appear once in the file)."""
    lines = SMOKE.splitlines()
    for key, value in run.items():
        if any(ln.startswith(f"{key} =") for ln in lines):
            lines = [f"{key} = {value}" if ln.startswith(f"{key} =") else ln for ln in lines]
        else:
            lines.insert(lines.index("[run]") + 1, f"{key} = {value}")
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("key, value, expect", [
    ("dt", '"fast"', "[run] dt must be a positive number, got 'fast'"),
    ("n_steps", "2.7", "[run] n_steps must be a positive integer, got 2.7"),
    ("plots", '"no"', "[run] plots must be true or false"),
    ("backend", '"nope"', "[run] backend must be one of ["),
])
def test_run_table_types(tmp_path, capsys, key, value, expect):
    fails(capsys, ["run", write(tmp_path, case_with(**{key: value}), "case.toml")], expect)


def test_a_huge_value_is_not_echoed_whole(tmp_path, capsys):
    line = fails(capsys, ["solve", write(tmp_path, BOX + f'[flow]\npressure_corner = "{"x" * 200_000}"\n')],
                 "[flow] pressure_corner must be one of")
    assert len(line) < 300, len(line)
    line = fails(capsys, ["solve", write(tmp_path, f'[domain]\nkind = "box"\n{"k" * 200_000} = 1\n')],
                 "unknown key(s)", "in [domain]")
    assert len(line) < 400, len(line)
    assert len(show("y" * 200_000)) <= 80 and len(show(list(range(10**5)))) <= 80


def test_api_types_are_checked_with_the_field_named():
    with pytest.raises(SceneError, match="particle free must be True or False, got 'no'"):
        Particle(centre=(0, 0), radius=0.1, free="no")
    with pytest.raises(SceneError, match="allow_overlap must be True or False, got 'no'"):
        Scene(allow_overlap="no")
    with pytest.raises(SceneError, match="particle radius must be a number, got '0.1'"):
        Particle(centre=(0, 0), radius="0.1")
    with pytest.raises(SceneError, match="box nx must be a positive integer, got '10'"):
        Box(nx="10")
    assert Particle(centre=(0, 0), radius=0.1, free=np.bool_(True)).free is True


# ------------------------------------------------------------------ values
def test_size_refused_before_meshing(tmp_path, capsys, monkeypatch):
    t0 = time.perf_counter()
    fails(capsys, ["solve", write(tmp_path, '[domain]\nkind = "box"\nn = 5000\n')],
          "2.25e+08 unknowns", "GiB", "FDM_MAX_UNKNOWNS")
    assert time.perf_counter() - t0 < 2
    # the estimate is the count of the assembled spaces (box and three-layer)
    from fdm.assemble import fixed_system

    for dom in (Box(nx=7, ny=5), fdm.ThreeLayer(nxA=10, nyA=12, nxB=3, nyB=2, nxC=2, nyC=2)):
        fs = fixed_system(Scene(domain=dom))
        assert estimate_size(dom)[0] == fs.basis_u.N + fs.basis_p.N
    assert estimate_size(fdm.ThreeLayer())[0] < MAX_UNKNOWNS
    monkeypatch.setenv("FDM_MAX_UNKNOWNS", "100")
    with pytest.raises(SceneError, match="above the limit 100"):
        Scene(domain=Box(nx=10, ny=10))
    monkeypatch.setenv("FDM_MAX_UNKNOWNS", str(10**9))
    assert Scene(domain=Box(nx=5000, ny=5000)).domain.nx == 5000   # the override lets it through


@pytest.mark.parametrize("key, value, expect", [
    ("dt", "50.0", "[run] dt = 50.0 is too large"),
    ("repulsion_range", "-0.1", "[run] repulsion_range must be a finite number >= 0, got -0.1"),
    ("snapshot_every", "-1", "[run] snapshot_every must be an integer >= 0, got -1"),
    ("checkpoint_every", "0", "[run] checkpoint_every must be a positive integer, got 0"),
])
def test_run_values(tmp_path, capsys, key, value, expect):
    fails(capsys, ["run", write(tmp_path, case_with(**{key: value}), "case.toml")], expect)


def test_time_step_limit_and_the_shipped_cases(tmp_path, capsys):
    """The limit is the time the fastest disk of A+B (the imposed flow at its corner, eps b with
    b = 0.75 the half-width of A+B) takes to cross the relocation band (w = lxB = 0.25 on Table 1):
    0.25 / (0.5 x 0.75) = 2/3 at eps = 0.5. A case just above it is refused, just below accepted."""
    dt_max, w, b = max_time_step(fdm.ThreeLayer(), 0.5)
    assert (w, b) == (0.25, 0.75) and abs(dt_max - 2.0 / 3.0) < 1e-15
    smoke = fdm.production.run.read_case(os.path.join(ROOT, "cases", "suspension_smoke.toml"))
    lim = max_time_step(smoke.scene.domain, smoke.scene.eps)[0]
    fails(capsys, ["run", write(tmp_path, case_with(dt=repr(1.001 * lim)), "case.toml")], "[run] dt = ", "is too large")
    fdm.production.run.case_from_dict(tomllib.loads(case_with(dt=repr(0.999 * lim))))
    for name in ("suspension_smoke", "suspension_150", "suspension_150_lub", "suspension_225"):
        case = fdm.production.run.read_case(os.path.join(ROOT, "cases", f"{name}.toml"))
        assert case.run["dt"] < max_time_step(case.scene.domain, case.scene.eps)[0] / 10


def test_wall_touching_disk_refused_by_both_solvers(tmp_path, capsys):
    """gap < h = 0.1 on the 10x10 grid: fdm, the reference and the CLI give the same refusal."""
    scene = dict(domain=Box(nx=10, ny=10), particles=(Particle(centre=(0.35, 0.0), radius=0.1),))
    errors = []
    for solve in (fdm.solve, bfm_reference.solve):
        with pytest.raises(SceneError, match=r"is 0.05 from the box wall; both solvers need a wall gap of at least "
                                             r"0.1 = 1 h") as e:
            solve(Scene(**scene))
        errors.append(str(e.value))
    assert errors[0] == errors[1]
    line = fails(capsys, ["solve", write(tmp_path, BOX + DISK.replace("[0.0, 0.0]", "[0.35, 0.0]"))])
    assert line.endswith(errors[0])
    # a gap of one element is accepted, and random placement keeps the gap
    Scene(domain=Box(nx=10, ny=10), particles=(Particle(centre=(0.3, 0.0), radius=0.1),))
    sc = fdm.io.scene_from_dict({"domain": {"n": 10}, "random": {"n_particles": 8, "radius": 0.05, "seed": 2}})
    assert (np.abs(sc.centres) + 0.05 <= 0.4 + 1e-15).all()


@pytest.mark.parametrize("key", sorted(fdm.production.run.RUN_SPEC))
def test_every_run_key_is_checked_and_named(tmp_path, capsys, key):
    """Each [run] key of a case file is type-checked when the case is read: a value of the wrong
    kind is refused in one line that names `[run] <key>` (no key goes unchecked)."""
    from fdm.production.run import RUN_SPEC

    bad = "5" if RUN_SPEC[key] == "str" else '"x"'
    fails(capsys, ["run", write(tmp_path, case_with(**{key: bad}), "case.toml")], f"[run] {key}")


# ------------------------------------------------------------------ output path
def test_output_path_checked_before_solving(tmp_path, capsys):
    scene = write(tmp_path, BOX + DISK)
    with mock.patch("fdm.solve", side_effect=AssertionError("solved before the check")):
        fails(capsys, ["solve", scene, "-o", str(tmp_path / "nope" / "r.json")], "-o", "does not exist")
        fails(capsys, ["solve", scene, "-o", str(tmp_path)], "is a directory")
    with mock.patch("os.access", return_value=False):
        fails(capsys, ["solve", scene, "-o", str(tmp_path / "r.json")], "is not writable")


def test_os_error_on_a_user_path_is_one_line(tmp_path, capsys):
    """A write that fails after the checks (simulated: full disk) ends in one line, exit 4; an
    OSError that names no path is a bug and is not hidden."""
    out = str(tmp_path / "r.json")
    with mock.patch("fdm.io.write_result", side_effect=OSError(28, "No space left on device", out)):
        fails(capsys, ["solve", write(tmp_path, BOX + DISK), "-o", out], f"cannot use '{out}'", "No space left",
              code=4)
    with mock.patch("fdm.cli.cmd_backends", side_effect=OSError("no filename: a bug, not the user's path")):
        with pytest.raises(OSError):
            main(["backends"])


# ------------------------------------------------------------------ scheduler
def _sweep(tmp_path, **points):
    return write(tmp_path, f'[sweep]\nname = "t"\nbase = "{ROOT}/cases/suspension_smoke.toml"\noutput = "{tmp_path}/runs"\n'
                 f'n_steps = 1\n[[points]]\n' + "".join(f"{k} = {v}\n" for k, v in points.items()), "sw.toml")


def test_scheduler_not_an_address(tmp_path, capsys):
    fails(capsys, ["sweep", _sweep(tmp_path, n_particles=4), "--scheduler", "notaurl"],
          "--scheduler 'notaurl' is not a dask scheduler address")


def test_unreachable_scheduler_fails_fast(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("fdm.production.sweep.CONNECT_TIMEOUT", 1)
    t0 = time.perf_counter()
    fails(capsys, ["sweep", _sweep(tmp_path, n_particles=4), "--scheduler", "tcp://127.0.0.1:1"],
          "cannot reach the dask scheduler 'tcp://127.0.0.1:1' within 1 s")
    assert time.perf_counter() - t0 < 10


@pytest.mark.parametrize("points, expect", [
    ({"n_particles": 2.5}, "[[points]] #0 n_particles must be a positive integer, got 2.5"),
    ({"dt": 50.0}, "run dt50.0: [run] dt = 50.0 is too large"),
    ({"colour": 1}, "unknown key(s) ['colour'] in [[points]] #0"),
])
def test_sweep_values_refused_before_any_run(tmp_path, capsys, points, expect):
    fails(capsys, ["sweep", _sweep(tmp_path, **points), "-q"], expect)
    assert not os.path.exists(tmp_path / "runs")


def test_special_files_are_refused_without_blocking(tmp_path, capsys):
    """A FIFO given as a scene, case or sweep file would block `open` until a writer comes, a
    device would never end: refused from its stat, before any read."""
    fifo = str(tmp_path / "pipe.toml")
    os.mkfifo(fifo)
    t0 = time.perf_counter()
    fails(capsys, ["solve", fifo], "is a FIFO (named pipe), not a regular file", "scene file")
    fails(capsys, ["run", fifo], "is a FIFO (named pipe), not a regular file", "case file")
    fails(capsys, ["sweep", "/dev/zero"], "is a character device, not a regular file", "sweep file")
    assert time.perf_counter() - t0 < 20          # nothing waited on the pipe
    run = tmp_path / "run"
    run.mkdir()
    os.mkfifo(run / "checkpoint.npz")
    from fdm.production.checkpoint import load_info

    with pytest.raises(SceneError, match="FIFO"):
        load_info(str(run / "checkpoint.npz"))


@pytest.mark.parametrize("table, message", [
    ('[fluid]\neta = 1e300\n', "[fluid] eta = 1e+300 is out of range"),
    ('[fluid]\neta = 1e-300\n', "[fluid] eta = 1e-300 is out of range"),
    ('[flow]\neps = -1e200\n', "[flow] eps = -1e+200 is out of range"),
])
def test_values_whose_products_overflow_are_refused_with_the_key(tmp_path, capsys, table, message):
    """An eta of 1e300 would give inf stresses without an error: each input number must stay
    within 1e-100 .. 1e100 in magnitude, the key named."""
    fails(capsys, ["solve", write(tmp_path, BOX + DISK + table)], message)
    with pytest.raises(SceneError, match="viscosity eta = 1e\\+300 is out of range"):
        Scene(domain=Box(nx=10, ny=10), eta=1e300)
    with pytest.raises(SceneError, match="particle velocity = 1e\\+200 is out of range"):
        Particle(centre=(0.0, 0.0), radius=0.1, velocity=(1e200, 0.0))
