"""Particle descriptions side by side: the paper's ring (Eq. 18) against rings with a held
interior (`fdm.description`), fdm only, on every gauge whose reference is known or stored.

Gauges (each an error against an independent reference):

- section5: the Section 5 test (fixed disk R = 0.05, pure strain, default N_c) on 50, 100 and
  200 elements per side, the error of the particle contribution (`cases._common`) against the
  converged boundary-fitted reference;
- exact: the exact cylinder-in-strain solution as boundary data, the bulk deviatoric stress
  against the exact value (`cases.exact_strain`);
- rotation: the Section 5 test on 50x50 with the first point turned by theta, the spread of the
  error over theta (rotation invariance, Fig. 7);
- array: the square array of cylinders (one fixed disk per periodic cell, mean velocity 1)
  at phi 0.05-0.6 and R/h 3, 6 and 10, and on grids 50, 100 (200 at two phi), the drag against
  the boundary-integral values of Barnett et al. (2018), ../shared/anchors/square_array_drag.md;
- random: 30 fixed disks at phi 0.2 in the periodic cell (`cases.periodic_array.random_scene`),
  the per-disk force against the boundary-fitted periodic reference (P3, solved once and kept in
  runs/particle_description/reference_random.json);
- pairs: the free pair of `cases.near_contact` at R/h 1.5-10 and gaps 4 h to 0.1 h (references
  stored in runs/near_contact/rows.json), the separation-velocity error;
- snapshots: the 36 stored Fig. 23 configurations of the table-model runs
  (runs/radius_accuracy_table, reference P3 with the Eq. 28 region integrals), eta_r in A,
  no near-contact model (the table was measured for the ring).

Each layout's numbers are kept in runs/particle_description/<layout>.json (resumable per gauge).

    .venv/bin/python -m cases.particle_description [--layouts NAME,...] [--gauges G,...]
"""
from __future__ import annotations

import argparse
import glob
import json
import math
import os
import time

import numpy as np

from fdm.description import DESCRIPTIONS, Description

from . import _common as C

STORE = os.path.join(C.REPO, "runs", "particle_description")
COMMAND = ".venv/bin/python -m cases.particle_description"

#: drag D = F / (eta U) of the square array, the BIE2D driver output (anchors/square_array_drag.md)
BIE = {0.05: 15.5578223189026, 0.10: 24.8316752488511, 0.20: 51.5269489618012, 0.30: 102.881303670066,
       0.40: 217.894314721993, 0.50: 532.548118462765, 0.60: 1763.57311251743}
ARRAY_R_OVER_H = (3, 6, 10)
ARRAY_GRIDS, ARRAY_FINE = (50, 100), (200, (0.2, 0.5))
SECTION5_GRIDS, EXACT_GRIDS = (50, 100, 200), (50, 100)
THETAS = tuple(np.linspace(0.0, 0.5, 6))          # radians, the first point turned by theta
RANDOM_GRIDS = (50, 100)
PAIR_GAPS = (4.0, 2.0, 1.0, 0.5, 0.25, 0.1)
SNAPSHOTS = os.path.join(C.REPO, "runs", "radius_accuracy_table")
GAUGES = ("section5", "exact", "rotation", "array", "random", "pairs", "snapshots")
#: gauges with the table near-contact model (need the description's table, `cases.near_contact_table`)
TABLE_GAUGES = ("pairs_table", "snapshots_table")

