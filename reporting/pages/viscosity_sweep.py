"""The page of a viscosity sweep (Fig. 23): eta_r against the mean area fraction in A for the
150- and 225-particle systems (different markers) and the dilute ones, the 2D Einstein line
1 + 2 phi, the fits and the fixed grid's systematic error of `reporting.viscosity_fits`, the
eps_eff trend and each run's memory; ``render(data, out_dir, made)`` writes the page and its
figures from the data of `reporting.sweep_data` alone."""
from __future__ import annotations

import os

import numpy as np

from fdm import paper
from fdm.outputs import write_whole

from ._common import save
from ..viscosity_fits import (EXPO, SYSTEMATIC, corrected, error_scale, fit, fit_kd_free, fit_text, kd, run_systematic,
                              systematic_cell, systematic_sources, verdict, versus_fit, versus_local)

STYLE = {150: ("o", "C0", "150 disks"), 225: ("s", "C1", "225 disks"), "dilute": ("^", "C2", "dilute (20-60 disks)")}


def _systematic_text(sysm, model=None):
    if sysm is None and model is not None:
        return (f"not yet measured for the {model!r} near-contact model of these runs (`{systematic_sources(model)[1]}`"
                " will hold it); the paper's method's values (`reports/radius_accuracy.md`) do not apply "
                "to them, so no column is corrected.")
    if sysm is None:
        return ("not yet measured (the production-accuracy case, `cases.production_accuracy`, adds it as gray bars); the "
                "single-disk particle stress at R = 0.03 on h = 0.01 is +1.3% (N_c 20) / +2.0% (N_c 19), "
                "reports/nc_convergence.md, and one 150-disk configuration is +1.5% against the reference.")
    m, sd, of, a = sysm
    what = "eta_r in A (Eqs. 28-29)" if of == "eta_r" else "the particle contribution eta_r - 1"
    if "source" in a:         # per-run measurements of this sweep's own runs (`systematic_from_runs`)
        txt = (f"{100 * m:+.2f}% +- {100 * sd:.2f}% of {what}: the mean and spread over the measured {a['of']} of "
               f"these (their own configurations, {a['configurations']} snapshots, fdm as the runs solve them against the reference, "
               f"`{a['source']}`)")
    else:
        txt = (f"{100 * m:+.2f}% +- {100 * sd:.2f}% of {what} over all {a['configurations']} of {a['of']} production "
               f"configurations (fdm at the production h against the reference, `{SYSTEMATIC}`)")
    bands = a.get("eta_r_by_phi") if of == "eta_r" else None
    if bands:
        txt += ("; it depends on phi: " + ", ".join(
            f"{100 * b['mean']:+.2f}% +- {100 * b['std']:.2f}% at phi {b['phi_min']:.2f}-{b['phi_max']:.2f} "
            f"({b['n']} configurations)" for b in bands)
            + ". Column 'systematic' and the gray bars: that error at the run's phi (interpolated between the "
              "bands, held beyond them and marked 'extrapolated' there), times eta_r; fdm - reference, so the "
              "reference value is eta_r minus it")
    return txt + "."


def _measured_text(a):
    """What 'measured at R = ...' means in the systematic column of analysis `a`."""
    if not a.measured:
        return ""
    src = systematic_sources(a.model)[1].replace(".json", ".md")
    own = (f" Measured at the run's own radius ({', '.join(sorted(a.measured))}; `{src}`): that run's own "
           "configurations against the reference (the mean over its snapshots, their spread as the uncertainty")
    if a.model is None:
        return own + ("; the R = 0.03 spread at its phi where one snapshot was measured), tagged 'measured at R = ..., "
                      "k snapshots'; the R = 0.03 values elsewhere.")
    return own + ("), tagged 'measured at R = ..., k snapshots'; a run not measured yet takes the measured runs' "
                  "values interpolated in phi (held beyond them, tagged 'extrapolated').")


def plot_eps_eff(plt, path, groups, style, done, x, lin, quad, eps):
    """eps_eff in A against phi: the finished runs with their SEs, the fits, the paper's point."""
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    for g, rs in groups.items():
        rs = [r for r in rs if r in done]
        if rs:
            m, c, lab = style[g]
            ax.errorbar([r["phi"] for r in rs], [r["eps_eff"] for r in rs], yerr=[r["eps_eff_se"] for r in rs],
                        fmt=m, color=c, mfc=c if g != 225 else "white", capsize=3, label=lab)
    ax.plot(x, lin.curve(x), "k:", lw=0.9, label=f"straight line (chi^2/dof {lin.chi2_dof:.1f})")
    if quad is not None:
        ax.plot(x, quad.curve(x), "k-", lw=0.9, label=f"{eps:g} + b phi + c phi^2 (chi^2/dof {quad.chi2_dof:.1f})")
    ax.plot([paper.PHI], [paper.EPS_EFF], "r*", ms=10, label=f"paper: {paper.EPS_EFF:g} at phi {paper.PHI:g}")
    ax.set(xlabel="phi (mean area fraction in A)", ylabel="eps_eff in A", title="effective strain rate in A")
    ax.legend(fontsize=7)
    save(fig, path)


