"""The data of a dynamics run's report (`fdm run`; its page: `reporting.pages.suspension_run`):
the run's settings, its series, its state and, at the end of the run itself, the nodal fields of
its last configuration, as plain data.

    finish(case, cols, res, state)   the entry point ``fdm.run_report`` (pyproject.toml): at the end
                                     of `fdm run`, the plots into the run folder and the report
    load(case_file) -> dict          a finished run from its run folder (no solve)
"""
from __future__ import annotations

import os

import numpy as np


def fields_of(res):
    """The nodal values in region A of a solved configuration that the fields figure draws:
    {"x", "y", "speed", "p", "sxx", "centres", "radii", "half": A's half sides}."""
    from fdm.production.region import half_A
    from fdm.quadrature import evaluate

    fs = res.fields["fixed"]
    m = fs.grid.mesh
    ax_, ay_ = half_A(res.scene.domain)
    inA = np.flatnonzero((np.abs(m.p[0]) <= ax_ + 1e-12) & (np.abs(m.p[1]) <= ay_ + 1e-12))
    x, y = m.p[0, inA], m.p[1, inA]
    u = res.fields["u"][fs.basis_u.nodal_dofs[:, inA]]
    pv, g = evaluate(fs, res.fields["u"], res.fields["p"], np.column_stack([x, y]))
    return {"x": x, "y": y, "speed": np.hypot(*u), "p": pv, "sxx": -pv + 2.0 * fs.eta * g[0, 0],
            "centres": np.asarray(res.scene.centres), "radii": np.asarray(res.scene.radii), "half": (ax_, ay_)}


def run_data(case, cols, state, res=None):
    """{"run": the run's settings (name, case file, steps, dt, disks, radius, eps, eta, domain,
    output folder, plots, report, whether a fields figure is there), "state": {"step",
    "relocations", "clamps"}, "series": the columns, "fields": `fields_of` ``res`` (None without)}."""
    o, sc = case.run, case.scene
    d = sc.domain
    fields_png = os.path.join(o["output"], "fields.png")
    run = {"name": o["name"], "case": case.path, "n_steps": int(o["n_steps"]), "dt": o["dt"],
           "n_particles": len(sc.particles), "radius": sc.radii[0], "eps": sc.eps, "eta": sc.eta,
           "domain": f"{type(d).__name__} {d}", "output": o["output"], "plots": o["plots"], "report": o["report"],
           "has_fields_figure": os.path.exists(fields_png)}
    return {"run": run, "state": {"step": state.step, "relocations": state.relocations, "clamps": state.clamps},
            "series": dict(cols), "fields": None if res is None else fields_of(res)}


def finish(case, cols, res, state):
    """Write the plots into the run's output folder and the report (``[run] report``); returns the
    statistics (None for a run without steps)."""
    from .pages.suspension_run import write

    return write(run_data(case, cols, state, res), case.run["report"])


def load(case_file):
    """A finished `fdm run` from its run folder: `run_data` of the case file as read, its
    series.csv and the last checkpoint's state (no solve)."""
    from fdm.production import checkpoint
    from fdm.production.run import read_case, read_series

    case = read_case(case_file)
    out = case.run["output"]
    state, _ = checkpoint.load(os.path.join(out, "checkpoint.npz"))
    return run_data(case, read_series(os.path.join(out, "series.csv")), state)
