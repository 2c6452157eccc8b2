"""The measured errors of the settings guide as cells: one setting (description, near-contact
model, N_c rule, resolution) at one (phi, R/h) point with its error, its source file and the
command of the report that owns it, read gauge by gauge from the stored data (no solve); the N_c
rule a cell's N_c follows; `dedupe`, where two sources measured the same point."""
from __future__ import annotations

import functools
import glob
import math
import os

import numpy as np

from .settings_sources import ROOT, command_of, path_of, read_csv, read_json


def _cell(gauge, source, err, r_over_h, *, description="ring", model="none", nc_rule="default", nc=None,
          resolution=None, phi=None, gap_h=None, std=None, n=1, signed=True):
    """One measured error (a fraction, stored in percent) of one setting at one (phi, R/h) point."""
    return {"gauge": gauge, "description": description, "model": model, "nc_rule": nc_rule, "nc": nc,
            "resolution": resolution or f"R/h {r_over_h:.3g}", "r_over_h": float(r_over_h),
            "phi": None if phi is None else float(phi), "gap_h": None if gap_h is None else float(gap_h),
            "err_pct": 100.0 * float(err), "std_pct": None if std is None else 100.0 * float(std), "n": int(n),
            "signed": signed, "source": source, "command": command_of(source)}


# ------------------------------------------------------------------------------- N_c rules
def _box_side():
    """Side of the Section 5 box (`fdm.scenes.paper_single`'s default L)."""
    import inspect

    from fdm.scenes import paper_single

    return float(inspect.signature(paper_single).parameters["L"].default)


@functools.lru_cache(maxsize=None)
def _nc_opt():
    """{(R, grid): N_c,opt} of the single-disk scans: reports/nc_opt_fig23.md first (the rule of the
    Fig. 23 runs), then the scans of runs/reports/nc_convergence.json."""
    a = read_json("runs/reports/nc_opt_fig23.json")["data"]
    out = {(round(r["R"], 6), int(a["grid"])): int(r["nc_opt"]) for r in a["rows"]}
    b = read_json("runs/reports/nc_convergence.json")["data"]
    for r in [v for _, v in b["summary"]["__items__"]] + b["radii"]:
        out.setdefault((round(r["radius"], 6), int(r["grid"])), int(r["nc_opt"]))
    return out


def nc_rule(nc, radius, h, density=1.0):
    """Name of the N_c rule that gives `nc` for a disk of `radius` on elements of size `h`: 'default'
    (`fdm.scene.default_nc`), 'N_c,opt' (the single-disk scan), the paper's 28, the former
    round(2 pi R/h), else the number itself."""
    from fdm.scene import default_nc
    from fdm.scenes import PAPER_NC

    grid = int(round(_box_side() / h))
    if nc == default_nc(radius, h, density):
        return "default"
    if nc == _nc_opt().get((round(radius, 6), grid)):
        return "N_c,opt"
    if nc == PAPER_NC:
        return f"{PAPER_NC} (the paper's)"
    if nc == round(2 * math.pi * radius / h):
        return "round(2 pi R/h)"
    return str(nc)


def nc_settings():
    """The N_c rules, descriptions and near-contact models the code offers, with the R/h where
    N_c,opt of reports/nc_opt_fig23.md differs from the default rule."""
    from fdm.description import DEFAULT, DESCRIPTIONS
    from fdm.lubrication import MODELS, Lubrication
    from fdm.scene import default_nc
    from fdm.scenes import PAPER_NC

    a = read_json("runs/reports/nc_opt_fig23.json")["data"]
    h = _box_side() / a["grid"]
    differ = [{"R": r["R"], "r_over_h": r["R"] / h, "nc_opt": r["nc_opt"], "default": default_nc(r["R"], h)}
              for r in a["rows"] if r["nc_opt"] != default_nc(r["R"], h)]
    return {"descriptions": sorted(DESCRIPTIONS), "default_description": DEFAULT, "models": list(MODELS),
            "default_model": Lubrication.__dataclass_fields__["model"].default, "paper_nc": PAPER_NC,
            "nc_opt_differs": differ, "nc_opt_source": "runs/reports/nc_opt_fig23.json",
            "nc_opt_rows": len(a["rows"])}


# --------------------------------------------------------------------------- gauge: eta_r
#: the settings of cases.production_accuracy: stored key -> (near-contact model, h divisor)
PRODUCTION_SETTINGS = (("fdm_h_off", "none", 1), ("fdm_h_table", "table", 1), ("fdm_h_lub", "cutoff", 1),
                       ("fdm_h/2_off", "none", 2), ("fdm_h/2_lub", "cutoff", 2))