#: the layouts measured: the paper's ring and rings with a held interior (`fdm.description`; the
#: presets of `fdm.description.DESCRIPTIONS` as they are)
LAYOUTS = (
    DESCRIPTIONS["ring"],
    DESCRIPTIONS["inner"],
    Description("inner_d1.5", depths=(1.5,)),
    Description("inner_d2", depths=(2.0,)),
    Description("inner_d1_n0.5", depths=(1.0,), density=0.5),
    DESCRIPTIONS["two_inner"],
    Description("half", fractions=(0.5,)),
    DESCRIPTIONS["ring1.25"],
    Description("ring1.5", ring_density=1.5),
    Description("ring1.25_d1_n0.5", depths=(1.0,), density=0.5, ring_density=1.25),
    Description("ring1.25_d1.5_n0.5", depths=(1.5,), density=0.5, ring_density=1.25),
    Description("ring1.25_d2_n0.5", depths=(2.0,), density=0.5, ring_density=1.25),
    Description("ring1.25_half", fractions=(0.5,), ring_density=1.25),
    Description("ring1.25_i0.05", ring_density=1.25, inset=0.05),
    Description("ring1.25_i0.025", ring_density=1.25, inset=0.025),
    Description("ring1.25_i0.1", ring_density=1.25, inset=0.1),
    Description("ring1.5_i0.1", ring_density=1.5, inset=0.1),
    Description("ring1.5_i0.2", ring_density=1.5, inset=0.2),
    DESCRIPTIONS["ring1.25_b1.5"],
    DESCRIPTIONS["ring1.25_i0.05_b1.5"],
    DESCRIPTIONS["ring1.25_i0.05_b2"],
    DESCRIPTIONS["ring1.25_c1.5"],
    DESCRIPTIONS["ring1.25_i0.05_b2_c1.5"],
    DESCRIPTIONS["ring1.25_i0.025_b2_c1.5"],
)
BY_NAME = {d.name: d for d in LAYOUTS}


# ----------------------------------------------------------------------------------- gauges
class _Solvers(dict):
    """One `fdm.Solver` per fixed part (mesh, fluid, flow), built on first use."""

    def solve(self, scene, **kw):
        import fdm
        from fdm.assemble import fixed_key

        key = fixed_key(scene)
        if key not in self:
            self[key] = fdm.Solver(scene)
        return self[key].solve(scene, **kw)


def section5(desc, solvers):
    """Error of the particle contribution of the Section 5 test per grid (default N_c)."""
    from fdm.scenes import paper_single

    out = {}
    for g in SECTION5_GRIDS:
        t0 = time.perf_counter()
        r = solvers.solve(paper_single(grid=g, nc=None).replace(description=desc), keep_fields=False)
        out[str(g)] = {"err": C.particle_error(float(r.bulk_stress[0, 0])), "nc": r.info["nc"][0],
                       "n_interior": r.info["n_interior"], "wall": time.perf_counter() - t0}
    return out


def exact(desc, solvers):
    """Bulk deviatoric stress against the exact cylinder-in-strain value per grid."""
    from . import exact_strain as E

    want, s_xx = E.exact_bulk_dev()
    out = {}
    for g in EXACT_GRIDS:
        r = solvers.solve(E.scene(g).replace(description=desc), split=False, keep_fields=False)
        dev = 0.5 * float(r.bulk_stress[0, 0] - r.bulk_stress[1, 1])
        out[str(g)] = {"err": (dev - want) / s_xx}
    return out


def rotation(desc, solvers, grid=50):
    """The Section 5 error with the first point turned by each of `THETAS` (Fig. 7)."""
    from fdm.scenes import paper_single

    errs = [C.particle_error(float(solvers.solve(paper_single(grid=grid, nc=None, theta=float(t)).replace(
        description=desc), keep_fields=False).bulk_stress[0, 0])) for t in THETAS]
    return {"grid": grid, "thetas": list(THETAS), "err": errs, "spread": float(np.ptp(errs))}


def _drag(desc, solvers, phi, grid):
    from fdm.scenes import periodic_array

    t0 = time.perf_counter()
    r = solvers.solve(periodic_array(phi, grid=grid).replace(description=desc), keep_fields=False)
    R = math.sqrt(phi / math.pi)
    return {"grid": grid, "r_over_h": R * grid, "nc": r.info["nc"][0], "n_interior": r.info["n_interior"],
            "drag": float(r.force[0, 0]), "err": float(r.force[0, 0]) / BIE[phi] - 1.0,
            "wall": time.perf_counter() - t0, "n_unknowns": r.info["n_unknowns"]}


