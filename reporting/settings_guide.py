"""Choosing settings for an accuracy: fdm's measured error over the area fraction phi and the
resolution R/h for every setting the project offers (grid, N_c rule, particle description,
near-contact model), beside the cost and the command that measured each number.

Reads stored data only (the report JSONs and run folders listed in the registry entry
``settings``); nothing is solved. The contract of the report:

    analyse() -> dict            the error cells, the costs and the sources, plain data
    render(data, out_dir)        out_dir/settings.md and out_dir/settings.png, from `data` only
    headline(data) -> str        the dashboard's line (`reporting.dashboard`)

    .venv/bin/fdm report settings
"""
from __future__ import annotations

import csv
import fnmatch
import functools
import glob
import io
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
    report (`cases.production_accuracy_report.by_phi`): the paper's method's bands as
    reports/production_accuracy.json stores them, the other settings' from the configurations."""
    from cases import production_accuracy as PA
    from cases.production_accuracy_report import PHI_BANDS as BANDS, by_phi, errors, phi_A
    from fdm.scene import default_nc

    pattern = "runs/production_accuracy/*.json"
    cfgs = [_json(os.path.relpath(p, ROOT)) for p in sorted(glob.glob(_abs(pattern)))]
    E = [errors(d) for d in cfgs]
    phis = np.array([phi_A(d["centres"], PA.R) for d in cfgs])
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

    from .particle_description import by_run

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


# --------------------------------------------------------------------------- recommendation
def in_band(cell, gauge, band):
    """True when `cell` lies in the regime `band` of `gauge` (phi: (lo, hi]; gap: [lo, hi))."""
    lo, hi = band[0], band[1]
    if gauge["regime"] == "gap":
        x = cell["gap_h"]
        return x is not None and x >= lo and (hi is None or x < hi)
    x = cell["phi"]
    return x is not None and x > lo and (hi is None or x <= hi)


def option_label(o):
    nc = "" if o["nc_rule"] == "default" else f", {_nc_text(o['nc_rule'])}"
    return f"{o['description']} + {o['model']}{nc}, {o['resolution']}"


def _factor(relative, description, model):
    """The measured cost ratio of (description, model), None where not measured."""
    return next((r["ratio"] for r in relative if r["description"] == description and r["model"] == model), None)


def options(cells, relative):
    """The settings (description, model, N_c rule, resolution) among `cells`, each with its worst
    |error|, its largest R/h, its measured cost ratio and the phi / gap span of its cells."""
    groups = {}
    for c in cells:
        groups.setdefault((c["description"], c["model"], c["nc_rule"], c["resolution"]), []).append(c)
    out = []
    for (desc, model, rule, res), cs in groups.items():
        w = max(cs, key=lambda c: abs(c["err_pct"]))
        xs = [c["phi"] if c["phi"] is not None else c["gap_h"] for c in cs]
        o = {"description": desc, "model": model, "nc_rule": rule, "resolution": res, "worst_pct": w["err_pct"],
             "worst_std_pct": w["std_pct"], "r_over_h": max(c["r_over_h"] for c in cs),
             "factor": _factor(relative, desc, model), "x_min": min(xs), "x_max": max(xs), "n_cells": len(cs),
             "sources": sorted({c["source"] for c in cs})}
        o["label"] = option_label(o)
        out.append(o)
    return out


#: how the recommendation orders settings by cost (quoted on the page)
COST_RULE = ("cheapest = the smallest R/h (at a fixed radius the element count grows as (R/h)^2), then the smallest "
             "measured cost ratio of the description and model; a setting whose cost was not measured comes last")


def cost_key(o):
    """Sort key of `COST_RULE`: (R/h, measured cost ratio or inf, label)."""
    return (round(o["r_over_h"], 2), math.inf if o["factor"] is None else o["factor"], o["label"])


