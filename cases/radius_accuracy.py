"""Fixed-grid error of production eta_r at the other radii of Fig. 23.

`cases.production_accuracy` measured the systematic error of eta_r in A at R = 0.03 only
(R/h = 3). The viscosity curve also runs R = 0.02 (R/h = 2, N_c 10), 0.025, 0.035 and 0.04
(R/h = 4, N_c 26). Here: three configurations (SNAPSHOTS) of each sweep run at those radii, its last
checkpoint (its step is recorded; a run resumed later keeps the snapshot measured) and the
positions logged at about 1/3 and 2/3 of its steps (all after the start-up transient), solved
by fdm as in production (Table 1 mesh, h = 0.01, the run's N_c, the paper's method) and by the
boundary-fitted reference at P3, h_surface = R/10, with the Eq. 28 region integrals (A's sides
as mesh edges). Overlapping or touching pairs are pushed apart to a gap of 0.1 h first, as in
the production-accuracy case (the number moved is reported). Quantity: eta_r in A (Eq. 29),
sigma_xx - sigma_yy and eps_eff in A, fdm - reference. Per run: the mean over its snapshots
(the systematic error the sweep report removes) and their standard deviation (the spread of one
configuration's error, quoted as the uncertainty of that correction as for R = 0.03).

Each configuration is kept in runs/radius_accuracy/<name>.json (last checkpoint) or
<name>_step<k>.json (the case resumes); the report
is reports/radius_accuracy.md and reports/radius_accuracy.json (read by the sweep report).

    .venv/bin/fdm report radius_accuracy [--solve]     (``load`` the stored configurations / ``analyse``:
                                               solve what is missing, ``only`` a subset; ``render``)
"""
from __future__ import annotations

import glob
import json
import os
import time

import numpy as np

from . import _common as C
from .production_accuracy import H, save_config, ref_solve, scene, separate
from .production_accuracy_report import phi_A
from fdm.production.statistics import spread
from fdm.outputs import write_whole

STORE = os.path.join("runs", "radius_accuracy")
SWEEP = os.path.join("runs", "viscosity_curve")
#: (disks, R, N_c) of the sweep runs measured, in the order they are solved
RUNS = ((225, 0.02, 10), (150, 0.02, 10), (150, 0.04, 26), (150, 0.025, 16), (150, 0.035, 22),
        (225, 0.025, 16), (225, 0.035, 22))
COMMAND = ".venv/bin/fdm report radius_accuracy --solve"
#: configurations per run: the last checkpoint and the logged positions at k / SNAPSHOTS of its steps
SNAPSHOTS = 3


def name_of(n, R, nc):
    return f"n_particles{n}_radius{R:g}_nc{nc}"


def snapshot_steps(folder, last):
    """The earlier snapshots of a run: the logged steps nearest k / SNAPSHOTS of its last step
    (k = 1 .. SNAPSHOTS - 1), distinct and below `last`."""
    from fdm.production.checkpoint import load_positions

    logged = load_positions(folder)["steps"]
    want = [last * k / SNAPSHOTS for k in range(1, SNAPSHOTS)]
    return sorted({int(logged[np.argmin(np.abs(logged - w))]) for w in want} - {int(last)})


def file_of(n, R, nc, step=None):
    """Store path of a configuration: the last checkpoint (step None) or an earlier logged step."""
    return os.path.join(STORE, name_of(n, R, nc) + (f"_step{step}" if step is not None else "") + ".json")


def one(n, R, nc, step=None):
    """Reference P3 and fdm at h of sweep run (n, R, nc) at its last checkpoint (step None) or at
    an earlier step of its positions log; JSON-ready."""
    import fdm
    from fdm.errors import SceneError
    from fdm.production.checkpoint import load, load_positions
    from fdm.production.region import region_stress

    from .production_accuracy import solve_summary

    folder = os.path.join(SWEEP, name_of(n, R, nc))
    if step is None:
        st, _ = load(os.path.join(folder, "checkpoint.npz"))
        c0, at = st.centres, int(st.step)
    else:
        log_ = load_positions(folder)
        i = np.flatnonzero(log_["steps"] == step)
        if not len(i):
            raise SceneError(f"{folder}: step {step} is not in the positions log (logged: "
                             f"{int(log_['steps'][0])}..{int(log_['steps'][-1])})")
        c0, at = np.asarray(log_["centres"][i[0]], float), int(step)
    c, moved = separate(c0, radius=R, min_gap=0.1 * H)
    out = {"name": name_of(n, R, nc), "n": n, "radius": R, "nc": nc, "step": at, "moved": moved,
           "max_shift_over_h": float(np.abs(c - c0).max() / H), "centres": c.tolist(),
           "phi_A": phi_A(c, R)}
    out["ref_P3"] = ref_solve(c, 3, radius=R)
    sc = scene(c, nc=nc, radius=R)
    t0 = time.perf_counter()
    r = fdm.Solver(sc).solve(sc, keep_fields=True)
    out["fdm_h_off"] = {**solve_summary(r, region_stress(r)), "seconds": time.perf_counter() - t0}
    return out


def errors(d):
    ref, f = d["ref_P3"]["region"], d["fdm_h_off"]["region"]
    return {"eta_r_A": f["eta_r"] / ref["eta_r"] - 1, "dev_A": f["dev"] / ref["dev"] - 1,
            "eps_eff_A": f["eps_eff"] / ref["eps_eff"] - 1,
            "particle_dev": d["fdm_h_off"]["particle_dev"] / d["ref_P3"]["particle_dev"] - 1}


