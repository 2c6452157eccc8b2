"""Fixed-grid error of the table-model Fig. 23 runs on their own configurations.

The runs of `cases/viscosity_curve_table.toml` (the table near-contact model, N_c by the default
rule) are solved again at logged steps after the start-up transient: by fdm exactly as the run
solved them (Table 1 mesh, h = 0.01, `Lubrication(model="table")`, Eq. 28 region integrals) and
by the boundary-fitted reference at P3, h_surface = R/10, with the region integrals (A's sides as
mesh edges), as in `cases.radius_accuracy` for the paper's method. Snapshots: steps 250, 400,
550, 700, 850 and 1000 of a run whose mean phi in A is >= 0.3, steps 400, 700, 1000 otherwise
(fixed steps, so a run that goes on later keeps them; strain 6.25 at step 250). Pairs closer than
0.1 h are pushed apart to 0.1 h along their line of centres before both solve (`separate`; the
number of disks moved, the largest shift and the smallest gap before and after are kept). At the
two densest points fdm is also solved at h/2 with the table model (the observed order in h and a
Richardson estimate), and one dense configuration by the reference at P4 (its own error at the
smallest gaps). Per particle: the rigid-velocity error binned by the smallest gap / h and by the
number of neighbours closer than 0.5 h (`reporting.pages.production_accuracy.errors`).

Each configuration is kept in runs/radius_accuracy_table/<run>_step<k>.json (the case resumes);
the report is reports/radius_accuracy_table.md and reports/radius_accuracy_table.json (the keys
of reports/radius_accuracy.json; read by the sweep report of the table curve).

    .venv/bin/fdm report radius_accuracy_table [--solve]     (``load`` the stored configurations / ``analyse``:
                                               solve what is missing, ``only`` a subset; ``render``)
"""
from __future__ import annotations

import glob
import json
import os
import time

import numpy as np

from fdm.geometry import pair_gaps

from .production_accuracy import H, save_config, fdm_solve, ref_solve, separate, phi_A

STORE = os.path.join("runs", "radius_accuracy_table")
SWEEP = os.path.join("runs", "viscosity_curve_table")
#: (disks, R) of the sweep runs, densest first (the order they are solved)
RUNS = ((225, 0.035), (150, 0.04), (150, 0.035), (225, 0.03), (150, 0.03), (225, 0.025), (150, 0.025),
        (225, 0.02), (150, 0.02))
STEPS_DENSE, STEPS, DENSE_PHI = (250, 400, 550, 700, 850, 1000), (400, 700, 1000), 0.3
#: h/2 with the table at the two densest points; the reference at P4 on one dense configuration
FINE_RUNS, P4_AT = ((225, 0.035), (150, 0.04)), (150, 0.04, 1000)
MIN_GAP = 0.1 * H
COMMAND = ".venv/bin/fdm report radius_accuracy_table --solve"


def name_of(n, R):
    return f"n_particles{n}_radius{R:g}"


def file_of(n, R, step):
    return os.path.join(STORE, f"{name_of(n, R)}_step{step}.json")


def run_phi(folder, after=200):
    """Mean phi in A of a run's series after step `after` (None before it gets there)."""
    from fdm.production.run import read_series

    s = read_series(os.path.join(folder, "series.csv"))
    keep = np.asarray(s["step"]) > after
    return float(np.mean(np.asarray(s["phi"])[keep])) if keep.any() else None


def steps_of(folder):
    """The snapshot steps of a run that its positions log already holds."""
    from fdm.production.checkpoint import load_positions

    phi = run_phi(folder)
    want = STEPS_DENSE if phi is not None and phi >= DENSE_PHI else STEPS
    logged = set(int(s) for s in load_positions(folder)["steps"])
    return [s for s in want if s in logged]


def neighbours_closer(centres, radius, limit):
    """Per disk: how many others are closer than `limit` (surface gap)."""
    g = pair_gaps(np.asarray(centres, float), np.full(len(centres), radius))
    return (g < limit).sum(axis=1).tolist()


def _table():
    from fdm.lubrication import Lubrication

    return Lubrication(model="table")


