"""The 150- and 225-disk production runs side by side, written into
reports/suspension.md between its `<!-- runs:begin -->` / `<!-- runs:end -->` markers: ``load()``
reads the two run folders (and the page); the section is written by
`reporting.pages.suspension_compare`. (It stays beside the sweep's analysis,
`reporting.viscosity_fits`, which it reads the systematic error through.)

    .venv/bin/fdm report suspension_compare
"""
import os

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

from fdm import paper  # noqa: E402
from fdm.production.run import read_series  # noqa: E402
from fdm.production.statistics import stat, summarize  # noqa: E402
from fdm.production.sweep import SUMMARY_KEYS  # noqa: E402

RUNS = (("150 disks, R = 0.03, N_c 19", "runs/suspension_150"), ("225 disks, R = 0.03, N_c 20", "runs/suspension_225"))
ROWS = (("phi in A (Eq. 27)", "phi", None), ("sigma_xx (Eq. 28)", "sxx", paper.SIGMA_XX), ("sigma_yy", "syy", paper.SIGMA_YY),
        ("sigma_xy", "sxy", paper.SIGMA_XY), ("sigma_xx - sigma_yy", "sdiff", None), ("eps_eff", "eps_eff", paper.EPS_EFF),
        ("eta_r (Eq. 29)", "eta_r", None), ("horizontal distance (two-sided)", "d_h", paper.D_H),
        ("vertical distance (two-sided)", "d_v", paper.D_V))
#: what the page quotes (`reporting.registry`): the rows of its table (label, series key, the paper's value)
QUOTED = {"rows": ROWS}


def _one_sided_component(folder):
    from fdm.production.checkpoint import load_positions
    from fdm.production.region import neighbour_distances

    pos = load_positions(os.path.join(ROOT, folder))
    half = (0.5, 0.5)   # region A of the Table 1 domain
    vals = [neighbour_distances(c, half, definition="one-sided component") for c in np.asarray(pos["centres"], float)]
    return tuple(np.mean(vals, axis=0))


def load():
    """{"cols": [(name, steps, discarded, mean overlaps, steps with one, smallest gap, median
    s/step)], "stats": [{key: (mean, SE)} per run], "systematic": `viscosity_fits.systematic` of
    reports/production_accuracy.json, "one_sided": (h, v), "page": reports/suspension.md as it is}."""
    from reporting.viscosity_fits import systematic

    cols, stats = [], []
    for name, folder in RUNS:
        s = read_series(os.path.join(ROOT, folder, "series.csv"))
        s["sdiff"] = s["sxx"] - s["syy"]
        # the averaging window of the viscosity-curve table (fdm.production.sweep.summarize_run), so
        # that both reports give the same means; sigma_xy, not in that table, uses the same window
        _, disc = summarize(s, list(SUMMARY_KEYS), min_blocks=8)
        st = {k: stat(s[k], discard=disc, min_blocks=8) for _, k, _ in ROWS}
        n = int(s["step"].size)
        cols.append((name, n, disc, float(np.mean(s["n_overlap"])), int((s["n_overlap"] > 0).sum()),
                     float(np.min(s["min_gap"])), float(np.median(s["t_step"]))))
        stats.append({k: (float(v.mean), float(v.se)) for k, v in st.items()})
    with open(os.path.join(ROOT, "reports", "suspension.md")) as f:
        page = f.read()
    return {"cols": cols, "stats": stats, "systematic": systematic(os.path.join(ROOT, "reports", "production_accuracy.json")),
            "one_sided": _one_sided_component("runs/suspension_150_positions"), "page": page}