def stored():
    """Every stored configuration, run by run (in RUNS order), each run's by step."""
    out = []
    for n, R, nc in RUNS:
        paths = [file_of(n, R, nc)]
        paths += sorted(glob.glob(os.path.join(STORE, name_of(n, R, nc) + "_step*.json")))
        run = []
        for p in paths:
            if os.path.exists(p):
                with open(p) as f:
                    run.append(json.load(f))
        out += sorted(run, key=lambda d: d["step"])
    return out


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


def write(cfgs, outdir, bands=()):
    """<outdir>/radius_accuracy.md and .json from the stored configurations (``bands``: the
    R = 0.03 error by phi band of reports/production_accuracy.json, quoted for comparison)."""
    rows = [{"name": d["name"], "step": d["step"], "n": d["n"], "radius": d["radius"], "R_over_h": d["radius"] / H,
             "nc": d["nc"], "phi": d["phi_A"], **errors(d)} for d in cfgs]
    runs = by_run(cfgs)
    keep = {"h": H, "snapshots_per_run": SNAPSHOTS, "configs": rows, "runs": runs}
    write_whole(os.path.join(outdir, "radius_accuracy.json"), lambda f: json.dump(keep, f, indent=1))
    want = len(RUNS) * SNAPSHOTS
    L = ["# Fixed-grid error of eta_r at the other radii of Fig. 23\n",
         f"Regenerate: `{COMMAND}` (solves what is not in runs/radius_accuracy/; `.venv/bin/fdm report "
         "radius_accuracy` rereads it).\n",
         " ".join(__doc__.split("\n\n")[1].split()) + "\n",
         f"Measured {len(cfgs)} of {want} configurations ({len(runs)} of {len(RUNS)} runs)"
         + (" (PARTIAL)." if len(cfgs) < want else "."), "",
         "## Per run (the correction the sweep report applies)\n",
         "| run | disks | R | R/h | N_c | snapshots (steps) | phi in A | eta_r error, mean +- std | "
         "sxx - syy error | eps_eff error | particle part (whole domain) |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]

    def pm(r, k):
        sd = r[k + "_std"]
        return f"{100 * r[k]:+.2f}%" + (f" +- {100 * sd:.2f}%" if sd is not None else "")

    for r in runs:
        L.append(f"| {r['name']} | {r['n']} | {r['radius']:g} | {r['radius'] / H:.1f} | {r['nc']} | "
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
    path = os.path.join(outdir, "radius_accuracy.md")
    write_whole(path, "\n".join(L) + "\n")
    return path


def solve_missing(only=None):
    """Solve every configuration not yet in runs/radius_accuracy/ (``only``: those names), the last
    checkpoints first, then the earlier snapshots, run by run."""
    os.makedirs(STORE, exist_ok=True)
    todo = []
    for n, R, nc in RUNS:
        nm = name_of(n, R, nc)
        folder = os.path.join(SWEEP, nm)
        if only and nm not in only:
            continue
        if not os.path.exists(os.path.join(folder, "checkpoint.npz")):
            print(f"radius_accuracy: {nm}: no checkpoint, skipped", flush=True)
            continue
        todo.append((n, R, nc, None))
        last = file_of(n, R, nc)
        if os.path.exists(last):  # the snapshot measured fixes the run's length (a resumed run keeps it)
            with open(last) as f:
                step = json.load(f)["step"]
        else:
            from fdm.production.checkpoint import load as load_checkpoint
            step = int(load_checkpoint(os.path.join(folder, "checkpoint.npz"))[0].step)
        todo += [(n, R, nc, k) for k in snapshot_steps(folder, step)]
    for n, R, nc, k in sorted(todo, key=lambda t: t[3] is not None):
        p = file_of(n, R, nc, k)
        if os.path.exists(p):
            continue
        t0 = time.perf_counter()
        save_config(p, one(n, R, nc, k))
        print(f"radius_accuracy: {name_of(n, R, nc)} step {k or 'last'} in {time.perf_counter() - t0:.0f} s",
              flush=True)


def load():
    """{"configs": the stored configurations, "bands": the R = 0.03 bands of
    reports/production_accuracy.json ([] without it)} (no solve)."""
    path, bands = os.path.join(C.REPORTS, "production_accuracy.json"), []
    if os.path.exists(path):
        with open(path) as f:
            bands = json.load(f).get("eta_r_by_phi") or []
    return {"configs": stored(), "bands": bands}


def analyse(only=None):
    """`solve_missing`, then `load`."""
    solve_missing(only)
    return load()


def headline(data):
    """The eta_r-in-A error of each run (mean over its snapshots), by phi."""
    runs = sorted(by_run(data["configs"]), key=lambda r: r["phi"])
    return "eta_r in A error per run: " + ", ".join(f"{100 * r['eta_r_A']:+.1f}% (phi {r['phi']:.2f})" for r in runs)


def render(data, out_dir, made=None):
    """<out_dir>/radius_accuracy.md and .json from `load`'s data; returns the paths."""
    md = write(data["configs"], out_dir, data["bands"])
    return [md, os.path.join(out_dir, "radius_accuracy.json")]