def array(desc, solvers):
    """Square-array drag errors: at R/h close to each of `ARRAY_R_OVER_H` (grid = round(R/h / R))
    and on the fixed grids."""
    by_rh, by_grid = {}, {}
    for phi in BIE:
        R = math.sqrt(phi / math.pi)
        by_rh[str(phi)] = {str(t): _drag(desc, solvers, phi, max(4, round(t / R))) for t in ARRAY_R_OVER_H}
        grids = ARRAY_GRIDS + ((ARRAY_FINE[0],) if phi in ARRAY_FINE[1] else ())
        by_grid[str(phi)] = {str(g): _drag(desc, solvers, phi, g) for g in grids}
    return {"by_r_over_h": by_rh, "by_grid": by_grid}


def random_reference():
    """Per-disk forces of the 30-disk random periodic cell by the boundary-fitted periodic
    reference at P3 (solved once, then read from the store)."""
    path = os.path.join(STORE, "reference_random.json")
    if os.path.exists(path):
        with open(path) as f:
            return json.load(f)
    from bfm_reference import periodic as bp

    from .periodic_array import random_scene

    t0 = time.perf_counter()
    ref = bp.solve(random_scene(RANDOM_GRIDS[0]), order=3)
    out = {"force": np.asarray(ref.force).tolist(), "order": 3, "ndof": int(ref.info["ndof"]),
           "wall": time.perf_counter() - t0}
    _write(path, out)
    return out


def random(desc, solvers):
    """rms and max per-disk force error of the random cell, over the mean force magnitude."""
    from .periodic_array import random_scene

    F_ref = np.asarray(random_reference()["force"])
    scale = float(np.mean(np.hypot(*F_ref.T)))
    out = {}
    for g in RANDOM_GRIDS:
        sc = random_scene(g)
        r = solvers.solve(sc.replace(description=desc), keep_fields=False)
        e = np.hypot(*(np.asarray(r.force) - F_ref).T) / scale
        out[str(g)] = {"rms": float(np.sqrt(np.mean(e ** 2))), "max": float(e.max()),
                       "total": float(np.asarray(r.force)[:, 0].sum() / F_ref[:, 0].sum() - 1.0),
                       "r_over_h": float(sc.radii[0] * g)}
    return out


def pairs(desc, solvers, lubrication=False):
    """The free pair of `cases.near_contact` at every stored (R, grid, gap) with a reference,
    line of centres along x: the separation-velocity error (no near-contact model, or
    `lubrication`); beside it the ring's stored error with the same model."""
    from .near_contact import kinematics, scene

    with open(os.path.join(C.REPO, "runs", "near_contact", "rows.json")) as f:
        rows = json.load(f)
    out = []
    for row in rows:
        if "ref" not in row or row["angle"] != 0.0 or row["gap_h"] not in PAIR_GAPS:
            continue
        sc = scene(row["radius"], row["grid"], 0.0, row["gap"], lubrication=lubrication).replace(description=desc)
        r = solvers.solve(sc, keep_fields=False)
        k, rf = kinematics(r.rigid, 0.0), row["ref"]
        out.append({"r_over_h": row["radius"] * row["grid"], "grid": row["grid"], "gap_h": row["gap_h"],
                    "err_n": (k["vn"] - rf["vn"]) / math.hypot(rf["vn"], rf["vt"]),
                    "err_n_ring": row["table" if lubrication else "off"]["err_n"]})
    return out


def _table_model():
    from fdm.lubrication import Lubrication

    return Lubrication(model="table")


def pairs_table(desc, solvers):
    """`pairs` with the table near-contact model measured for the description."""
    return pairs(desc, solvers, lubrication=_table_model())


