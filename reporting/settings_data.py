"""The data of the settings guide (`reporting.pages.settings_guide`): every measured error of the
stored reports as cells of one setting (description, near-contact model, N_c rule, resolution)
at one (phi, R/h) point, each with its source file and the command of the report that owns it,
and the measured costs. Reads stored data only (the files of the registry entry ``settings``);
nothing is solved.

    analyse() -> dict            the error cells, the costs and the sources, plain data
"""
from __future__ import annotations

import csv
import fnmatch
import functools
import glob
import json
import math
import os

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
NAME = "settings"
COMMAND = ".venv/bin/fdm report settings"
#: accuracy targets of the recommendation, in percent
THRESHOLDS = (1.0, 2.0, 5.0)
#: regimes: phi bands (lo, hi], hi None = no bound; gap bands [lo, hi) in h
PHI_BANDS = ((0.0, 0.2, "phi <= 0.2"), (0.2, 0.3, "0.2 < phi <= 0.3"), (0.3, 0.4, "0.3 < phi <= 0.4"),
             (0.4, None, "phi > 0.4"))
GAP_BANDS = ((1.0, None, "gap >= 1 h"), (0.25, 1.0, "0.25 h <= gap < 1 h"), (0.0, 0.25, "gap < 0.25 h"))

#: the gauges: what is measured, how the error is defined, the axis of the table and the figure
GAUGES = (
    {"key": "eta_r", "title": "eta_r in region A of production configurations",
     "what": "the relative viscosity of region A (Eqs. 28-29) of stored production / Fig. 23 configurations, fdm on "
             "the Table 1 mesh against the boundary-fitted reference (P3, A's sides as mesh edges); a cell is one "
             "run's mean over its configurations (+- their spread), or one phi band of the production-accuracy "
             "configurations",
     "error": "(eta_r[fdm] - eta_r[ref]) / eta_r[ref]", "x": "phi", "regime": "phi", "columns": "band"},
    {"key": "array", "title": "Square array of fixed cylinders: drag",
     "what": "one fixed disk per periodic cell, mean velocity 1: the drag against the converged periodic reference "
             "(boundary-fitted, and boundary-integral values); resolution 'R/h ~ k' = the grid chosen for that R/h at "
             "each phi, 'grid N' = N elements per cell side at every phi",
     "error": "(F[fdm] - F[ref]) / F[ref]", "x": "phi", "regime": "phi", "columns": "phi"},
    {"key": "random", "title": "Random periodic cell: per-disk force (rms)",
     "what": "fixed disks at random in the periodic cell: the rms over the disks of |F_i[fdm] - F_i[ref]| over the "
             "mean |F_ref| (a magnitude: no sign)",
     "error": "rms_i |F_i[fdm] - F_i[ref]| / mean_i |F_i[ref]|", "x": "r_over_h", "regime": "phi", "columns": "r_over_h"},
    {"key": "single", "title": "Single disk (the Section 5 test): particle part of the bulk stress",
     "what": "one fixed disk in pure strain in the unit box: the bulk stress against the converged boundary-fitted "
             "reference, over the reference's particle contribution",
     "error": "(bulk_xx[fdm] - bulk_xx[ref]) / particle_xx[ref]", "x": "r_over_h", "regime": "phi", "columns": "r_over_h"},
    {"key": "pair", "title": "Free pair near contact: separation velocity",
     "what": "two free disks in the box, line of centres along x, at surface gaps 4 h to 0.1 h: the separation "
             "velocity against the boundary-fitted reference, over the reference's |U2 - U1|; the regimes are gap "
             "bands (the pair has no phi)",
     "error": "(v_n[fdm] - v_n[ref]) / |U2 - U1|[ref]", "x": "gap_h", "regime": "gap", "columns": "gap_h"},
)


# ------------------------------------------------------------------------ stored files, owners
def _abs(rel):
    return os.path.join(ROOT, rel)


def _json(rel):
    with open(_abs(rel)) as f:
        return json.load(f)


def _csv(rel):
    with open(_abs(rel)) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def _reads(rel, pattern):
    """True when the registry input `pattern` (a path, a folder or a glob) covers the file `rel`."""
    return rel == pattern or rel.startswith(pattern.rstrip("/") + "/") or fnmatch.fnmatch(rel, pattern)


@functools.lru_cache(maxsize=None)
def owner(rel):
    """Name of the registered report that owns the stored file `rel`: the one that writes it, else
    the reader named after the file's folder or stem, else the first that reads it (None: none)."""
    from .registry import REPORTS

    reports = [r for r in REPORTS if r.name != NAME]
    writers = [r for r in reports if rel in r.outputs]
    if writers:
        return writers[0].name
    readers = [r for r in reports if any(_reads(rel, p) for p in r.inputs)]
    parts = set(os.path.splitext(rel)[0].split("/"))
    pick = [r for r in readers if r.name in parts] or readers
    return pick[0].name if pick else None


