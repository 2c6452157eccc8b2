"""The data of Fig. 23 by both methods side by side, the paper's method and the table
near-contact model point by point (what is compared, and why: the page,
`reporting.pages.viscosity_curve_compare`).

    .venv/bin/fdm report viscosity_curve_compare

``load()`` reads both sweeps' run folders (no solve); the page is
`reporting.pages.viscosity_curve_compare`. (This study stays beside the sweep's analysis,
`reporting.viscosity_fits`, which it and the page both call.)
"""
from __future__ import annotations

import os

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SWEEPS = (("paper's method", "cases/viscosity_curve.toml"), ("table model", "cases/viscosity_curve_table.toml"))
#: short table-model runs of the dilute points (reused from the paper-method sweep if they agree)
DILUTE = "cases/viscosity_curve_table_dilute.toml"
#: what the page quotes (`reporting.registry`): the two sweeps (label, sweep file) and the dilute one
QUOTED = {"sweeps": SWEEPS, "dilute": DILUTE}


def _analysis(path):
    """`viscosity_fits.analyse` of a sweep from its run folders (as `fdm sweep --report-only`)."""
    from fdm.production.sweep import merge_results, read_sweep
    from reporting.viscosity_fits import analyse

    sw = read_sweep(os.path.join(ROOT, path))
    sw.target_steps = sw.n_steps
    return analyse(sw, merge_results(list(sw.runs), []))


def closest_approach(output, run, after):
    """Smallest surface gap (absolute) of a run's series after its discarded transient (NaN
    without it)."""
    from fdm.production.run import read_series

    p = os.path.join(ROOT, output, run, "series.csv")
    if not os.path.exists(p):
        return float("nan")
    s = read_series(p)
    keep = np.asarray(s["step"]) >= after
    g = np.asarray(s.get("min_gap", []), float)
    return float(np.nanmin(g[keep])) if g.size and keep.any() else float("nan")


def _h():
    """Element size of the sweeps' Table 1 mesh in A (the unit of the closest approach)."""
    from fdm.scene import ThreeLayer

    return ThreeLayer().h_max


def _point(a, r):
    """What the comparison needs of one run of analysis `a`: raw and corrected eta_r."""
    from reporting.viscosity_fits import corrected, run_systematic

    done = r in a.done
    out = {"run": r["run"], "n": int(r["n_particles"]), "radius": float(r["radius"]), "phi": r["phi"],
           "eta_r": r["eta_r"], "se": r["eta_r_se"], "steps": int(r["steps"]), "done": done,
           "overlaps": r["overlaps_per_step"],
           "closest": closest_approach(a.sweep.output, r["run"], int(r["discarded"])) / _h()}
    if a.sysm is not None:
        m, sd, tag = run_systematic(r, a.sysm, a.measured)
        c = corrected(r, a.sysm, a.measured)
        out.update({"sys": float(m), "sys_sd": float(sd), "tag": tag, "eta_c": c["eta_r"], "se_c": c["eta_r_se"]})
    return out


def load():
    """Both sweeps' points matched by (disks, radius), and each corrected curve's fits, from the
    run folders."""
    per = {}
    fits = {}
    for label, path in SWEEPS:
        a = _analysis(path)
        per[label] = {(int(r["n_particles"]), float(r["radius"])): _point(a, r) for r in a.results}
        fits[label] = {"raw": [_fit_line(k, q) for k, q in a.fits.items()],
                       "corrected": a.corrected_fits() if a.sysm is not None else []}
    keys = sorted(set(per[SWEEPS[0][0]]) | set(per[SWEEPS[1][0]]), key=lambda k: (k[1], k[0]))
    rows = [{"key": k, **{lab: per[lab].get(k) for lab, _ in SWEEPS}} for k in keys]
    for row in rows:
        p, t = row[SWEEPS[0][0]], row[SWEEPS[1][0]]
        if p and t:
            row["diff"] = t["eta_r"] - p["eta_r"]
            row["diff_se"] = row["diff"] / np.hypot(p["se"], t["se"])
            if "eta_c" in p and "eta_c" in t:
                row["diff_c"] = t["eta_c"] - p["eta_c"]
                row["diff_c_se"] = row["diff_c"] / np.hypot(p["se_c"], t["se_c"])
    dilute = dilute_check(per[SWEEPS[0][0]])
    fits[SWEEPS[1][0]]["with_dilute"] = _table_fits_with_dilute(rows, dilute)
    return {"rows": rows, "fits": fits, "dilute": dilute}


def dilute_check(paper_points):
    """The short table runs of the dilute points against the paper-method runs of the same
    (disks, R): eta_r difference in combined SEs; [] before the runs exist."""
    from fdm.production.sweep import merge_results, read_sweep

    sw = read_sweep(os.path.join(ROOT, DILUTE))
    out = []
    for r in merge_results(list(sw.runs), []):
        p = paper_points.get((int(r["n_particles"]), float(r["radius"])))
        if p is None or not np.isfinite(r["eta_r_se"]):
            continue
        d = r["eta_r"] - p["eta_r"]
        out.append({"n": int(r["n_particles"]), "radius": float(r["radius"]), "steps": int(r["steps"]),
                    "target": int(sw.n_steps), "eta_r": r["eta_r"], "se": r["eta_r_se"], "paper": p["eta_r"],
                    "paper_se": p["se"], "diff": d, "diff_se": d / np.hypot(r["eta_r_se"], p["se"]),
                    "overlaps": r["overlaps_per_step"], "paper_overlaps": p["overlaps"]})
    return out


def _table_fits_with_dilute(rows, dilute):
    """Fits of the finished table points plus the paper-method dilute points, where every short
    table run agrees with them within 2 combined SEs (raw, and corrected where both are)."""
    from reporting.viscosity_fits import EXPO, KD, expo, fit, kd

    P, T = (lab for lab, _ in SWEEPS)
    if not dilute or any(d["steps"] < d["target"] or abs(d["diff_se"]) > 2 for d in dilute):
        return []
    keys = {(d["n"], d["radius"]) for d in dilute}
    own = [r[T] for r in rows if r[T] and r[T]["done"]]
    if len(own) < 2:                         # the dilute points alone say nothing of the dense end
        return []
    pts = own + [r[P] for r in rows if r["key"] in keys and r[P]]
    out = []
    for key, se, what in (("eta_r", "se", "raw"), ("eta_c", "se_c", "corrected")):
        q = [p for p in pts if key in p]
        if len(q) < 3 or len(q) < len(pts):
            continue
        x, y, s_ = (np.array([p[k] for p in q]) for k in ("phi", key, se))
        for name, f in ((KD, kd), (EXPO, expo)):
            out.append(f"{what} {_fit_line(name, (f, fit(x, y, s_, f)))}")
    return out


def _fit_line(name, fq):
    from reporting.viscosity_fits import fit_text

    _, q = fq
    return f"{name}: " + (fit_text(q, "phi_m" if "KD" in name or "Krieger" in name else "b") if q else "-")