def recommend(data):
    """Per gauge and regime: the cheapest setting whose worst measured |error| there is within each
    threshold (None: no measured setting is), the most accurate one, and the number of cells."""
    out = []
    for g in data["gauges"]:
        cells = [c for c in data["cells"] if c["gauge"] == g["key"]]
        for band in g["bands"]:
            opts = options([c for c in cells if in_band(c, g, band)], data["costs"]["relative"])
            picks = {}
            for t in data["thresholds"]:
                ok = sorted((o for o in opts if abs(o["worst_pct"]) <= t), key=cost_key)
                picks[f"{t:g}"] = ok[0] if ok else None
            best = min(opts, key=lambda o: (abs(o["worst_pct"]), cost_key(o))) if opts else None
            out.append({"gauge": g["key"], "title": g["title"], "regime": band[2], "n_options": len(opts),
                        "n_cells": sum(o["n_cells"] for o in opts), "picks": picks, "best": best})
    return out


def no_setting(rec, threshold):
    """The regimes of `recommend`'s rows that hold measurements but no setting within `threshold`
    (a key of the picks, e.g. '1')."""
    return [r for r in rec if r["n_cells"] and r["picks"][threshold] is None]


def short_label(o):
    """A setting in a few words: description + model, the N_c rule where not the default, resolution."""
    nc = "" if o["nc_rule"] == "default" else f" {_nc_text(o['nc_rule'])}"
    return f"{o['description']} + {o['model']}{nc} {o['resolution']}"


def headline(data):
    """One line: per phi band, the cheapest setting within 1% on eta_r and on the square-array drag
    (its worst |error|), or the best measured where none is."""
    rec = recommend(data)
    t = f"{data['thresholds'][0]:g}"
    parts = []
    for gauge, name in (("eta_r", "eta_r in A"), ("array", "square-array drag")):
        cells = []
        for r in (r for r in rec if r["gauge"] == gauge):
            p = r["picks"][t]
            if p is not None:
                cells.append(f"{r['regime']}: {short_label(p)} ({abs(p['worst_pct']):.2f}%)")
            elif r["best"] is not None:
                cells.append(f"{r['regime']}: none (best {short_label(r['best'])}, {abs(r['best']['worst_pct']):.2f}%)")
            else:
                cells.append(f"{r['regime']}: not measured")
        parts.append(f"{t}% on {name}: " + "; ".join(cells))
    return " | ".join(parts)


# ------------------------------------------------------------------------------------ render
def _fmt(c, foot):
    """One cell entry: signed (or rms) error in percent, +- spread, its source footnote."""
    v = f"{c['err_pct']:+.2f}%" if c["signed"] else f"{c['err_pct']:.2f}%"
    if c["std_pct"] is not None and c["n"] > 1:
        v += f" +- {c['std_pct']:.2f}"
    return f"{v}[^{foot[c['source']]}]"


def _nc_text(rule):
    """An N_c rule as the tables print it."""
    return rule if rule.startswith("N_c") else f"N_c {rule}"


def _column(c, gauge):
    """The table column of a cell: its phi band, phi, R/h or gap."""
    if gauge["columns"] == "band":
        return next(b[2] for b in gauge["bands"] if in_band(c, gauge, b))
    if gauge["columns"] == "phi":
        return f"phi {c['phi']:g}"
    if gauge["columns"] == "gap_h":
        return f"gap {c['gap_h']:g} h"
    return f"R/h {c['r_over_h']:.3g}"


def _row(c, gauge):
    """The table row of a cell: its setting, with the resolution unless the columns are R/h."""
    base = f"{c['description']} + {c['model']}"
    if gauge["columns"] != "gap_h":
        base += f", {_nc_text(c['nc_rule'])}"
    return base if gauge["columns"] == "r_over_h" else f"{base}, {c['resolution']}"


def _order(values, cells, gauge, axis):
    """Columns / rows in a stable, meaningful order."""
    if axis == "col" and gauge["columns"] == "band":
        return [b[2] for b in gauge["bands"] if b[2] in values]

    def num(v):
        c = next(c for c in cells if (_column(c, gauge) if axis == "col" else _row(c, gauge)) == v)
        if axis == "col":
            return (-c["gap_h"] if gauge["columns"] == "gap_h" else c["phi"] if gauge["columns"] == "phi" else c["r_over_h"],)
        return (c["description"] != "ring", c["description"], c["model"], c["nc_rule"], c["r_over_h"], v)
    return sorted(values, key=num)


