"""Sweeps of independent production runs on dask.distributed (Fig. 23).

A sweep file names a base case (a `fdm run` case file: scene + ``[run]``) and the points to
run, as an explicit list or a grid (product) over the overrides below::

    [sweep]
    name = "viscosity_curve"
    base = "cases/suspension_150.toml"
    output = "runs/viscosity_curve"       # one folder per run: series.csv, checkpoint.npz
    report = "reports/viscosity_curve.md"
    n_steps = 2000
    workers = 2                            # LocalCluster size (default: one per 2 cores)

    [grid]                                 # and/or [[points]] tables with the same keys
    n_particles = [20, 40, 60]
    radius = [0.03]
    seed = [0]

Override keys: ``n_particles``, ``radius``, ``seed`` (initial positions, ``[random]``),
``run_seed`` (relocation RNG), ``dt``, ``nc``. A point ``case = "cases/x.toml"`` instead takes
that case file as it is, with its own run folder (a run made outside the sweep, reused, not
rerun). Early stop (Fig. 23 campaign): with ``[sweep] stop_se = 0.005`` and ``min_steps = 1000``
a run stops once it has at least min_steps steps and the blocking SE of eta_r is at most
stop_se eta_r (checked every ``chunk`` steps, default 100); the run folder then holds
``stopped.json`` and the run counts as finished. Each run is resumable from its checkpoint: a
restarted sweep skips runs whose checkpoint has reached ``n_steps`` and resumes the others, so
a sweep can span sessions and machines (commit the run folders: they are small).

The engine is dask.distributed: a LocalCluster on this machine by default, or an existing
scheduler (``--scheduler tcp://host:8786``), whose workers must see the same files.
"""
from __future__ import annotations

import copy
import csv
import itertools
import logging
import os
import sys
import time

import numpy as np

from .. import options
from ..errors import SceneError
from ..validate import check_table, check_tables, show
# the run-folder state a sweep reads (re-exported: fdm.production.sweep.steps_done, ...)
from .run_folder import STOP_FILE, output_of as _output, steps_done, stopped  # noqa: F401

log = logging.getLogger(__name__)

#: keys a [[points]] entry or a [grid] axis may set, and the [sweep] keys (`fdm.options`)
OVERRIDES = options.spec(options.SWEEP_POINT)
SWEEP_KEYS = options.spec(options.SWEEP)
#: the series a run is summarised by (one common MSER window over them: `summarize_run`)
SUMMARY_KEYS = ("phi", "eta_r", "eps_eff", "sxx", "syy", "sdiff", "d_h", "d_v")
#: seconds to wait for an existing dask scheduler (`--scheduler`) before giving up
CONNECT_TIMEOUT = 5
RESULT_COLUMNS = ["run", "n_particles", "radius", "nc", "seed", "steps", "stopped", "discarded", "phi", "phi_se",
                  "eta_r", "eta_r_se", "eps_eff", "eps_eff_se", "sxx", "sxx_se", "syy", "syy_se", "sdiff", "sdiff_se",
                  "d_h", "d_h_se", "d_v", "d_v_se", "overlaps_per_step", "s_per_step", "relocations",
                  "rss_ref_mb", "rss_last_mb", "rss_growth", "rss_end_mb"]


class Sweep:
    """A parsed sweep: name, output folder, report path, steps and the run case dicts."""

    def __init__(self, name, output, report, n_steps, workers, runs, stop=None, note=""):
        self.name, self.output, self.report = name, output, report
        #: free text of the sweep file's [sweep] note (design choices), printed in the report
        self.note = note
        self.n_steps, self.workers, self.runs = int(n_steps), workers, runs
        #: early-stop rule {'min_steps', 'stop_se', 'chunk'} or None (run every point to n_steps)
        self.stop = stop
        #: the files the sweep was read from (sweep file, base case, point cases): never an output
        self.inputs = ()


def _point_name(point):
    if "case" in point:
        return None  # named by the case file's [run] name
    return "_".join(f"{k}{point[k]}" for k in OVERRIDES if k in point) or "base"


