import os
import sys

if os.environ.get("PYTEST_XDIST_WORKER"):
    # one test process per core (pytest -n 2): one MKL / OpenMP thread each, set before MKL loads
    os.environ.setdefault("MKL_NUM_THREADS", "1")
    os.environ.setdefault("OMP_NUM_THREADS", "1")

import matplotlib

matplotlib.use("Agg")
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def pytest_terminal_summary(terminalreporter):
    """How often PARDISO's first pivoting variant failed and the next one was tried."""
    mod = sys.modules.get("fdm.backends")
    if mod is not None:
        f = mod.FALLBACKS
        terminalreporter.write_line(f"fdm PARDISO solves: {f['solves']}, pivoting-variant fallbacks: {f['fallbacks']}")
