"""The page of `cases.production_accuracy`: per-configuration errors against the reference,
their aggregates (by setting, by gap bin, by area-fraction band), the Markdown report with its PNG,
and `reports/production_accuracy.json`, the systematic error of production eta_r read by
`reporting.sweep_report.systematic`.
The store and the description it quotes come with the study's data (``data["quoted"]``), the
area fraction in A of each configuration (``phi_A``) with the configuration.
"""
from __future__ import annotations

import json
import os

import numpy as np

from fdm.production.statistics import spread
from fdm.outputs import write_whole

BINS = ((0.0, 0.25), (0.25, 1.0), (1.0, 2.0), (2.0, np.inf))
#: area-fraction bands of the systematic error of eta_r (dilute runs, suspension_150, suspension_225)
PHI_BANDS = ((0.0, 0.12), (0.12, 0.25), (0.25, 1.0))


def by_phi(cfgs, E, key="fdm_h_off", phis=None):
    """The eta_r-in-A error of setting `key` per band of `PHI_BANDS`: a list of
    {phi, phi_min, phi_max, n, mean, std, dev_mean, dev_std} for the bands holding
    configurations (dev: the error of sigma_xx - sigma_yy in A, where the errors carry it).
    `phis`: the configurations' area fractions in A (default: their ``phi_A``)."""
    phis = np.array([d["phi_A"] for d in cfgs] if phis is None else phis, float)
    err = np.array([e[key]["eta_r_A"] for e in E])
    v = np.array([e[key].get("dev_A", np.nan) for e in E])
    out = []
    for lo, hi in PHI_BANDS:
        m = (phis >= lo) & (phis < hi)
        if m.any():
            out.append({"phi": float(phis[m].mean()), "phi_min": float(phis[m].min()),
                        "phi_max": float(phis[m].max()), "n": int(m.sum()), "mean": float(err[m].mean()),
                        "std": spread(err[m]), "dev_mean": float(v[m].mean()), "dev_std": spread(v[m])})
    return out


def errors(d, ref="ref_P3"):
    """Per-configuration errors against the reference `ref` (dict)."""
    if ref not in d:
        ref = "ref_P2"
    rr = np.array(d[ref]["rigid"])
    scale = np.abs(rr[:, :2]).max()
    gaps = np.array(d["gap_over_h"])
    out = {"ref": ref, "particle_dev": d[ref]["particle_dev"], "bulk_dev": d[ref]["bulk_dev"]}
    if "ref_P2" in d and ref != "ref_P2":
        out["ref_est"] = abs(d["ref_P2"]["particle_dev"] / d[ref]["particle_dev"] - 1)
    reg = d[ref].get("region")
    if reg is not None:
        out["region"] = reg
        if "ref_P2" in d and ref != "ref_P2" and "region" in d["ref_P2"]:
            out["region_est"] = abs(d["ref_P2"]["region"]["eta_r"] / reg["eta_r"] - 1)
    if ref + "_plain" in d:      # the same reference without A's edges in the mesh
        out["plain_vs_embedded"] = abs(d[ref + "_plain"]["particle_dev"] / d[ref]["particle_dev"] - 1)
    for k in [k for k in d if k.startswith("fdm_")]:
        f = d[k]
        fr = np.array(f["rigid"])
        du = np.hypot(*(fr[:, :2] - rr[:, :2]).T) / scale
        dw = np.abs(fr[:, 2] - rr[:, 2])
        out[k] = {"particle_dev": f["particle_dev"] / d[ref]["particle_dev"] - 1,
                  "bulk_dev": f["bulk_dev"] / d[ref]["bulk_dev"] - 1,
                  "du": du.tolist(), "dw": dw.tolist(),
                  "bins": [{"n": int(m.sum()), "du_med": float(np.median(du[m])) if m.any() else float("nan"),
                            "du_max": float(du[m].max()) if m.any() else float("nan"),
                            "dw_med": float(np.median(dw[m])) if m.any() else float("nan"),
                            "dw_max": float(dw[m].max()) if m.any() else float("nan")}
                           for m in [(gaps >= lo) & (gaps < hi) for lo, hi in BINS]]}
        if reg is not None and "region" in f:
            out[k]["eta_r_A"] = f["region"]["eta_r"] / reg["eta_r"] - 1
            out[k]["dev_A"] = f["region"]["dev"] / reg["dev"] - 1
            out[k]["eps_eff_A"] = f["region"]["eps_eff"] / reg["eps_eff"] - 1
    return out


