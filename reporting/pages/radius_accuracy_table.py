"""The page of `cases.radius_accuracy_table`: per-run systematic error of the
table-model curve, the reference's own error at the smallest gaps (P3 against P4), fdm at h/2 at
the two densest points, and where the rest lives (per-particle errors by gap and by neighbours
closer than 0.5 h). Writes reports/radius_accuracy_table.md and .json."""
from __future__ import annotations

import json
import os

import numpy as np

from fdm.production.statistics import spread

from . import _common as C
from .production_accuracy import BINS, errors
from fdm.outputs import write_whole

#: neighbours closer than 0.5 h: bins of the count
NEIGHBOUR_BINS = ((0, 0), (1, 1), (2, 99))
#: configurations pooled for the per-particle analysis
POOL_PHI = 0.35


def by_run(cfgs, key="fdm_h_table"):
    """Per run: mean and spread (ddof 1) over its snapshots of eta_r, sxx - syy and eps_eff in A."""
    runs = {}
    for d in cfgs:
        runs.setdefault(d["name"], []).append(d)
    out = []
    for name, ds in runs.items():
        E = [errors(d)[key] for d in ds]
        row = {"name": name, "n": ds[0]["n"], "radius": ds[0]["radius"], "snapshots": len(ds),
               "steps": [d["step"] for d in ds], "phi": float(np.mean([d["phi_A"] for d in ds])),
               "phi_min": min(d["phi_A"] for d in ds), "phi_max": max(d["phi_A"] for d in ds),
               "moved": float(np.mean([d["moved"] for d in ds])),
               "min_gap_run_over_h": min(d["min_gap_run_over_h"] for d in ds),
               "min_gap_over_h": min(d["min_gap_over_h"] for d in ds)}
        for k in ("eta_r_A", "dev_A", "eps_eff_A"):
            v = np.array([e[k] for e in E])
            row[k], row[k + "_std"] = float(v.mean()), (spread(v) if len(v) > 1 else None)
        out.append(row)
    return out


def _pm(m, sd):
    return f"{100 * m:+.2f}%" + (f" +- {100 * sd:.2f}%" if sd is not None else "")


def _run_lines(runs, h):
    L = ["| run | R/h | snapshots (steps) | phi in A | disks moved (mean) | smallest gap run -> solved [h] | "
         "eta_r error, mean +- std | sxx - syy error | eps_eff error |", "|---|---|---|---|---|---|---|---|---|"]
    for r in runs:
        L.append(f"| {r['name']} | {r['radius'] / h:.1f} | {r['snapshots']} ({', '.join(map(str, r['steps']))}) | "
                 f"{r['phi']:.4f} | {r['moved']:.1f} | {r['min_gap_run_over_h']:+.3f} -> {r['min_gap_over_h']:.3f} | "
                 f"{_pm(r['eta_r_A'], r['eta_r_A_std'])} | {_pm(r['dev_A'], r['dev_A_std'])} | "
                 f"{_pm(r['eps_eff_A'], r['eps_eff_A_std'])} |")
    return L


def _config_lines(cfgs):
    L = ["| run | step | moved | phi in A | eta_r ref (P3) | eta_r fdm | error | s ref / fdm |", "|---|---|---|---|---|---|---|---|"]
    for d in cfgs:
        e = errors(d)["fdm_h_table"]
        L.append(f"| {d['name']} | {d['step']} | {d['moved']} | {d['phi_A']:.4f} | {d['ref_P3']['region']['eta_r']:.4f} | "
                 f"{d['fdm_h_table']['region']['eta_r']:.4f} | {100 * e['eta_r_A']:+.2f}% | "
                 f"{d['ref_P3']['seconds']:.0f} / {d['fdm_h_table']['seconds']:.0f} |")
    return L