def snapshots_table(desc, solvers):
    """`snapshots` with the table near-contact model measured for the description (the model the
    production runs use)."""
    return snapshots(desc, solvers, lubrication=_table_model())


def snapshots(desc, solvers, lubrication=False):
    """eta_r in A of every stored Fig. 23 snapshot (no near-contact model, or `lubrication`)
    against its P3 reference; the ring with the table model as the runs solved it, from the
    store."""
    from fdm.production.region import region_stress
    from fdm.stress import particle_stresslets

    from .production_accuracy import stresslet_deviator, scene
    from .radius_accuracy_table import stresslet_errors

    out = []
    for p in sorted(glob.glob(os.path.join(SNAPSHOTS, "*_step*.json"))):
        with open(p) as f:
            d = json.load(f)
        sc = scene(d["centres"], radius=d["radius"], lubrication=lubrication).replace(description=desc)
        t0 = time.perf_counter()
        r = solvers.solve(sc, keep_fields=True)
        wall = time.perf_counter() - t0
        eta, ref = float(region_stress(r).eta_r), d["ref_P3"]["region"]["eta_r"]
        mine = {**d, "fdm": {"stresslet_dev": stresslet_deviator(particle_stresslets(r))}}
        out.append({"name": d["name"], "n": d["n"], "radius": d["radius"], "step": d["step"], "phi_A": d["phi_A"],
                    "eta_r": eta, "eta_r_ref": ref, "err": eta / ref - 1.0,
                    "err_table": d["fdm_h_table"]["region"]["eta_r"] / ref - 1.0, "wall": wall,
                    "n_interior": r.info["n_interior"],
                    # per disk: signed stresslet error (`stresslet_errors`), smallest gap / h and
                    # neighbours closer than 0.5 h, the ring + table run's error beside it
                    "stresslet_err": np.round(stresslet_errors(mine, "fdm"), 6).tolist(),
                    "stresslet_err_table": np.round(stresslet_errors(d, "fdm_h_table"), 6).tolist(),
                    "gap_over_h": np.round(d["gap_over_h"], 4).tolist(), "near_05h": d["near_05h"]})
        r = None
    return out


#: the stored production configurations (runs/production_accuracy/: R = 0.03, 12) and the Fig. 23
#: radius-accuracy ones (runs/radius_accuracy/: R = 0.02-0.04, 21), each with its P3 reference
CONFIGS = (("production_accuracy", os.path.join(C.REPO, "runs", "production_accuracy")),
           ("radius_accuracy", os.path.join(C.REPO, "runs", "radius_accuracy")))


def configs(desc, solvers, lubrication=False):
    """eta_r in A of the 12 + 21 stored production / radius-accuracy configurations against their
    P3 references (fdm only: the references are stored), N_c by the description's rule; the
    stored fdm of the paper's method (at the N_c it was solved with) beside it."""
    from fdm.production.region import region_stress

    from .production_accuracy import R, scene

    out = []
    for study, folder in CONFIGS:
        for p in sorted(glob.glob(os.path.join(folder, "*.json"))):
            with open(p) as f:
                d = json.load(f)
            radius = d.get("radius", R)
            sc = scene(d["centres"], radius=radius, lubrication=lubrication, split=False).replace(description=desc)
            t0 = time.perf_counter()
            r = solvers.solve(sc, keep_fields=True)
            wall = time.perf_counter() - t0
            eta, ref = float(region_stress(r).eta_r), d["ref_P3"]["region"]["eta_r"]
            out.append({"study": study, "name": d["name"], "n": d["n"], "radius": radius, "nc": sorted(set(r.info["nc"])),
                        "phi_A": d.get("phi_A"), "eta_r": eta, "eta_r_ref": ref, "err": eta / ref - 1.0,
                        "err_stored_paper": d["fdm_h_off"]["region"]["eta_r"] / ref - 1.0,
                        "nc_stored": d.get("nc"), "wall": wall, "n_interior": r.info["n_interior"]})
            r = None
    return out


