"""Report of a viscosity sweep (Fig. 23): eta_r against the mean area fraction in A, with the
2D Einstein line 1 + 2 phi and the blocking standard errors of `fdm.statistics`."""
from __future__ import annotations

import os

import numpy as np


def write_report(sweep, results, command=None):
    """Write ``sweep.report`` (Markdown) and a PNG beside it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    report = sweep.report
    os.makedirs(os.path.dirname(os.path.abspath(report)), exist_ok=True)
    png = os.path.splitext(report)[0] + ".png"
    base = sweep.runs[0][1]
    dom = base.get("domain", {})
    lA = dom.get("lxA", 1.0)
    phi = np.array([r["phi"] for r in results])
    eta = np.array([r["eta_r"] for r in results])
    pse = np.array([r["phi_se"] for r in results])
    ese = np.array([r["eta_r_se"] for r in results])
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    ax.errorbar(phi, eta, xerr=pse, yerr=ese, fmt="o", capsize=3, label="fdm runs (mean +- SE)")
    x = np.linspace(0, max(0.05, np.nanmax(phi) * 1.15 if phi.size else 0.3), 50)
    ax.plot(x, 1 + 2 * x, "k--", label="Einstein 2D: 1 + 2 phi")
    ax.set(xlabel="phi (area fraction in A)", ylabel="eta_r", title=f"{sweep.name}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)
    target = getattr(sweep, "target_steps", sweep.n_steps)
    partial = [r for r in results if r["steps"] < target]
    cmd = command or f".venv/bin/fdm sweep <sweep.toml> (sweep {sweep.name})"
    lines = [f"# Viscosity curve: {sweep.name}\n", f"Command: `{cmd}`\n",
             ("**PARTIAL**: " + ", ".join(f"{r['run']} ({r['steps']}/{target} steps)" for r in partial) + "\n")
             if partial else f"All {len(results)} runs finished ({target} steps each).\n",
             "Means after the MSER-detected transient (`discarded` steps); standard errors by blocking "
             "(correlation-aware). Einstein 2D: eta_r = 1 + 2 phi.\n",
             "| run | particles | R | A side / R | steps | discarded | phi | eta_r | 1 + 2 phi | (eta_r - 1) / (2 phi) | eps_eff | s/step |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        lines.append(f"| {r['run']} | {r['n_particles']} | {r['radius']:g} | {lA / r['radius']:.0f} | {r['steps']} | "
                     f"{r['discarded']} | {r['phi']:.4f} +- {r['phi_se']:.4f} | {r['eta_r']:.4f} +- {r['eta_r_se']:.4f} | "
                     f"{1 + 2 * r['phi']:.4f} | {(r['eta_r'] - 1) / (2 * r['phi']):.3f} | {r['eps_eff']:.4f} +- {r['eps_eff_se']:.4f} | {r['s_per_step']:.2f} |")
    lines += ["", "(eta_r - 1) / (2 phi) -> 1 is the Einstein limit; above it at finite phi come the pair "
              "interactions (O(phi^2)) and the fdm discretisation error of the particle contribution "
              "(about +2% for R = 0.03 on h = 0.01 with N_c = 19, reports/nc_convergence.md).",
              "", f"![eta_r vs phi]({os.path.basename(png)})", "",
              "Box walls raise a single particle's stresslet (about 3% for R = 0.05 in L = 1); here the "
              "sample region A is surrounded by the B and C bands, so the walls are "
              f"{dom.get('lxB', 0.25) + dom.get('lxC', 0.25):g} away from A."]
    with open(report, "w") as f:
        f.write("\n".join(lines) + "\n")
    return report