def command_of(rel):
    """The command that regenerates the stored file `rel`: its owner's ``command(solve=True)``."""
    from .registry import BY_NAME

    name = owner(rel)
    return BY_NAME[name].command(solve=True) if name else "(no registered report)"


def _measured_by(rel):
    """The command a stored file records as having made it, where it records one."""
    if "*" in rel or not os.path.isfile(_abs(rel)):
        return None
    if rel.endswith(".csv"):
        with open(_abs(rel)) as f:
            first = f.readline().strip()
        return first.lstrip("# ").strip() if first.startswith("#") else None
    body = _json(rel)
    return body.get("command") or body.get("cmd") if isinstance(body, dict) else None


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
    a = _json("runs/reports/nc_opt_fig23.json")["data"]
    out = {(round(r["R"], 6), int(a["grid"])): int(r["nc_opt"]) for r in a["rows"]}
    b = _json("runs/reports/nc_convergence.json")["data"]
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


def _nc_settings():
    """The N_c rules, descriptions and near-contact models the code offers, with the R/h where
    N_c,opt of reports/nc_opt_fig23.md differs from the default rule."""
    from fdm.description import DEFAULT, DESCRIPTIONS
    from fdm.lubrication import MODELS, Lubrication
    from fdm.scene import default_nc
    from fdm.scenes import PAPER_NC

    a = _json("runs/reports/nc_opt_fig23.json")["data"]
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
    cfgs = [_json(os.path.relpath(p, ROOT)) for p in sorted(glob.glob(_abs(pattern)))]
    E = [errors(d) for d in cfgs]
    phis = np.array([PA.phi_A(d["centres"], PA.R) for d in cfgs])
    stored = _json("reports/production_accuracy.json")["settings"]["fdm_h_off"]["eta_r_A_by_phi"]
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
    a = _json(src)
    return [_cell("eta_r", src, r["eta_r_A"], r["radius"] / a["h"], phi=r["phi"], std=r["eta_r_A_std"],
                  n=r["snapshots"], nc=r["nc"], nc_rule=nc_rule(r["nc"], r["radius"], a["h"])) for r in a["runs"]]


def _eta_radius_accuracy_table():
    """eta_r cells of the table-model runs on their own configurations (reports/radius_accuracy_table.json):
    one per run at h (N_c as the run's results.csv records it) and, where solved, at h/2."""
    from fdm.scene import default_nc

    src = "reports/radius_accuracy_table.json"
    a = _json(src)
    nc_of = {r["run"]: int(r["nc"]) for r in _csv("runs/viscosity_curve_table/results.csv")}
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

    h = _json("reports/radius_accuracy_table.json")["h"]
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
    for row in _json(src)["rows"]:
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
    r = _json(src)["random"]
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
    a = _json(src)["data"]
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
    a = _json(src)["data"]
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
    for row in _json(src):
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


# ------------------------------------------------------------------------------------ cost
def _cost_relative():
    """Seconds of one production solve per setting, interleaved in one process
    (runs/particle_description/cost.json): ratio to the ring with the table model, per configuration."""
    src = "runs/particle_description/cost.json"
    rows = _json(src)["rows"]
    out = {}
    for r in rows:
        desc, _, model = r["layout"].partition(" + ")
        e = out.setdefault(r["layout"], {"description": desc, "model": model or "none", "by_n": {}, "seconds": {},
                                         "source": src, "command": command_of(src)})
        e["by_n"][str(r["n"])] = r["ratio"]
        e["seconds"][str(r["n"])] = r["seconds"]
    for e in out.values():
        e["ratio"] = float(np.mean(list(e["by_n"].values())))
    return list(out.values())


def _median_step(rel, n=None):
    rows = _csv(rel)[:n]
    return float(np.median([float(r["t_step"]) for r in rows])), len(rows)


