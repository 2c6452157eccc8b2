"""The grid's own near-contact resistance, tabulated (the paper has no lubrication):
two equal disks in the paper's box (L = 1, eta = 1) on a 100x100 grid (200x200 for R/h = 10, so
that R <= 0.05 = R/L everywhere: at R = 0.1 the walls change the single-disk drag error that the
antisymmetric forces carry at the larger gaps), radius R = (R/h) h for R/h = 1.5-10, at surface gaps 0.1 h to 8 h, in four grid alignments (line of centres at 0, 30
and 60 degrees, the pair's midpoint on a node or shifted by a fraction of h), fdm with the rings
retracted from the neighbour by max(RETRACT h, RETRACT_R R) (`band_of`, `Lubrication(model='grid')`,
`fdm.description.retract_points`) against the boundary-fitted reference (P3, h_surface = R/10,
the gap refined to gap/2). Four modes, each giving what the grid resolves or misses:

- squeeze: closing speed 1, quiescent box: G = c_n(gap) - (F_ref - F_fdm) in units eta 2 a*/h
  (c_n of `fdm.lubrication.c_normal`);
- drive: both disks held in the imposed elongation (eps = 0.5): the missing normal force
  T = (F_ref - F_fdm) / (eta R eps cos 2 alpha), alpha the angle of the line of centres;
- shear: U_t = +-0.5 along the tangent (surface-speed difference 1): Gs = c_t - (F_ref - F_fdm)
  in units of eta (c_t of `fdm.lubrication.c_tangential`, the 'Delta' mode);
- roll: counter-rotation omega = +-1 (the 'S' mode): Gr = c_t - (T_ref - T_fdm) / (2 a d_1) in
  units of eta.

Forces are antisymmetric pair combinations ((F_2 - F_1) / 2, which drops the drag a pair off the
stagnation point feels). The reference is solved at 0 degrees with the midpoint at the origin
and used for every alignment (rotation invariance; the walls change it by < 0.5%, measured at
4 h). The mean over the alignments (for the drive: over the two 0-degree ones, see `table`) is
the package table `fdm/data/near_contact_table.json` read by `Lubrication(model='table')`; the
spread (max - min over all four) is kept beside it: the part of the grid's resistance no
(gap, R/h) table can hold. Measuring the rows and writing the solver's table are separate steps:
the report only renders, and says when the shipped table differs from the stored rows.

    .venv/bin/fdm case near_contact_table --publish       (the rows: about 30 min on 2 cores; resumes per R/h)
    .venv/bin/python -m cases.near_contact_table --write-table     (the package table from the stored rows)
    .venv/bin/python -m cases.near_contact_table --description NAME   (rows and table of another description)
"""
from __future__ import annotations

import json
import os
import time

import numpy as np

from fdm.description import description_of

from . import _common as C
from fdm.outputs import write_whole

GRID = 100
#: largest R/L measured on GRID x GRID; above it the grid is refined (`grid_of`)
MAX_R_OVER_L = 0.05
R_OVER_H = (1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 10.0)
GAPS = (0.1, 0.2, 0.35, 0.6, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0)     # in h
#: (angle of the line of centres [deg], midpoint offset [h])
ALIGNMENTS = ((0.0, (0.0, 0.0)), (0.0, (0.37, 0.21)), (30.0, (0.19, 0.43)), (60.0, (0.41, 0.07)))
MODES = ("squeeze", "drive", "shear", "roll")
QUICK = {"r_over_h": (3.0,), "gaps": (1.0, 0.25), "alignments": ALIGNMENTS[:2]}
REF = {"order": 3, "divisor": 10}
#: the ring retraction band the table is measured with is max(RETRACT h, RETRACT_R R) (`band_of`;
#: fdm.lubrication's defaults: 2.5 h from reports/retraction_width.md; R/2 because at R/h = 10 a
#: 3 h band leaves the four alignments' squeeze forces at 4 h far apart, the 5 h of R/2 brings them
#: together: the spread with R/2 is the R/h = 10 rows of reports/near_contact_table.md)


