"""The page of the dynamic cross-check, fdm against the boundary-fitted reference along a
trajectory (the study: `cases.dynamic_crosscheck`): reports/dynamic_crosscheck.md and .png."""
from __future__ import annotations

import os

import numpy as np

from fdm.outputs import write_whole

#: the study's settings, quoted on the page
EPS, DT, R = 0.5, 0.05, 0.05
FROM_STUDY = {"EPS": "EPS", "DT": "DT", "R": "R"}


def _plot(pair, five, png):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 3, figsize=(14, 4.2))
    for name, c, a in (("pair", pair, ax[0]), ("five", five, ax[1])):
        for i in range(c["pf"].shape[1]):
            a.plot(*c["pr"][:, i].T, "k-", lw=1, label="reference" if i == 0 else None)
            a.plot(*c["pf"][:, i].T, "o", ms=2.5, label="fdm" if i == 0 else None)
            a.add_patch(plt.Circle(c["pr"][-1, i], R, fill=False, color="k", lw=0.5))
        a.set_aspect("equal")
        a.set_title(f"{name}: trajectories (strain {EPS * DT * (c['pf'].shape[0] - 1):.2f})")
        a.legend()
    strain = EPS * DT * np.arange(pair["pf"].shape[0])
    ax[2].plot(strain, pair["sep_r"] - 2 * R, "k-", label="reference")
    ax[2].plot(strain, pair["sep_f"] - 2 * R, "o", ms=3, label="fdm")
    ax[2].set(xlabel="strain", ylabel="gap", title="pair: surface gap vs strain")
    ax[2].legend()
    fig.tight_layout()
    write_whole(png, lambda f: fig.savefig(f, format="png", dpi=110), binary=True)
    plt.close(fig)


def _lines(pair, five, costs, png, cmd):
    lines = ["# Dynamic cross-check: fdm against the boundary-fitted reference\n",
             f"Command: `{cmd}`\n",
             "Free disks R = 0.05 in the unit box, eps = 0.5, dt = 0.05, Euler then AB2 for both solvers; "
             "fdm 100x100 default N_c, reference P2-P1 with h_surface = R/10 remeshed every step.\n",
             "| case | steps | max trajectory difference | largest displacement | relative | max velocity difference / max velocity | min gap fdm | min gap ref | fdm s/step | ref s/step |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for name, c in (("pair", pair), ("five", five)):
        gapf = c["sep_f"].min() - 2 * R
        gapr = c["sep_r"].min() - 2 * R
        lines.append(f"| {name} | {c['vf'].shape[0]} | {c['max_diff']:.2e} | {c['displacement']:.3f} | {c['rel_diff']:.2%} | "
                     f"{c['vel_rel']:.2%} | {gapf:.4f} | {gapr:.4f} | {c['sf'].mean():.2f} | {c['sr'].mean():.2f} |")
    lines += ["", "Per-step cost (one configuration, meshing included for the reference; fdm's fixed blocks "
              "assembled once before). 150 particles: Table 1 domain, R = 0.03, reference h_surface = R/10.", "",
              "| particles | fdm [s] | reference [s] | of which meshing [s] | fdm / reference |", "|---|---|---|---|---|"]
    for n, (tf, tr, tm) in costs.items():
        lines.append(f"| {n} | {tf:.2f} | {tr:.2f} | {tm:.2f} | {tf / tr:.2f} |")
    lines += ["", f"![trajectories]({os.path.basename(png)})", "",
              "Timings were taken on a shared 2-core machine; the ratio is the meaningful figure."]
    return lines


def report(pair, five, costs, path, cmd):
    """Write the report at ``path`` and its PNG beside it from the data of `analyse`; returns the path."""
    png = os.path.splitext(path)[0] + ".png"
    _plot(pair, five, png)
    write_whole(path, "\n".join(_lines(pair, five, costs, png, cmd)) + "\n")
    return path


def headline(data):
    """The largest trajectory difference to the reference, of the pair and of the five disks."""
    return ", ".join(f"{name}: max trajectory difference {d['max_diff']:.1e} ({d['rel_diff']:.2%} of the displacement)"
                     for name, d in (("pair", data["pair"]), ("five disks", data["five"])))


def render(data, out_dir, made):
    """<out_dir>/dynamic_crosscheck.md and .png (the wall time is not printed in them); returns the paths."""
    path = report(data["pair"], data["five"], data["costs"], os.path.join(out_dir, "dynamic_crosscheck.md"),
                  cmd=made.command)
    return [path, os.path.splitext(path)[0] + ".png"]
