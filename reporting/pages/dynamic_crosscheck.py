"""The page of the dynamic cross-check, fdm against the boundary-fitted reference along a
trajectory (the study: `cases.dynamic_crosscheck`): reports/dynamic_crosscheck.md and .png."""
from __future__ import annotations

import os

import numpy as np

from fdm.outputs import write_whole


def _plot(pair, five, q, png):
    """The trajectories of both cases and the pair's gap (``q``: the study's quoted constants)."""
    eps, dt, R = q["eps"], q["dt"], q["radius"]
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
        a.set_title(f"{name}: trajectories (strain {eps * dt * (c['pf'].shape[0] - 1):.2f})")
        a.legend()
    strain = eps * dt * np.arange(pair["pf"].shape[0])
    ax[2].plot(strain, pair["sep_r"] - 2 * R, "k-", label="reference")
    ax[2].plot(strain, pair["sep_f"] - 2 * R, "o", ms=3, label="fdm")
    ax[2].set(xlabel="strain", ylabel="gap", title="pair: surface gap vs strain")
    ax[2].legend()
    fig.tight_layout()
    write_whole(png, lambda f: fig.savefig(f, format="png", dpi=110), binary=True)
    plt.close(fig)


def _lines(pair, five, costs, q, png, cmd):
    R = q["radius"]
    lines = ["# Dynamic cross-check: fdm against the boundary-fitted reference\n",
             f"Command: `{cmd}`\n",
             f"Free disks R = {R:g} in the unit box, eps = {q['eps']:g}, dt = {q['dt']:g}, Euler then AB2 for both solvers; "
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


def report(pair, five, costs, q, path, cmd):
    """Write the report at ``path`` and its PNG beside it from the data of `analyse` (``q``: the
    study's quoted constants); returns the path."""
    png = os.path.splitext(path)[0] + ".png"
    _plot(pair, five, q, png)
    write_whole(path, "\n".join(_lines(pair, five, costs, q, png, cmd)) + "\n")
    return path


def headline(data):
    """The largest trajectory difference to the reference, of the pair and of the five disks."""
    return ", ".join(f"{name}: max trajectory difference {d['max_diff']:.1e} ({d['rel_diff']:.2%} of the displacement)"
                     for name, d in (("pair", data["pair"]), ("five disks", data["five"])))


def render(data, out_dir, made):
    """<out_dir>/dynamic_crosscheck.md and .png (the wall time is not printed in them); returns the paths."""
    path = report(data["pair"], data["five"], data["costs"], data["quoted"], os.path.join(out_dir, "dynamic_crosscheck.md"),
                  cmd=made.command)
    return [path, os.path.splitext(path)[0] + ".png"]
