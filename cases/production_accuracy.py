"""Validation where the production runs live: configurations taken from the
production runs (Table 1 mesh, R = 0.03 on h = 0.01, many gaps below h), solved by fdm at the
production h and at h/2, without and with the lubrication correction (and at h with the
measured-grid-resistance model 'table', with and without its drive term, and with
its retracted rings alone), and by the
boundary-fitted reference at P2 and P3 (h_surface = R/10; P3 is the reference, P2 - P3 its
error estimate).

Configurations (a figure caption): 4 from the continuation of suspension_150 (phi ~ 0.20,
runs/suspension_150_positions), 5 from suspension_225 (phi ~ 0.30, its positions log), 3 from
the dilute runs (phi 0.03-0.09, their checkpoints). Production runs overlap (fdm tolerates it,
a boundary-fitted mesh cannot): overlapping or touching pairs are pushed apart along their line
of centres to a gap of 0.1 h (`separate`, the number moved is reported). Quantities: the
particle part of the deviatoric bulk stress (P_xx - P_yy)/2 and the deviatoric bulk stress of
the whole domain (Eqs. 21-25; its relative error is that of a whole-domain eta_r), rigid
velocity and omega errors per particle binned by the particle's smallest gap / h, and the
Eq. 28 stress of the extended A-domain with its eps_eff and eta_r (Eq. 29), the quantities of
the production series (reference: `bfm_reference.solve(..., region=True)`, A's sides are mesh
edges; fdm: `fdm.production.region.region_stress`).

Each configuration's result is kept in runs/production_accuracy/<name>.json, so the case
resumes where it stopped (about 7 minutes per 150-disk configuration here).

    .venv/bin/fdm case production_accuracy [--quick]

The page (errors against the reference, their aggregates, reports/production_accuracy.md, .png
and .json) is `reporting.pages.production_accuracy`.
"""
from __future__ import annotations

import functools
import glob
import json
import os
import time

import numpy as np

from fdm.geometry import pair_gaps

from . import _common as C

R, H = 0.03, 0.01
MIN_GAP = 0.1 * H
STORE = os.path.join("runs", "production_accuracy")
FINE = {"nxA": 200, "nyA": 200, "nxB": 50, "nyB": 50, "nxC": 14, "nyC": 14}
REF_ORDERS = (2, 3)
#: what the page quotes (`reporting.registry`): the store of finished configurations and the
#: description (the second paragraph of this docstring)
QUOTED = {"store": STORE, "about": __doc__.split("\n\n")[1]}


def phi_A(centres, radius):
    """Area fraction in region A (Eq. 27) of a configuration of disks of `radius` on the
    Table 1 domain."""
    from fdm.production.region import area_fraction, half_A
    from fdm.scene import ThreeLayer

    c = np.asarray(centres, float)
    return area_fraction(c, np.full(len(c), radius), half_A(ThreeLayer()))


def _with_phi(cfgs):
    """The configurations, each with its area fraction in A (``phi_A``, Eq. 27)."""
    return [{**d, "phi_A": phi_A(d["centres"], R)} for d in cfgs]


def sources():
    """(name, centres, nc at production h) of the configurations, interleaved over phi so a
    partial run covers all three concentrations."""
    from fdm.production.checkpoint import load, load_positions

    out = {"150": [], "225": [], "dilute": []}
    p150 = load_positions("runs/suspension_150_positions")
    for s in (2010, 2040, 2070, 2100):
        k = int(np.flatnonzero(p150["steps"] == s)[0])
        out["150"].append((f"s150_step{s}", p150["centres"][k].astype(float), 19))
    p225 = load_positions("runs/suspension_225")
    for s in (200, 300, 400, 500, 600):
        hit = np.flatnonzero(p225["steps"] == s)
        if hit.size:
            out["225"].append((f"s225_step{s}", p225["centres"][int(hit[0])].astype(float), None))
    for n in (60, 40, 20):
        # the dilute runs go on (Fig. 23 sweep): a configuration solved once stays pinned to its
        # stored centres (already separated: `separate` leaves them), not to the newest checkpoint
        kept = sorted(glob.glob(os.path.join(STORE, f"n{n}_step*.json")))
        if kept:
            with open(kept[0]) as f:
                c = np.array(json.load(f)["centres"], float)
            out["dilute"].append((os.path.basename(kept[0])[:-5], c, 19))
            continue
        st, _ = load(f"runs/viscosity_curve/n_particles{n}_radius0.03/checkpoint.npz")
        out["dilute"].append((f"n{n}_step{st.step}", st.centres.copy(), 19))
    order = []
    for k in range(max(len(v) for v in out.values())):
        for g in ("150", "225", "dilute"):
            if k < len(out[g]):
                order.append(out[g][k])
    return order