def band_of(r_h, description=C.RING):
    """The retraction band (in h) the row R/h is measured with: the band of `description`
    (`fdm.description.Description.band`; the paper's ring's: max(RETRACT h, RETRACT_R R))."""
    return float(description_of(description).band.width(r_h))


STORE = os.path.join("runs", "near_contact_table")
TABLE = os.path.join(C.REPO, "fdm", "data", "near_contact_table.json")


def grid_of(r_h):
    """Elements per side for the row R/h: GRID, doubled until R = (R/h) / n <= MAX_R_OVER_L."""
    n = GRID
    while r_h / n > MAX_R_OVER_L + 1e-12:
        n *= 2
    return n


def pair(radius, g, angle, offset, mode, grid_rings=True, grid=GRID, description=C.RING):
    """The two disks at gap g h in one of `MODES` (see the module docstring), on grid x grid."""
    from fdm.lubrication import Lubrication
    from fdm.scene import Box, Particle, Scene

    h = 1.0 / grid
    n = np.array([np.cos(np.radians(angle)), np.sin(np.radians(angle))])
    t = np.array([-n[1], n[0]])
    d = radius + 0.5 * g * h
    m = np.asarray(offset, float) * h
    v, w1, w2, eps = {"squeeze": (0.5 * n, 0.0, 0.0, 0.0), "drive": (0.0 * n, 0.0, 0.0, C.PAPER["eps"]),
                      "shear": (0.5 * t, 0.0, 0.0, 0.0), "roll": (0.0 * n, 1.0, -1.0, 0.0)}[mode]
    sc = Scene(domain=Box(nx=grid, ny=grid), eps=eps, eta=C.PAPER["eta"], description=description,
               lubrication=Lubrication(model="grid", retract=band_of(round(radius * grid, 9), description))
               if grid_rings else None,
               particles=(Particle(centre=tuple(m - d * n), radius=radius, velocity=tuple(v), omega=w1),
                          Particle(centre=tuple(m + d * n), radius=radius, velocity=tuple(-v), omega=w2)))
    return sc, n, t


def _measure(mode, forces, torques, n, t):
    """The pair's resisting force (squeeze, shear), pulling-apart force (drive) or resisting
    torque (roll), as antisymmetric combinations of the two disks."""
    f = np.asarray(forces, float)[:2, :2]
    if mode in ("squeeze", "drive"):
        return 0.5 * float((f[1] - f[0]) @ n)
    if mode == "shear":
        return 0.5 * float((f[1] - f[0]) @ t)
    return -0.5 * float(torques[0] - torques[1])


def _fdm_torques(res):
    lam, pts, own = res.fields["lam"], res.fields["points"], res.fields["owner"]
    rel = pts - res.scene.centres[own]
    return np.bincount(own, weights=rel[:, 0] * lam[:, 1] - rel[:, 1] * lam[:, 0], minlength=2)


def stored_refs(row_):
    """The reference force of each mode of a stored row (its 0-degree value, before the
    cos 2 alpha of the drive), so that a row can be re-measured without the reference solves."""
    return {m: next(a["f_ref"] for a in row_[m] if a["angle"] == 0.0) for m in MODES}


