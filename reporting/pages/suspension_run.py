"""The page of a dynamics run (`fdm run`): its report (statistics with blocking SEs beside the
paper's values, the pressure gauge, the speed per stage) and its plots like Figs. 16-22, from the
data of `reporting.suspension_report` alone (the run's settings, series and state, and the nodal
fields of its last configuration where the run has them)."""
from __future__ import annotations

import os

import numpy as np

from fdm import paper
from fdm.outputs import write_whole
from fdm.production.statistics import summarize

from . import _common as C

PAPER = {"sxx": paper.SIGMA_XX, "syy": paper.SIGMA_YY, "sxy": f"~{paper.SIGMA_XY:g} (+-{paper.SIGMA_XY_FLUCTUATION:g})",
         "d_h": paper.D_H, "d_v": paper.D_V, "eps_eff": f"{paper.EPS_EFF:g} (phi {paper.PHI:g})"}
KEYS = ["phi", "sxx", "syy", "sxy", "eps_eff", "eta_r", "d_h", "d_v", "p_mean", "half_trace", "half_diff"]
LABEL = {"phi": "phi (Eq. 27)", "sxx": "sigma_xx (Eq. 28)", "syy": "sigma_yy", "sxy": "sigma_xy",
         "eps_eff": "eps_eff", "eta_r": "eta_r (Eq. 29)", "d_h": "horizontal distance", "d_v": "vertical distance",
         "p_mean": "<p> over A", "half_trace": "(sigma_xx + sigma_yy)/2", "half_diff": "(sigma_xx - sigma_yy)/2"}


def plot_series(cols, path, discard=0):
    """phi(t) (Fig. 19), stresses (Fig. 20), distances (Fig. 21), eta_r and eps_eff (Fig. 22)."""
    plt = C.pyplot()
    s = cols["strain"]
    fig, ax = plt.subplots(2, 2, figsize=(12, 7), sharex=True)
    ax[0, 0].plot(s, cols["phi"])
    ax[0, 0].set_ylabel("phi in A")
    for k in ("sxx", "syy", "sxy"):
        ax[0, 1].plot(s, cols[k], label=k)
    ax[0, 1].legend()
    ax[0, 1].set_ylabel("bulk stress in A")
    ax[1, 0].plot(s, cols["d_h"], label="horizontal")
    ax[1, 0].plot(s, cols["d_v"], label="vertical")
    ax[1, 0].legend()
    ax[1, 0].set_ylabel("closest-neighbour distance")
    ax[1, 1].plot(s, cols["eta_r"], label="eta_r")
    ax[1, 1].plot(s, cols["eps_eff"] / np.abs(cols["eps_eff"]).max() * np.nanmean(cols["eta_r"]), ":",
                  label="eps_eff (scaled)")
    ax[1, 1].legend()
    ax[1, 1].set_ylabel("relative viscosity")
    for a in ax.ravel():
        if discard:
            a.axvline(s[min(discard, len(s) - 1)], color="k", lw=0.8, ls="--")
    for a in ax[1]:
        a.set_xlabel("strain eps t")
    fig.tight_layout()
    try:
        write_whole(path, lambda f: fig.savefig(f, format="png", dpi=100), binary=True)
    finally:
        plt.close(fig)


def plot_fields(fields, path):
    """Velocity magnitude, pressure and sigma_xx in A for one configuration (Figs. 16-18), from
    the nodal values of ``fields`` (the run data's)."""
    plt = C.pyplot()
    import matplotlib.tri as mtri

    ax_, ay_ = fields["half"]
    tri = mtri.Triangulation(fields["x"], fields["y"])
    fig, axs = plt.subplots(1, 3, figsize=(16, 5))
    th = np.linspace(0, 2 * np.pi, 60)
    for a, f, title in zip(axs, (fields["speed"], fields["p"], fields["sxx"]), ("|u|", "pressure", "sigma_xx")):
        lo, hi = np.percentile(f, [1, 99])
        cs = a.tricontourf(tri, np.clip(f, lo, hi), 30, cmap="viridis" if title == "|u|" else "RdBu_r")
        for c, r in zip(fields["centres"], fields["radii"]):
            a.plot(c[0] + r * np.cos(th), c[1] + r * np.sin(th), "k-", lw=0.5)
        a.set(xlim=(-ax_, ax_), ylim=(-ay_, ay_), aspect="equal", title=title)
        fig.colorbar(cs, ax=a, shrink=0.8)
    C.save(fig, path, dpi=100)


