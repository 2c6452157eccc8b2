"""Fixed-grid error of production eta_r at the other radii of Fig. 23 (issue 13).

`cases.production_accuracy` measured the systematic error of eta_r in A at R = 0.03 only
(R/h = 3). The viscosity curve also runs R = 0.02 (R/h = 2, N_c 10), 0.025, 0.035 and 0.04
(R/h = 4, N_c 26). Here: the last checkpoint of each sweep run at those radii (its step is
recorded; a run resumed later keeps the snapshot measured), solved
by fdm as in production (Table 1 mesh, h = 0.01, the run's N_c, the paper's method) and by the
boundary-fitted reference at P3, h_surface = R/10, with the Eq. 28 region integrals (A's sides
as mesh edges). Overlapping or touching pairs are pushed apart to a gap of 0.1 h first, as in
the production-accuracy case (the number moved is reported). Quantity: eta_r in A (Eq. 29),
sigma_xx - sigma_yy and eps_eff in A, fdm - reference.

Each configuration is kept in runs/radius_accuracy/<name>.json (the case resumes); the report
is reports/radius_accuracy.md and reports/radius_accuracy.json (read by the sweep report).

    .venv/bin/python -m cases.radius_accuracy [--only NAME,...] [--report-only]
"""
from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

from .production_accuracy import H, _save, ref_solve, scene, separate
from .production_accuracy_report import phi_A

STORE = os.path.join("runs", "radius_accuracy")
SWEEP = os.path.join("runs", "viscosity_curve")
#: (disks, R, N_c) of the sweep runs measured, in the order they are solved
RUNS = ((225, 0.02, 10), (150, 0.02, 10), (150, 0.04, 26), (150, 0.025, 16), (150, 0.035, 22),
        (225, 0.025, 16), (225, 0.035, 22))
COMMAND = ".venv/bin/python -m cases.radius_accuracy"


def name_of(n, R, nc):
    return f"n_particles{n}_radius{R:g}_nc{nc}"


def one(n, R, nc):
    """Reference P3 and fdm at h of the last checkpoint of sweep run (n, R, nc); JSON-ready."""
    import fdm
    from fdm.production.checkpoint import load
    from fdm.production.region import region_stress

    from .production_accuracy import _summary

    st, _ = load(os.path.join(SWEEP, name_of(n, R, nc), "checkpoint.npz"))
    c, moved = separate(st.centres, radius=R, min_gap=0.1 * H)
    out = {"name": name_of(n, R, nc), "n": n, "radius": R, "nc": nc, "step": int(st.step), "moved": moved,
           "max_shift_over_h": float(np.abs(c - st.centres).max() / H), "centres": c.tolist(),
           "phi_A": phi_A(c, R)}
    out["ref_P3"] = ref_solve(c, 3, radius=R)
    sc = scene(c, nc=nc, radius=R)
    t0 = time.perf_counter()
    r = fdm.Solver(sc).solve(sc, keep_fields=True)
    out["fdm_h_off"] = {**_summary(r, region_stress(r)), "seconds": time.perf_counter() - t0}
    return out


def errors(d):
    ref, f = d["ref_P3"]["region"], d["fdm_h_off"]["region"]
    return {"eta_r_A": f["eta_r"] / ref["eta_r"] - 1, "dev_A": f["dev"] / ref["dev"] - 1,
            "eps_eff_A": f["eps_eff"] / ref["eps_eff"] - 1,
            "particle_dev": d["fdm_h_off"]["particle_dev"] / d["ref_P3"]["particle_dev"] - 1}


def stored():
    out = []
    for n, R, nc in RUNS:
        p = os.path.join(STORE, name_of(n, R, nc) + ".json")
        if os.path.exists(p):
            with open(p) as f:
                out.append(json.load(f))
    return out


def write(cfgs, outdir="reports"):
    """reports/radius_accuracy.md and .json from the stored configurations."""
    sysm_path = os.path.join(outdir, "production_accuracy.json")
    bands = []
    if os.path.exists(sysm_path):
        with open(sysm_path) as f:
            bands = json.load(f).get("eta_r_by_phi") or []
    rows = [{"name": d["name"], "n": d["n"], "radius": d["radius"], "R_over_h": d["radius"] / H, "nc": d["nc"],
             "phi": d["phi_A"], **errors(d)} for d in cfgs]
    with open(os.path.join(outdir, "radius_accuracy.json"), "w") as f:
        json.dump({"h": H, "configs": rows}, f, indent=1)
    L = ["# Fixed-grid error of eta_r at the other radii of Fig. 23\n",
         f"Regenerate: `{COMMAND}` (solves what is not in runs/radius_accuracy/; `--report-only` rereads it).\n",
         " ".join(__doc__.split("\n\n")[1].split()) + "\n",
         f"Measured {len(cfgs)} of {len(RUNS)} configurations" + (" (PARTIAL)." if len(cfgs) < len(RUNS) else "."), "",
         "| configuration (last checkpoint of) | disks | R | R/h | N_c | step | moved | phi in A | eta_r ref (P3) "
         "| eta_r fdm | eta_r error | sxx - syy error | eps_eff error | particle part (whole domain) | s ref / fdm |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for d, r in zip(cfgs, rows):
        L.append(f"| {d['name']} | {d['n']} | {d['radius']:g} | {r['R_over_h']:.1f} | {d['nc']} | {d['step']} | "
                 f"{d['moved']} | {r['phi']:.4f} | {d['ref_P3']['region']['eta_r']:.4f} | "
                 f"{d['fdm_h_off']['region']['eta_r']:.4f} | {100 * r['eta_r_A']:+.2f}% | {100 * r['dev_A']:+.2f}% | "
                 f"{100 * r['eps_eff_A']:+.2f}% | {100 * r['particle_dev']:+.2f}% | "
                 f"{d['ref_P3']['seconds']:.0f} / {d['fdm_h_off']['seconds']:.0f} |")
    if bands:
        L += ["", "For comparison, R = 0.03 (R/h = 3, `reports/production_accuracy.md`), eta_r in A by phi band: "
              + "; ".join(f"phi {b['phi_min']:.2f}-{b['phi_max']:.2f}: {100 * b['mean']:+.2f}% +- {100 * b['std']:.2f}% "
                          f"({b['n']} configurations)" for b in bands) + "."]
    L += ["", "One configuration per run: a single snapshot, so the spread between snapshots of one run (at R = 0.03 "
          "about 1% at phi 0.3, 0.2% at phi 0.2) is not measured here."]
    path = os.path.join(outdir, "radius_accuracy.md")
    with open(path, "w") as f:
        f.write("\n".join(L) + "\n")
    return path


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", help="comma-separated configuration names")
    ap.add_argument("--report-only", action="store_true")
    a = ap.parse_args(argv)
    if not a.report_only:
        os.makedirs(STORE, exist_ok=True)
        only = set(a.only.split(",")) if a.only else None
        for n, R, nc in RUNS:
            nm = name_of(n, R, nc)
            p = os.path.join(STORE, nm + ".json")
            if os.path.exists(p) or (only and nm not in only):
                continue
            if not os.path.exists(os.path.join(SWEEP, nm, "checkpoint.npz")):
                print(f"radius_accuracy: {nm}: no checkpoint, skipped", flush=True)
                continue
            t0 = time.perf_counter()
            _save(p, one(n, R, nc))
            print(f"radius_accuracy: {nm} in {time.perf_counter() - t0:.0f} s", flush=True)
    print("wrote", write(stored()))


if __name__ == "__main__":
    main()