def _apply(base, point, name, output):
    if "case" in point:
        return _external(point)
    d = copy.deepcopy(base)
    rnd = d.setdefault("random", {})
    run = d.setdefault("run", {})
    for k, v in point.items():
        if k in ("n_particles", "radius", "seed", "nc"):
            rnd[k] = v
        elif k == "run_seed":
            run["seed"] = v
        else:
            run[k] = v
    if "n_particles" not in rnd or "radius" not in rnd:
        raise SceneError(f"run {name}: the base case needs a [random] table (n_particles, radius) or the sweep must set them")
    run.update({"name": name, "output": os.path.join(output, name), "snapshots": "", "report": "",
                "plots": False, "snapshot_every": 0})
    return d


def _external(point):
    """The case dict of a ``case = "file.toml"`` point (its own name and run folder)."""
    from ..io import load_toml

    if len(point) > 1:
        raise SceneError(f"a sweep point with case = {show(point['case'])} takes no overrides, got {sorted(point)}")
    d = load_toml(point["case"], "sweep point case")
    run = d.setdefault("run", {})
    run.setdefault("name", os.path.splitext(os.path.basename(point["case"]))[0])
    return d


def sweep_from_dict(d, path="<dict>"):
    """Build a `Sweep` from the dict of a sweep file (the base case may be inline as ``case``)."""
    s = check_table("sweep", d.get("sweep", {}), SWEEP_KEYS)
    if "case" in d:
        base = d["case"]
    elif "base" in s:
        from ..io import load_toml

        base = load_toml(s["base"], f"sweep {path}: base case")
    else:
        raise SceneError(f"sweep {path}: needs [sweep] base = 'case.toml' or an inline [case] table")
    if not isinstance(base, dict):
        raise SceneError(f"sweep {path}: [case] must be a table, got {show(base)}")
    name = s.get("name", "sweep")
    output = s.get("output", os.path.join("runs", name))
    points = check_tables("points", d.get("points", []), OVERRIDES)
    if "grid" in d:
        g = d["grid"]
        if not isinstance(g, dict):
            raise SceneError(f"[grid] must be a table, got {show(g)}")
        if not g:
            raise SceneError(f"sweep {path}: [grid] is empty (give it keys such as n_particles = [20, 40], or drop it)")
        empty = sorted(k for k in g if isinstance(g[k], list) and not g[k])
        if empty:
            raise SceneError(f"sweep {path}: [grid] {', '.join(empty)} = [] is empty, so the grid has no points "
                             "(give at least one value)")
        axes = [[(k, v) for v in (g[k] if isinstance(g[k], list) else [g[k]])] for k in g]
        points += [check_table("grid", dict(combo), OVERRIDES) for combo in itertools.product(*axes)]
    if not points:
        raise SceneError(f"sweep {path}: no runs (give [grid] or [[points]])")
    runs = []
    for p in points:
        nm = _point_name(p)
        c = _apply(base, p, nm, output)
        runs.append((nm or c["run"]["name"], c))
    names = [n for n, _ in runs]
    if len(set(names)) != len(names):
        raise SceneError(f"sweep {path}: duplicate run points {sorted(set(n for n in names if names.count(n) > 1))}")
    _distinct_folders(runs, path)
    from .run import case_from_dict

    for nm, c in runs:  # refuse a bad run now, not on a worker in the middle of the sweep
        try:
            case_from_dict(_case_dict(c))
        except SceneError as exc:
            raise SceneError(f"sweep {path}: run {nm}: {exc}") from None
    n_steps = s.get("n_steps", base.get("run", {}).get("n_steps", 100))
    stop = None
    if "stop_se" in s or "min_steps" in s:
        if not ("stop_se" in s and "min_steps" in s):
            raise SceneError(f"sweep {path}: the early-stop rule needs both [sweep] stop_se and min_steps")
        stop = {"stop_se": float(s["stop_se"]), "min_steps": int(s["min_steps"]), "chunk": int(s.get("chunk", 100))}
    sweep = Sweep(name, output, s.get("report", ""), n_steps, s.get("workers"), runs, stop, s.get("note", ""))
    read = [path if path != "<dict>" else None, s.get("base")] + [pt.get("case") for pt in points]
    sweep.inputs = tuple(f for f in read if f)
    return sweep