def _gauge_table(cells, gauge, foot):
    """Markdown table of one gauge: rows = settings, columns = phi bands / phi / R/h / gaps."""
    cols = _order({_column(c, gauge) for c in cells}, cells, gauge, "col")
    rows = _order({_row(c, gauge) for c in cells}, cells, gauge, "row")
    grid = {}
    for c in sorted(cells, key=lambda c: (c["phi"] or 0, c["r_over_h"])):
        grid.setdefault((_row(c, gauge), _column(c, gauge)), []).append(c)
    L = ["| setting | " + " | ".join(cols) + " |", "|---|" + "---|" * len(cols)]
    for r in rows:
        entries = []
        for col in cols:
            cs = grid.get((r, col), [])
            if gauge["columns"] == "band":
                entries.append("<br>".join(f"{_fmt(c, foot)} (phi {c['phi']:.2f})" for c in cs) or "-")
            else:
                entries.append("<br>".join(_fmt(c, foot) for c in cs) or "-")
        label = r
        if gauge["columns"] == "phi" and "grid" in r:
            rh = [c["r_over_h"] for (rr, _), cs in grid.items() if rr == r for c in cs]
            label += f" (R/h {min(rh):.3g}-{max(rh):.3g})"
        L.append(f"| {label} | " + " | ".join(entries) + " |")
    return L


def _cost_lines(cost, foot):
    """The cost section: relative cost per setting, seconds per step and memory, h/2, single disk."""
    L = ["Relative cost of one production solve, all settings timed interleaved in one process (best of its "
         "repeats; ratio to ring + table):", "", "| setting | " + " | ".join(
             f"{n} disks: s (ratio)" for n in cost["relative"][0]["by_n"]) + " | mean ratio |",
         "|---|" + "---|" * (len(cost["relative"][0]["by_n"]) + 1)]
    for r in cost["relative"]:
        L.append(f"| {r['description']} + {r['model']} | " + " | ".join(
            f"{r['seconds'][n]:.2f} ({r['by_n'][n]:.2f})" for n in r["by_n"]) + f" | {r['ratio']:.2f}[^{foot[r['source']]}] |")
    L += ["", "Seconds per production step and memory (shared 2-core machine; runs under different load):", "",
          "| setting | disks | what | s / step | memory: peak RSS of a step [MB] (sweeps: around step 50) |",
          "|---|---|---|---|---|"]
    for r in cost["steps"]:
        s = "-" if r["seconds"] is None else f"{r['seconds']:.2f}" + (
            f" ({r['seconds_range'][0]:.2f}-{r['seconds_range'][1]:.2f})" if r.get("seconds_range") else "")
        m = "-" if r["memory_mb"] is None else f"{r['memory_mb']:.0f}" + (
            f" ({r['memory_range'][0]:.0f}-{r['memory_range'][1]:.0f})" if r.get("memory_range") else "")
        L.append(f"| ring + {r['model']} | {r['n_particles']} | {r['what']}[^{foot[r['source']]}] | {s} | {m} |")
    h2 = cost["h2"]
    L += ["", f"Halving h (R/h doubled): one solve at h/2 takes {h2['median']:.2f}x the seconds of one at h (median over "
          f"{h2['n']} production configurations, {h2['min']:.2f}-{h2['max']:.2f})[^{foot[h2['source']]}].", "",
          "Single disk (the Section 5 test), seconds of one fdm solve:", "",
          "| level | backend | error | first solve [s] | warm [s] |", "|---|---|---|---|---|"]
    for r in cost["single"]:
        warm = "-" if r["seconds_warm"] is None else f"{r['seconds_warm']:.2f}"
        first = f"{r['seconds_first']:.2f}[^{foot[r['source']]}]"
        L.append(f"| {r['level']} | {r['backend']} | {r['err_pct']:+.2f}% | {first} | {warm} |")
    return L


