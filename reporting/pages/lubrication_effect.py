"""The page of the cut-off lubrication correction's effect on the production run (the study:
`cases.lubrication_effect`, which reads the two series.csv): reports/lubrication_effect.md."""
import os

from fdm.outputs import write_whole


def _rows(d, n, skip):
    ms = lambda v: f"{v[0]:.4f} +- {v[1]:.4f}"
    return {"steps": n, "with overlap": f"{d['overlap_steps']} of {n}",
            "overlapping pairs per step (mean)": f"{d['overlap_mean']:.2f}",
            "overlapping pairs per step (max)": f"{d['overlap_max']}",
            "smallest gap": f"{d['min_gap']:.4f}", "median smallest gap per step": f"{d['median_gap']:.4f}",
            f"eta_r mean over steps {skip}-{n - 1} (+- blocking SE)": ms(d["eta_r"]),
            f"sigma_xx mean over steps {skip}-{n - 1}": ms(d["sxx"]),
            f"phi in A mean over steps {skip}-{n - 1}": ms(d["phi"]),
            "median s/step (runs under different machine load)": f"{d['t_step']:.2f}"}


def headline(data):
    """The overlap counts and the smallest gap of the two runs."""
    n, (a, b), runs = data["n"], data["runs"], data["quoted"]["runs"]
    return (f"first {n} steps: steps with an overlap {a['overlap_steps']} ({runs[0][1]}) against {b['overlap_steps']} "
            f"({runs[1][1]}); smallest gap {a['min_gap']:.4f} against {b['min_gap']:.4f}")


def render(data, out_dir, made):
    """<out_dir>/lubrication_effect.md from `load`'s data; returns the path."""
    n, skip, q = data["n"], data["skip"], data["quoted"]
    runs = q["runs"]
    cols = [_rows(d, n, skip) for d in data["runs"]]
    lines = [f"# Lubrication correction on the production run (first {n} steps)", "", "Produced by:", "",
             "```", q["command"], "```", "",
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
             f"| quantity | {runs[0][0]} ({runs[0][1]}) | {runs[1][0]} ({runs[1][1]}) |", "|---|---|---|"]
    for k in cols[0]:
        lines.append(f"| {k} | {cols[0][k]} | {cols[1][k]} |")
    out = os.path.join(out_dir, "lubrication_effect.md")
    write_whole(out, "\n".join(lines) + "\n")
    return [out]
