"""The README figure: the paper's Section 5 test (one fixed disk R = 0.05 at the centre of the
unit box, eps = 0.5, eta = 1) solved by fdm on 100x100 with the paper's N_c = 28 (`fdm demo`),
its numbers beside the converged boundary-fitted reference stored by the N_c study.

    .venv/bin/fdm report paper_single      (one solve, about a minute: the figure needs the fields)

``make(out_dir)`` solves and writes <out_dir>/paper_single.png and .json; ``load()`` reads the
numbers of reports/paper_single.json back (no solve); the headline is
`reporting.pages.paper_single`.
"""
from __future__ import annotations

import json
import os

from . import _common as C

GRID = 100
#: the stored study whose reference values the numbers are compared with
REFERENCE = os.path.join(C.REPO, "runs", "reports", "nc_convergence.json")


def make(out_dir):
    """`fdm demo` into ``out_dir``. <out_dir>/paper_single.json is kept as it was when only its
    timings changed (they differ on every solve), so that regenerating the report rewrites
    nothing whose content did not change. Returns the paths."""
    from types import SimpleNamespace

    from fdm.cli import cmd_demo
    from fdm.outputs import write_whole

    path = os.path.join(out_dir, "paper_single.json")
    before = open(path, "rb").read() if os.path.exists(path) else None
    cmd_demo(SimpleNamespace(grid=GRID, nc=None, backend=None, out=out_dir, no_reference=True))
    if before is not None:
        old, new = json.loads(before), json.load(open(path))
        if {k: v for k, v in old.items() if k != "timings"} == {k: v for k, v in new.items() if k != "timings"}:
            write_whole(path, before, binary=True)
    return [os.path.join(out_dir, "paper_single.png"), path]


def load():
    """{"grid", "nc", "bulk_xx", "fluid_xx", "particle_xx", "residual", "reference": {"bulk_xx",
    "particle_xx"} of the converged reference (None where the N_c study is not stored)} from
    reports/paper_single.json."""
    with open(os.path.join(C.REPORTS, "paper_single.json")) as f:
        r = json.load(f)
    ref = None
    if os.path.exists(REFERENCE):
        with open(REFERENCE) as f:
            stored = json.load(f)["data"]["ref"]
        ref = {k: float(stored[k]) for k in ("bulk_xx", "particle_xx")}
    return {"grid": GRID, "nc": int(r["info"]["nc"][0]), "bulk_xx": float(r["bulk_stress"][0][0]),
            "fluid_xx": float(r["fluid_stress"][0][0]), "particle_xx": float(r["particle_stress"][0][0]),
            "residual": float(r["residual"]), "reference": ref}