def row(r_h, g, alignments, refs=None, description=C.RING):
    """fdm and reference measures of one (R/h, gap) in every alignment and mode; `refs` (mode ->
    reference force, `stored_refs`) skips the reference solves (a row re-measured for another
    retraction band: the reference does not depend on it)."""
    import bfm_reference
    import fdm
    from fdm.lubrication import c_normal, c_tangential

    grid = grid_of(r_h)
    radius = r_h / grid
    h = 1.0 / grid
    a_star, eta = radius / 2, C.PAPER["eta"]
    cn = float(c_normal(g * h, a_star, eta))
    ct = float(c_tangential(g * h, a_star, eta))
    d1 = radius * (1.0 + g * h / (2 * radius))
    out = {"r_over_h": r_h, "gap_h": g, "grid": grid, "retract": band_of(r_h, description), "c_n": cn, "c_t": ct,
           **{m: [] for m in MODES}}
    for mode in MODES:
        if refs is not None:
            f_ref = refs[mode]
        else:
            sc0, n0, t0_ = pair(radius, g, 0.0, (0.0, 0.0), mode, grid_rings=False, grid=grid)
            ref = bfm_reference.solve(sc0, h_surface=radius / REF["divisor"], order=REF["order"], estimate=False)
            f_ref = _measure(mode, ref.info["particle_forces"], np.ravel(ref.info["particle_torques"]), n0, t0_)
        for angle, offset in alignments:
            c2 = np.cos(np.radians(2 * angle))
            sc, n, t = pair(radius, g, angle, offset, mode, grid=grid, description=description)
            t0 = time.perf_counter()
            res = fdm.solve(sc)
            f_fdm = _measure(mode, res.fields["forces"], _fdm_torques(res), n, t)
            t_fdm = time.perf_counter() - t0
            ref_here = f_ref * c2 if mode == "drive" else f_ref
            value = {"squeeze": lambda: (cn - (ref_here - f_fdm)) * h / (eta * 2 * a_star),
                     "drive": lambda: (ref_here - f_fdm) / (eta * radius * C.PAPER["eps"] * c2),
                     "shear": lambda: (ct - (ref_here - f_fdm)) / eta,
                     "roll": lambda: (ct - (ref_here - f_fdm) / (2 * d1 * d1)) / eta}[mode]()
            out[mode].append({"angle": angle, "offset": list(offset), "f_fdm": f_fdm, "f_ref": ref_here,
                              "value": value, "fdm_s": t_fdm})
    return out


def run(quick=False):
    cfg = QUICK if quick else {"r_over_h": R_OVER_H, "gaps": GAPS, "alignments": ALIGNMENTS}
    store = os.path.join(C.QUICK_OUT, "near_contact_table") if quick else STORE
    os.makedirs(store, exist_ok=True)
    rows = []
    for r_h in cfg["r_over_h"]:
        path = os.path.join(store, f"r_over_h{r_h:g}.json")
        part = []
        if os.path.exists(path) and not quick:
            with open(path) as fh:
                part = [r for r in json.load(fh) if r.get("grid", GRID) == grid_of(r_h)]
        # rows measured with another retraction band (before the band was stored: 3 h) are
        # measured again, fdm only, with their stored reference forces
        stale = [r["gap_h"] for r in part if r.get("retract", 3.0) != band_of(r_h)]
        for g in stale:                      # saved after each gap: resumable
            t0 = time.perf_counter()
            old = next(r for r in part if r["gap_h"] == g)
            part = sorted([r for r in part if r["gap_h"] != g]
                          + [row(r_h, g, cfg["alignments"], refs=stored_refs(old))], key=lambda r: r["gap_h"])
            write_whole(path, lambda fh: json.dump(part, fh))
            print(f"near_contact_table: R/h {r_h:g}, gap {g:g} re-measured for retract {band_of(r_h):g} h in "
                  f"{time.perf_counter() - t0:.0f} s", flush=True)
        missing = [g for g in cfg["gaps"] if g not in {r["gap_h"] for r in part}]
        if missing:
            t0 = time.perf_counter()
            part = sorted(part + [row(r_h, g, cfg["alignments"]) for g in missing], key=lambda r: r["gap_h"])
            write_whole(path, lambda fh: json.dump(part, fh))
            print(f"near_contact_table: R/h {r_h:g}, gaps {missing} done in {time.perf_counter() - t0:.0f} s",
                  flush=True)
        rows += [r for r in part if r["gap_h"] in cfg["gaps"]]
    data = {"rows": rows, "r_over_h": list(cfg["r_over_h"]), "gaps": list(cfg["gaps"]), "quick": quick,
            "shipped": None if quick else shipped()}
    return {**data, "table": table(data)}


def _stored_rows(path, desc):
    if not os.path.exists(path):
        return []
    with open(path) as fh:
        return [r for r in json.load(fh) if r.get("description") == desc.as_dict()]