def one(n, R, step, solvers):
    """The reference P3 (P4 too at `P4_AT`) and fdm with the table at h (and h/2 on `FINE_RUNS`)
    of one logged configuration; JSON-ready."""
    from fdm.production.checkpoint import load_positions

    log_ = load_positions(os.path.join(SWEEP, name_of(n, R)))
    c0 = np.asarray(log_["centres"][int(np.flatnonzero(log_["steps"] == step)[0])], float)
    c, moved = separate(c0, radius=R, min_gap=MIN_GAP)
    g0, g1 = (pair_gaps(x, np.full(len(x), R)) for x in (c0, c))
    out = {"name": name_of(n, R), "n": n, "radius": R, "step": int(step), "moved": moved,
           "max_shift_over_h": float(np.abs(c - c0).max() / H), "centres": c.tolist(), "phi_A": phi_A(c, R),
           "min_gap_run_over_h": float(g0.min() / H), "min_gap_over_h": float(g1.min() / H),
           "gap_over_h": (g1.min(axis=1) / H).tolist(), "near_05h": neighbours_closer(c, R, 0.5 * H)}
    out["ref_P3"] = ref_solve(c, 3, radius=R)
    if (n, R, step) == P4_AT:
        out["ref_P4"] = ref_solve(c, 4, radius=R)
    key = (n, R)
    solvers.setdefault(key, {})
    out["fdm_h_table"] = fdm_solve(c, None, "h", _table, solvers[key], radius=R)
    if key in FINE_RUNS:
        out["fdm_h2_table"] = fdm_solve(c, None, "h/2", _table, solvers[key], radius=R)
    return out


def stored():
    """Every stored configuration, run by run (RUNS order), by step."""
    out = []
    for n, R in RUNS:
        run = [json.load(open(p)) for p in glob.glob(os.path.join(STORE, name_of(n, R) + "_step*.json"))]
        out += sorted(run, key=lambda d: d["step"])
    return out


def solve_missing(only=None):
    """Solve every snapshot not yet stored (runs in RUNS order, steps in order)."""
    os.makedirs(STORE, exist_ok=True)
    solvers = {}
    for n, R in RUNS:
        folder = os.path.join(SWEEP, name_of(n, R))
        if (only and name_of(n, R) not in only) or not os.path.exists(os.path.join(folder, "positions.npz")):
            continue
        for step in steps_of(folder):
            p = file_of(n, R, step)
            if os.path.exists(p):
                continue
            t0 = time.perf_counter()
            save_config(p, one(n, R, step, solvers))
            print(f"radius_accuracy_table: {name_of(n, R)} step {step} in {time.perf_counter() - t0:.0f} s", flush=True)


#: what the page quotes (`reporting.registry`): the element size and the design (the commands,
#: the second paragraph of this docstring, the number of runs and the snapshot steps)
QUOTED = {"h": H, "command": COMMAND, "reread": ".venv/bin/fdm report radius_accuracy_table",
          "about": " ".join(__doc__.split("\n\n")[1].split()), "n_runs": len(RUNS),
          "steps": {"dense (phi >= %g)" % DENSE_PHI: STEPS_DENSE, "other": STEPS}}


def load():
    """{"configs": every stored configuration, each with the per-disk stresslet errors of the
    table-model solve (``stresslet_err``, `stresslet_errors`)} (no solve)."""
    configs = stored()
    for d in configs:
        d["stresslet_err"] = stresslet_errors(d)
    return {"configs": configs}


def analyse(only=None):
    """`solve_missing` (``only``: those run names), then `load`."""
    solve_missing(only)
    return load()


def stresslet_errors(d, key="fdm_h_table"):
    """Per disk: the signed error of its stresslet deviator along the reference's,
    (dev_fdm - dev_ref) . dev_ref / |dev_ref| / mean |dev_ref| (`fdm.stress.particle_stresslets`);
    [] where the configuration was solved before the stresslets were kept."""
    if "stresslet_dev" not in d[key] or "stresslet_dev" not in d["ref_P3"]:
        return []
    f, r = np.asarray(d[key]["stresslet_dev"]), np.asarray(d["ref_P3"]["stresslet_dev"])
    nr = np.hypot(r[:, 0], r[:, 1])
    return (np.einsum("ij,ij->i", f - r, r) / np.maximum(nr, 1e-300) / nr.mean()).tolist()