def _pick(o):
    if o is None:
        return "**none**"
    f = "cost not measured" if o["factor"] is None else f"x{o['factor']:.2f}"
    sd = f" +- {o['worst_std_pct']:.2f}" if o["worst_std_pct"] is not None else ""
    cells = f"{o['n_cells']} cell{'s' if o['n_cells'] > 1 else ''}"
    return f"{o['label']}: {abs(o['worst_pct']):.2f}%{sd} ({cells}, {_span(o)}; {f})"


def _span(o):
    lo, hi = o["x_min"], o["x_max"]
    return f"at {lo:.2g}" if lo == hi else f"{lo:.2g}-{hi:.2g}"


def _recommend_lines(data):
    """The recommendation table, the regimes without a setting within the first threshold and the
    regimes without a measurement."""
    rec = recommend(data)
    ts = [f"{t:g}" for t in data["thresholds"]]
    L = ["Per gauge and regime, the cheapest measured setting whose worst |error| over its cells in the regime is "
         f"within each target ({COST_RULE}); the worst cell's spread over its configurations after +-, the phi "
         "(gap) span of its cells and its measured cost ratio (relative cost table) in brackets. A pick rests on the cells named: it is not an interpolation "
         "to other phi or R/h, and an eta_r cell is a run's mean (one configuration scatters by its +-).", "",
         "| gauge | regime | " + " | ".join(f"<= {t}%" for t in ts) + " | most accurate measured |",
         "|---|---|" + "---|" * (len(ts) + 1)]
    for r in rec:
        if r["n_cells"] == 0:
            L.append(f"| {r['gauge']} | {r['regime']} | " + " | ".join("no measurement" for _ in ts) + " | - |")
            continue
        L.append(f"| {r['gauge']} | {r['regime']} | " + " | ".join(_pick(r["picks"][t]) for t in ts)
                 + f" | {_pick(r['best'])} |")
    none, empty = no_setting(rec, ts[0]), [r for r in rec if not r["n_cells"]]
    L += ["", f"Regimes where no measured setting reaches {ts[0]}%:", ""]
    L += [f"- {r['gauge']}, {r['regime']}: best {_pick(r['best'])}" for r in none] or ["- none"]
    L += ["", "Regimes without any measurement (no stored data: nothing can be said there):", ""]
    L += [f"- {r['gauge']}, {r['regime']}" for r in empty] or ["- none"]
    return L


def _check_lines(checks):
    """Sources that measured the same setting at the same point: count and largest difference."""
    pairs = {}
    for c in checks:
        pairs.setdefault((c["gauge"], c["kept"], c["other"]), []).append(abs(c["diff_pct"]))
    if not pairs:
        return ["(no point was measured by two sources)"]
    L = ["| gauge | kept (the owner's file) | also measured in | points | largest difference [%-points] |",
         "|---|---|---|---|---|"]
    for (g, a, b), d in sorted(pairs.items()):
        L.append(f"| {g} | `{a}` | `{b}` | {len(d)} | {max(d):.2g} |")
    return L


def _settings_lines(s):
    differ = ", ".join(f"R/h {d['r_over_h']:g} (N_c,opt {d['nc_opt']}, default {d['default']})" for d in s["nc_opt_differs"])
    return [f"- grid: R/h = disk radius over element size (the Table 1 A-region element for the production runs; "
            "halving h doubles it).",
            f"- N_c rule: `default` = `fdm.scene.default_nc`, 2 ceil(density pi R/h); `N_c,opt` = the single-disk "
            f"scan's optimum (reports/nc_opt_fig23.md for the Fig. 23 radii; it differs from the default only at "
            f"{differ or 'no radius'}; where both agree the cell says `default`); `{s['paper_nc']} (the paper's)`; "
            "`round(2 pi R/h)` = the former default some production runs keep.",
            f"- particle description (`fdm.description`): named {', '.join(s['descriptions'])}; default "
            f"**{s['default_description']}** (the paper's ring); the other layouts are those measured by "
            "`cases.particle_description`.",
            f"- near-contact model: `none` = the paper's method; `fdm.lubrication.Lubrication(model=...)` with models "
            f"{', '.join(s['models'])}; `Lubrication()` defaults to **{s['default_model']}** (the production setting)."]


