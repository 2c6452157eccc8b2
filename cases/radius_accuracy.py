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
                                               solve what is missing, ``only`` a subset; the page:
                                               `reporting.pages.radius_accuracy`)
"""
from __future__ import annotations

import glob
import json
import os
import time

import numpy as np

from . import _common as C
from .production_accuracy import H, phi_A, save_config, ref_solve, scene, separate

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


#: what the page quotes (`reporting.registry`): the settings, the command and the description
#: (the second paragraph of this docstring)
QUOTED = {"h": H, "runs": RUNS, "command": COMMAND, "snapshots": SNAPSHOTS, "about": __doc__.split("\n\n")[1]}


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