def _eta_production_accuracy():
    """eta_r cells of the production-accuracy configurations (R = 0.03 runs), per phi band of the
    report (`reporting.pages.production_accuracy.by_phi`): the paper's method's bands as
    reports/production_accuracy.json stores them, the other settings' from the configurations."""
    from cases import production_accuracy as PA
    from .pages.production_accuracy import PHI_BANDS as BANDS, by_phi, errors
    from fdm.scene import default_nc

    pattern = "runs/production_accuracy/*.json"
    cfgs = [read_json(os.path.relpath(p, ROOT)) for p in sorted(glob.glob(path_of(pattern)))]
    E = [errors(d) for d in cfgs]
    phis = np.array([PA.phi_A(d["centres"], PA.R) for d in cfgs])
    stored = read_json("reports/production_accuracy.json")["settings"]["fdm_h_off"]["eta_r_A_by_phi"]
    out = []
    for key, model, div in PRODUCTION_SETTINGS:
        h = PA.H / div
        bands = stored if key == "fdm_h_off" else by_phi(cfgs, E, key, phis)
        for b in bands:
            lo, hi = next((lo, hi) for lo, hi in BANDS if lo <= b["phi"] < hi)
            ncs = {d["nc"] if d["nc"] is not None and div == 1 else default_nc(PA.R, h)
                   for d, p in zip(cfgs, phis) if lo <= p < hi}
            nc = ncs.pop() if len(ncs) == 1 else None
            src = "reports/production_accuracy.json" if key == "fdm_h_off" else pattern
            out.append(_cell("eta_r", src, b["mean"], PA.R / h, model=model, phi=b["phi"], std=b["std"], n=b["n"],
                             nc=nc, nc_rule=nc_rule(nc, PA.R, h) if nc else "mixed"))
    return out


def _eta_radius_accuracy():
    """eta_r cells of the paper's method at the other Fig. 23 radii (reports/radius_accuracy.json),
    one per run: the mean over its snapshots."""
    src = "reports/radius_accuracy.json"
    a = read_json(src)
    return [_cell("eta_r", src, r["eta_r_A"], r["radius"] / a["h"], phi=r["phi"], std=r["eta_r_A_std"],
                  n=r["snapshots"], nc=r["nc"], nc_rule=nc_rule(r["nc"], r["radius"], a["h"])) for r in a["runs"]]


def _eta_radius_accuracy_table():
    """eta_r cells of the table-model runs on their own configurations (reports/radius_accuracy_table.json):
    one per run at h (N_c as the run's results.csv records it) and, where solved, at h/2."""
    from fdm.scene import default_nc

    src = "reports/radius_accuracy_table.json"
    a = read_json(src)
    nc_of = {r["run"]: int(r["nc"]) for r in read_csv("runs/viscosity_curve_table/results.csv")}
    out = []
    for r in a["runs"]:
        nc = nc_of.get(r["name"])
        out.append(_cell("eta_r", src, r["eta_r_A"], r["radius"] / a["h"], model="table", phi=r["phi"],
                         std=r["eta_r_A_std"], n=r["snapshots"], nc=nc,
                         nc_rule=nc_rule(nc, r["radius"], a["h"]) if nc else "?"))
    runs = {r["name"]: r for r in a["runs"]}
    for name in dict.fromkeys(f["name"] for f in a["fine"]):
        e = np.array([f["err_h2"] for f in a["fine"] if f["name"] == name])
        R, h2 = runs[name]["radius"], a["h"] / 2
        out.append(_cell("eta_r", src, e.mean(), R / h2, model="table", phi=runs[name]["phi"],
                         std=e.std(ddof=1) if len(e) > 1 else None, n=len(e), nc=default_nc(R, h2)))
    return out