def _sci_or_dash(x):
    return "-" if x is None or not np.isfinite(x) else f"{x:.1e}"


def _observed_order(E, key, what):
    """One line: log2 |err(h)| / |err(h/2)| of `key` without correction, median and per
    configuration."""
    with np.errstate(divide="ignore"):
        order = np.log2(np.array([abs(e["fdm_h_off"][key]) / abs(e["fdm_h/2_off"][key]) for e in E]))
    return (f"Observed order in h of {what} (h -> h/2, no correction): median {np.median(order):.2f} "
            f"(per configuration {', '.join(f'{o:.2f}' for o in order)}).")


def _plot_errors(cfgs, E, keys, png):
    """Rigid-velocity and omega errors against the smallest gap, per setting (points + medians)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(12, 4.2))
    g = np.concatenate([np.array(d["gap_over_h"]) for d in cfgs]) if cfgs else np.zeros(0)
    edges = np.array([0.0, 0.15, 0.25, 0.5, 1.0, 2.0, 4.0, np.inf])       # medians per gap bin: the lines
    for (k, m), col in zip(zip(keys, "o^svD"), ("C0", "C1", "C2", "C3", "C4")):
        for a, what, floor in ((ax[0], "du", 1e-6), (ax[1], "dw", 1e-7)):
            v = np.concatenate([e[k][what] for e in E])
            a.loglog(np.maximum(g, 1e-2), np.maximum(v, floor), m, ms=2.0, color=col, alpha=0.25)
            b = np.digitize(g, edges) - 1
            x = [np.median(g[b == i]) for i in range(edges.size - 1) if (b == i).sum() >= 5]
            y = [np.median(v[b == i]) for i in range(edges.size - 1) if (b == i).sum() >= 5]
            a.loglog(np.maximum(x, 1e-2), y, "-" + m, color=col, ms=5, lw=1.6, label=f"{k[4:]} (median per gap bin)")
    ax[0].set(xlabel="smallest gap / h", ylabel="|U_fdm - U_ref| / max |U_ref|", title="rigid velocity error")
    ax[1].set(xlabel="smallest gap / h", ylabel="|omega_fdm - omega_ref|", title="rotation rate error")
    for a in ax:
        a.legend(fontsize=7)
    fig.tight_layout()
    write_whole(png, lambda f: fig.savefig(f, format="png", dpi=110), binary=True)
    plt.close(fig)


def _intro_lines(cfgs, total, cmd, elapsed, store, about, keys):
    return ["# Production accuracy: fdm against the boundary-fitted reference on production configurations\n",
            f"Command: `{cmd}` ({elapsed:.0f} s this call; finished configurations are read back from `{store}`)\n",
            ("**PARTIAL**: " + f"{len(cfgs)} of {total} configurations done.\n") if len(cfgs) < total else
            f"All {total} configurations done.\n",
            about + "\n",
            "Settings (columns h_* at the production h = 0.01, h/2_* on the Table 1 mesh with every element halved): off = the "
            "paper's method; lub = the cut-off lubrication correction (`Lubrication(model='cutoff')`); table = `Lubrication(model='table')` "
            "(rings retracted from close neighbours, plus the tabulated resistance the grid then misses); "
            "table_nodrive = the same without its drive term; grid = the retracted rings alone, no added force "
            "(what the table's forces have to make up).\n",
            "## Particle part of the deviatoric bulk stress, (fdm - ref) / ref\n",
            "| configuration | disks | moved apart (largest shift / h) | ref (P_xx - P_yy)/2 | ref error estimate (P2 vs P3) | " +
            " | ".join(k[4:] for k in keys) + " | bulk deviatoric, h off | bulk deviatoric, h lub |",
            "|---|---|---|---|---|" + "---|" * len(keys) + "---|---|"]


def _particle_lines(cfgs, E, keys, agg):
    """Per configuration and per setting: the particle part and the whole-domain deviatoric
    stress (fills `agg`)."""
    L = []
    for d, e in zip(cfgs, E):
        L.append(f"| {d['name']} | {d['n']} | {d['moved']} ({d.get('max_shift_over_h', 0.0):.2f}) | "
                 f"{e['particle_dev']:.5f} | {e.get('ref_est', float('nan')):.1e} | "
                 + " | ".join(f"{100 * e[k]['particle_dev']:+.2f}%" for k in keys)
                 + f" | {100 * e.get('fdm_h_off', {}).get('bulk_dev', np.nan):+.2f}% | "
                   f"{100 * e.get('fdm_h_lub', {}).get('bulk_dev', np.nan):+.2f}% |")
    if not E:
        return L
    L += ["", "| setting | particle part: mean | std | min | max | mean of abs | closer than h_off in | "
          "whole-domain bulk deviatoric (a whole-domain eta_r): mean | std |",
          "|---|---|---|---|---|---|---|---|---|"]
    p_off = np.array([e["fdm_h_off"]["particle_dev"] for e in E]) if "fdm_h_off" in keys else None
    for k in keys:
        p = np.array([e[k]["particle_dev"] for e in E])
        b = np.array([e[k]["bulk_dev"] for e in E])
        agg[k] = {"particle_mean": float(p.mean()), "particle_std": spread(p),
                  "particle_mean_abs": float(np.abs(p).mean()), "bulk_mean": float(b.mean()),
                  "bulk_std": spread(b)}
        closer = "-" if p_off is None or k == "fdm_h_off" else \
            f"{int((np.abs(p) < np.abs(p_off)).sum())} of {len(p)}"
        L.append(f"| {k[4:]} | {100 * p.mean():+.2f}% | {100 * spread(p):.2f}% | {100 * p.min():+.2f}% | "
                 f"{100 * p.max():+.2f}% | {100 * np.abs(p).mean():.2f}% | {closer} | {100 * b.mean():+.2f}% | "
                 f"{100 * spread(b):.2f}% |")
    if "fdm_h/2_off" in keys:
        L += ["", _observed_order(E, "particle_dev", "the particle part")]
    return L + _gap_lines(cfgs, E, keys)


def _gap_lines(cfgs, E, keys):
    L = ["", "## Rigid-velocity and omega errors by the particle's smallest gap\n",
         "| setting | gap / h | particles | velocity error median / max | omega error median / max |",
         "|---|---|---|---|---|"]
    for k in keys:
        for b, (lo, hi) in enumerate(BINS):
            n = sum(e[k]["bins"][b]["n"] for e in E)
            sel = [(np.array(d["gap_over_h"]) >= lo) & (np.array(d["gap_over_h"]) < hi) for d in cfgs]
            du = np.concatenate([np.array(e[k]["du"])[s] for s, e in zip(sel, E)])
            dw = np.concatenate([np.array(e[k]["dw"])[s] for s, e in zip(sel, E)])
            if n:
                L.append(f"| {k[4:]} | {lo:g}-{hi:g} | {n} | {100 * np.median(du):.2f}% / {100 * du.max():.2f}% | "
                         f"{np.median(dw):.1e} / {dw.max():.1e} |")
    return L


_REGION_ABOUT = ("The quantity of the production series: the stress of A plus the outer parts of the disks "
                 "crossing A's sides with their centre inside, minus the inner parts of those with their centre "
                 "outside, and eps_eff = <D> over A. Reference: A's sides are edges of its mesh (exact region "
                 "integrals); 'mesh check' is the change of the whole-domain particle stress between the reference "
                 "meshes with and without those edges (two meshes of the same problem; it should stay near the "
                 "P2-P3 estimate). 'ref estimate' needs P2 solved with A's edges too, done for the configurations "
                 "solved after the region integrals existed ('-' elsewhere: their whole-domain P2-P3 estimate is in "
                 "the first table); 'mesh check' exists for those whose first reference solve had no A edges.\n")


def _region_lines(cfgs_r, E_r, n_all, rk, phis):
    """Per configuration: eta_r in A (Eqs. 28-29) of every setting against the reference."""
    L = ["", "## Eq. 28 stress of the extended A-domain: eta_r (Eq. 29), (fdm - ref) / ref\n", _REGION_ABOUT,
         f"{len(E_r)} of {n_all} configurations have the reference's region integrals"
         + ("." if len(E_r) == n_all else "; the others wait for their P3 re-solve (PARTIAL).") + "\n",
         "| configuration | phi in A | disks in A / crossing (centre in) / crossing (centre out) | ref eta_r in A | "
         "ref estimate (P2 vs P3) | mesh check | " + " | ".join(k[4:] for k in rk) + " | eps_eff, h off |",
         "|---|---|---|---|---|---|" + "---|" * len(rk) + "---|"]
    for d, e, ph in zip(cfgs_r, E_r, phis):
        g = e["region"]
        L.append(f"| {d['name']} | {ph:.3f} | {g['n_int']} / {g['n_cint']} / {g['n_cext']} | "
                 f"{g['eta_r']:.4f} | "
                 f"{_sci_or_dash(e.get('region_est'))} | {_sci_or_dash(e.get('plain_vs_embedded'))} | "
                 + " | ".join(f"{100 * e[k]['eta_r_A']:+.2f}%" for k in rk)
                 + f" | {100 * e['fdm_h_off']['eps_eff_A']:+.2f}% |")
    return L


def _region_summary_lines(E_r, rk, agg):
    L = ["", "| setting | eta_r in A: mean | std | min | max | mean of abs | (sigma_xx - sigma_yy) in A: mean | std |",
         "|---|---|---|---|---|---|---|---|"]
    for k in rk:
        eta = np.array([e[k]["eta_r_A"] for e in E_r])
        v = np.array([e[k]["dev_A"] for e in E_r])
        agg.setdefault(k, {}).update({"eta_r_A_mean": float(eta.mean()), "eta_r_A_std": spread(eta),
                                      "dev_A_mean": float(v.mean()), "dev_A_std": spread(v)})
        L.append(f"| {k[4:]} | {100 * eta.mean():+.2f}% | {100 * spread(eta):.2f}% | {100 * eta.min():+.2f}% | "
                 f"{100 * eta.max():+.2f}% | {100 * np.abs(eta).mean():.2f}% | {100 * v.mean():+.2f}% | "
                 f"{100 * spread(v):.2f}% |")
    if "fdm_h/2_off" in rk:
        L += ["", _observed_order(E_r, "eta_r_A", "eta_r in A")]
    return L


def _band_lines(bands, rk):
    L = ["", "### eta_r in A by area fraction (mean +- std over the configurations of each band)\n",
         "The error depends on the concentration: the production error bar of a run is the one of its "
         "band (interpolated linearly in phi between the bands' mean phi by "
         "`reporting.sweep_report.systematic_at`, held beyond them).\n",
         "| phi band | configurations | mean phi | " + " | ".join(k[4:] for k in rk) + " |",
         "|---|---|---|" + "---|" * len(rk)]
    for i, b in enumerate(bands[rk[0]]):
        L.append(f"| {b['phi_min']:.3f} - {b['phi_max']:.3f} | {b['n']} | {b['phi']:.3f} | "
                 + " | ".join(f"{100 * bands[k][i]['mean']:+.2f}% +- {100 * bands[k][i]['std']:.2f}%" for k in rk)
                 + " |")
    L += ["", "The same for sigma_xx - sigma_yy in A (Eq. 28):\n",
          "| phi band | " + " | ".join(k[4:] for k in rk) + " |", "|---|" + "---|" * len(rk)]
    for i, b in enumerate(bands[rk[0]]):
        L.append(f"| {b['phi_min']:.3f} - {b['phi_max']:.3f} | "
                 + " | ".join(f"{100 * bands[k][i]['dev_mean']:+.2f}% +- {100 * bands[k][i]['dev_std']:.2f}%"
                              for k in rk) + " |")
    return L


def _write_json(path, n_cfgs, total, agg, n_region):
    """production_accuracy.json, read by the viscosity-curve and suspension reports."""
    full = n_region == n_cfgs
    data = {"configurations": n_cfgs, "of": total, "settings": agg,
            "particle_relative_error": agg["fdm_h_off"]["particle_mean"],
            "particle_relative_error_std": agg["fdm_h_off"]["particle_std"],
            "eta_r_relative_error": agg["fdm_h_off"].get("eta_r_A_mean") if full else None,
            "eta_r_relative_error_std": agg["fdm_h_off"].get("eta_r_A_std") if full else None,
            "eta_r_A_configurations": n_region,
            "eta_r_by_phi": agg["fdm_h_off"].get("eta_r_A_by_phi") if full else None,
            "note": "particle part of the deviatoric bulk stress at the production h, no correction, "
                    "against the reference P3 R/10 (about this times (eta_r - 1) is the error of "
                    "eta_r); eta_r_relative_error: that of eta_r in A (Eqs. 28-29) itself, when the "
                    "reference has the region integrals of every configuration; eta_r_by_phi: the same per "
                    "area-fraction band (phi in A, Eq. 27)"}
    write_whole(path, lambda f: json.dump(data, f, indent=2))


def _settings_and_region(cfgs, E):
    """The fdm settings every configuration has, and the (configuration, errors) pairs whose
    reference has the region integrals for all of them (the eta_r-in-A set; the others wait for
    their P3 re-solve with A's sides as mesh edges)."""
    keys = [k for k in E[0] if k.startswith("fdm_") and all(k in e for e in E)] if E else []
    return keys, [(d, e) for d, e in zip(cfgs, E) if "region" in e and all("eta_r_A" in e[k] for k in keys)]


def headline(data):
    """The paper's method's error of eta_r in A over the configurations and per phi band."""
    cfgs = data["configs"]
    keys, RE = _settings_and_region(cfgs, [errors(d) for d in cfgs])
    if "fdm_h_off" not in keys or not RE:
        return None
    eta = np.array([e["fdm_h_off"]["eta_r_A"] for _, e in RE])
    bands = by_phi([d for d, _ in RE], [e for _, e in RE])
    return (f"eta_r in A, fdm - reference: {100 * eta.mean():+.2f}% +- {100 * spread(eta):.2f}% over {len(RE)} "
            "configurations; by phi band: "
            + ", ".join(f"{100 * b['mean']:+.2f}% (phi {b['phi_min']:.2f}-{b['phi_max']:.2f})" for b in bands))


def write(data, outdir, cmd, elapsed):
    """The report of `cases.production_accuracy` (its data quotes the store of finished
    configurations and the paragraph of its docstring that describes it)."""
    cfgs, q = data["configs"], data["quoted"]
    E = [errors(d) for d in cfgs]
    keys, RE = _settings_and_region(cfgs, E)
    png = os.path.join(outdir, "production_accuracy.png")
    _plot_errors(cfgs, E, keys, png)
    total = data.get("total", len(cfgs))
    agg = {}
    L = (_intro_lines(cfgs, total, cmd, elapsed, q["store"], q["about"].replace("\n", " "), keys)
         + _particle_lines(cfgs, E, keys, agg))
    rk = keys if RE else []
    if rk:
        cfgs_r, E_r = [d for d, _ in RE], [e for _, e in RE]
        phis = [d["phi_A"] for d in cfgs_r]
        L += _region_lines(cfgs_r, E_r, len(E), rk, phis) + _region_summary_lines(E_r, rk, agg)
        bands = {k: by_phi(cfgs_r, E_r, k, phis) for k in rk}
        agg["fdm_h_off"]["eta_r_A_by_phi"] = bands.get("fdm_h_off", [])
        L += _band_lines(bands, rk)
    L += ["", "![errors vs gap](production_accuracy.png)"]
    write_whole(os.path.join(outdir, "production_accuracy.md"), "\n".join(L) + "\n")
    if not data.get("quick") and "fdm_h_off" in agg:
        _write_json(os.path.join(outdir, "production_accuracy.json"), len(cfgs), total, agg, len(RE))
    return [png]


def render(data, outdir, made):
    """The page (`write`); returns the paths."""
    cmd, elapsed = made
    return [os.path.join(outdir, "production_accuracy.md"), *write(data, outdir, cmd, elapsed)]