def _step_rows_runs():
    """Seconds per step and memory of the Fig. 23 sweeps (results.csv), median per number of disks."""
    out = []
    for rel, model in (("runs/viscosity_curve/results.csv", "none"), ("runs/viscosity_curve_table/results.csv", "table")):
        rows = _csv(rel)
        for n in sorted({int(r["n_particles"]) for r in rows}):
            mine = [r for r in rows if int(r["n_particles"]) == n]
            s = [float(r["s_per_step"]) for r in mine]
            mb = [float(r["rss_ref_mb"]) for r in mine if r["rss_ref_mb"] not in ("", "nan", "na")]
            mb = [m for m in mb if math.isfinite(m)]
            many = len(mine) > 1
            out.append({"what": f"Fig. 23 sweep: median over {len(mine)} runs (min-max)" if many else "Fig. 23 sweep: one run",
                        "model": model, "n_particles": n, "seconds": float(np.median(s)),
                        "seconds_range": [min(s), max(s)] if many else None, "memory_mb": float(np.median(mb)) if mb else None,
                        "memory_range": [min(mb), max(mb)] if len(mb) > 1 else None,
                        "source": rel, "command": command_of(rel), "measured_by": None})
    return out


def _step_rows_bench():
    """The production-step benchmark, the cut-off run beside its paper-method twin, and the memory run."""
    src = "benchmarks/baselines/production_step.json"
    b = _json(src)
    out = [{"what": f"benchmark `{r['case']}` run with {r['n_particles']} disks, median of {r['steps']} steps", "model": "none",
            "n_particles": r["n_particles"], "seconds": r["median_t_step"]["fixed-fluid"], "memory_mb": None,
            "source": src, "command": command_of(src), "measured_by": b["command"]} for r in b["runs"]]
    lub, n_lub = _median_step("runs/suspension_150_lub/series.csv")
    base, _ = _median_step("runs/suspension_150/series.csv", n_lub)
    for rel, model, s in (("runs/suspension_150/series.csv", "none", base),
                          ("runs/suspension_150_lub/series.csv", "cutoff", lub)):
        out.append({"what": f"150-disk run, median of its first {n_lub} steps", "model": model, "n_particles": 150,
                    "seconds": s, "memory_mb": None, "source": rel, "command": command_of(rel), "measured_by": None})
    mem = "benchmarks/baselines/memory_suspension_225_after.csv"
    rows = _csv(mem)
    out.append({"what": f"memory run ({len(rows)} steps), peak RSS of a step", "model": "none", "n_particles": 225,
                "seconds": None, "memory_mb": max(float(r["rss_peak_mb"]) for r in rows), "source": mem,
                "command": command_of(mem), "measured_by": _measured_by(mem)})
    return out


def _cost_h2():
    """Wall seconds of one solve at h/2 over one at h of the production-accuracy configurations."""
    pattern = "runs/production_accuracy/*.json"
    r = [d["fdm_h/2_off"]["seconds"] / d["fdm_h_off"]["seconds"]
         for d in (_json(os.path.relpath(p, ROOT)) for p in sorted(glob.glob(_abs(pattern))))]
    return {"median": float(np.median(r)), "min": float(min(r)), "max": float(max(r)), "n": len(r),
            "source": pattern, "command": command_of(pattern)}


def _cost_single():
    """Wall seconds of the single-disk fdm solves of runs/reports/speed_vs_error.json (first and warm)."""
    src = "runs/reports/speed_vs_error.json"
    rows = _json(src)["data"]["single"]["rows"]
    return [{"level": r["level"], "backend": r["backend"], "seconds_first": r["time"], "seconds_warm": r["warm"],
             "err_pct": 100 * r["err"], "source": src, "command": command_of(src)}
            for r in rows if r["solver"] == "fdm"]


def costs():
    """Every stored cost: relative (interleaved), per step, memory, the h/2 factor, single-disk solves."""
    return {"relative": _cost_relative(), "steps": _step_rows_runs() + _step_rows_bench(), "h2": _cost_h2(),
            "single": _cost_single()}


# --------------------------------------------------------------------------------- analyse
def _sources(cells, cost):
    paths = [c["source"] for c in cells] + [c["source"] for c in cost["relative"]] + \
        [c["source"] for c in cost["steps"]] + [cost["h2"]["source"]] + [c["source"] for c in cost["single"]] + \
        ["runs/reports/nc_opt_fig23.json", "runs/viscosity_curve_table/results.csv"]
    return [{"path": p, "report": owner(p), "command": command_of(p), "measured_by": _measured_by(p)}
            for p in dict.fromkeys(paths)]


def analyse():
    """Every measured error of the stored reports as cells, the costs, the cross-checks between
    sources that measured the same point, and the sources with their commands (plain data)."""
    raw = [c for read in READERS for c in read()]
    cells, checks = dedupe(raw)
    cost = costs()
    return {"gauges": [{**g, "bands": [list(b) for b in (GAP_BANDS if g["regime"] == "gap" else PHI_BANDS)]}
                       for g in GAUGES],
            "thresholds": list(THRESHOLDS), "cells": cells, "cross_checks": checks, "costs": cost,
            "settings": _nc_settings(), "sources": _sources(cells, cost), "command": COMMAND}
