"""The renderer of ``fdm sweep`` (entry point ``fdm.sweep_report``, pyproject.toml): the page of a
viscosity sweep (Fig. 23) written beside ``sweep.report``. The correction and the fits are
`reporting.viscosity_fits`, the page's data `reporting.sweep_data`, the figures and the markdown
`reporting.pages.viscosity_sweep`; the names below are re-exported for the callers that knew them
here."""
from __future__ import annotations

import os

from .pages.viscosity_sweep import render
from .sweep_data import data_of
from .viscosity_fits import (BY_RADIUS, EXPO, KD, SYSTEMATIC, Fit, SweepAnalysis, Trend, analyse, corrected,  # noqa: F401
                             eps_eff_trend, expo, fit, fit_kd_free, imposed_eps, kd, measured_by_run,
                             near_contact_model, run_systematic, systematic, systematic_at, systematic_cell,
                             systematic_from_runs, systematic_sources, versus_fit, versus_local)


def write_report(sweep, results, command=None):
    """Write ``sweep.report`` (Markdown) and its figures beside it (the page's ``render`` of
    `data_of` the sweep's run summaries); returns the report path."""
    out_dir = os.path.dirname(os.path.abspath(sweep.report))
    return render(data_of(sweep, results, command), out_dir)[0]