def _mb(v):
    """MB as an integer, '-' where the run has not written it yet (memory.json comes at a chunk's end)."""
    return f"{v:.0f}" if np.isfinite(v) else "-"


def _memory_section(results):
    """Each run's peak RSS per step around step 50 and in its last 10% of steps, and at the end of
    its last chunk (empty for runs whose series has no rss_mb column)."""
    from fdm.production.memory import MAX_GROWTH

    have = [r for r in results if np.isfinite(r.get("rss_ref_mb", float("nan")))]
    if not have:
        return []
    L = ["", f"Memory per run (`rss_mb`, the peak RSS of each step; the gate asks the end within {MAX_GROWTH:.0%} of step 50):", "",
         "| run | steps | around step 50 [MB] | last 10% of steps [MB] | growth | end of the last chunk [MB] |",
         "|---|---|---|---|---|---|"]
    for r in have:
        L.append(f"| {r['run']} | {r['steps']} | {r['rss_ref_mb']:.0f} | {r['rss_last_mb']:.0f} | "
                 f"{100 * r['rss_growth']:+.1f}% | {_mb(r.get('rss_end_mb', float('nan')))} |")
    return L


def plot_memory(plt, path, series, results):
    """rss_mb against step for every run with the column (`reporting.sweep_data.memory_series`: the peak per step, a
    10-step running maximum), each with its ceiling (1 + `MAX_GROWTH` times the peak around step 50).
    False if none has it."""
    from fdm.production.memory import MAX_GROWTH

    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    drawn = False
    for i, r in enumerate(x for x in results if np.isfinite(x.get("rss_ref_mb", float("nan")))):
        if r["run"] not in series:
            continue
        step, rss = series[r["run"]]
        k = np.isfinite(rss)
        padded = np.concatenate([np.full(9, rss[k][0]), rss[k]])
        win = np.lib.stride_tricks.sliding_window_view(padded, 10).max(axis=1)
        ax.plot(step[k], win, color=f"C{i}", lw=1, label=r["run"])
        ax.axhline((1 + MAX_GROWTH) * r["rss_ref_mb"], color=f"C{i}", ls=":", lw=0.8)
        drawn = True
    if drawn:
        ax.set(xlabel="step", ylabel="peak RSS per step [MB] (10-step max)",
               title=f"memory along the runs (dotted: {1 + MAX_GROWTH:g} x the peak around step 50)")
        ax.legend(fontsize=7)
        fig.tight_layout()
        write_whole(path, lambda f: fig.savefig(f, format="png", dpi=110), binary=True)
    plt.close(fig)
    return drawn


def _plot_curve(plt, a, png):
    """eta_r against phi with the systematic bars, Einstein, the fits; returns the phi axis."""
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for g, rs in a.groups.items():
        m, c, lab = STYLE[g]
        phi, eta, se = (np.array([r[k] for r in rs]) for k in ("phi", "eta_r", "eta_r_se"))
        fin = np.array([r in a.done for r in rs])
        ax.errorbar(phi, eta, yerr=se, fmt="none", ecolor=c, capsize=3)
        if fin.any():
            ax.plot(phi[fin], eta[fin], m, color=c, mfc=c if g != 225 else "white", label=lab)
        if (~fin).any():
            ax.plot(phi[~fin], eta[~fin], m, color=c, mfc="none", alpha=0.45, label=f"{lab}, PARTIAL")
        if a.sysm is not None:
            m_ = np.array([run_systematic(r, a.sysm, a.measured)[0] for r in rs])
            ax.errorbar(phi, eta, yerr=np.abs(m_) * error_scale(eta, a.sysm), fmt="none", ecolor="gray", capsize=6, lw=0.6)
            if a.sysm[2] == "eta_r":
                ax.plot(phi, eta / (1.0 + m_), "x", color="gray", ms=4,
                        label="systematic removed" if g == next(iter(a.groups)) else None)
    allp = np.array([r["phi"] for r in a.results]) if a.results else np.array([0.3])
    x = np.linspace(0, max(0.05, float(np.nanmax(allp)) * 1.1), 200)
    ax.plot(x, 1 + 2 * x, "k--", lw=1, label="Einstein 2D: 1 + 2 phi")
    for (name, (f, p)), ls in zip(a.fits.items(), ("-", ":")):
        if p is not None:
            xx = x[x < 0.999 * p[0]] if f is kd else x
            ax.plot(xx, f(xx, p[0]), "k" + ls, lw=0.9, label=f"{name.split(' ')[0]} fit")
    ax.set(xlabel="phi (mean area fraction in A)", ylabel="eta_r", title="Fig. 23: relative viscosity")
    ax.legend(fontsize=7)
    save(fig, png)
    return x


