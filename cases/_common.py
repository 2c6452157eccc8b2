"""Shared plumbing of the validation cases: cached solves of the paper's Section 5 test with
both solvers, the error measure, the folders of `fdm case` (the Markdown/PNG writers of the pages
are `reporting.pages._common`).

Error of the particle contribution (used by every case): the fdm bulk stress minus the
converged boundary-fitted bulk stress, divided by the reference particle contribution,

    err = (bulk_xx[fdm] - bulk_xx[ref]) / particle_xx[ref],

which is the paper's "the error can mostly be attributed to the error in the particle
contribution" (Section 5.2); it equals (bulk_xx - 1) / (ref - 1) - 1 to 1e-6 since the
reference fluid part is 1 to 1e-8.
"""
from __future__ import annotations

import functools
import os
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
REPORTS = os.path.join(REPO, "reports")
#: scratch output of `fdm case` (relative to the working directory, like every command's ./out)
QUICK_OUT = os.path.join("out", "cases")

#: the paper's Section 5 test (caption of Figs. 3-8)
PAPER = {"L": 1.0, "radius": 0.05, "eps": 0.5, "eta": 1.0}
#: the validation studies measure the paper's method: their scenes hold each disk by the paper's
#: ring (Eq. 18), pinned, whatever the library's default description (`fdm.description.DEFAULT`)
RING = "ring"


def command(name, quick=False):
    """The command that reproduces a case report (after the README setup)."""
    return f".venv/bin/fdm case {name}" + (" --quick" if quick else "")


# ---------------------------------------------------------------------------------- solves
@functools.lru_cache(maxsize=16)
def reference(radius=PAPER["radius"]):
    """Converged boundary-fitted reference of the Section 5 test (bfm_reference, cached)."""
    import bfm_reference

    return bfm_reference.converged_paper_reference(radius=radius)


def ref_values(radius=PAPER["radius"]):
    r = reference(radius)
    return {"bulk_xx": float(r.bulk_stress[0, 0]), "bulk_yy": float(r.bulk_stress[1, 1]),
            "fluid_xx": float(r.fluid_stress[0, 0]), "particle_xx": float(r.particle_stress[0, 0]),
            "particle_yy": float(r.particle_stress[1, 1])}


def particle_error(bulk_xx, radius=PAPER["radius"]):
    """Relative error of the particle contribution (module docstring)."""
    ref = ref_values(radius)
    return (bulk_xx - ref["bulk_xx"]) / ref["particle_xx"]


#: one fdm.Solver per (grid, radius-independent) box mesh, held by the cases of this process
SOLVERS = {}
#: results of `fdm_paper` per parameter set (a case asks for the same point several times)
_RESULTS = {}


def solver(scene):
    """The `fdm.Solver` of this scene's mesh (built once per grid in a case process)."""
    import fdm
    from fdm.assemble import fixed_key

    key = fixed_key(scene)
    if key not in SOLVERS:
        SOLVERS[key] = fdm.Solver(scene)
    return SOLVERS[key]


def fdm_paper(grid=100, nc=28, radius=PAPER["radius"], theta=0.0, backend=None, split=True):
    """(Result, wall seconds of the solve) of fdm on the Section 5 test (kept per parameter set
    in-process; the solver of each grid is built once, outside the timing)."""
    from fdm.scenes import paper_single

    key = (int(grid), int(nc), float(radius), float(theta), backend, bool(split))
    if key not in _RESULTS:
        scene = paper_single(grid=key[0], nc=key[1], radius=key[2], theta=key[3], backend=backend,
                             compute=("bulk", "split") if split else ("bulk",))
        s = solver(scene)
        t0 = time.perf_counter()
        res = s.solve(scene)
        _RESULTS[key] = (res, time.perf_counter() - t0)
    return _RESULTS[key]


def row_of(res, radius=PAPER["radius"]):
    """Scalar summary of an fdm Result of the paper test."""
    b, f, p = res.bulk_stress, res.fluid_stress, res.particle_stress
    out = {"bulk_xx": float(b[0, 0]), "bulk_yy": float(b[1, 1]), "bulk_xy": float(b[0, 1]),
           "err": particle_error(b[0, 0], radius),
           "residual": float(res.residual), "t_solve": float(res.timings["total"])}
    if f is not None:
        out.update(fluid_xx=float(f[0, 0]), particle_xx=float(p[0, 0]))
    return out


def evaluate(fs, u, p, pts, chunk=2000):
    """`fdm.quadrature.evaluate` in chunks (its skfem inverse mapping allocates a block that
    grows with the number of points per call; 90,000 points at once need ~26 GiB)."""
    from fdm.quadrature import evaluate as ev

    parts = [ev(fs, u, p, pts[i:i + chunk]) for i in range(0, len(pts), chunk)]
    return np.concatenate([a for a, _ in parts]), np.concatenate([g for _, g in parts], axis=2)


# ---------------------------------------------------------------------------------- folders
def out_dir(quick, out=None):
    d = out if out is not None else (QUICK_OUT if quick else REPORTS)
    os.makedirs(d, exist_ok=True)
    return d


def pct(x):
    """A signed percentage (the studies' progress lines; the pages have their own)."""
    return f"{100.0 * x:+.2f}%"


def spread(values):
    v = np.asarray(values, float)
    return float(v.max() - v.min())