def separate(centres, radius=R, min_gap=MIN_GAP, max_iter=200, half=(0.75, 0.75)):
    """Push pairs closer than `min_gap` apart along their line of centres (vectorised sweeps
    over all such pairs), keeping every disk inside the A+B square `half` (the positions logs are
    float32: a disk tangent to a side can sit an ulp outside); returns (new centres, number of
    particles moved)."""
    lim = np.asarray(half, float) - radius
    c = np.clip(np.array(centres, float), -lim, lim)
    r = np.full(len(c), radius)
    moved = np.zeros(len(c), bool)
    for _ in range(max_iter):
        g = pair_gaps(c, r)
        i, j = np.nonzero(np.triu(g < min_gap, 1))
        if not i.size:
            return c, int(moved.sum())
        d = c[j] - c[i]
        n = d / np.hypot(d[:, 0], d[:, 1])[:, None]
        push = 0.5 * (min_gap - g[i, j] + 1e-9)[:, None] * n
        np.add.at(c, i, -push)
        np.add.at(c, j, push)
        c = np.clip(c, -lim, lim)
        moved[i] = moved[j] = True
    raise RuntimeError(f"could not separate the disks to a gap of {min_gap} in {max_iter} sweeps")


def scene(centres, nc=None, fine=False, lubrication=False, split=True, radius=R):
    from fdm.scene import Particle, Scene, ThreeLayer

    dom = ThreeLayer(**FINE) if fine else ThreeLayer()
    return Scene(domain=dom, particles=tuple(Particle(centre=tuple(x), radius=radius, nc=nc, free=True) for x in centres),
                 eps=0.5, eta=1.0, compute=("bulk", "split") if split else ("bulk",), allow_overlap=True,
                 lubrication=lubrication, description=C.RING)


def deviator(s):
    from fdm.rheology import half_difference

    return half_difference(s)


def stresslet_deviator(S):
    """Per particle: the deviator of the symmetric part of each (2, 2) moment, (S_xx - S_yy) / 2
    and (S_xy + S_yx) / 2."""
    S = np.asarray(S)
    return np.stack([0.5 * (S[:, 0, 0] - S[:, 1, 1]), 0.5 * (S[:, 0, 1] + S[:, 1, 0])], axis=1).tolist()


def _ref_stresslets(res):
    """The reference's traction moments about each centre (its info holds them about the origin)."""
    T = np.asarray(res.info["particle_traction_moments"])
    F = np.asarray(res.info["particle_forces"])
    return T - np.einsum("ni,nj->nij", F, res.scene.centres)


def solve_summary(res, region=None):
    """JSON-ready numbers of one solve; `region` is the Eq. 28 dict (reference) or
    `RegionStress` (fdm)."""
    out = {"particle_dev": deviator(res.particle_stress), "bulk_dev": deviator(res.bulk_stress),
           "rigid": np.asarray(res.rigid).tolist(), "seconds": float(res.timings.get("total", 0.0))}
    if region is not None:
        g = region if isinstance(region, dict) else vars(region)
        out["region"] = {"dev": deviator(np.asarray(g["stress"])), "eps_eff": float(g["eps_eff"]),
                         "eta_r": float(g["eta_r"]), "area": float(g["area"]),
                         "n_int": int(g["n_int"]), "n_cint": int(g["n_cint"]), "n_cext": int(g["n_cext"])}
    return out


