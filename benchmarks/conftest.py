"""pytest-benchmark timings of the fdm solver; not part of the default test run.

    .venv/bin/python -m pytest benchmarks -n 0 --benchmark-storage=benchmarks/baselines --benchmark-autosave
    .venv/bin/python -m pytest benchmarks -n 0 --benchmark-storage=benchmarks/baselines --benchmark-compare

``-n 0``: one process. The test suite runs in two (pyproject.toml), and under pytest-xdist
pytest-benchmark times nothing, so a run in several processes is refused here.

Each scene is timed with the default ordering (`ordering='fixed-fluid'`) and with METIS of the
whole matrix every solve (`'metis-each-step'`) in the same run; `cases/performance.py` reads the saved JSON for
`reports/performance.md`.
"""
import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def pytest_configure(config):
    if (config.getoption("numprocesses", None) or 0) and not config.getoption("benchmark_disable", False):
        raise pytest.UsageError("the benchmarks time one process: run them with -n 0 "
                                "(pytest benchmarks -n 0 --benchmark-storage=benchmarks/baselines ...)")
