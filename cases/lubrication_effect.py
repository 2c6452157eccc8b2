"""Effect of the cut-off lubrication correction on the production run: the first N steps of
`suspension_150` (paper's method) and `suspension_150_lub` (same case, same seeds, with
`[lubrication] enabled = true`) side by side: overlaps, smallest gap, eta_r, cost per step.
``load()`` reads the two series.csv (produce the second with `fdm run
cases/suspension_150_lub.toml --steps N`); the page, reports/lubrication_effect.md, is
`reporting.pages.lubrication_effect`.

Run:  fdm report lubrication_effect
"""
import os

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

from fdm.production.run import read_series  # noqa: E402
from fdm.production.statistics import block_se  # noqa: E402

CMD = "fdm report lubrication_effect"
RUNS = (("suspension_150", "paper's method"), ("suspension_150_lub", "with the lubrication correction"))
#: what the page quotes (`reporting.registry`)
QUOTED = {"command": CMD, "runs": RUNS}


def summary(s, n, skip):
    """The numbers of one run's first ``n`` steps (means from step ``skip`` on, with their blocking SE)."""
    sel, late = slice(0, n), slice(skip, n)
    ms = lambda x: (float(np.mean(x)), float(block_se(x, min_blocks=8)[0]))
    return {"overlap_steps": int(np.sum(s["n_overlap"][sel] > 0)), "overlap_mean": float(np.mean(s["n_overlap"][sel])),
            "overlap_max": int(np.max(s["n_overlap"][sel])), "min_gap": float(np.min(s["min_gap"][sel])),
            "median_gap": float(np.median(s["min_gap"][sel])), "eta_r": ms(s["eta_r"][late]),
            "sxx": ms(s["sxx"][late]), "phi": ms(s["phi"][late]), "t_step": float(np.median(s["t_step"][sel]))}


def load():
    """{"n": steps both runs have, "skip": start of the means, "runs": [`summary` per run of RUNS]}
    from the two series.csv."""
    series = [read_series(os.path.join(ROOT, "runs", name, "series.csv")) for name, _ in RUNS]
    n = int(min(len(s["step"]) for s in series))
    skip = min(50, n // 4)
    return {"n": n, "skip": skip, "runs": [summary(s, n, skip) for s in series]}