def ref_solve(c, o, radius=R):
    """The reference at P`o`, h_surface = radius/10, with the Eq. 28 region integrals."""
    import bfm_reference

    t0 = time.perf_counter()
    r = bfm_reference.solve(scene(c, radius=radius), h_surface=radius / 10, order=o, estimate=False, region=True)
    return {**solve_summary(r, r.info["region"]), "seconds": time.perf_counter() - t0, "ndof": r.info["ndof"],
            "stresslet_dev": stresslet_deviator(_ref_stresslets(r))}


def one(name, centres, nc, solvers, orders=REF_ORDERS, fine=True):
    """All solves of one configuration (dict, JSON-ready); fine=False: fdm at h, off and lub only."""
    c, moved = separate(centres)
    out = {"name": name, "n": len(c), "moved": moved, "max_shift_over_h": float(np.abs(c - centres).max() / H),
           "centres": c.tolist(), "nc": nc}
    for o in orders:
        out[f"ref_P{o}"] = ref_solve(c, o)
    for lev, name_, lub in [s_ for s_ in SETTINGS if fine or s_[:2] in (("h", "off"), ("h", "lub"))]:
        out[f"fdm_{lev}_{name_}"] = fdm_solve(c, nc, lev, lub, solvers)
    g = pair_gaps(c, np.full(len(c), R))
    out["gap_over_h"] = (g.min(axis=1) / H).tolist()
    return out


def fdm_solve(c, nc, lev, lub, solvers, radius=R):
    """One fdm solve of a configuration at level 'h' or 'h/2' with correction `lub` (a
    Lubrication, a bool, or a function making one: the table is read only when it is used)."""
    if callable(lub):
        lub = lub()
    sc = scene(c, nc=nc if lev == "h" else None, fine=lev == "h/2", lubrication=lub, radius=radius)
    if lev not in solvers:
        import fdm

        solvers[lev] = fdm.Solver(sc)
    from fdm.production.region import region_stress

    t0 = time.perf_counter()
    r = solvers[lev].solve(sc, keep_fields=True)
    sec = time.perf_counter() - t0
    from fdm.stress import particle_stresslets

    out = {**solve_summary(r, region_stress(r)), "seconds": sec, "stresslet_dev": stresslet_deviator(particle_stresslets(r))}
    out["region"]["gap_tractions"] = True     # Eq. 28 with the pairs' gap tractions (stored before: redone)
    out["band_split"] = True                  # retracted rings: the unheld band counted as fluid (redone)
    out["band"] = _band(lub)
    return out


def _band(lub):
    """[h, radius] of the ring retraction band of `lub` for the paper's ring
    (`fdm.lubrication.retraction_band`), None without."""
    from fdm.lubrication import Lubrication, retraction_band
    from fdm.scene import Scene

    b = retraction_band(Scene(lubrication=lub, description=C.RING)) if isinstance(lub, Lubrication) else None
    return None if b is None else [b.h, b.radius]


def _stale(entry, lub):
    """A stored fdm entry made before the Eq. 28 gap tractions, or (retracted rings) before the
    fluid/particle split left the unheld band to the fluid (`fdm.stress.interior_integrals`) or
    with another retraction band."""
    if not entry.get("region", {}).get("gap_tractions"):
        return True
    lub = lub() if callable(lub) else lub
    band = _band(lub)
    return band is not None and (not entry.get("band_split") or entry.get("band") != band)


def _cutoff():
    from fdm.lubrication import Lubrication

    return Lubrication(model="cutoff")          # the cut-off model, named (the default is 'table')


def _table(drive=True):
    from fdm.lubrication import Lubrication

    return Lubrication(model="table", drive=drive)


def _grid():
    from fdm.lubrication import Lubrication

    return Lubrication(model="grid")            # the ring's band, the one its table is measured with