def _page(data, png):
    """The Markdown page from `data`."""
    sources = data["sources"]
    foot = {s["path"]: f"s{i + 1}" for i, s in enumerate(sources)}
    L = ["# Choosing settings for an accuracy", "",
         f"Generated by `{data['command']}` from stored report data only (no solve). fdm's measured error on "
         f"{len(data['gauges'])} gauges ({', '.join(g['key'] for g in data['gauges'])}), for every setting combination "
         "that was measured, over the area fraction phi and the resolution R/h, beside the cost of each setting and the "
         "command that measured each number (the footnote of each cell). Sign convention: **fdm minus reference**, "
         "relative to the reference (a negative error: fdm reads low); the random cell's rms is a magnitude. Errors are "
         "in percent. Where a table has '-', that setting was not measured there.", "",
         f"![error map]({os.path.basename(png)})", "", "## The settings", "", *_settings_lines(data["settings"]), ""]
    for g in data["gauges"]:
        cells = [c for c in data["cells"] if c["gauge"] == g["key"]]
        L += [f"## {g['title']}", "", f"Measured: {g['what']}. Error: `{g['error']}`.", ""]
        L += _gauge_table(cells, g, foot) if cells else ["(no stored measurement)"]
        L.append("")
    L += ["## Cost", "", *_cost_lines(data["costs"], foot), "", "## Recommendation per regime", "",
          *_recommend_lines(data), "", "## Sources that measured the same point", "", *_check_lines(data["cross_checks"]),
          "", "## Regenerate", "", f"This page: `{data['command']}`. The sources (each number's footnote) and the "
          "command that regenerates each:", ""]
    for cmd in dict.fromkeys(s["command"] for s in sources):
        L.append(f"- `{cmd}`: " + ", ".join(f"`{s['path']}`" for s in sources if s["command"] == cmd))
    L.append("")
    for s in sources:
        by = f"; measured by `{s['measured_by']}`" if s["measured_by"] else ""
        L.append(f"[^{foot[s['path']]}]: `{s['path']}` (report {s['report']}): `{s['command']}`{by}")
    return "\n".join(L) + "\n"


def _style(data):
    """Colour per (description, model): the named descriptions each their own, the other measured
    layouts grey; the same in every panel."""
    import matplotlib

    named = set(data["settings"]["descriptions"])
    keys = sorted({(c["description"], c["model"]) for c in data["cells"] if c["description"] in named},
                  key=lambda k: (k[0] != "ring", k))
    cmap = matplotlib.colormaps["tab10"]
    colour = {k: cmap(i % 10) for i, k in enumerate(keys)}
    return lambda c: colour.get((c["description"], c["model"]), "0.7"), colour


def _marker_of(g):
    """What the marker shows in a panel: the N_c rule where the x axis is R/h, else the resolution."""
    return "nc_rule" if g["x"] == "r_over_h" else "resolution"


def _axes_format(ax, signed):
    """Symmetric-log error axis with plain percent labels, the +-1% band shaded."""
    from matplotlib.ticker import FixedLocator, FuncFormatter

    if signed:
        ax.set_yscale("symlog", linthresh=1.0, linscale=0.6)
        ticks = [-100, -10, -5, -2, -1, 0, 1, 2, 5, 10, 100, 1000]
        ax.axhspan(-1.0, 1.0, color="0.88", zorder=0)
        ax.axhline(0.0, color="k", lw=0.5)
    else:
        ax.set_yscale("log")
        ticks = [0.1, 0.5, 1, 2, 5, 10, 100]
        ax.set_ylim(bottom=min(ax.get_ylim()[0], 0.5))
        ax.axhspan(ax.get_ylim()[0], 1.0, color="0.88", zorder=0)
    lo, hi = ax.get_ylim()
    ax.yaxis.set_major_locator(FixedLocator([t for t in ticks if lo <= t <= hi]))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}%"))
    ax.yaxis.set_minor_locator(FixedLocator([]))


