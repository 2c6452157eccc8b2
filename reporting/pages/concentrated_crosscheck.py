"""The page of the concentrated dynamic cross-check (the study: `cases.concentrated_crosscheck`):
reports/concentrated_crosscheck.md, .png and .npz (all trajectories); the settings, command and
caption it quotes come with the study's data (``data["quoted"]``).
"""
from __future__ import annotations

import os

import numpy as np

from fdm.outputs import write_whole


def render(data, out_dir, made=None):
    """<out_dir>/concentrated_crosscheck.md, .png and .npz from the trajectories; returns the paths."""
    md = report(data["trajectories"], data["n_steps"], data["quoted"],
                os.path.join(out_dir, "concentrated_crosscheck.md"))
    base = os.path.splitext(md)[0]
    return [md, base + ".png", base + ".npz"]


def headline(data):
    """Each fdm setting's mean eta_r against the remeshed reference's, over the steps all have."""
    out = data["trajectories"]
    k = min(len(v["eta"]) for v in out.values())
    ref = out["ref"]["eta"][:k].mean()
    return f"eta_r over {k} steps against the reference remeshed every step: " + ", ".join(
        f"{label} {100 * (out[key]['eta'][:k].mean() / ref - 1):+.2f}%"
        for key, (label, _) in data["quoted"]["settings"].items())


def report(out, n_steps, q, path):
    """The page at ``path`` and its .png and .npz beside it (``q``: the study's quoted constants)."""
    eps, dt, R, grid, settings = q["eps"], q["dt"], q["radius"], q["grid"], q["settings"]
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    base = os.path.splitext(path)[0]
    np.savez_compressed(base + ".npz", **{f"{k}_{f}": v[f] for k, v in out.items() for f in v})
    ref = out["ref"]
    k = min(len(v["eta"]) for v in out.values())
    strain = eps * dt * np.arange(k + 1)
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
    rows = []
    for key, (label, st) in settings.items():
        d = np.linalg.norm(out[key]["pos"][:k + 1] - ref["pos"][:k + 1], axis=2)   # (k+1, N)
        ax[0].plot(strain, d.max(axis=1) / R, st, label=f"{label}: max")
        ax[0].plot(strain, np.median(d, axis=1) / R, st, lw=0.8, label=f"{label}: median")
        rows.append((label, d))
    ax[0].set(xlabel="strain", ylabel="|x_fdm - x_ref| / R", title="trajectory divergence", yscale="log")
    ax[0].legend(fontsize=7)
    for key, label in [("ref", "reference")] + [(k, v[0]) for k, v in settings.items()]:
        ax[1].plot(strain[:-1], out[key]["eta"][:k], label=label)
        ax[2].plot(strain[:-1], out[key]["min_gap"][:k] / (1.0 / grid), label=label)
    ax[1].set(xlabel="strain", ylabel="eta_r of the box", title="eta_r")
    ax[2].axhline(0, color="k", lw=0.5)
    ax[2].set(xlabel="strain", ylabel="min gap / h", title="closest pair (negative: overlap)")
    for a in ax[1:]:
        a.legend(fontsize=7)
    fig.tight_layout()
    write_whole(base + ".png", lambda f: fig.savefig(f, format="png", dpi=110), binary=True)
    plt.close(fig)
    L = ["# Concentrated dynamic cross-check\n", f"Command: `{q['command']} --steps {n_steps}`\n",
         q["caption"].replace("\n", " ") + "\n",
         f"Steps compared: {k} (strain {eps * dt * k:.2f}).\n",
         "| solver | steps with an overlap | overlapping pairs per step (max) | deepest overlap / R | min gap / h "
         "| eta_r mean +- std | eta_r vs reference | s / step |", "|---|---|---|---|---|---|---|---|"]
    for key, label in [("ref", "reference (remeshed)")] + [(k, v[0]) for k, v in settings.items()]:
        v = out[key]
        e = v["eta"][:k]
        L.append(f"| {label} | {int((v['n_overlap'][:k] > 0).sum())} | {v['n_overlap'][:k].mean():.2f} "
                 f"({v['n_overlap'][:k].max()}) | {min(0.0, v['min_gap'][:k].min()) / R:.3f} | "
                 f"{v['min_gap'][:k].min() * grid:.3f} | {e.mean():.4f} +- {e.std():.4f} | "
                 f"{100 * (e.mean() / ref['eta'][:k].mean() - 1):+.2f}% | {v['sec'].mean():.2f} |")
    mid = k // 2
    L += ["", f"| fdm setting | trajectory difference / R at the end: max / median | at strain {eps * dt * mid:.2f}: "
          "max / median |", "|---|---|---|"]
    for label, d in rows:
        L.append(f"| {label} | {d[-1].max() / R:.3f} / {np.median(d[-1]) / R:.3f} | "
                 f"{d[mid].max() / R:.3f} / {np.median(d[mid]) / R:.3f} |")
    L += ["", f"![divergence, eta_r, closest pair]({os.path.basename(base)}.png)"]
    write_whole(path, "\n".join(L) + "\n")
    return path
