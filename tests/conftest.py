import os
import sys

import matplotlib

matplotlib.use("Agg")
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def pytest_terminal_summary(terminalreporter):
    """How often PARDISO's first pivoting variant failed and the next one was tried."""
    mod = sys.modules.get("fdm.backends")
    if mod is not None:
        f = mod.FALLBACKS
        terminalreporter.write_line(f"fdm PARDISO solves: {f['solves']}, pivoting-variant fallbacks: {f['fallbacks']}")