def _distinct_folders(runs, path):
    """Refuse two runs that share one run folder: the second would find the first's checkpoint,
    count as finished and report the first's numbers as its own."""
    seen = {}
    for nm, c in runs:
        folder = os.path.realpath(_output(c))
        if folder in seen:
            raise SceneError(f"sweep {path}: runs {seen[folder]} and {nm} share the run folder "
                             f"{show(_output(c), 200)}; each run needs its own ([run] output of the case files)")
        seen[folder] = nm


def check_workers(workers, where="--workers"):
    """`workers` as an int >= 1 (None: the default); SceneError otherwise (0 would silently mean
    the default, a negative count would start no worker and wait for ever)."""
    if workers is None:
        return None
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise SceneError(f"{where} must be an integer >= 1 (LocalCluster worker processes), got {show(workers)}")
    return int(workers)


def check_outputs(sweep, inputs=(), runs=True):
    """Refuse, before any run starts, a sweep whose outputs cannot be written: the sweep folder
    (results.csv), the report (a file, with its PNGs beside it) and, with `runs`, every run
    folder; none of them may be one of `inputs` (the sweep file, its base case)."""
    from ..outputs import check_file, check_folder

    check_folder(sweep.output, "[sweep] output", inputs=inputs)
    check_file(os.path.join(sweep.output, "results.csv"), "[sweep] output results.csv", inputs=inputs,
               make_folder=True)
    if sweep.report:
        check_file(sweep.report, "[sweep] report", inputs=inputs, make_folder=True)
    for nm, c in sweep.runs if runs else ():
        check_folder(_output(c), f"run {nm}: [run] output", inputs=inputs)


def _case_dict(c):
    """A copy of a run's case dict (the run must not change the sweep's)."""
    return copy.deepcopy(c)


def read_sweep(path):
    """Read a TOML sweep file."""
    from ..io import load_toml

    d = load_toml(path, "sweep")
    return sweep_from_dict(d, path)


def finished(case_dict, n_steps):
    """A run is finished when it reached n_steps or was stopped by the SE rule."""
    return steps_done(case_dict) >= n_steps or stopped(case_dict) is not None


def run_point(case_dict, n_steps, stop=None):
    """Run (or resume, or skip if finished) one sweep point and summarise it.

    stop : the sweep's early-stop rule (`Sweep.stop`) or None. A top-level function so that
    dask can ship it to a worker process.
    """
    import json

    from .run import case_from_dict, make_dynamics, read_series, run_case
    from .statistics import summarize

    case = case_from_dict(_case_dict(case_dict))
    done = steps_done(case_dict)
    t0 = time.perf_counter()
    ran, dyn = 0, None
    csv_path = os.path.join(case.run["output"], "series.csv")
    while done < n_steps and stopped(case_dict) is None:
        target = n_steps if stop is None else min(n_steps, max(stop["min_steps"], done + stop["chunk"]))
        # one Dynamics (Solver, fixed blocks, fluid ordering) for all chunks of the point
        dyn = make_dynamics(case) if dyn is None else dyn
        # no checkpoint yet: at most a partial series of a first chunk killed before its first
        # checkpoint, which cannot be resumed, so the point starts over
        run_case(case, resume=done > 0, overwrite=done == 0, steps=target, progress=False, dynamics=dyn)
        ran += target - done
        done = target
        if stop is not None and done >= stop["min_steps"] and done < n_steps:
            st, _ = summarize(read_series(csv_path), ["eta_r"], min_blocks=8)
            rel = st["eta_r"].se / abs(st["eta_r"].mean)
            if rel <= stop["stop_se"]:
                from ..outputs import write_whole

                write_whole(os.path.join(case.run["output"], STOP_FILE),
                            json.dumps({"step": done, "eta_r": st["eta_r"].mean, "eta_r_se": st["eta_r"].se,
                                        "rule": stop}, indent=2))
    return summarize_run(case, case_dict, ran=ran, wall=time.perf_counter() - t0)


