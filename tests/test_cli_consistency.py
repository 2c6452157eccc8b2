"""The CLI behaves the same in every subcommand: help for every flag, global options after the
subcommand, unknown names refused in one line, progress numbered like the series, a finished
run's resume that does nothing, `fdm demo --grid` with its own N_c, one meaning per output
field name, and every command that writes files naming them at its end. Each test goes
through `fdm.cli.main` (or the `fdm` process) as a user does, on scenes of a few seconds."""
import argparse
import json
import os
import re
import subprocess
import sys

from fdm.cli import main
from fdm.production.run import read_series

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BOX = '[domain]\nkind = "box"\nn = 10\n[[particles]]\ncentre = [0.0, 0.0]\nradius = 0.1\n'
TINY_RUN = """[domain]
kind = "three_layer"
nxA = 20
nyA = 20
nxB = 5
nyB = 5
nxC = 2
nyC = 2
[random]
n_particles = 4
radius = 0.08
seed = 3
[run]
name = "tiny"
dt = 0.05
n_steps = 2
checkpoint_every = 2
seed = 1
output = "{out}"
plots = false
report = ""
snapshots = ""
"""


def _scene(tmp_path, text=BOX, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def _cli(capsys, *argv):
    """(exit status, stdout, stderr) of `fdm ARGV` in-process."""
    capsys.readouterr()
    rc = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert "Traceback" not in err, err
    return rc, out, err


def _refused(capsys, *argv, expect):
    rc, out, err = _cli(capsys, *argv)
    lines = err.strip().splitlines()
    assert rc == 2 and len(lines) == 1 and expect in lines[0], (rc, err)
    return lines[0]


def _subcommands():
    from fdm.cli import parser

    ap = parser()
    sub = next(a for a in ap._actions if isinstance(a, argparse._SubParsersAction))
    return ap, sub


# ------------------------------------------------------------------ help and options
def test_every_flag_of_every_subcommand_has_a_help_text(capsys):
    ap, sub = _subcommands()
    assert {"solve", "demo", "matrix", "backends", "run", "sweep", "case", "report"} <= set(sub.choices)
    bare = [f"{name} {a.dest}" for name, p in [("fdm", ap), *sub.choices.items()] for a in p._actions
            if not isinstance(a, (argparse._HelpAction, argparse._SubParsersAction))
            and (not a.help or a.help == argparse.SUPPRESS)]
    assert bare == [], f"no help text: {bare}"
    assert all(c.help for c in sub._choices_actions), "a subcommand without a help line"
    rc, out, _ = _cli(capsys, "demo", "--help")
    assert rc == 0 and "default rule 2 ceil(pi R / h)" in out and "elements per side" in out


def test_global_options_are_accepted_after_the_subcommand(tmp_path):
    scene = _scene(tmp_path)

    def fdm(*argv):
        r = subprocess.run([sys.executable, "-m", "fdm", *argv], capture_output=True, text=True, cwd=ROOT,
                           env={**os.environ, "OMP_NUM_THREADS": "1"}, timeout=120)
        assert r.returncode == 0, r.stderr[-2000:]
        return r.stderr

    assert "INFO fdm.solver: solved" in fdm("solve", scene, "-v")
    assert "INFO fdm.solver: solved" in fdm("-v", "solve", scene)
    assert "INFO" not in fdm("solve", scene)


def test_unknown_names_are_refused_by_every_listing_command(tmp_path, capsys):
    _refused(capsys, "report", "--list", "nosuch", expect="no report 'nosuch'")
    _refused(capsys, "report", "nosuch", expect="no report 'nosuch'")
    _refused(capsys, "case", "nosuch", expect="invalid choice: 'nosuch'")
    _refused(capsys, "run", _scene(tmp_path), "--ordering", "nosuch", expect="invalid choice: 'nosuch'")
    _refused(capsys, "nosuch", expect="invalid choice: 'nosuch'")
    _refused(capsys, "solve", _scene(tmp_path), "--nosuch", expect="unrecognized arguments: --nosuch")
    # a known name lists that report only
    rc, out, _ = _cli(capsys, "report", "--list", "nc_convergence")
    heads = [line.split()[0] for line in out.splitlines() if line and not line.startswith(" ")]
    assert rc == 0 and heads == ["nc_convergence"], out[:500]


# ------------------------------------------------------------------ runs and sweeps
def test_progress_counts_like_the_series_and_a_finished_resume_does_nothing(tmp_path, capsys):
    out = tmp_path / "run"
    case = _scene(tmp_path, TINY_RUN.format(out=out), "case.toml")
    rc, stdout, err = _cli(capsys, "run", case)
    assert rc == 0, err
    steps = [int(m) for m in re.findall(r"^tiny: step (\d+) \(\d+ of 2\)", err, re.M)]
    assert steps == list(read_series(str(out / "series.csv"))["step"]) == [0, 1]
    last = stdout.strip().splitlines()[-1]
    assert "ran steps 0-1" in last and f"wrote {out}{os.sep}: series.csv, checkpoint.npz" in last, last
    before = {f: ((out / f).read_bytes(), (out / f).stat().st_mtime_ns) for f in os.listdir(out)}
    rc, stdout, err = _cli(capsys, "run", case, "--resume")
    assert rc == 0, err
    assert "nothing to do" in stdout and "steps 0-1" in stdout and "nothing written" in stdout, stdout
    assert "step" not in err                                   # no progress line: nothing ran
    assert {f: ((out / f).read_bytes(), (out / f).stat().st_mtime_ns) for f in os.listdir(out)} == before


def _sweep_file(tmp_path, report=True):
    text = (f'[sweep]\nname = "t"\nbase = "{ROOT}/cases/suspension_smoke.toml"\noutput = "{tmp_path}/runs"\n'
            f'n_steps = 1\nworkers = 1\n' + (f'report = "{tmp_path}/rep/t.md"\n' if report else "")
            + "[[points]]\nn_particles = 4\n[[points]]\nn_particles = 5\n")
    return _scene(tmp_path, text, "sw.toml")


def test_status_of_a_sweep_not_started_says_so_instead_of_nan(tmp_path, capsys):
    rc, out, err = _cli(capsys, "sweep", _sweep_file(tmp_path), "--status")
    assert rc == 0, err
    assert "nan" not in out.lower(), out
    rows = [line for line in out.splitlines() if line.startswith("n_particles")]
    assert len(rows) == 2 and all(r.split()[-3:] == ["-", "not", "started"] for r in rows), rows
    assert "no time estimate" in out.splitlines()[-1] and "0.0" not in out.splitlines()[-1], out
    assert not os.path.exists(tmp_path / "runs")


def test_a_sweep_ends_by_naming_its_results_and_report(tmp_path, capsys):
    sw = _sweep_file(tmp_path)
    rc, out, err = _cli(capsys, "sweep", sw, "-q", "--only", "n_particles4")
    assert rc == 0, err
    last = out.strip().splitlines()[-1]
    results, report = tmp_path / "runs" / "results.csv", tmp_path / "rep" / "t.md"
    assert f"wrote the results {results} and the report {report} with t.png" in last, last
    assert results.is_file() and report.is_file() and (tmp_path / "rep" / "t.png").is_file()
    assert (tmp_path / "runs" / "n_particles4" / "series.csv").is_file()


# ------------------------------------------------------------------ demo, matrix, solve
def test_demo_grid_takes_the_default_nc_rule_unless_nc_is_given(tmp_path, capsys):
    from fdm.cli import demo_scene
    from fdm.scene import default_nc

    assert demo_scene(100)[0].nc_of(0) == 28                     # the paper's test as the README shows it
    for argv, nc in ((["--grid", "30"], default_nc(0.05, 1 / 30)), (["--grid", "30", "--nc", "12"], 12)):
        rc, out, err = _cli(capsys, "demo", *argv, "--no-reference", "--out", tmp_path / "d")
        assert rc == 0, err
        assert f"30x30 Q2-Q1, N_c = {nc} (" in out.splitlines()[0], out.splitlines()[0]
        with open(tmp_path / "d" / "paper_single.json") as f:
            assert json.load(f)["info"]["nc"] == [nc]
        last = out.strip().splitlines()[-1]
        assert last == f"wrote {tmp_path / 'd' / 'paper_single.png'} and {tmp_path / 'd' / 'paper_single.json'}"
    assert default_nc(0.05, 1 / 30) == 10


def test_matrix_names_the_files_it_writes_and_its_real_argument(tmp_path, capsys):
    scene = _scene(tmp_path)
    out = tmp_path / "out"
    rc, stdout, err = _cli(capsys, "matrix", scene, out)
    assert rc == 0, err
    last = stdout.strip().splitlines()[-1]
    assert last.startswith(f"wrote {out} (the matrix") and f"and {out}.rhs.mtx (the right-hand side)" in last, last
    assert out.is_file() and (tmp_path / "out.rhs.mtx").is_file() and not (tmp_path / "out.mtx").exists()
    msg = _refused(capsys, "matrix", scene, tmp_path / "nodir" / "x.mtx", expect="does not exist")
    assert "invalid input: OUT (the matrix file) '" in msg and "-o '" not in msg, msg
    rc, usage, _ = _cli(capsys, "matrix", "--help")
    assert rc == 0 and "SCENE OUT" in usage and " -o" not in usage, usage


def test_solve_names_its_output_file_and_keeps_json_clean(tmp_path, capsys):
    scene, res = _scene(tmp_path), tmp_path / "r.json"
    rc, out, err = _cli(capsys, "solve", scene, "-o", res)
    assert rc == 0 and out.strip().splitlines()[-1] == f"wrote {res} (the result as JSON)" and res.is_file()
    rc, out, err = _cli(capsys, "solve", scene, "-o", res, "--json")
    assert rc == 0 and json.loads(out)["backend"] and f"wrote {res}" in err


def test_a_field_name_means_one_count_in_every_output(tmp_path, capsys):
    """`fdm solve --json` (info) and `fdm matrix` (the layout in the header) share a name only
    where they count the same thing."""
    scene = _scene(tmp_path)
    rc, out, err = _cli(capsys, "solve", scene, "--json")
    assert rc == 0, err
    info = {k: v for k, v in json.loads(out)["info"].items() if isinstance(v, int)}
    rc, _, err = _cli(capsys, "matrix", scene, tmp_path / "a.mtx")
    assert rc == 0, err
    header = "".join(line for line in open(tmp_path / "a.mtx") if line.startswith("%"))
    layout = {k: int(v) for k, v in re.findall(r"(\w+)=(\d+)", header)}
    shared = set(info) & set(layout)
    assert {"n_lambda", "n_rigid", "n_unknowns"} <= shared, (info, layout)
    assert {k: info[k] for k in shared} == {k: layout[k] for k in shared}
    assert layout["n_velocity_free"] < info["n_velocity"] and layout["n_pressure_free"] < info["n_pressure"]