def _eta_particle_description():
    """eta_r cells of every stored layout of `cases.particle_description` on the 36 table-run
    configurations (runs/particle_description/<layout>.json), per run, without a near-contact model
    and, where measured, with the layout's table model."""
    from cases import particle_description as PD
    from fdm.scene import default_nc

    from .pages.particle_description import by_run

    h = read_json("reports/radius_accuracy_table.json")["h"]
    out = []
    for d in PD.stored():
        lay = d["layout"]
        src = f"runs/particle_description/{lay['name']}.json"
        for key, model in (("snapshots", "none"), ("snapshots_table", "table")):
            snaps = d.get(key) or []
            for name, (mean, std, n) in by_run(snaps).items():
                mine = [s for s in snaps if s["name"] == name]
                R = mine[0]["radius"]
                nc = default_nc(R, h, lay["ring_density"])
                out.append(_cell("eta_r", src, mean, R / h, description=lay["name"], model=model, nc=nc,
                                 phi=np.mean([s["phi_A"] for s in mine]), std=std if n > 1 else None, n=n))
        out += _eta_configs(d, src, h)
    return out


def _eta_configs(d, src, h):
    """eta_r cells of a layout on the stored radius-accuracy configurations (three of each
    paper-method Fig. 23 run), per run: the ``configs`` gauges of `cases.particle_description`."""
    out = []
    lay = d["layout"]
    for key, model in (("configs", "none"), ("configs_table", "table")):
        runs = {}
        for c in d.get(key) or []:
            if c["study"] == "radius_accuracy":
                runs.setdefault(c["name"].split("_step")[0], []).append(c)
        for cs in runs.values():
            e = np.array([c["err"] for c in cs])
            out.append(_cell("eta_r", src, e.mean(), cs[0]["radius"] / h, description=lay["name"], model=model,
                             nc=cs[0]["nc"][0], phi=np.mean([c["phi_A"] for c in cs]),
                             std=e.std(ddof=1) if e.size > 1 else None, n=e.size))
    return out


# --------------------------------------------------------------------------- gauge: array
def _array_periodic_array():
    """Square-array drag cells of reports/periodic_array.json (the paper's ring): at R/h ~ 3 and 6
    and on the fixed grids."""
    src = "reports/periodic_array.json"
    out = []
    for row in read_json(src)["rows"]:
        phi = row["phi"]
        R = math.sqrt(phi / math.pi)                     # one disk in the unit cell
        for q in row["resolution"]:
            out.append(_cell("array", src, q["err"], q["r_over_h"], phi=phi, nc=q["nc"], resolution=f"R/h ~ {q['target']:g}",
                             nc_rule=nc_rule(q["nc"], R, R / q["r_over_h"])))
        for g, q in row["fdm"].items():
            out.append(_cell("array", src, q["err"], R * int(g), phi=phi, nc=q["nc"], resolution=f"grid {g}",
                             nc_rule=nc_rule(q["nc"], R, 1.0 / int(g))))
    return out


def _array_particle_description():
    """Square-array drag cells of every layout of runs/particle_description/ measured on the array."""
    from cases import particle_description as PD

    out = []
    for d in PD.stored():
        if "array" not in d:
            continue
        lay, a = d["layout"], d["array"]
        src = f"runs/particle_description/{lay['name']}.json"
        for label, table in (("R/h ~ {}", a["by_r_over_h"]), ("grid {}", a["by_grid"])):
            for phi, by in table.items():
                R = math.sqrt(float(phi) / math.pi)
                for k, q in by.items():
                    out.append(_cell("array", src, q["err"], q["r_over_h"], description=lay["name"], phi=float(phi),
                                     nc=q["nc"], resolution=label.format(k),
                                     nc_rule=nc_rule(q["nc"], R, R / q["r_over_h"], lay["ring_density"])))
    return out


# -------------------------------------------------------------------------- gauge: random
def _random_cells():
    """Random periodic cell: per-disk force rms of reports/periodic_array.json (the ring) and of the
    layouts of runs/particle_description/."""
    from cases import particle_description as PD
    from cases.periodic_array import PHI_RANDOM

    src = "reports/periodic_array.json"
    r = read_json(src)["random"]
    out = [_cell("random", src, row["rms"], r["radius"] * row["grid"], phi=PHI_RANDOM, signed=False)
           for row in r["rows"]]
    for d in PD.stored():
        if "random" in d:
            name = d["layout"]["name"]
            out += [_cell("random", f"runs/particle_description/{name}.json", q["rms"], q["r_over_h"], description=name,
                          phi=PHI_RANDOM, signed=False) for q in d["random"].values()]
    return out


# -------------------------------------------------------------------------- gauge: single
#: N_c rules a single-disk scan row is kept for (the scans hold every N_c)
SINGLE_RULES = ("default", "N_c,opt", "28 (the paper's)")