def _intro_lines(a, command):
    sweep = a.sweep
    cmd = command or f".venv/bin/fdm sweep <sweep.toml> --report-only (sweep {sweep.name})"
    partial = [r for r in a.results if r not in a.done]
    L = [f"# Viscosity curve (Fig. 23): {sweep.name}\n", f"Regenerate from the committed run folders: `{cmd}`\n"]
    if partial:
        L.append("**PARTIAL**: " + ", ".join(f"{r['run']} ({r['steps']}/{a.target} steps)" for r in partial)
                 + ". Partial points are drawn hollow and pale and are left out of the fits.\n")
    else:
        L.append(f"All {len(a.results)} runs finished ({a.target} steps, or stopped by the SE rule).\n")
    stop = getattr(sweep, "stop", None)
    L += ["Means after the MSER-detected transient (`discarded` steps); standard errors by blocking "
          "(correlation-aware). Einstein 2D: eta_r = 1 + 2 phi." +
          (f" Early stop: a run may end at >= {stop['min_steps']} steps once SE(eta_r) <= "
           f"{100 * stop['stop_se']:.1f}% of eta_r (column 'stopped')." if stop else ""), "",
          "Systematic error of the fixed grid: " + _systematic_text(a.sysm, a.model) + _measured_text(a), ""]
    if getattr(sweep, "note", ""):
        L += ["Design (from the sweep file): " + " ".join(sweep.note.split()), ""]
    return L