def _cell(v):
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def report_text(data, cols, stats, discard, figs):
    """Markdown summary of a run (statistics with blocking SEs, paper values, timings)."""
    o, state = data["run"], data["state"]
    n = len(cols["step"])
    partial = state["step"] < o["n_steps"]
    L = [f"# Suspension run `{o['name']}`" + (" (PARTIAL)" if partial else ""), ""]
    if partial:
        L += [f"**Partial run: {state['step']} of {o['n_steps']} steps.** Statistics below are from these steps only "
              f"and are not converged; continue with `fdm run {o['case']} --resume`.", ""]
    L += [f"Case `{o['case']}`: {o['n_particles']} free disks R = {o['radius']:g}, eps = {o['eps']:g}, "
          f"eta = {o['eta']:g}, dt = {o['dt']:g}; domain {o['domain']}.", "",
          f"Steps {n} (strain {cols['strain'][-1] if n else 0:.3f}), relocations {state['relocations']}, "
          f"inflow clamps {state['clamps']}, steps with overlaps {int((cols['n_overlap'] > 0).sum())} "
          f"(max {int(cols['n_overlap'].max()) if n else 0} pairs, smallest gap {cols['min_gap'].min():.3g}).", ""]
    from fdm.production.memory import line

    mem = line(cols)
    L += [mem, ""] if mem else []
    L += ["## Time averages", "",
          f"Start-up transient detected by MSER-5 (on every series, largest kept): **{discard} steps** discarded. "
          "Standard errors by blocking (Flyvbjerg-Petersen, largest estimate over levels with >= 16 blocks); "
          "n_eff = (std / SE)^2.", "",
          "| quantity | mean | SE | std | n_eff | block | paper |", "|---|---|---|---|---|---|---|"]
    for k in KEYS:
        s = stats[k]
        L.append(f"| {LABEL[k]} | {s.mean:.4f} | {s.se:.4f} | {s.std:.4f} | {s.n_eff:.1f} | {s.block} | "
                 f"{_cell(PAPER.get(k, ''))} |")
    ht, pm = stats["half_trace"].mean, stats["p_mean"].mean
    L += ["", "## Pressure gauge", "",
          "The pressure is pinned to zero at an outer corner, so sigma_xx + sigma_yy carries the pressure level in A "
          "while sigma_xx - sigma_yy does not. Here (sigma_xx + sigma_yy)/2 = "
          f"{ht:.4f} +- {stats['half_trace'].se:.4f} and -<p>_A = {-pm:.4f} +- {stats['p_mean'].se:.4f}; "
          f"(sigma_xx + sigma_yy)/2 + <p>_A = {ht + pm:.4f}. A non-zero half-trace that follows -<p>_A is gauge, "
          "not anisotropy: only sigma_xx - sigma_yy (and eta_r) is physical for an incompressible suspension.", ""]
    tcols = ["t_ring", "t_system", "t_factor", "t_solve", "t_bulk", "t_measure", "t_step"]
    med = {k: float(np.median(cols[k])) for k in tcols}
    other = med["t_step"] - med["t_factor"]
    L += ["## Speed (median per step)", "", "| stage | s |", "|---|---|"]
    L += [f"| {k[2:]} | {med[k]:.3f} |" for k in tcols]
    L += ["", f"Everything except the factorization: {other:.3f} s = {100 * other / max(med['t_factor'], 1e-12):.0f}% "
          f"of the factorization.", ""]
    L += ["## Figures", ""] + [f"![{os.path.basename(f)}]({f})" for f in figs]
    return "\n".join(L) + "\n"


def add_derived(cols):
    """Gauge-dependent / independent combinations of the stress columns."""
    cols = dict(cols)
    cols["half_trace"] = 0.5 * (cols["sxx"] + cols["syy"])
    cols["half_diff"] = 0.5 * (cols["sxx"] - cols["syy"])
    return cols


def write(data, report):
    """The plots into the run's output folder (``data["run"]["output"]``, with ``plots``) and the
    report at ``report`` ('' : none), its figures linked relative to it; returns the statistics
    (None for a run without steps)."""
    o = data["run"]
    cols = add_derived(data["series"])
    if len(cols["step"]) == 0:
        return None
    stats, discard = summarize(cols, KEYS)
    figs = []
    if o["plots"]:
        p = os.path.join(o["output"], "series.png")
        plot_series(cols, p, discard)
        figs.append(p)
        p = os.path.join(o["output"], "fields.png")
        if data["fields"] is not None:
            plot_fields(data["fields"], p)
            figs.append(p)
        elif o["has_fields_figure"]:        # a report remade from the run folder keeps the run's last fields
            figs.append(p)
    if report:
        rel = [os.path.relpath(f, os.path.dirname(os.path.abspath(report))) for f in figs]
        os.makedirs(os.path.dirname(os.path.abspath(report)), exist_ok=True)
        write_whole(report, report_text(data, cols, stats, discard, rel))
    return stats


def headline(data):
    """The run's length and its means of phi in A, eta_r and eps_eff after the transient."""
    cols = add_derived(data["series"])
    n = len(cols["step"])
    if n == 0:
        return None
    stats, discard = summarize(cols, KEYS)
    return (f"{n} steps (first {discard} discarded): phi in A {stats['phi'].mean:.4f}, eta_r {stats['eta_r'].mean:.4f} "
            f"+- {stats['eta_r'].se:.4f}, eps_eff {stats['eps_eff'].mean:.4f} +- {stats['eps_eff'].se:.4f}")


def render(data, out_dir, made=None):
    """The report of a run into <out_dir>/<its report's name>, and its series figure into the run
    folder (where the run keeps its figures; the fields figure needs the last configuration's
    solution and is left as it is). Returns the paths."""
    report = os.path.join(out_dir, os.path.basename(data["run"]["report"]))
    write(data, report)
    return [report, os.path.join(data["run"]["output"], "series.png")]