def fine_rows(cfgs):
    """fdm at h and h/2 with the table against the reference: errors, observed order, and the
    first-order Richardson estimate 2 f(h/2) - f(h) of eta_r in A."""
    out = []
    for d in cfgs:
        if "fdm_h2_table" not in d:
            continue
        ref, f1, f2 = (d[k]["region"]["eta_r"] for k in ("ref_P3", "fdm_h_table", "fdm_h2_table"))
        e1, e2 = f1 / ref - 1, f2 / ref - 1
        out.append({"name": d["name"], "step": d["step"], "ref": ref, "h": f1, "h2": f2, "err_h": e1, "err_h2": e2,
                    "order": float(np.log2(abs(e1 / e2))) if e2 != 0 and e1 * e2 > 0 else None,
                    "richardson": 2 * f2 - f1, "err_richardson": (2 * f2 - f1) / ref - 1,
                    "seconds_h2": d["fdm_h2_table"]["seconds"]})
    return out


def _fine_lines(rows):
    if not rows:
        return ["(not measured yet)"]
    L = ["| run | step | eta_r ref | fdm h | fdm h/2 | error h | error h/2 | observed order | Richardson 2 f(h/2) - f(h) | "
         "its error | s at h/2 |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        o = f"{r['order']:.2f}" if r["order"] is not None else "- (sign change)"
        L.append(f"| {r['name']} | {r['step']} | {r['ref']:.4f} | {r['h']:.4f} | {r['h2']:.4f} | {100 * r['err_h']:+.2f}% | "
                 f"{100 * r['err_h2']:+.2f}% | {o} | {r['richardson']:.4f} | {100 * r['err_richardson']:+.2f}% | "
                 f"{r['seconds_h2']:.0f} |")
    return L


def per_particle(cfgs, pool_phi=POOL_PHI):
    """Rigid-velocity error |U_fdm - U_ref| / max |U_ref| (and |omega| error) and stresslet error
    (``stresslet_err`` of the study's data) of every disk of the table-model solves of the
    configurations at phi >= pool_phi, binned by its smallest gap / h and by its number of
    neighbours closer than 0.5 h."""
    du, dw, ds, gap, nb = [], [], [], [], []
    for d in cfgs:
        if d["phi_A"] < pool_phi:
            continue
        e = errors(d)["fdm_h_table"]
        du += e["du"]; dw += e["dw"]; gap += d["gap_over_h"]; nb += d["near_05h"]
        ds += d.get("stresslet_err", [])        # none where no stresslets were kept
    du, dw, ds, gap, nb = map(np.asarray, (du, dw, ds, gap, nb))
    has_s = ds.size == du.size and ds.size > 0

    def stats(m, label):
        if not m.any():
            return {"bin": label, "n": 0}
        out = {"bin": label, "n": int(m.sum()), "du_med": float(np.median(du[m])), "du_p90": float(np.quantile(du[m], 0.9)),
               "du_max": float(du[m].max()), "dw_med": float(np.median(dw[m])), "dw_max": float(dw[m].max())}
        if has_s:
            out.update({"ds_mean": float(ds[m].mean()), "ds_med": float(np.median(np.abs(ds[m]))),
                        "ds_p90": float(np.quantile(np.abs(ds[m]), 0.9))})
        return out

    return {"n": int(du.size), "by_gap": [stats((gap >= lo) & (gap < hi), f"{lo:g}-{hi:g} h") for lo, hi in BINS],
            "by_neighbours": [stats((nb >= lo) & (nb <= hi), f"{lo}" if lo == hi else f">= {lo}") for lo, hi in NEIGHBOUR_BINS]}


_PCOLS = (("du_med", "du median"), ("du_p90", "du 90%"), ("du_max", "du max"), ("dw_med", "omega err median"),
          ("dw_max", "omega err max"), ("ds_mean", "stresslet err mean"), ("ds_med", "|stresslet err| median"),
          ("ds_p90", "|stresslet err| 90%"))


def _particle_lines(pp):
    L = []
    for k, what in (("by_gap", "smallest gap"), ("by_neighbours", "neighbours closer than 0.5 h")):
        cols = [c for c in _PCOLS if any(c[0] in b for b in pp[k])]
        L += ["", f"By {what} ({pp['n']} disks of the configurations at phi >= {POOL_PHI}):", "",
              "| bin | disks | " + " | ".join(h for _, h in cols) + " |", "|---" * (len(cols) + 2) + "|"]
        for b in pp[k]:
            cells = [(f"{100 * b[c]:+.2f}%" if c == "ds_mean" else f"{b[c]:.2e}") if c in b else "-" for c, _ in cols]
            L.append(f"| {b['bin']} | {b['n']} | " + " | ".join(cells) + " |")
    return L


def p4_lines(cfgs, h):
    d = next((d for d in cfgs if "ref_P4" in d), None)
    if d is None:
        return ["P3 against P4: not measured yet."]
    p3, p4 = d["ref_P3"]["region"]["eta_r"], d["ref_P4"]["region"]["eta_r"]
    return [f"The reference's own error at the smallest gaps: {d['name']} step {d['step']} (phi {d['phi_A']:.3f}, "
            f"smallest gap {d['min_gap_over_h']:.3f} h = {d['min_gap_over_h'] * h / d['radius']:.4f} R): eta_r in A "
            f"{p3:.6f} at P3, {p4:.6f} at P4, relative difference {abs(p3 / p4 - 1):.1e} "
            f"({d['ref_P3']['ndof']} / {d['ref_P4']['ndof']} dofs, {d['ref_P3']['seconds']:.0f} / {d['ref_P4']['seconds']:.0f} s)."]


def write(cfgs, outdir, q):
    """The report and JSON; ``q``: the study's quoted constants (its element size ``h``, the
    command, the design paragraph, the number of runs and the snapshot steps)."""
    h = q["h"]
    cmd, reread = q["command"], q["reread"]
    runs, fine, pp = by_run(cfgs), fine_rows(cfgs), per_particle(cfgs)
    write_whole(os.path.join(outdir, "radius_accuracy_table.json"), lambda f: json.dump({"h": h, "model": "table", "snapshot_steps": q["steps"],
                   "configs": [{"name": d["name"], "step": d["step"], "n": d["n"], "radius": d["radius"], "phi": d["phi_A"],
                                **{k: errors(d)["fdm_h_table"][k] for k in ("eta_r_A", "dev_A", "eps_eff_A")}} for d in cfgs],
                   "runs": runs, "fine": fine, "per_particle": pp}, f, indent=1))
    L = ["# Fixed-grid error of the table-model Fig. 23 runs on their own configurations\n",
         f"Regenerate: `{cmd}` (solves what is not in runs/radius_accuracy_table/; `{reread}` rereads it).\n",
         q["about"] + "\n",
         f"Measured {len(cfgs)} configurations of {len(runs)} of {q['n_runs']} runs"
         + (" (PARTIAL: the other runs have not reached their snapshot steps)." if len(runs) < q["n_runs"] else "."), "",
         f"## Per run (fdm - reference, eta_r in A; `{reread}`)\n", *_run_lines(runs, h), "",
         *p4_lines(cfgs, h), "", f"## fdm at h/2 with the table model (`{reread}`)\n", *_fine_lines(fine), "",
         f"## Where the rest lives: per-particle rigid-velocity error (`{reread}`)\n",
         "du = |U_fdm - U_ref| / max |U_ref| of the configuration; omega error absolute (eps = 0.5); stresslet error: "
         "each disk's traction moment about its centre (fdm: its ring's multipliers plus the gap tractions of its "
         "corrected pairs, `fdm.stress.particle_stresslets`; reference: the traction integral), the deviator's error "
         "along the reference's, over the configuration's mean |deviator| (mean: signed; the rest: |.|).",
         *_particle_lines(pp), "",
         "## Per configuration\n", *_config_lines(cfgs), "",
         "The std is the spread of one configuration's error over the run's snapshots (ddof 1)."]
    return C.write_lines(os.path.join(outdir, "radius_accuracy_table.md"), L)


def headline(data):
    """The eta_r-in-A error of each table-model run (mean over its snapshots), by phi."""
    return "table model, eta_r in A error per run: " + C.by_phi(by_run(data["configs"]))


def render(data, out_dir, made=None):
    """<out_dir>/radius_accuracy_table.md and .json (`write`); returns the paths."""
    return [write(data["configs"], out_dir, data["quoted"]), os.path.join(out_dir, "radius_accuracy_table.json")]