def _table_lines(a):
    L = ["| run | disks | R | N_c | steps | stopped | phi | eta_r | systematic (fixed grid) | (eta_r - 1)/(2 phi) "
         "| eps_eff | sxx - syy | its systematic | d_h | d_v | overlaps/step | s/step |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(a.results, key=lambda r: ({150: 0, 225: 1}.get(r["n_particles"], 2), r["phi"])):
        L.append(f"| {r['run']} | {r['n_particles']} | {r['radius']:g} | {r.get('nc', '')} | {r['steps']} | "
                 f"{'yes' if r.get('stopped') else ''} | {r['phi']:.4f} +- {r['phi_se']:.4f} | "
                 f"{r['eta_r']:.4f} +- {r['eta_r_se']:.4f} | {systematic_cell(r, a.sysm, measured=a.measured)} | "
                 f"{(r['eta_r'] - 1) / (2 * r['phi']):.3f} | "
                 f"{r['eps_eff']:.4f} +- {r['eps_eff_se']:.4f} | {r.get('sdiff', float('nan')):.4f} | "
                 f"{systematic_cell(r, a.sysm, 'dev', a.measured)} | "
                 f"{r.get('d_h', float('nan')):.4f} | {r.get('d_v', float('nan')):.4f} | "
                 f"{r.get('overlaps_per_step', float('nan')):.2f} | {r['s_per_step']:.2f} |")
    return L + _memory_section(a.results)


def _fit_lines(a):
    L = ["", "## Fits (finished runs, weighted by 1/SE^2)", ""]
    for name, (f, p) in a.fits.items():
        L.append(f"- {name}: " + (fit_text(p, "phi_m" if f is kd else "b") if p else "not enough finished points"))
    free = fit_kd_free(a.phi_u, a.eta_u, a.se_u)
    if free:
        (pm, spm), (k, sk), chi2 = free
        L.append(f"- Krieger-Dougherty with the intrinsic viscosity free, (1 - phi/phi_m)^(-k phi_m) (a diagnosis, "
                 f"not drawn): phi_m = {pm:.4f} +- {spm:.4f}, k = {k:.3f} +- {sk:.3f} (chi^2/dof {chi2:.2f}; "
                 "Einstein's 2D k is 2).")
    if a.sysm is not None and len(a.use) >= 2:
        L.append("- The same two fits with each point's fixed-grid systematic removed (divided by 1 + the column "
                 "'systematic', SE combined with its spread; not drawn): " + "; ".join(a.corrected_fits()) + ".")
    return L


def _versus_row(a, r, f150, fb, c150, fc, p150):
    """One row of the 225-against-150 table."""
    d, se = versus_fit(r, f150)
    loc = versus_local(r, p150)
    cell = "outside the 150-disk range"
    if loc is not None:
        e, dl, sl, width = loc
        cell = (f"{e:.4f} | {dl:+.4f} / {sl:.4f} = {dl / sl:+.1f} ({verdict(dl / sl)}"
                + (f"; chord bound {100 * fb.value * width ** 2 / 4:.2f}%" if fb else "") + ")")
    cor = ""
    rc = None if a.sysm is None else corrected(r, a.sysm, a.measured)
    loc_c = None if rc is None else versus_local(rc, c150)
    if loc_c is not None:
        e, dl, sl, _ = loc_c
        cor = f"{e:.4f}: {dl:+.4f} / {sl:.4f} = {dl / sl:+.1f} ({verdict(dl / sl)})"
    elif fc:                        # outside the 150 range: against the KD fit of the corrected 150 points
        dc, sc = versus_fit(rc, fc)
        cor = f"KD fit {kd(r['phi'], fc.value):.4f}: {dc:+.4f} / {sc:.4f} = {dc / sc:+.1f} ({verdict(dc / sc)})"
    return (f"| {r['run']} | {r['phi']:.4f} | {r['eta_r']:.4f} +- {r['eta_r_se']:.4f} | "
            f"{kd(r['phi'], f150.value):.4f} | {d:+.4f} / {se:.4f} = {d / se:+.1f} "
            f"({verdict(d / se)}) | {cell} | {cor} |")


def _versus_lines(a):
    L = ["", "## 225 against 150", ""]
    p150 = [r for r in a.groups.get(150, []) if r in a.done]
    p225 = [r for r in a.groups.get(225, []) if r in a.done]
    f150 = fit(np.array([r["phi"] for r in p150]), np.array([r["eta_r"] for r in p150]),
               np.array([r["eta_r_se"] for r in p150]), kd) if len(p150) >= 2 else None
    if not (f150 and p225):
        return L + ["Not yet decidable: it needs at least two finished 150-disk points and one finished 225-disk "
                    f"point (now {len(p150)} and {len(p225)})."]
    L.append(f"The 150-disk points alone, Krieger-Dougherty: {fit_text(f150, 'phi_m')}. Residuals of the "
             "150-disk points against it, in their SEs: " + ", ".join(
                 f"{(r['eta_r'] - kd(r['phi'], f150.value)) / r['eta_r_se']:+.1f} (phi {r['phi']:.3f})"
                 for r in sorted(p150, key=lambda run: run["phi"])) + ".")
    L.append("")
    fb = a.fits[EXPO][1]
    L += ["| 225-disk run | phi | eta_r | 150 KD fit | difference / combined SE | 150 points, ln eta_r "
          "interpolated | difference / combined SE | the same, fixed-grid systematic removed from all |",
          "|---|---|---|---|---|---|---|---|"]
    c150 = [] if a.sysm is None else [corrected(run, a.sysm, a.measured) for run in p150]
    fc = fit(np.array([run["phi"] for run in c150]), np.array([run["eta_r"] for run in c150]),
             np.array([run["eta_r_se"] for run in c150]), kd) if c150 else None
    L += [_versus_row(a, r, f150, fb, c150, fc, p150) for r in sorted(p225, key=lambda run: run["phi"])]
    return L + ["", "Combined SE: the run's SE, its phi SE through the curve's slope and the curve's own SE (the fit's, "
                "inflated by its Birge ratio; or the two bracketing points'); 'consistent' below 2 SE. The interpolation "
                "column is model-free; its chord bound is the most a chord of ln eta = 2 phi + b phi^2 (fitted b) "
                "can miss the curve between the bracketing points. Last column: every point divided by 1 + its "
                "systematic error (column 'systematic'; measured at the run's own radius where it is), its SE "
                "combined with that error's spread; a point with a systematic of its own moves relative to its "
                "neighbours only there; a point outside the 150-disk range is compared with the KD fit of the "
                "corrected 150-disk points."]


def _eps_lines(a):
    L = ["", "## eps_eff against phi", ""]
    quad, free_q, lin, eps = a.quad, a.free_q, a.lin, a.eps
    if lin is None:
        return L + ["Needs at least three finished runs."]
    if quad is not None:
        (b, sb), (c, sc) = quad.coef
        L.append(f"Weighted (1/SE^2) fit through the finished runs, held at the imposed eps = {eps:g} at phi = 0 "
                 f"(no disk in A): eps_eff = {eps:g} + ({b:+.4f} +- {sb:.4f}) phi + ({c:+.4f} +- {sc:.4f}) phi^2 "
                 f"(chi^2/dof {quad.chi2_dof:.2f}); at the paper's phi = {paper.PHI:g} it gives {quad.at[0]:.4f} +- "
                 f"{quad.at[1]:.4f} (the paper: {paper.EPS_EFF:g}).")
    if free_q is not None:
        (a0, sa0) = free_q.coef[0]
        lead = "Checks: the" if quad is not None else "Weighted (1/SE^2) fits through the finished runs: the"
        L.append(f"{lead} quadratic with its intercept free gives eps_eff(0) = {a0:.4f} +- {sa0:.4f} "
                 f"(chi^2/dof {free_q.chi2_dof:.2f}; value at {paper.PHI:g}: {free_q.at[0]:.4f} +- {free_q.at[1]:.4f}).")
    (c0, s0), (b, sb) = lin.coef
    L.append(f"{'The' if free_q is None else 'A'} straight line eps_eff = ({c0:.4f} +- {s0:.4f}) + ({b:+.4f} +- "
             f"{sb:.4f}) phi has chi^2/dof {lin.chi2_dof:.2f} (at {paper.PHI:g}: {lin.at[0]:.4f} +- {lin.at[1]:.4f})"
             + ("; the points bend below it." if lin.chi2_dof > 2 else "."))
    near = min(a.done, key=lambda r: abs(r["phi"] - paper.PHI))
    L.append(f"The run nearest the paper's phi, {near['run']} (phi {near['phi']:.4f}): eps_eff = "
             f"{near['eps_eff']:.4f} +- {near['eps_eff_se']:.4f}. "
             "The strain rate in A falls below the imposed eps as the disks take up more of A.")
    own = sorted((m_ for m_ in a.measured.values() if m_.get("eps_eff_A") is not None), key=lambda m_: m_["phi"])
    if own:
        L.append("These are fdm values; its own fixed-grid error of eps_eff, where measured at the run's radius "
                 "(`reports/radius_accuracy.md`), is " + ", ".join(
                     f"{100 * m_['eps_eff_A']:+.2f}% (phi {m_['phi']:.2f})" for m_ in own)
                 + ": fdm - reference, so the reference curve lies that much lower at the dense end.")
    return L


def headline(data):
    """The finished runs and the eta_r range over phi."""
    a = data["analysis"]
    if not a.results:
        return None
    lo, hi = min(a.results, key=lambda r: r["phi"]), max(a.results, key=lambda r: r["phi"])
    return (f"{len(a.done)} of {len(a.results)} runs finished; eta_r {lo['eta_r']:.3f} at phi {lo['phi']:.3f} "
            f"to {hi['eta_r']:.3f} at phi {hi['phi']:.3f}")


def render(data, out_dir, made=None):
    """<out_dir>/<page>.md, its curve PNG beside it, the eps_eff PNG once three runs are finished and
    the memory PNG where runs have it, from `reporting.sweep_data.data_of`'s data alone; returns the paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    a = data["analysis"]
    report = os.path.join(out_dir, data["page"])
    os.makedirs(out_dir, exist_ok=True)
    stem = os.path.splitext(report)[0]
    png, png_eps, png_mem = stem + ".png", stem + "_eps_eff.png" if a.lin is not None else None, stem + "_memory.png"
    x = _plot_curve(plt, a, png)
    if png_eps:
        plot_eps_eff(plt, png_eps, a.groups, STYLE, a.done, x, a.lin, a.quad, a.eps)
    L = _intro_lines(a, data["command"]) + _table_lines(a) + _fit_lines(a) + _versus_lines(a) + _eps_lines(a)
    if png_eps:
        L += ["", f"![eps_eff vs phi]({os.path.basename(png_eps)})"]
    mem = plot_memory(plt, png_mem, data["memory"], a.results)
    if mem:
        L += ["", f"![peak RSS per step along each run]({os.path.basename(png_mem)})", "",
              "(A sudden drop is a restart: a resumed run starts in a fresh process.)"]
    L += ["", f"![eta_r vs phi]({os.path.basename(png)})", "",
          "The paper finds the rise 'exponential' and the 225-disk results matching the 150-disk ones; it "
          f"reports eps_eff = {paper.EPS_EFF:g} at phi = {paper.PHI:g}. Box walls raise a single particle's stresslet (about 3% for "
          "R = 0.05 in L = 1); here the sample region A is surrounded by the B and C bands."]
    write_whole(report, "\n".join(L) + "\n")
    return [report, png] + ([png_eps] if png_eps else []) + ([png_mem] if mem else [])
