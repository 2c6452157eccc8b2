"""Closest-neighbour distances of Fig. 21 under four definitions, from the particle
positions a run folder stores at every checkpoint (`positions.npz`), so the paper's 0.111 /
0.106 (horizontal / vertical) can be bracketed.

suspension_150 finished before positions were stored: `continue_150` (``python -m
cases.neighbour_distances --continue-150 N``) continues it for N steps from its final
checkpoint into runs/suspension_150_positions (checkpoint every 2 steps, the committed run is not
touched); the statistics of that stationary continuation stand for it. ``load()`` reads the
positions; the page is `reporting.pages.neighbour_distances`.

    .venv/bin/fdm report neighbour_distances
"""
import argparse
import os
import shutil

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

from fdm import paper  # noqa: E402
from fdm.production.checkpoint import load_positions  # noqa: E402
from fdm.production.region import DISTANCE_DEFINITIONS, half_A, neighbour_distances  # noqa: E402
from fdm.production.statistics import block_se  # noqa: E402

RUNS = {"suspension_150 (continuation)": ("cases/suspension_150.toml", "runs/suspension_150_positions"),
        "suspension_225": ("cases/suspension_225.toml", "runs/suspension_225")}
PAPER = (paper.D_H, paper.D_V)
#: what the page quotes (`reporting.registry`): the paper's horizontal / vertical distances
QUOTED = {"paper": PAPER}
MIN_STEP = 100     # skip the start-up (strain 2.5) where positions exist from the start


def continue_150(n_steps):
    from fdm.production.run import read_case, run_case

    out = os.path.join(ROOT, RUNS["suspension_150 (continuation)"][1])
    if not os.path.exists(os.path.join(out, "checkpoint.npz")):
        os.makedirs(out, exist_ok=True)
        for f in ("checkpoint.npz", "series.csv"):
            shutil.copy(os.path.join(ROOT, "runs", "suspension_150", f), out)
    case = read_case(os.path.join(ROOT, "cases", "suspension_150.toml"))
    case.run.update({"output": out, "snapshots": "", "snapshot_every": 0, "report": "", "plots": False,
                     "checkpoint_every": 2, "name": "suspension_150_positions"})
    from fdm.production import checkpoint

    state, _ = checkpoint.load(os.path.join(out, "checkpoint.npz"))
    run_case(case, resume=True, steps=max(state.step, 2000 + n_steps), progress=True)


def load():
    """{"runs": [{"name", "rows": [{"definition", "n", "steps": (first, last), "mean": (h, v),
    "se": (h, v)}] (empty: no positions.npz yet)} per run of RUNS]} from the run folders."""
    from fdm.production.run import read_case

    out = []
    for name, (case_file, folder) in RUNS.items():
        path, rows = os.path.join(ROOT, folder), []
        if os.path.exists(os.path.join(path, "positions.npz")):
            pos = load_positions(path)
            steps = np.asarray(pos["steps"])
            keep = steps >= (MIN_STEP if steps.min() < MIN_STEP else steps.min())
            half = half_A(read_case(os.path.join(ROOT, case_file)).scene.domain)
            for d in DISTANCE_DEFINITIONS:
                vals = np.array([neighbour_distances(c, half, definition=d)
                                 for c in np.asarray(pos["centres"], float)[keep]])
                rows.append({"definition": d, "n": int(keep.sum()), "steps": (int(steps[keep].min()), int(steps[keep].max())),
                             "mean": tuple(float(x) for x in vals.mean(axis=0)),
                             "se": tuple(float(block_se(vals[:, k], min_blocks=4)[0]) for k in range(2))})
        out.append({"name": name, "rows": rows})
    return {"runs": out}


def main(argv=None):
    """``python -m cases.neighbour_distances --continue-150 N``: continue suspension_150 for N
    steps into runs/suspension_150_positions (a run of hours; the report is then
    ``fdm report neighbour_distances``)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--continue-150", type=int, required=True, metavar="N",
                    help="continue suspension_150 for N steps into runs/suspension_150_positions")
    continue_150(ap.parse_args(argv).continue_150)


if __name__ == "__main__":
    from fdm.cli import script

    script(main)