def configs_table(desc, solvers):
    """`configs` with the table near-contact model measured for the description."""
    return configs(desc, solvers, lubrication=_table_model())


#: the stored trajectories of the remeshed reference (`cases.dynamic_crosscheck`)
DYNAMIC = os.path.join(C.REPO, "runs", "reports", "dynamic_crosscheck.json")


def _stored_array(a):
    """An array as the report store writes it ({'__ndarray__': flat list, 'dtype', 'shape'})."""
    return np.asarray(a["__ndarray__"], dtype=a["dtype"]).reshape(a["shape"])


def dynamic(desc, solvers, lubrication=False):
    """The trajectories of `cases.dynamic_crosscheck` (a pair through near contact, five disks)
    stepped by fdm with the description, against the stored trajectories of the reference
    remeshed every step: the largest position difference over the largest displacement."""
    import fdm
    from fdm.production.dynamics import State

    from . import dynamic_crosscheck as D

    with open(DYNAMIC) as f:
        stored = json.load(f)["data"]
    out = {}
    for key, centres in (("pair", D.PAIR), ("five", D.five_centres())):
        pr = _stored_array(stored[key]["pr"])
        scene0 = D.scene_of(State.initial(np.asarray(centres, float)), 100).replace(description=desc,
                                                                                   lubrication=lubrication or None)
        solver = fdm.Solver(scene0)
        pf, _, sec = D.trajectory(lambda sc: solver.solve(sc.replace(description=desc, lubrication=lubrication or None),
                                                          keep_fields=False), centres, pr.shape[0] - 1)
        disp = np.linalg.norm(pr[-1] - pr[0], axis=1).max()
        dmax = np.linalg.norm(pf - pr, axis=2).max()
        out[key] = {"rel_diff": float(dmax / disp), "max_diff": float(dmax), "displacement": float(disp),
                    "rel_diff_ring_stored": float(stored[key]["rel_diff"]), "s_per_step": float(np.median(sec)),
                    "n_steps": int(pr.shape[0] - 1)}
    return out


def concentrated_table(desc, solvers, n_steps=200):
    """The concentrated cross-check (`cases.concentrated_crosscheck`: 30 free disks in a strip,
    200 steps, 100x100) stepped by fdm with the description and its table near-contact model,
    against the stored trajectory of the reference remeshed every step: eta_r of the box (mean
    over the steps) and the position difference over R at the end; the ring's stored table run
    beside it."""
    import fdm
    from fdm.production.dynamics import State

    from . import concentrated_crosscheck as CC

    with np.load(os.path.join(C.REPO, CC.STORE, f"ref_{n_steps}.npz")) as z:
        ref = {k: z[k] for k in z.files}
    with np.load(os.path.join(C.REPO, CC.STORE, f"fdm_table_{n_steps}.npz")) as z:
        ring = {k: z[k] for k in z.files}
    lub = _table_model()
    solver = fdm.Solver(CC.scene_of(State.initial(CC.centres()), lubrication=lub).replace(description=desc))
    mine = CC.run(desc.name, lambda sc: solver.solve(sc.replace(description=desc), keep_fields=False), n_steps,
                  lubrication=lub)

    def measures(tr):
        k = min(len(tr["eta"]), len(ref["eta"]))
        d = np.linalg.norm(tr["pos"][k] - ref["pos"][k], axis=1) / CC.R
        return {"steps": int(k), "eta_err": float(tr["eta"][:k].mean() / ref["eta"][:k].mean() - 1),
                "end_max": float(d.max()), "end_median": float(np.median(d)),
                "steps_overlap": int((tr["n_overlap"][:k] > 0).sum()), "s_per_step": float(np.median(tr["sec"]))}

    return {**measures(mine), "ring_stored": measures(ring)}


def dynamic_table(desc, solvers):
    """`dynamic` with the table near-contact model measured for the description."""
    return dynamic(desc, solvers, lubrication=_table_model())


