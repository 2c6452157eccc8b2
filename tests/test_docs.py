"""The documentation site: it builds with warnings as errors, its examples run, and the tutorial's
commands run as written from a fresh directory (shortened where a lesson runs a suspension)."""
from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOCS = os.path.join(ROOT, "docs")
TUTORIAL = os.path.join(DOCS, "tutorial")

#: the tutorial commands that run a suspension or a full solve, and the shorter form the test runs
SHORTER = {
    ".venv/bin/fdm demo": ".venv/bin/fdm demo --grid 40 --no-reference",
    ".venv/bin/fdm run cases/suspension_smoke.toml": ".venv/bin/fdm run cases/suspension_smoke.toml --steps 3",
    ".venv/bin/fdm run cases/suspension_smoke.toml --resume --steps 12":
        ".venv/bin/fdm run cases/suspension_smoke.toml --resume --steps 5",
    ".venv/bin/fdm sweep cases/sweep_smoke.toml --workers 1": ".venv/bin/fdm sweep cases/sweep_smoke.toml --workers 1 --steps 2",
}
#: tutorial commands the test does not run, and why
NOT_RUN = {
    ".venv/bin/fdm report periodic_array": "rewrites the checkout's reports/ (the registry tests cover it)",
}


#: tutorial commands that only print (every other one ends by saying what it wrote, and where)
PRINTS_ONLY = {".venv/bin/fdm solve cases/paper_single.toml", ".venv/bin/fdm sweep cases/sweep_smoke.toml --status",
               ".venv/bin/fdm report --list", ".venv/bin/fdm report --list periodic_array"}


def tutorial_commands():
    """Every ``$ `` line of the ```console blocks of the tutorial, in lesson order."""
    order = ["first_solve", "first_run", "first_sweep", "reading_a_report"]
    cmds = []
    for name in order:
        with open(os.path.join(TUTORIAL, f"{name}.md")) as f:
            text = f.read()
        for block in re.findall(r"```console\n(.*?)```", text, re.S):
            cmds += [ln[2:].strip() for ln in block.splitlines() if ln.startswith("$ ")]
    return cmds


def shortened(cmd):
    """The argv the test runs for a tutorial command (None: not run, `NOT_RUN`)."""
    return None if cmd in NOT_RUN else shlex.split(SHORTER.get(cmd, cmd))


def test_tutorial_lists_the_lessons_commands():
    cmds = tutorial_commands()
    assert ".venv/bin/fdm demo" in cmds and ".venv/bin/fdm sweep cases/sweep_smoke.toml --status" in cmds
    for cmd in list(SHORTER) + list(NOT_RUN) + list(PRINTS_ONLY):
        assert cmd in cmds, f"the test shortens or skips {cmd!r}, which the tutorial no longer has"


def test_tutorial_commands_run_from_a_fresh_directory(tmp_path):
    """Run from an empty directory holding only the checkout's case files and `.venv/`: every
    command succeeds and writes into ./out only (the fresh directory holds nothing else after).
    Shortened: the Section 5 scene file on 40x40 instead of 100x100."""
    (tmp_path / "cases").mkdir()
    for f in os.listdir(os.path.join(ROOT, "cases")):
        if f.endswith(".toml"):
            shutil.copy(os.path.join(ROOT, "cases", f), tmp_path / "cases" / f)
    scene = tmp_path / "cases" / "paper_single.toml"
    text = scene.read_text()
    assert "\nn = 100\n" in text
    scene.write_text(text.replace("\nn = 100\n", "\nn = 40\n").replace("nc = 28", "nc = 14"))
    os.symlink(os.path.dirname(os.path.dirname(sys.executable)), tmp_path / ".venv")
    for cmd in tutorial_commands():
        if cmd.startswith("python3 -m venv"):
            continue  # the README's install, which CI runs itself
        argv = shortened(cmd)
        if argv is None:
            continue
        r = subprocess.run(argv, cwd=tmp_path, capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, f"{cmd}: exit {r.returncode}\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}"
        if cmd not in PRINTS_ONLY:
            assert "wrote" in (r.stdout + r.stderr), f"{cmd} does not say what it wrote:\n{r.stdout[-1000:]}"
    assert sorted(os.listdir(tmp_path)) == [".venv", "cases", "out"]
    out = tmp_path / "out"
    assert (out / "paper_single.png").is_file() and (out / "paper_single_result.json").is_file()
    series = (out / "suspension_smoke" / "series.csv").read_text().splitlines()
    assert series[0].startswith("step,") and series[-1].split(",")[0] == "4"   # steps 0-4: resumed to 5
    assert (out / "sweep_smoke" / "results.csv").is_file() and (out / "sweep_smoke" / "sweep_smoke.md").is_file()


def test_docs_examples_run_and_pages_read_without_warnings(tmp_path):
    """``sphinx-build -W -b doctest``: every example of the pages and of the API docstrings runs
    and gives what the page says, and a broken reference or a bad docstring fails the reading.
    (CI builds the html site with -W as well: `.ci/run`.)"""
    r = subprocess.run([sys.executable, "-m", "sphinx", "-W", "-E", "-q", "-b", "doctest", DOCS, str(tmp_path)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, (r.stdout + r.stderr)[-4000:]