def measure_description(desc, r_over_h=None, write_table=True, reverse=False):
    """The table measured again for the particle description `desc` (`fdm.description`): every
    stored (R/h, gap) row of the ring, fdm only with the ring rows' reference forces (the
    reference does not depend on how fdm holds the disks), rows kept in
    runs/near_contact_table/<name>/ (resumable per gap), the table written to
    `fdm.lubrication.table_path(desc)` once every row is there (`r_over_h`: measure only these
    rows; several processes may share a row, `reverse` walks its gaps from the widest: each
    re-reads the stored gaps before measuring one and merges before writing)."""
    from fdm.lubrication import table_path

    if desc.band.crowded is not None:
        from fdm.errors import SceneError

        raise SceneError(f"description {desc.name!r} has a crowded band: it blends the tables of "
                         f"{desc.sibling(desc.band.alone).name!r} and {desc.sibling(desc.band.crowded).name!r}; "
                         "measure those")
    store = os.path.join(STORE, desc.name)
    os.makedirs(store, exist_ok=True)
    rows = []
    for r_h in R_OVER_H:
        with open(os.path.join(STORE, f"r_over_h{r_h:g}.json")) as fh:
            ring = [r for r in json.load(fh) if r.get("grid", GRID) == grid_of(r_h) and r["gap_h"] in GAPS]
        path = os.path.join(store, f"r_over_h{r_h:g}.json")
        todo = ring if r_over_h is None or r_h in r_over_h else []
        for old in (todo[::-1] if reverse else todo):
            if any(r["gap_h"] == old["gap_h"] for r in _stored_rows(path, desc)):
                continue
            t0 = time.perf_counter()
            new = row(r_h, old["gap_h"], ALIGNMENTS, refs=stored_refs(old), description=desc)
            part = [r for r in _stored_rows(path, desc) if r["gap_h"] != old["gap_h"]]
            part = sorted(part + [{**new, "description": desc.as_dict()}], key=lambda r: r["gap_h"])
            write_whole(path, lambda fh: json.dump(part, fh))
            print(f"near_contact_table [{desc.name}]: R/h {r_h:g}, gap {old['gap_h']:g} in "
                  f"{time.perf_counter() - t0:.0f} s", flush=True)
        rows += _stored_rows(path, desc)
    data = {"rows": rows, "r_over_h": list(R_OVER_H), "gaps": list(GAPS), "quick": False}
    if len(rows) < len(R_OVER_H) * len(GAPS) or not write_table:
        return data
    tab = {**table(data, desc), "description": desc.as_dict(),
           "command": f".venv/bin/python -m cases.near_contact_table --description {desc.name}"}
    write_whole(table_path(desc), json.dumps(tab, indent=1))
    return data


def write_ring_table():
    """Write the ring's package table `fdm/data/near_contact_table.json` from the stored rows
    (runs/near_contact_table/); refused while rows are missing. Returns the path."""
    from fdm.errors import SceneError

    data = stored()
    if len(data["rows"]) < len(R_OVER_H) * len(GAPS):
        raise SceneError(f"runs/near_contact_table/ holds {len(data['rows'])} of {len(R_OVER_H) * len(GAPS)} rows: "
                         "measure them first (.venv/bin/fdm case near_contact_table --publish)")
    write_whole(TABLE, lambda fh: json.dump(table(data), fh, indent=1))
    return TABLE


def stored():
    """The stored rows of the ring's table (no solve; rows not measured yet are left out)."""
    rows = []
    for r_h in R_OVER_H:
        path = os.path.join(STORE, f"r_over_h{r_h:g}.json")
        if os.path.exists(path):
            with open(path) as fh:
                rows += [r for r in json.load(fh) if r.get("grid", GRID) == grid_of(r_h) and r["gap_h"] in GAPS
                         and r.get("retract", 3.0) == band_of(r_h)]
    return {"rows": rows, "r_over_h": list(R_OVER_H), "gaps": list(GAPS), "quick": False}