def _single(src, radius, grid, nc, err, description="ring", density=1.0):
    L = _box_side()
    h = L / grid
    return _cell("single", src, err, radius / h, description=description, nc=nc, phi=math.pi * radius ** 2 / L ** 2,
                 nc_rule=nc_rule(nc, radius, h, density))


def _single_nc_opt():
    """Single-disk cells of runs/reports/nc_opt_fig23.json: N_c,opt and the default rule at each radius."""
    src = "runs/reports/nc_opt_fig23.json"
    a = read_json(src)["data"]
    out = []
    for r in a["rows"]:
        out.append(_single(src, r["R"], a["grid"], r["nc_opt"], r["err_opt"]))
        if r["default"] != r["nc_opt"]:
            out.append(_single(src, r["R"], a["grid"], r["default"], r["err_default"]))
    return out


def _single_nc_convergence():
    """Single-disk cells of runs/reports/nc_convergence.json: the scans at R = 0.05 per grid and at
    the other radii, at the N_c of the offered rules."""
    src = "runs/reports/nc_convergence.json"
    a = read_json(src)["data"]
    scans = [(s["radius"], g, rows) for (g, rows), (_, s) in zip(a["scans"]["__items__"], a["summary"]["__items__"])]
    scans += [(r["radius"], r["grid"], r["rows"]) for r in a["radii"]]
    out = []
    for R, g, rows in scans:
        cells = [_single(src, R, g, row["nc"], row["err"]) for row in rows]
        out += [c for c in cells if c["nc_rule"] in SINGLE_RULES]
    return out


def _single_particle_description():
    """Single-disk cells (the Section 5 test, default N_c of the layout) of runs/particle_description/."""
    import inspect

    from cases import particle_description as PD
    from fdm.scenes import paper_single

    R = float(inspect.signature(paper_single).parameters["radius"].default)
    out = []
    for d in PD.stored():
        lay = d["layout"]
        for g, q in d.get("section5", {}).items():
            out.append(_single(f"runs/particle_description/{lay['name']}.json", R, int(g), q["nc"], q["err"],
                               lay["name"], lay["ring_density"]))
    return out


# ---------------------------------------------------------------------------- gauge: pair
#: runs/near_contact/rows.json setting keys -> near-contact model
PAIR_MODELS = (("off", "none"), ("on", "cutoff"), ("series", "series"), ("table", "table"))


def _pair_near_contact():
    """Free-pair cells of runs/near_contact/rows.json (the ring): line of centres along x, every gap
    with a reference, every model."""
    src = "runs/near_contact/rows.json"
    out = []
    for row in read_json(src):
        if "ref" not in row or row["angle"] != 0.0 or row["gap_h"] <= 0:
            continue
        for key, model in PAIR_MODELS:
            out.append(_cell("pair", src, row[key]["err_n"], row["radius"] * row["grid"], model=model,
                             gap_h=row["gap_h"]))
    return out


def _pair_particle_description():
    """Free-pair cells of the layouts of runs/particle_description/ (no model, and their table model)."""
    from cases import particle_description as PD

    out = []
    for d in PD.stored():
        name = d["layout"]["name"]
        for key, model in (("pairs", "none"), ("pairs_table", "table")):
            out += [_cell("pair", f"runs/particle_description/{name}.json", p["err_n"], p["r_over_h"], description=name,
                          model=model, gap_h=p["gap_h"]) for p in d.get(key, [])]
    return out


READERS = (_eta_radius_accuracy_table, _eta_production_accuracy, _eta_radius_accuracy, _eta_particle_description,
           _array_periodic_array, _array_particle_description, _random_cells, _single_nc_opt, _single_nc_convergence,
           _single_particle_description, _pair_near_contact, _pair_particle_description)


def _key(c):
    return (c["gauge"], c["description"], c["model"], c["nc_rule"], c["nc"], c["resolution"],
            None if c["phi"] is None else round(c["phi"], 4), round(c["r_over_h"], 3), c["gap_h"])


def dedupe(cells):
    """(cells, cross-checks): the first cell of each setting and point in reading order (the owning
    report's source comes first); a later one from another file becomes a cross-check."""
    kept, checks = {}, []
    for c in cells:
        k = _key(c)
        if k not in kept:
            kept[k] = c
        elif kept[k]["source"] != c["source"]:
            checks.append({"gauge": c["gauge"], "kept": kept[k]["source"], "other": c["source"],
                           "diff_pct": c["err_pct"] - kept[k]["err_pct"]})
    return list(kept.values()), checks