def summarize_run(case, case_dict, ran=0, wall=0.0):
    """One row of results.csv: means and blocking SEs of a run's series (after MSER)."""
    from .run import read_series
    from .statistics import summarize

    cols = read_series(os.path.join(case.run["output"], "series.csv"))
    cols["sdiff"] = cols["sxx"] - cols["syy"]
    keys = list(SUMMARY_KEYS)
    stats, disc = summarize(cols, keys, min_blocks=8)
    out = {"run": case.run["name"], "n_particles": len(case.scene.particles),
           "radius": float(case.scene.particles[0].radius), "nc": case.scene.nc_of(0),
           "seed": case_dict.get("random", {}).get("seed", 0),
           "steps": int(cols["step"].size), "stopped": stopped(case_dict) is not None, "discarded": int(disc),
           "overlaps_per_step": float(np.mean(cols["n_overlap"])) if cols["step"].size else float("nan"),
           "s_per_step": float(np.median(cols["t_step"])) if cols["t_step"].size else float("nan"),
           "relocations": int(cols["relocations"][-1]) if cols["relocations"].size else 0,
           "ran_steps": ran, "wall": wall}
    for k in keys:
        out[k], out[k + "_se"] = stats[k].mean, stats[k].se
    out.update(_memory_fields(case.run["output"], cols))
    return out


def _memory_fields(folder, cols):
    """rss_ref_mb (peak around step 50), rss_last_mb, rss_growth (`fdm.production.memory`) and
    rss_end_mb (the end of the last chunk, ``memory.json``); nan where the run has none."""
    import json

    from .memory import summary

    s = summary(cols) or {}
    end = float("nan")
    path = os.path.join(folder, "memory.json")
    if os.path.exists(path):
        with open(path) as f:
            end = json.load(f).get("end_of_run_peak_mb", end)
    return {"rss_ref_mb": s.get("reference_mb", float("nan")), "rss_last_mb": s.get("last_mb", float("nan")),
            "rss_growth": s.get("growth", float("nan")), "rss_end_mb": end}


