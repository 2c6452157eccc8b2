"""The measured costs of the settings the guide compares (stored data only): the interleaved
relative cost per setting, seconds per step and memory of the runs and benchmarks, the cost of
halving h, the single-disk solves."""
from __future__ import annotations

import glob
import math
import os

import numpy as np

from .settings_sources import ROOT, command_of, measured_by, path_of, read_csv, read_json


def _cost_relative():
    """Seconds of one production solve per setting, interleaved in one process
    (runs/particle_description/cost.json): ratio to the ring with the table model, per configuration."""
    src = "runs/particle_description/cost.json"
    rows = read_json(src)["rows"]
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
    rows = read_csv(rel)[:n]
    return float(np.median([float(r["t_step"]) for r in rows])), len(rows)


def _step_rows_runs():
    """Seconds per step and memory of the Fig. 23 sweeps (results.csv), median per number of disks."""
    out = []
    for rel, model in (("runs/viscosity_curve/results.csv", "none"), ("runs/viscosity_curve_table/results.csv", "table")):
        rows = read_csv(rel)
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
    b = read_json(src)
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
    rows = read_csv(mem)
    out.append({"what": f"memory run ({len(rows)} steps), peak RSS of a step", "model": "none", "n_particles": 225,
                "seconds": None, "memory_mb": max(float(r["rss_peak_mb"]) for r in rows), "source": mem,
                "command": command_of(mem), "measured_by": measured_by(mem)})
    return out


def _cost_h2():
    """Wall seconds of one solve at h/2 over one at h of the production-accuracy configurations."""
    pattern = "runs/production_accuracy/*.json"
    r = [d["fdm_h/2_off"]["seconds"] / d["fdm_h_off"]["seconds"]
         for d in (read_json(os.path.relpath(p, ROOT)) for p in sorted(glob.glob(path_of(pattern))))]
    return {"median": float(np.median(r)), "min": float(min(r)), "max": float(max(r)), "n": len(r),
            "source": pattern, "command": command_of(pattern)}


def _cost_single():
    """Wall seconds of the single-disk fdm solves of runs/reports/speed_vs_error.json (first and warm)."""
    src = "runs/reports/speed_vs_error.json"
    rows = read_json(src)["data"]["single"]["rows"]
    return [{"level": r["level"], "backend": r["backend"], "seconds_first": r["time"], "seconds_warm": r["warm"],
             "err_pct": 100 * r["err"], "source": src, "command": command_of(src)}
            for r in rows if r["solver"] == "fdm"]


def costs():
    """Every stored cost: relative (interleaved), per step, memory, the h/2 factor, single-disk solves."""
    return {"relative": _cost_relative(), "steps": _step_rows_runs() + _step_rows_bench(), "h2": _cost_h2(),
            "single": _cost_single()}