def _panel(ax, cells, g, colour_of):
    """One gauge: error against its x axis, one line per table row (setting), markers by the
    resolution (or the N_c rule), a legend of the markers."""
    from matplotlib.lines import Line2D

    x, what = g["x"], _marker_of(g)
    kinds = sorted({c[what] for c in cells})
    marker = {k: "osD^v<>phX*8d"[i % 13] for i, k in enumerate(kinds)}
    groups = {}
    for c in cells:
        groups.setdefault(_row(c, g), []).append(c)
    for _, cs in sorted(groups.items(), key=lambda kv: colour_of(kv[1][0]) != "0.7"):   # grey first, below
        cs = sorted(cs, key=lambda c: c[x])
        grey = colour_of(cs[0]) == "0.7"
        ax.plot([c[x] for c in cs], [c["err_pct"] for c in cs], "-", lw=0.5 if grey else 0.9, color=colour_of(cs[0]),
                alpha=0.6 if grey else 0.9)
        for c in cs:
            ax.plot(c[x], c["err_pct"], marker[c[what]], ms=3.5, color=colour_of(c), alpha=0.6 if grey else 0.95)
    _axes_format(ax, bool(cells) and cells[0]["signed"])
    if x == "gap_h":
        ax.set_xscale("log")
        ax.invert_xaxis()
    ax.set_xlabel({"phi": "phi", "r_over_h": "R/h", "gap_h": "surface gap / h"}[x])
    ax.set_ylabel("fdm - reference" if cells and cells[0]["signed"] else "rms error")
    ax.set_title(g["title"], fontsize=9)
    ax.legend(handles=[Line2D([], [], color="0.3", ls="", marker=marker[k], label=_nc_text(k) if what == "nc_rule" else k)
                       for k in kinds], fontsize=5.5, ncol=2, loc="best", framealpha=0.7)


def _figure(data):
    """PNG bytes of the error map: one panel per gauge, the colour legend in the last."""
    from cases._common import pyplot
    from matplotlib.lines import Line2D

    plt = pyplot()
    colour_of, colour = _style(data)
    fig, axes = plt.subplots(2, 3, figsize=(17, 9.5))
    for ax, g in zip(axes.flat, data["gauges"]):
        _panel(ax, [c for c in data["cells"] if c["gauge"] == g["key"]], g, colour_of)
    leg = axes.flat[-1]
    leg.axis("off")
    handles = [Line2D([], [], color=v, lw=2, label=f"{k[0]} + {k[1]}") for k, v in colour.items()]
    handles.append(Line2D([], [], color="0.7", lw=2, label="other measured layouts (grey)"))
    leg.legend(handles=handles, ncol=2, fontsize=8, loc="center", title="colour: description + near-contact model\n"
               "marker: resolution (R/h panels: N_c rule)\ngrey band: within 1%", title_fontsize=8)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    return buf.getvalue()


def render(data, out_dir):
    """out_dir/settings.md and out_dir/settings.png from `data` (nothing else is read); both are
    written whole together (`fdm.outputs.write_many`). Returns the paths."""
    from fdm.outputs import write_many

    md, png = os.path.join(out_dir, "settings.md"), os.path.join(out_dir, "settings.png")
    write_many([(png, _figure(data)), (md, _page(data, png).encode("utf-8"))], binary=True)
    return [md, png]


def main(argv=None):
    """`fdm report settings`: the page and the figure into reports/ from the stored data."""
    return render(analyse(), os.path.join(ROOT, "reports"))


if __name__ == "__main__":
    from fdm.cli import script

    script(lambda argv: print("wrote", *main(argv)))