def main(argv=None):
    """``python -m cases.near_contact_table --write-table``: the ring's package table from the
    stored rows; ``--description NAME``: the rows and the table of another particle description
    (`measure_description`). Both write `fdm/data/`, on purpose; the ring's rows are measured
    by ``fdm case near_contact_table --publish``."""
    import argparse

    from fdm.description import DESCRIPTIONS

    from .particle_description import BY_NAME

    known = {**BY_NAME, **DESCRIPTIONS}
    ap = argparse.ArgumentParser(description=main.__doc__.splitlines()[0])
    what = ap.add_mutually_exclusive_group(required=True)
    what.add_argument("--write-table", action="store_true", help="write fdm/data/near_contact_table.json from the "
                      "stored rows of the ring (no solve)")
    # a description with a crowded band has no table of its own: it blends those of its siblings
    what.add_argument("--description", choices=sorted(n for n, d in known.items() if n != "ring" and d.band.crowded is None),
                      help="measure the table of this particle description (fdm only) and write it")
    ap.add_argument("--r-over-h", help="comma-separated R/h rows to measure (default: all)")
    ap.add_argument("--reverse", action="store_true", help="measure each row's gaps from the widest (a second process)")
    a = ap.parse_args(argv)
    if a.write_table:
        print("wrote", write_ring_table())
        return
    rows = None if a.r_over_h is None else [float(x) for x in a.r_over_h.split(",")]
    data = measure_description(known[a.description], r_over_h=rows, reverse=a.reverse)
    from fdm.lubrication import table_path

    done = len(data["rows"]) == len(R_OVER_H) * len(GAPS)
    print("wrote", table_path(known[a.description]) if done else f"{len(data['rows'])} of {len(R_OVER_H) * len(GAPS)} rows")


#: table key of each mode
KEYS = {"squeeze": "G", "drive": "T", "shear": "Gs", "roll": "Gr"}
#: what the page quotes (`reporting.registry`)
QUOTED = {"alignments": ALIGNMENTS, "modes": MODES, "ref": REF, "store": STORE, "keys": KEYS}


def table(data, description=C.RING):
    """The package table: mean and spread over the alignments of each mode's measure on the
    (R/h, gap/h) grid (rows measured with the band of `description`, `band_of`)."""
    band = description_of(description).band
    w, wr = band.h, band.radius
    nr, ng = len(data["r_over_h"]), len(data["gaps"])
    out = {}
    for mode, key in KEYS.items():
        m, sp = np.full((nr, ng), np.nan), np.full((nr, ng), np.nan)
        for r in data["rows"]:
            i, j = data["r_over_h"].index(r["r_over_h"]), data["gaps"].index(r["gap_h"])
            v = np.array([a["value"] for a in r[mode]])
            # the drive is taken from the 0-degree alignments: at 30 and 60 degrees the grid also
            # turns the shear part of the strain (n . E . t) into a normal force, an artefact of
            # that alignment whose sign does not follow cos 2 alpha (kept in the spread)
            use = np.array([a["angle"] == 0.0 for a in r[mode]]) if mode == "drive" else np.ones(v.size, bool)
            m[i, j], sp[i, j] = v[use].mean(), v.max() - v.min()
        out[key], out[key + "_spread"] = m.tolist(), sp.tolist()
    return {"grid": [grid_of(r_h) for r_h in data["r_over_h"]],
            "about": "grid-resolved near-contact resistance of fdm (Q2-Q1, default N_c, rings retracted by "
                     f"max({w:g} h, {wr:g} R)) on a uniform grid, from cases/near_contact_table.py: G = c_n - (F_ref - F_fdm) "
                     "of a squeezed pair in units of eta 2 a* / h; T = (F_ref - F_fdm) / (eta R eps cos 2 alpha) of a "
                     "held pair in elongation (mean of the 0-degree alignments); Gs, Gr = c_t - missing shear / roll resistance, units eta; mean "
                     "(and max - min) over 4 grid alignments",
            "command": C.command("near_contact_table"), "retract": w, "retract_radius": wr,
            "r_over_h": data["r_over_h"], "gap_over_h": data["gaps"], **out}


def shipped():
    """The package table as shipped (`TABLE`), which the page compares with the rows."""
    with open(TABLE) as fh:
        return json.load(fh)


def load():
    """The stored rows (`stored`), the table they give (`table`) and the shipped table: the page's
    data (no solve)."""
    data = stored()
    return {**data, "table": table(data), "shipped": shipped()}


if __name__ == "__main__":
    from fdm.cli import script

    script(main)
