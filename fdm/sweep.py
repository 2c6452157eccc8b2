"""Sweeps of independent production runs on dask.distributed (issue 6; Fig. 23).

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
``run_seed`` (relocation RNG), ``dt``, ``nc``. Each run is resumable from its checkpoint: a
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

from .errors import SceneError
from .validate import check_table, check_tables, show

log = logging.getLogger(__name__)

OVERRIDES = {"n_particles": "int>0", "radius": "float>0", "seed": "int>=0", "run_seed": "int>=0", "dt": "float>0",
             "nc": "int>0"}
SWEEP_KEYS = {"name": "str", "base": "str", "output": "str", "report": "str", "n_steps": "int>0", "workers": "int>0"}
#: seconds to wait for an existing dask scheduler (`--scheduler`) before giving up
CONNECT_TIMEOUT = 5
RESULT_COLUMNS = ["run", "n_particles", "radius", "seed", "steps", "discarded", "phi", "phi_se", "eta_r", "eta_r_se",
                  "eps_eff", "eps_eff_se", "sxx", "sxx_se", "syy", "syy_se", "s_per_step", "relocations"]


class Sweep:
    """A parsed sweep: name, output folder, report path, steps and the run case dicts."""

    def __init__(self, name, output, report, n_steps, workers, runs):
        self.name, self.output, self.report = name, output, report
        self.n_steps, self.workers, self.runs = int(n_steps), workers, runs


def _point_name(point):
    return "_".join(f"{k}{point[k]}" for k in OVERRIDES if k in point) or "base"


def _apply(base, point, name, output):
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


def sweep_from_dict(d, path="<dict>"):
    """Build a `Sweep` from the dict of a sweep file (the base case may be inline as ``case``)."""
    s = check_table("sweep", d.get("sweep", {}), SWEEP_KEYS)
    if "case" in d:
        base = d["case"]
    elif "base" in s:
        from .io import load_toml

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
        axes = [[(k, v) for v in (g[k] if isinstance(g[k], list) else [g[k]])] for k in g]
        points += [check_table("grid", dict(combo), OVERRIDES) for combo in itertools.product(*axes)]
    if not points:
        raise SceneError(f"sweep {path}: no runs (give [grid] or [[points]])")
    runs = []
    for p in points:
        nm = _point_name(p)
        runs.append((nm, _apply(base, p, nm, output)))
    names = [n for n, _ in runs]
    if len(set(names)) != len(names):
        raise SceneError(f"sweep {path}: duplicate run points {sorted(n for n in names if names.count(n) > 1)}")
    from .run import case_from_dict

    for nm, c in runs:  # refuse a bad run now, not on a worker in the middle of the sweep
        try:
            case_from_dict(copy.deepcopy(c))
        except SceneError as exc:
            raise SceneError(f"sweep {path}: run {nm}: {exc}") from None
    n_steps = s.get("n_steps", base.get("run", {}).get("n_steps", 100))
    return Sweep(name, output, s.get("report", ""), n_steps, s.get("workers"), runs)


def read_sweep(path):
    """Read a TOML sweep file."""
    from .io import load_toml

    d = load_toml(path, "sweep")
    return sweep_from_dict(d, path)


def steps_done(case_dict):
    """Steps a run has completed according to its checkpoint (0 if none)."""
    from . import checkpoint

    ck = os.path.join(case_dict["run"]["output"], "checkpoint.npz")
    if not os.path.exists(ck):
        return 0
    state, _ = checkpoint.load(ck)
    return int(state.step)


def run_point(case_dict, n_steps):
    """Run (or resume, or skip if finished) one sweep point and summarise it.

    A top-level function so that dask can ship it to a worker process.
    """
    from .run import case_from_dict, read_series, run_case
    from .statistics import summarize

    case = case_from_dict(copy.deepcopy(case_dict))
    done = steps_done(case_dict)
    t0 = time.perf_counter()
    ran = 0
    if done < n_steps:
        # no checkpoint yet: at most a partial series of a first chunk killed before its first
        # checkpoint, which cannot be resumed, so the point starts over
        run_case(case, resume=done > 0, overwrite=done == 0, steps=n_steps, progress=False)
        ran = n_steps - done
    cols = read_series(os.path.join(case.run["output"], "series.csv"))
    keys = ["phi", "eta_r", "eps_eff", "sxx", "syy"]
    stats, disc = summarize(cols, keys, min_blocks=8)
    out = {"run": case.run["name"], "n_particles": len(case.scene.particles),
           "radius": float(case.scene.particles[0].radius), "seed": case_dict.get("random", {}).get("seed", 0),
           "steps": int(cols["step"].size), "discarded": int(disc),
           "s_per_step": float(np.mean(cols["t_step"])) if cols["t_step"].size else float("nan"),
           "relocations": int(cols["relocations"][-1]) if cols["relocations"].size else 0,
           "ran_steps": ran, "wall": time.perf_counter() - t0}
    for k in keys:
        out[k], out[k + "_se"] = stats[k].mean, stats[k].se
    return out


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
    n = int(workers or max(1, (os.cpu_count() or 2) // 2))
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

    todo = [(n, c) for n, c in sweep.runs]
    status = {n: steps_done(c) for n, c in todo}
    client, cluster = _client(scheduler, workers or sweep.workers)  # a bad scheduler fails before any output
    if progress:
        fin = sum(v >= sweep.n_steps for v in status.values())
        print(f"sweep {sweep.name}: {len(todo)} runs, {fin} finished, "
              f"{sum(0 < v < sweep.n_steps for v in status.values())} to resume", file=sys.stderr, flush=True)
    try:
        futs = {client.submit(run_point, c, sweep.n_steps, key=f"{sweep.name}-{n}", pure=False): n for n, c in todo}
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


def write_results(sweep, results):
    """`results.csv` in the sweep folder, and the report + plot if the sweep names one."""
    os.makedirs(sweep.output, exist_ok=True)
    path = os.path.join(sweep.output, "results.csv")
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=RESULT_COLUMNS, extrasaction="ignore")
        w.writeheader()
        w.writerows(results)
    if sweep.report:
        from .sweep_report import write_report

        write_report(sweep, results, command=getattr(sweep, "command", None))
    return path


def cmd_sweep(args):
    sw = read_sweep(args.sweep)
    sw.target_steps = sw.n_steps  # what the sweep file asks for: the report marks shorter runs partial
    sw.command = " ".join([".venv/bin/fdm sweep", args.sweep] + (["--steps", str(args.steps)] if args.steps else [])
                          + (["--only", args.only] if args.only else []))
    if args.steps:
        sw.n_steps = int(args.steps)
    all_runs = list(sw.runs)
    if args.only:
        want = set(args.only.split(","))
        unknown = want - {n for n, _ in sw.runs}
        if unknown:
            raise SceneError(f"--only: no run(s) {sorted(unknown)} in sweep {sw.name}; runs: {[n for n, _ in sw.runs]}")
        sw.runs = [(n, c) for n, c in sw.runs if n in want]
    run_sweep(sw, scheduler=args.scheduler, workers=args.workers, progress=not args.quiet,
              all_runs=all_runs if args.only else None)


def merge_results(all_runs, results):
    """The summaries of `results` plus those of the sweep's other runs that have steps on disk
    (not run now), in the sweep's order: `--only` must not drop them from results.csv/report."""
    by_name = {r["run"]: r for r in results}
    out = []
    for name, case_dict in all_runs:
        if name in by_name:
            out.append(by_name[name])
        elif steps_done(case_dict) > 0:
            out.append(run_point(case_dict, 0))
    return out


def add_commands(sub):
    p = sub.add_parser("sweep", help="run a sweep of production runs on dask (resumable)")
    p.add_argument("sweep", help="sweep TOML file")
    p.add_argument("--scheduler", default=None, help="address of an existing dask scheduler (default: LocalCluster)")
    p.add_argument("--workers", type=int, default=None, help="LocalCluster workers")
    p.add_argument("--steps", type=int, default=None, help="override n_steps")
    p.add_argument("--only", default=None, help="comma-separated run names to run (default: all)")
    p.add_argument("-q", "--quiet", action="store_true")
    p.set_defaults(fn=cmd_sweep)
