"""The page of the fixed-grid error of production eta_r at the other radii of Fig. 23 (the study:
`cases.radius_accuracy`): reports/radius_accuracy.md and reports/radius_accuracy.json (read by the
sweep report), with the errors of each stored configuration and their mean per run.
The settings, command and description it quotes come with the study's data (``data["quoted"]``).
"""
from __future__ import annotations

import json
import os

import numpy as np

from fdm.production.statistics import spread
from fdm.outputs import write_whole

from . import _common as C


def errors(d):
    ref, f = d["ref_P3"]["region"], d["fdm_h_off"]["region"]
    return {"eta_r_A": f["eta_r"] / ref["eta_r"] - 1, "dev_A": f["dev"] / ref["dev"] - 1,
            "eps_eff_A": f["eps_eff"] / ref["eps_eff"] - 1,
            "particle_dev": d["fdm_h_off"]["particle_dev"] / d["ref_P3"]["particle_dev"] - 1}


def by_run(cfgs):
    """Per run: mean and standard deviation over its snapshots of each error (`errors`)."""
    runs = {}
    for d in cfgs:
        runs.setdefault(d["name"], []).append(d)
    out = []
    for name, ds in runs.items():
        e = [errors(d) for d in ds]
        row = {"name": name, "n": ds[0]["n"], "radius": ds[0]["radius"], "nc": ds[0]["nc"],
               "snapshots": len(ds), "steps": [d["step"] for d in ds],
               "phi": float(np.mean([d["phi_A"] for d in ds]))}
        for k in e[0]:
            v = np.array([x[k] for x in e])
            row[k] = float(v.mean())
            row[k + "_std"] = spread(v) if len(v) > 1 else None
        out.append(row)
    return out


def write(cfgs, outdir, q, bands=()):
    """<outdir>/radius_accuracy.md and .json from the stored configurations (``q``: the study's
    quoted constants; ``bands``: the R = 0.03 error by phi band of reports/production_accuracy.json,
    quoted for comparison)."""
    h = q["h"]
    rows = [{"name": d["name"], "step": d["step"], "n": d["n"], "radius": d["radius"], "R_over_h": d["radius"] / h,
             "nc": d["nc"], "phi": d["phi_A"], **errors(d)} for d in cfgs]
    runs = by_run(cfgs)
    keep = {"h": h, "snapshots_per_run": q["snapshots"], "configs": rows, "runs": runs}
    write_whole(os.path.join(outdir, "radius_accuracy.json"), lambda f: json.dump(keep, f, indent=1))
    want = len(q["runs"]) * q["snapshots"]
    L = ["# Fixed-grid error of eta_r at the other radii of Fig. 23\n",
         f"Regenerate: `{q['command']}` (solves what is not in runs/radius_accuracy/; `.venv/bin/fdm report "
         "radius_accuracy` rereads it).\n",
         " ".join(q["about"].split()) + "\n",
         f"Measured {len(cfgs)} of {want} configurations ({len(runs)} of {len(q['runs'])} runs)"
         + (" (PARTIAL)." if len(cfgs) < want else "."), "",
         "## Per run (the correction the sweep report applies)\n",
         "| run | disks | R | R/h | N_c | snapshots (steps) | phi in A | eta_r error, mean +- std | "
         "sxx - syy error | eps_eff error | particle part (whole domain) |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]

    def pm(r, k):
        sd = r[k + "_std"]
        return f"{100 * r[k]:+.2f}%" + (f" +- {100 * sd:.2f}%" if sd is not None else "")

    for r in runs:
        L.append(f"| {r['name']} | {r['n']} | {r['radius']:g} | {r['radius'] / h:.1f} | {r['nc']} | "
                 f"{r['snapshots']} ({', '.join(map(str, r['steps']))}) | {r['phi']:.4f} | {pm(r, 'eta_r_A')} | "
                 f"{pm(r, 'dev_A')} | {pm(r, 'eps_eff_A')} | {pm(r, 'particle_dev')} |")
    L += ["", "## Per configuration\n",
          "| run | step | moved | phi in A | eta_r ref (P3) | eta_r fdm | eta_r error | sxx - syy error | "
          "eps_eff error | particle part (whole domain) | s ref / fdm |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]
    for d, r in zip(cfgs, rows):
        L.append(f"| {d['name']} | {d['step']} | {d['moved']} | {r['phi']:.4f} | "
                 f"{d['ref_P3']['region']['eta_r']:.4f} | {d['fdm_h_off']['region']['eta_r']:.4f} | "
                 f"{100 * r['eta_r_A']:+.2f}% | {100 * r['dev_A']:+.2f}% | {100 * r['eps_eff_A']:+.2f}% | "
                 f"{100 * r['particle_dev']:+.2f}% | {d['ref_P3']['seconds']:.0f} / {d['fdm_h_off']['seconds']:.0f} |")
    if bands:
        L += ["", "For comparison, R = 0.03 (R/h = 3, `reports/production_accuracy.md`), eta_r in A by phi band: "
              + "; ".join(f"phi {b['phi_min']:.2f}-{b['phi_max']:.2f}: {100 * b['mean']:+.2f}% +- {100 * b['std']:.2f}% "
                          f"({b['n']} configurations)" for b in bands) + "."]
    L += ["", "The std is the spread of one configuration's error (ddof 1), quoted as the uncertainty of the run's "
          "correction as the R = 0.03 bands are; it is conservative (the mean of the snapshots is known to about "
          "std / sqrt(snapshots) if they are independent). A run with one snapshot takes the R = 0.03 spread at its phi "
          "in the sweep report. Earlier snapshots come from the positions log (stored in single precision, "
          "3e-8 from the checkpoint's centres)."]
    return C.write_lines(os.path.join(outdir, "radius_accuracy.md"), L)


def headline(data):
    """The eta_r-in-A error of each run (mean over its snapshots), by phi."""
    return "eta_r in A error per run: " + C.by_phi(by_run(data["configs"]))


def render(data, out_dir, made=None):
    """<out_dir>/radius_accuracy.md and .json from `load`'s data; returns the paths."""
    md = write(data["configs"], out_dir, data["quoted"], data["bands"])
    return [md, os.path.join(out_dir, "radius_accuracy.json")]