def _client(scheduler=None, workers=None):
    import dask

    # distributed configures its loggers (INFO) when first imported: keep them at WARNING
    dask.config.set({"logging": {"distributed": "warning"}})
    from dask.distributed import Client, LocalCluster

    if scheduler:
        from distributed.comm import parse_address, parse_host_port

        try:
            scheme, loc = parse_address(scheduler)
            if scheme != "inproc":
                parse_host_port(loc)
        except (TypeError, ValueError) as exc:
            raise SceneError(f"--scheduler {show(scheduler)} is not a dask scheduler address like "
                             f"tcp://host:8786 ({exc})") from None
        try:
            return Client(scheduler, timeout=CONNECT_TIMEOUT), None
        except (OSError, TimeoutError) as exc:
            raise SceneError(f"cannot reach the dask scheduler {show(scheduler)} within {CONNECT_TIMEOUT} s "
                             f"({type(exc).__name__}: {exc}); is it running?") from None
    n = check_workers(workers) or max(1, (os.cpu_count() or 2) // 2)
    threads = str(max(1, (os.cpu_count() or 2) // n))
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                           silence_logs=logging.WARNING,
                           env={"MKL_NUM_THREADS": threads, "OMP_NUM_THREADS": threads})
    return Client(cluster), cluster


def run_sweep(sweep, scheduler=None, workers=None, progress=True, all_runs=None):
    """Run every point of `sweep` (finished ones are skipped, unfinished ones resumed).

    `all_runs`: the full run list when `sweep.runs` is a subset (`--only`); results.csv and the
    report then also list the other runs that have steps on disk (`merge_results`).

    Returns the list of per-run summaries (`run_point`), in the sweep's order.
    """
    from dask.distributed import as_completed

    workers = check_workers(workers)
    check_outputs(sweep, sweep.inputs)
    todo = [(n, c) for n, c in sweep.runs]
    status = {n: (sweep.n_steps if finished(c, sweep.n_steps) else steps_done(c)) for n, c in todo}
    client, cluster = _client(scheduler, workers or sweep.workers)  # a bad scheduler fails before any output
    if progress:
        fin = sum(v >= sweep.n_steps for v in status.values())
        print(f"sweep {sweep.name}: {len(todo)} runs, {fin} finished, "
              f"{sum(0 < v < sweep.n_steps for v in status.values())} to resume", file=sys.stderr, flush=True)
    try:
        futs = {client.submit(run_point, c, sweep.n_steps, sweep.stop, key=f"{sweep.name}-{n}", pure=False): n for n, c in todo}
        results, t0 = {}, time.perf_counter()
        for k, fut in enumerate(as_completed(futs), 1):
            name = futs[fut]
            try:
                results[name] = fut.result()
            except SceneError:
                raise
            except Exception as exc:  # report which run failed, keep the others' checkpoints
                raise SceneError(f"sweep {sweep.name}: run {name} failed: {exc}") from exc
            if progress:
                r = results[name]
                print(f"sweep {sweep.name}: {k}/{len(todo)} runs done ({name}: {r['steps']} steps, "
                      f"phi {r['phi']:.4f} eta_r {r['eta_r']:.4f} +- {r['eta_r_se']:.4f}) "
                      f"[{time.perf_counter() - t0:.0f} s]", file=sys.stderr, flush=True)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    out = [results[n] for n, _ in todo]
    write_results(sweep, out if all_runs is None else merge_results(all_runs, out))
    return out


def write_results(sweep, results, note_memory=True):
    """`results.csv` in the sweep folder, and the report + plot if the sweep names one (with
    `note_memory`, the peak RSS of writing them at its end: a sweep that ran; a report made again
    from the run folders leaves it out, so that regenerating it rewrites nothing that did not change)."""
    from ..outputs import write_whole

    try:
        os.makedirs(sweep.output, exist_ok=True)
    except OSError as exc:
        raise SceneError(f"sweep folder {show(sweep.output, 200)} cannot be created ({exc.strerror or exc})") from None
    path = os.path.join(sweep.output, "results.csv")

    def rows(f):
        w = csv.DictWriter(f, fieldnames=RESULT_COLUMNS, extrasaction="ignore")
        w.writeheader()
        w.writerows(results)
    write_whole(path, rows, newline="")
    if sweep.report:
        from ..plugins import SWEEP_REPORT, plugin

        write_report = plugin(SWEEP_REPORT)    # reporting.sweep_report.write_report (pyproject.toml)
        if write_report is None:
            log.warning("sweep %s: no sweep renderer installed (entry point %s): no report", sweep.name, SWEEP_REPORT)
        else:
            from .run import rss_mb

            rss_mb()                        # reset the peak: what follows is the report's own
            report = write_report(sweep, results, command=getattr(sweep, "command", None))
            if note_memory:
                _note_report_memory(report, rss_mb(reset=False))
    return path


def _note_report_memory(report, peak_mb):
    """Append the peak RSS of writing the report (the end of a sweep's runs: each run's own
    peaks are in its series and memory.json; the report is written by the sweep process)."""
    if report and np.isfinite(peak_mb):
        with open(report, "a") as f:
            f.write(f"\nPeak RSS while writing results.csv, this report and its plots: {peak_mb:.0f} MB "
                    "(the sweep process; the runs' own peaks are in the memory table above).\n")


def cmd_sweep(args):
    check_workers(args.workers)
    if args.steps is not None and args.steps < 1:
        raise SceneError(f"--steps must be an integer >= 1, got {args.steps}")
    sw = read_sweep(args.sweep)
    sw.target_steps = sw.n_steps  # what the sweep file asks for: the report marks shorter runs partial
    sw.command = " ".join([".venv/bin/fdm sweep", args.sweep] + (["--steps", str(args.steps)] if args.steps else [])
                          + (["--only", args.only] if args.only else []))
    if args.steps:
        sw.n_steps = int(args.steps)
    all_runs = list(sw.runs)
    if args.status:
        from .sweep_status import lines

        print("\n".join(lines(sw, workers=args.workers)))
        return
    if args.report_only:
        sw.command = f".venv/bin/fdm sweep {args.sweep} --report-only"
        check_outputs(sw, sw.inputs, runs=False)      # the run folders are only read
        out = merge_results(all_runs, [])
        path = write_results(sw, out, note_memory=False)
        print(f"{len(out)} runs with steps on disk summarised: wrote {path}"
              + (f" and {sw.report}" if sw.report else ""))
        return
    if args.only:
        want = set(args.only.split(","))
        unknown = want - {n for n, _ in sw.runs}
        if unknown:
            raise SceneError(f"--only: no run(s) {sorted(unknown)} in sweep {sw.name}; runs: {[n for n, _ in sw.runs]}")
        sw.runs = [(n, c) for n, c in sw.runs if n in want]
    run_sweep(sw, scheduler=args.scheduler, workers=args.workers, progress=not args.quiet,
              all_runs=all_runs if args.only else None)
    print(written(sw))


def written(sweep):
    """Where a sweep's results went: the run folders, results.csv and the report with its
    figures (the command's last line)."""
    inside = os.path.abspath(sweep.output) + os.sep
    others = [_output(c) for _, c in sweep.runs if not os.path.abspath(_output(c)).startswith(inside)]
    text = f"sweep {sweep.name}: {len(sweep.runs)} run folder(s) under {os.path.join(sweep.output, '')}"
    text += f" (reused: {', '.join(others)})" if others else ""
    text += f"; wrote the results {os.path.join(sweep.output, 'results.csv')}"
    if not (sweep.report and os.path.isfile(sweep.report)):
        return text + ("; no report ([sweep] report names none)" if not sweep.report else "; no report (see the log)")
    folder, stem = os.path.split(os.path.splitext(sweep.report)[0])
    figures = sorted(f for f in os.listdir(folder or ".")
                     if f.endswith(".png") and (f == stem + ".png" or f.startswith(stem + "_")))
    return text + f" and the report {sweep.report}" + (f" with {', '.join(figures)}" if figures else "")


def merge_results(all_runs, results):
    """The summaries of `results` plus those of the sweep's other runs that have steps on disk
    (not run now), in the sweep's order: `--only` must not drop them from results.csv/report."""
    by_name = {r["run"]: r for r in results}
    out = []
    for name, case_dict in all_runs:
        if name in by_name:
            out.append(by_name[name])
        elif steps_done(case_dict) > 0:
            from .run import case_from_dict

            out.append(summarize_run(case_from_dict(_case_dict(case_dict)), case_dict))
    return out


def add_commands(sub):
    p = sub.add_parser("sweep", help="run a sweep of production runs on dask (resumable)")
    p.add_argument("sweep", metavar="SWEEP", help="sweep file (TOML; e.g. cases/viscosity_curve.toml)")
    p.add_argument("--scheduler", default=None, help="address of an existing dask scheduler (default: LocalCluster)")
    p.add_argument("--workers", type=int, default=None, help="LocalCluster workers (default: [sweep] workers)")
    p.add_argument("--steps", type=int, default=None, help="steps per run (overrides [sweep] n_steps)")
    p.add_argument("--only", default=None, help="comma-separated run names to run (default: all)")
    p.add_argument("--report-only", action="store_true",
                   help="run nothing: summarise the run folders on disk into results.csv and the report")
    p.add_argument("--status", action="store_true",
                   help="run nothing: print each run's steps, state, pace and the compute left")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines (one per run done) on stderr")
    p.set_defaults(fn=cmd_sweep)