#: (level, name, lubrication) of the fdm solves per configuration: 'lub' is the cut-off
#: correction, 'table' the measured-grid-resistance model, 'table_nodrive' the same
#: without its drive term, 'grid' the table's retracted rings alone (no added force: what the
#: table's forces have to make up). Settings added later are solved for the stored
#: configurations on the next run.
SETTINGS = (("h", "off", False), ("h", "lub", _cutoff), ("h/2", "off", False), ("h/2", "lub", _cutoff),
            ("h", "table", _table), ("h", "table_nodrive", functools.partial(_table, drive=False)), ("h", "grid", _grid))


def save_config(path, d):
    with open(path + ".tmp", "w") as f:
        json.dump(d, f)
    os.replace(path + ".tmp", path)


def run(quick=False, stored_only=False):
    """Solve every configuration not yet in `STORE`, then add to the stored ones what they lack
    (fdm settings added later, the Eq. 28 region numbers). quick: the first dilute one, P2
    only, fdm at h only, not stored; stored_only: only add missing fdm settings and region
    numbers of fdm (no reference solve)."""
    srcs = sources()
    if quick:
        name, c, nc = [s for s in srcs if s[0].startswith("n20")][0]
        return {"configs": _with_phi([one(name, c, nc, {}, orders=(2,), fine=False)]), "quick": True}
    os.makedirs(STORE, exist_ok=True)
    solvers = {}
    paths = {name: os.path.join(STORE, f"{name}.json") for name, _, _ in srcs}
    if not stored_only:                      # 1. the configurations not solved at all
        for name, c, nc in srcs:
            if not os.path.exists(paths[name]):
                t0 = time.perf_counter()
                save_config(paths[name], one(name, c, nc, solvers))
                print(f"production_accuracy: {name} in {time.perf_counter() - t0:.0f} s", flush=True)
    done = []
    for name, c, nc in srcs:                 # 2. what the stored ones lack
        if not os.path.exists(paths[name]):
            continue
        with open(paths[name]) as f:
            d = json.load(f)
        c_ = np.array(d["centres"])
        t0, added = time.perf_counter(), []
        for lev, name_, lub in SETTINGS:
            key = f"fdm_{lev}_{name_}"
            if key not in d or _stale(d[key], lub):
                d[key] = fdm_solve(c_, nc, lev, lub, solvers)
                added.append(key)
        # configurations stored before the reference had region integrals: redo the highest order
        # with them (A's sides as mesh edges) and keep the first solve as a mesh check; the P2 - P3
        # estimate of eta_r in A comes from the configurations solved with both
        for o in () if stored_only else REF_ORDERS[-1:]:
            key = f"ref_P{o}"
            if "region" not in d.get(key, {}):
                if key in d:
                    d[key + "_plain"] = d[key]
                d[key] = ref_solve(c_, o)
                added.append(key)
        if added:
            save_config(paths[name], d)
            print(f"production_accuracy: {name} + {', '.join(added)} in {time.perf_counter() - t0:.0f} s", flush=True)
        done.append(d)
    return {"configs": _with_phi(done), "quick": False, "total": len(srcs)}


def stored():
    """The configurations already solved (read back from `STORE`, with their ``phi_A``), in the case's order."""
    out = []
    for name, _, _ in sources():
        path = os.path.join(STORE, f"{name}.json")
        if os.path.exists(path):
            with open(path) as f:
                out.append(json.load(f))
    return {"configs": _with_phi(out), "quick": False, "total": len(sources())}


def script(argv):
    """``python -m reporting.scripts production_accuracy --stored-only``: solve only the fdm
    settings the stored configurations lack (no new reference solve); returns (data, command),
    whose page `reporting.scripts` writes. The full case is ``fdm case production_accuracy
    --publish``; ``fdm report production_accuracy`` renders the stored configurations."""
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stored-only", action="store_true", required=True,
                    help="solve only the settings the stored configurations lack (no new reference solves)")
    ap.parse_args(argv)
    data = {**run(stored_only=True), "total": len(sources())}
    return data, ".venv/bin/python -m reporting.scripts production_accuracy --stored-only"
