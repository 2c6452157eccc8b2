"""Effect of the cut-off lubrication correction on the production run: the first N steps of
`suspension_150` (paper's method) and `suspension_150_lub` (same case, same seeds, with
`[lubrication] enabled = true`) side by side: overlaps, smallest gap, eta_r, cost per step.
Writes reports/lubrication_effect.md.

Run:  fdm report lubrication_effect   (reads the two series.csv; produce the second with
      `fdm run cases/suspension_150_lub.toml --steps N`)
"""
import os

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

from fdm.production.run import read_series  # noqa: E402
from fdm.production.statistics import block_se  # noqa: E402
from fdm.outputs import write_whole

CMD = "fdm report lubrication_effect"
RUNS = (("suspension_150", "paper's method"), ("suspension_150_lub", "with the lubrication correction"))


def mean_se(x):
    return f"{np.mean(x):.4f} +- {block_se(x, min_blocks=8)[0]:.4f}"


def summary(s, n, skip):
    sel = slice(0, n)
    late = slice(skip, n)
    return {
        "steps": n,
        "with overlap": f"{int(np.sum(s['n_overlap'][sel] > 0))} of {n}",
        "overlapping pairs per step (mean)": f"{np.mean(s['n_overlap'][sel]):.2f}",
        "overlapping pairs per step (max)": f"{int(np.max(s['n_overlap'][sel]))}",
        "smallest gap": f"{np.min(s['min_gap'][sel]):.4f}",
        "median smallest gap per step": f"{np.median(s['min_gap'][sel]):.4f}",
        f"eta_r mean over steps {skip}-{n - 1} (+- blocking SE)": mean_se(s["eta_r"][late]),
        f"sigma_xx mean over steps {skip}-{n - 1}": mean_se(s["sxx"][late]),
        f"phi in A mean over steps {skip}-{n - 1}": mean_se(s["phi"][late]),
        "median s/step (runs under different machine load)": f"{np.median(s['t_step'][sel]):.2f}",
    }


def main(argv=None):
    series = [read_series(os.path.join(ROOT, "runs", name, "series.csv")) for name, _ in RUNS]
    n = int(min(len(s["step"]) for s in series))
    skip = min(50, n // 4)
    cols = [summary(s, n, skip) for s in series]
    lines = [f"# Lubrication correction on the production run (first {n} steps)", "", "Produced by:", "",
             "```", CMD, "```", "",
             "Both runs: Table 1 mesh, 150 free disks R = 0.03 (N_c = 19), eps = 0.5, dt = 0.05, same seeds; "
             "the second switches on `fdm.lubrication` (defaults) from its case file. Over this short a "
             "window eta_r is not converged (compare the two columns, not with the paper); the overlap "
             "counts are the point.", "",
             "**Caveat (2026-12-16):** the stresses of the second run were computed before Eq. (28) took the "
             "gap tractions of corrected pairs at their contact points (`fdm.lubrication.pair_tractions`). "
             "A corrected pair astride a side of A then added F_lub times its distance from the origin, "
             "a bias of either sign per step; on one 225-disk configuration it moved eta_r in A "
             "from +2.2% to +5.2% against the reference "
             "(`reports/production_accuracy.md`). Its sigma and eta_r rows are therefore not comparable until "
             "that run is redone; the overlap rows are unaffected.", "",
             f"| quantity | {RUNS[0][0]} ({RUNS[0][1]}) | {RUNS[1][0]} ({RUNS[1][1]}) |", "|---|---|---|"]
    for k in cols[0]:
        lines.append(f"| {k} | {cols[0][k]} | {cols[1][k]} |")
    out = os.path.join(ROOT, "reports", "lubrication_effect.md")
    write_whole(out, "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    from fdm.cli import script

    script(main)
