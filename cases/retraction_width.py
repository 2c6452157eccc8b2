"""Ring-retraction band width of the table model at R/h = 3: an experiment, not the
shipped table. For each width w (in h) the R/h = 3 row of the near-contact table is measured again
with the rings retracted by w (fdm solves only: the reference forces are the stored ones of
`runs/near_contact_table/r_over_h3.json`), put into a copy of the package table, and the table
model built on it is evaluated where R/h = 3 matters:

- the free pair R = 0.03 on 100x100 (line of centres 0, 90, 45 degrees, gaps 4 h - 0.1 h) against
  the stored references of `runs/near_contact/rows.json` (target: 5%, `cases.near_contact.TARGETS`);
- eta_r in A (Eqs. 28-29), the whole-domain particle part and bulk deviatoric stress on the 12
  production configurations of `runs/production_accuracy/` against their reference P3.

The table measured with w = 3 h before this experiment is shown beside it from the stored results
of those two cases (the shipped table is now measured with max(2.5 h, R/2)).
`--r-over-h5 W ...` checks the same widths at R/h = 5 (its row re-measured, the free pair R = 0.05
on 100x100 against its stored references).

    .venv/bin/fdm report retraction_width --solve      (widths 1.5, 2, 2.5: about 5 minutes per width
                                                        on 2 cores; finished widths are kept in runs/retraction_width/)
    .venv/bin/python -m reporting.scripts retraction_width [--r-over-h5] W [W ...]   (other widths)

``load`` reads the stored widths; the page, reports/retraction_width.md, is
`reporting.pages.retraction_width`.
"""
from __future__ import annotations

import glob
import json
import os
import time

import numpy as np

from fdm.description import RETRACT, RETRACT_R, Description
from fdm.outputs import write_whole

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

STORE = os.path.join(ROOT, "runs", "retraction_width")
R_H, RADIUS, GRID = 3.0, 0.03, 100
CMD = ".venv/bin/fdm report retraction_width"
#: what the page quotes (`reporting.registry`)
QUOTED = {"command": CMD, "shipped_band": (RETRACT, RETRACT_R)}


def measure_row(w, r_h=R_H):
    """The R/h = `r_h` row of the table (G, T, Gs, Gr and their spreads) with retraction w:
    `cases.near_contact_table.row` with the stored reference forces (fdm solves only) and its
    `table` means, in the alignments the row was stored with."""
    from . import near_contact_table as T

    stored = json.load(open(os.path.join(ROOT, "runs", "near_contact_table", f"r_over_h{r_h:g}.json")))
    ring = Description("ring", retract=w)              # the paper's ring, the band's h part set to w
    rows = [T.row(r_h, r["gap_h"], [(a["angle"], tuple(a["offset"])) for a in r["squeeze"]],
                  refs=T.stored_refs(r), description=ring) for r in stored]
    gaps = [r["gap_h"] for r in rows]
    tab = T.table({"rows": rows, "r_over_h": [r_h], "gaps": gaps}, ring)
    return gaps, {k: tab[k][0] for base in T.KEYS.values() for k in (base, base + "_spread")}


def free_pairs(radius):
    """The free pair of `radius` on GRID x GRID at every stored gap and angle of
    `runs/near_contact/rows.json`, the 'table' setting solved again (`cases.near_contact.one`, with
    whatever table is loaded) against the stored reference, beside the shipped table's stored
    errors."""
    from . import near_contact as NC

    out = []
    for r in json.load(open(os.path.join(ROOT, "runs", "near_contact", "rows.json"))):
        if r["radius"] != radius or r["grid"] != GRID or r["gap_h"] <= 0 or "ref" not in r:
            continue
        new = NC.one(radius, GRID, r["angle"], r["gap_h"], row=r, only=("table",))["table"]
        err = "err_t" if r["angle"] == 45.0 else "err_n"
        out.append({"angle": r["angle"], "gap_h": r["gap_h"], "velocity": new[err], "velocity_w3": r["table"][err],
                    "pxx": new["err_p"], "pxx_w3": r["table"]["err_p"]})
    return out


def _table_with(rows_by_r_h, w, name):
    """A copy of the package table with the given rows replaced and retract w, written to STORE."""
    import fdm.lubrication as L

    tab = json.load(open(L.TABLE_PATH))
    for r_h, (gaps, row) in rows_by_r_h.items():
        if tab["gap_over_h"] != gaps:
            raise RuntimeError(f"the stored R/h = {r_h:g} row and the package table have different gaps")
        i = tab["r_over_h"].index(r_h)
        for k, v in row.items():
            tab[k][i] = v
    tab["retract"] = w
    os.makedirs(STORE, exist_ok=True)
    path = os.path.join(STORE, name)
    write_whole(path, lambda fh: json.dump(tab, fh))
    return path


def evaluate_r5(w):
    """The R/h = 5 check of one width: its row re-measured (R = 0.05 on GRID x GRID) and the free
    pair of that radius with the table built on it."""
    import fdm.lubrication as L

    t0 = time.perf_counter()
    gaps, row = measure_row(w, 5.0)
    path = _table_with({5.0: (gaps, row)}, w, f"table_w{w:g}_rh5.json")
    keep = L.GridTable._loaded
    L.GridTable._loaded = L.GridTable(path)
    try:
        pair = free_pairs(0.05)
    finally:
        L.GridTable._loaded = keep
    return {"w": w, "r_over_h": 5.0, "row": row, "gaps": gaps, "pair": pair, "seconds": time.perf_counter() - t0}


