"""The data of a viscosity sweep's page (`reporting.pages.viscosity_sweep`): the sweep's analysis
(`reporting.viscosity_fits.analyse`, which reads the systematic-error JSON) and the runs' memory
series, read from the run folders; no solve.

    data_of(sweep, results, command) -> dict     a sweep and its run summaries (`fdm sweep`)
    load(sweep_file) -> dict                     a sweep file's run folders (``--report-only``)
"""
from __future__ import annotations

import os

import numpy as np

from .viscosity_fits import analyse


def memory_series(output, results):
    """{run: (steps, rss_mb)} of every run of `results` with a memory reference whose series.csv
    is in the sweep folder ``output`` (the data of the page's memory figure)."""
    from fdm.production.run import read_series

    out = {}
    for r in results:
        csv = os.path.join(output or "", r["run"], "series.csv")
        if np.isfinite(r.get("rss_ref_mb", float("nan"))) and os.path.exists(csv):
            s = read_series(csv)
            out[r["run"]] = (np.asarray(s["step"]), np.asarray(s["rss_mb"], float))
    return out


def data_of(sweep, results, command=None):
    """What the page shows, from a sweep and its run summaries (reads the systematic-error JSON
    and the runs' memory series; no solve): {"analysis": `viscosity_fits.analyse`, "memory":
    `memory_series`, "command", "page": the report's file name}."""
    return {"analysis": analyse(sweep, results), "memory": memory_series(getattr(sweep, "output", ""), results),
            "command": command, "page": os.path.basename(sweep.report)}


def load(sweep_file):
    """`data_of` a sweep file's run folders, as ``fdm sweep SWEEP --report-only`` reads them."""
    from fdm.production.sweep import merge_results, read_sweep

    sw = read_sweep(sweep_file)
    sw.target_steps = sw.n_steps
    return data_of(sw, merge_results(list(sw.runs), []), f".venv/bin/fdm sweep {sweep_file} --report-only")