#: the production configurations timed by `cost` (stored snapshots: 150 and 225 disks, R 0.035)
COST_SNAPSHOTS = ("n_particles150_radius0.035_step1000", "n_particles225_radius0.035_step1000")


def _has_table(desc):
    """True if the table near-contact model has a table for `desc` (its own or its bands')."""
    from fdm.errors import SceneError
    from fdm.lubrication import GridTable

    try:
        GridTable.blend(desc, 3.0, 1.0, 1.0 if desc.band.crowded is not None else 0.0)
        return True
    except SceneError:
        return False


def cost(layouts, repeat=3):
    """Wall seconds of one production solve (Table 1 mesh, fixed ordering, the step's solve
    without the Eq. 28 post-processing) of a 150- and a 225-disk configuration for every layout,
    timed in this one process, interleaved, best of `repeat`, each layout with its near-contact
    table where it has one (the production setting); the ring with the table model as the runs
    solve it first. Multipliers and unknowns per layout."""
    from fdm.lubrication import Lubrication

    from .production_accuracy import scene

    solvers = _Solvers()
    settings = [("ring + table", DESCRIPTIONS["ring"], Lubrication(model="table"))] + [
        (d.name + " + table", d, Lubrication(model="table")) if _has_table(d) else (d.name, d, None) for d in layouts]
    out = {"repeat": repeat, "rows": []}
    for snap in COST_SNAPSHOTS:
        with open(os.path.join(SNAPSHOTS, snap + ".json")) as f:
            d = json.load(f)
        scenes = [scene(d["centres"], radius=d["radius"], lubrication=lub, split=False).replace(description=desc)
                  for _, desc, lub in settings]
        best = [math.inf] * len(settings)
        info = [None] * len(settings)
        solvers.solve(scenes[0], keep_fields=False)                 # fixed blocks and ordering once
        for _ in range(repeat):
            for k, sc in enumerate(scenes):
                t0 = time.perf_counter()
                r = solvers.solve(sc, keep_fields=False)
                best[k] = min(best[k], time.perf_counter() - t0)
                info[k] = (r.info["n_lambda"], r.info["n_unknowns"], r.info["n_interior"])
        for (name, _, _), t, (nl, nu, ni) in zip(settings, best, info):
            out["rows"].append({"snapshot": snap, "n": d["n"], "layout": name, "seconds": t, "ratio": t / best[0],
                                "n_lambda": nl, "n_unknowns": nu, "n_interior": ni})
            print(f"cost: {snap} {name}: {t:.2f} s ({t / best[0]:.2f} x ring + table)", flush=True)
    _write(os.path.join(STORE, "cost.json"), out)
    return out


FUNCTIONS = {"section5": section5, "exact": exact, "rotation": rotation, "array": array, "random": random,
             "pairs": pairs, "snapshots": snapshots, "pairs_table": pairs_table, "snapshots_table": snapshots_table,
             "configs": configs, "configs_table": configs_table, "dynamic": dynamic,
             "dynamic_table": dynamic_table, "concentrated_table": concentrated_table}


# ------------------------------------------------------------------------------------ store
def path_of(name):
    return os.path.join(STORE, f"{name}.json")


def _write(path, data):
    from fdm.outputs import write_whole

    os.makedirs(os.path.dirname(path), exist_ok=True)
    write_whole(path, json.dumps(data, indent=1) + "\n")


def load(name):
    p = path_of(name)
    if not os.path.exists(p):
        return None
    with open(p) as f:
        return json.load(f)


