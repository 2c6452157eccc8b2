"""The data of reports/performance.md (its page: `reporting.pages.performance`), read from the
saved benchmark runs: the per-configuration stage table of
'metis-each-step' (METIS of the whole matrix every solve; "old" in the tables) against the default
'fixed-fluid' (the fixed fluid ordering reused, multipliers inserted; "new"), the pytest-benchmark
figures, and the production step of `fdm run` side by side.

    .venv/bin/python -m pytest benchmarks --benchmark-storage=benchmarks/baselines --benchmark-save=solver
    .venv/bin/python benchmarks/production_step.py
    .venv/bin/fdm report performance
"""
import glob
import json
import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BASE = os.path.join(ROOT, "benchmarks", "baselines")
CMD_BENCH = ".venv/bin/python -m pytest benchmarks --benchmark-storage=benchmarks/baselines --benchmark-save=solver"
CMD_NOCNR = ("FDM_REPRODUCIBLE=0 .venv/bin/python -m pytest benchmarks --benchmark-storage=benchmarks/baselines "
             "--benchmark-save=solver_nocnr")
CMD_PROD = ".venv/bin/python benchmarks/production_step.py"
CMD = "fdm report performance"
#: what the page quotes (`reporting.registry`): the commands that make the benchmarks and the page
QUOTED = {"bench": CMD_BENCH, "nocnr": CMD_NOCNR, "production": CMD_PROD, "report": CMD}


def latest_benchmark(name="solver"):
    """(path relative to the checkout, JSON) of the latest pytest-benchmark save ``name``, or (None, None)."""
    files = sorted(glob.glob(os.path.join(BASE, "*", f"*_{name}.json")))
    if not files:
        return None, None
    with open(files[-1]) as f:
        return os.path.relpath(files[-1], ROOT), json.load(f)


def _json(path):
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def load():
    """Every stored benchmark the page reads: {"bench", "nocnr": `latest_benchmark`, "production":
    benchmarks/baselines/production_step.json, "symbolic": [reports/symbolic_reuse_*.json],
    "memory": `memory_rows`}."""
    return {"bench": latest_benchmark(), "nocnr": latest_benchmark("solver_nocnr"),
            "production": _json(os.path.join(BASE, "production_step.json")),
            "symbolic": [_json(p) for p in sorted(glob.glob(os.path.join(ROOT, "reports", "symbolic_reuse_*.json")))],
            "memory": memory_rows()}


def memory_rows():
    """[(tag, path, command, {column: values})] of benchmarks/memory_run.py's CSVs, 'before' first."""
    rows = []
    for tag in ("before", "after"):
        for path in sorted(glob.glob(os.path.join(BASE, f"memory_*_{tag}.csv"))):
            with open(path) as f:
                cmd = f.readline().lstrip("# ").strip()
                head = f.readline().strip().split(",")
                data = [list(map(float, ln.split(","))) for ln in f if ln.strip()]
            cols = {k: [r[i] for r in data] for i, k in enumerate(head)}
            rows.append((tag, os.path.relpath(path, ROOT), cmd, cols))
    return rows