def evaluate(w):
    """All numbers of one width (dict, JSON-ready)."""
    t0 = time.perf_counter()
    gaps, row = measure_row(w)
    path = _table_with({R_H: (gaps, row)}, w, f"table_w{w:g}.json")
    pair = _with_table(path, lambda: free_pairs(RADIUS))
    return {"w": w, "row": row, "gaps": gaps, "pair": pair, "production": production(path),
            "band_split": True, "seconds": time.perf_counter() - t0}


def _with_table(path, fn):
    """fn() with the table model reading the table at `path`."""
    import fdm.lubrication as L

    keep = L.GridTable._loaded
    L.GridTable._loaded = L.GridTable(path)
    try:
        return fn()
    finally:
        L.GridTable._loaded = keep


def production(path):
    """The table model of the table at `path` on the 12 production configurations against their
    reference P3, beside the stored 'table' (shipped) and 'off' results of the same case."""
    import fdm
    import fdm.lubrication as L
    from .production_accuracy import deviator, scene
    from fdm.production.region import region_stress

    def solve_all():
        lub = L.Lubrication(model="table")
        prod, solver = [], None
        for f in sorted(glob.glob(os.path.join(ROOT, "runs", "production_accuracy", "*.json"))):
            d = json.load(open(f))
            ref = d["ref_P3"]
            sc = scene(np.array(d["centres"]), nc=d["nc"], lubrication=lub)
            if solver is None:
                solver = fdm.Solver(sc)
            res = solver.solve(sc, keep_fields=True)

            def rel(x, key):
                return x / ref[key] - 1.0
            prod.append({"name": d["name"], "eta_r_A": region_stress(res).eta_r / ref["region"]["eta_r"] - 1.0,
                         "particle": rel(deviator(res.particle_stress), "particle_dev"),
                         "bulk": rel(deviator(res.bulk_stress), "bulk_dev"),
                         **{f"{k}_{s}": (d[f"fdm_h_{s}"]["region"]["eta_r"] / ref["region"]["eta_r"] - 1.0
                                         if k == "eta_r_A" else
                                         rel(d[f"fdm_h_{s}"][k + "_dev"], k + "_dev"))
                            for s in ("table", "off") for k in ("eta_r_A", "particle", "bulk")}})
        return prod
    return _with_table(path, solve_all)


def _stored_or(path, make):
    if os.path.exists(path):
        with open(path) as fh:
            return json.load(fh)
    r = make()
    os.makedirs(STORE, exist_ok=True)
    write_whole(path, lambda fh: json.dump(r, fh))
    print(f"retraction_width: {os.path.basename(path)} done in {r['seconds']:.0f} s", flush=True)
    return r


def _redo_stale_production():
    """Widths stored before the fluid/particle split left the unheld bands to the fluid: their
    production part again (its table is kept beside it; the free pairs' velocities do not depend on it)."""
    for path in sorted(glob.glob(os.path.join(STORE, "w*.json"))):
        r = json.load(open(path))
        if path.endswith("_rh5.json") or r.get("band_split"):
            continue
        t0 = time.perf_counter()
        r["production"] = production(os.path.join(STORE, f"table_w{r['w']:g}.json"))
        r["band_split"] = True
        write_whole(path, lambda fh: json.dump(r, fh))
        print(f"retraction_width: {os.path.basename(path)} production part redone in {time.perf_counter() - t0:.0f} s",
              flush=True)


def load():
    """{"results": the R/h = 3 widths, "checks5": the R/h = 5 checks} stored in runs/retraction_width/,
    widest first (no solve)."""
    stored = sorted(glob.glob(os.path.join(STORE, "w*.json")))
    results = [json.load(open(p)) for p in stored if not p.endswith("_rh5.json")]
    checks5 = [json.load(open(p)) for p in stored if p.endswith("_rh5.json")]
    return {"results": sorted(results, key=lambda r: -r["w"]), "checks5": sorted(checks5, key=lambda r: -r["w"])}


def analyse(widths=(), r_over_h5=()):
    """The R/h = 3 experiment of each width in ``widths`` and the R/h = 5 check of each in
    ``r_over_h5`` that is not stored yet (kept in runs/retraction_width/), then `load`."""
    for w in widths:
        _stored_or(os.path.join(STORE, f"w{w:g}.json"), lambda: evaluate(w))
    for w in r_over_h5:
        _stored_or(os.path.join(STORE, f"w{w:g}_rh5.json"), lambda: evaluate_r5(w))
    _redo_stale_production()
    return load()


def script(argv):
    """``python -m reporting.scripts retraction_width W [W ...]``: the R/h = 3 experiment per width;
    ``--r-over-h5 W [W ...]``: the R/h = 5 check of those widths (free pair only); returns (data,
    command), whose page `reporting.scripts` writes (``fdm report retraction_width --solve``
    measures 1.5, 2 and 2.5)."""
    argv = list(argv or [])
    r5 = bool(argv) and argv[0] == "--r-over-h5"
    widths = [float(x) for x in (argv[1:] if r5 else argv)]
    if not widths:
        raise SystemExit("usage: python -m reporting.scripts retraction_width [--r-over-h5] W [W ...]   (band widths in h, e.g. 1.5 2 2.5)")
    return analyse(() if r5 else widths, widths if r5 else ()), " ".join(
        [".venv/bin/python -m reporting.scripts retraction_width", *argv])
