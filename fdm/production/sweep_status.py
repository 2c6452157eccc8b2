"""Where a sweep stands (``fdm sweep FILE --status``): per run the steps done, its state, its
recent pace and what is left, and the campaign's remaining compute, read from the run folders
only (nothing is run or written).

Remaining steps are counted to ``n_steps``: a run under the early-stop rule may end sooner (at
``min_steps`` at the earliest, once SE(eta_r) <= stop_se eta_r), so the times are upper bounds at
the pace measured over each run's last steps (which depends on how loaded the machine was). A run
not started yet takes the mean pace of the started runs with its disk count, or of all started
runs, marked '~'; while no run has started, no pace is known and the time left is shown as '-'."""
from __future__ import annotations

import os

import numpy as np

#: steps whose median t_step is a run's recent pace
PACE_STEPS = 50


def _row(name, case_dict, sweep):
    from .run import read_series
    from .run_folder import holder, output_of, steps_done, stopped
    from .statistics import summarize

    out = output_of(case_dict)
    done, stop = steps_done(case_dict), stopped(case_dict)
    n = int(case_dict.get("random", {}).get("n_particles", 0))
    row = {"run": name, "n": n, "done": done, "pace": float("nan"), "se_rel": float("nan")}
    series = os.path.join(out, "series.csv")
    if os.path.exists(series):
        cols = read_series(series)
        if cols["step"].size:
            row["pace"] = float(np.median(cols["t_step"][-PACE_STEPS:]))
        if cols["step"].size >= 100:
            st, _ = summarize(cols, ["eta_r"], min_blocks=8)
            row["se_rel"] = float(st["eta_r"].se / abs(st["eta_r"].mean))
    if stop is not None:
        row["state"], row["left"] = f"finished (stopped at {stop['step']} by the SE rule)", 0
    elif done >= sweep.n_steps:
        row["state"], row["left"] = "finished", 0
    else:
        row["left"] = sweep.n_steps - done
        row["state"] = holder(out) or ("resumable" if done else "not started")
    return row


def status(sweep):
    """Rows (dicts) of `_row` for every run, unstarted runs' pace estimated (``estimated``)."""
    rows = [_row(name, c, sweep) for name, c in sweep.runs]
    known = [r for r in rows if np.isfinite(r["pace"])]
    for r in rows:
        r["estimated"] = not np.isfinite(r["pace"])
        if r["estimated"] and r["left"]:
            same = [k["pace"] for k in known if k["n"] == r["n"]] or [k["pace"] for k in known]
            r["pace"] = float(np.mean(same)) if same else float("nan")
    return rows


def lines(sweep, workers=None):
    """The status as printable lines."""
    rows = status(sweep)
    stop = sweep.stop
    head = f"sweep {sweep.name}: {sum(r['left'] == 0 for r in rows)}/{len(rows)} runs finished, target {sweep.n_steps} steps"
    if stop:
        head += f" (early stop from {stop['min_steps']} steps at SE <= {stop['stop_se']:.2%} of eta_r)"
    L = [head, f"{'run':32s} {'steps':>11s} {'SE/eta_r':>8s} {'s/step':>7s} {'left [h]':>8s}  state"]
    left_s = 0.0
    for r in rows:
        pace = (("~" if r["estimated"] else "") + f"{r['pace']:.2f}") if np.isfinite(r["pace"]) else "-"
        hours = r["left"] * r["pace"] / 3600.0 if r["left"] else 0.0
        left_s += hours * 3600.0 if np.isfinite(hours) else 0.0
        se = f"{r['se_rel']:.2%}" if np.isfinite(r["se_rel"]) else "-"
        left = f"{hours:>8.1f}" if np.isfinite(hours) else f"{'-':>8s}"
        L.append(f"{r['run']:32s} {r['done']:>5d}/{sweep.n_steps:<5d} {se:>8s} {pace:>7s} {left}  {r['state']}")
    w = workers or sweep.workers or 1
    unknown = [r["run"] for r in rows if r["left"] and not np.isfinite(r["pace"])]
    if unknown and len(unknown) == sum(bool(r["left"]) for r in rows):
        steps = sum(r["left"] for r in rows)
        L.append(f"left: {steps} steps in {len(unknown)} run(s), not started: no pace measured yet, so no time "
                 "estimate (one comes once a run has steps on disk)")
        return L
    L.append(f"left: at most {left_s / 3600:.1f} worker-hours, {left_s / 3600 / w:.1f} h on {w} workers "
             "(to n_steps at the recent pace; the early-stop rule can end runs sooner)"
             + (f"; no pace known for {', '.join(unknown)}" if unknown else ""))
    return L