def measure(desc, gauges=GAUGES, solvers=None):
    """Every gauge of `gauges` not yet stored for layout `desc`, stored after each gauge."""
    data = load(desc.name) or {"layout": desc.as_dict()}
    if Description(**data["layout"]) != desc:
        raise ValueError(f"stored layout {desc.name!r} differs from the one asked for: {data['layout']}")
    data["layout"] = desc.as_dict()
    solvers = _Solvers() if solvers is None else solvers
    for g in gauges:
        if g in data:
            continue
        t0 = time.perf_counter()
        value = FUNCTIONS[g](desc, solvers)
        # merged into what is stored now: another process may have stored other gauges meanwhile
        data = {**(load(desc.name) or {}), **{k: v for k, v in data.items() if k != "wall"}}
        data[g] = value
        data["wall"] = {**data.get("wall", {}), g: time.perf_counter() - t0}
        _write(path_of(desc.name), data)
        print(f"particle_description: {desc.name} {g} in {time.perf_counter() - t0:.0f} s", flush=True)
    return data


def stored():
    """Every stored layout, in `LAYOUTS` order then the others by name."""
    names = [d.name for d in LAYOUTS] + sorted(
        os.path.basename(p)[:-5] for p in glob.glob(os.path.join(STORE, "*.json"))
        if os.path.basename(p)[:-5] not in BY_NAME and not os.path.basename(p).startswith(("reference_", "cost")))
    return [d for d in (load(n) for n in names) if d is not None]


# ---------------------------------------------------------------- the report's data
#: per-disk attribution of the report: configurations at phi in A >= POOL_PHI
POOL_PHI = 0.3


def _stored_run_disks():
    """Per-disk stresslet errors of the runs' own solves (ring + table), from the snapshot store."""
    import glob
    import json

    from .radius_accuracy_table import stresslet_errors

    out = []
    for p in sorted(glob.glob(os.path.join(SNAPSHOTS, "*_step*.json"))):
        with open(p) as f:
            d = json.load(f)
        if d["phi_A"] >= POOL_PHI:
            out.append({"phi_A": d["phi_A"], "stresslet_err": stresslet_errors(d, "fdm_h_table"),
                        "gap_over_h": d["gap_over_h"], "near_05h": d["near_05h"]})
    return out


def _stored_cost():
    p = os.path.join(STORE, "cost.json")
    if not os.path.exists(p):
        return None
    import json

    with open(p) as f:
        return json.load(f)


#: what the page quotes (`reporting.registry.quoted`)
QUOTED = {"intro": __doc__.split("\n\n")[0], "bie_phis": tuple(BIE), "config_studies": tuple(s for s, _ in CONFIGS),
          "command": COMMAND, "pool_phi": POOL_PHI}


def load_all():
    """{"layouts": `stored`, "run_disks": `_stored_run_disks`, "cost":
    the stored cost measurement or None} (no solve)."""
    return {"layouts": stored(), "run_disks": _stored_run_disks(), "cost": _stored_cost()}


def analyse():
    """Measure every layout of `cases.particle_description` on every gauge (what is not stored;
    resumable per gauge), then `load_all`."""
    for layout in BY_NAME.values():
        measure(layout, list(GAUGES))
    return load_all()



def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--layouts", help="comma-separated layout names (default: all of LAYOUTS)")
    ap.add_argument("--gauges", help=f"comma-separated gauges (default: all of {','.join(GAUGES)})")
    ap.add_argument("--cost", action="store_true", help="time a production solve of every layout named (one process)")
    a = ap.parse_args(argv)
    names = a.layouts.split(",") if a.layouts else list(BY_NAME)
    unknown = [n for n in names if n not in BY_NAME]
    gauges = a.gauges.split(",") if a.gauges else list(GAUGES)
    bad = [g for g in gauges if g not in FUNCTIONS]
    if unknown or bad:
        from fdm.errors import SceneError

        raise SceneError(f"unknown layouts {unknown} or gauges {bad}; layouts: {list(BY_NAME)}; "
                         f"gauges: {list(FUNCTIONS)}")
    if a.cost:
        return cost([BY_NAME[n] for n in names])
    for n in names:
        measure(BY_NAME[n], gauges)


if __name__ == "__main__":
    from fdm.cli import script

    script(main)
