"""pytest-benchmark timings of the fdm solver; not part of the default test run.

    .venv/bin/python -m pytest benchmarks --benchmark-storage=benchmarks/baselines --benchmark-autosave
    .venv/bin/python -m pytest benchmarks --benchmark-storage=benchmarks/baselines --benchmark-compare

Each scene is timed with the default ordering (`ordering='fixed-fluid'`) and with METIS of the
whole matrix every solve (`'metis-each-step'`) in the same run; `reports/performance.py` turns the saved JSON into
`reports/performance.md`.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
