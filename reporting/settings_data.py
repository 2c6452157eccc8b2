"""The data of the settings guide (`reporting.pages.settings_guide`): every measured error of the
stored reports as cells of one setting (description, near-contact model, N_c rule, resolution)
at one (phi, R/h) point, each with its source file and the command of the report that owns it,
and the measured costs. Reads stored data only (the files of the registry entry ``settings``);
nothing is solved.

    analyse() -> dict            the error cells, the costs and the sources, plain data
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

from .settings_cells import READERS, dedupe, nc_settings
from .settings_costs import costs
from .settings_sources import command_of, measured_by, owner

COMMAND = ".venv/bin/fdm report settings"
#: accuracy targets of the recommendation, in percent
THRESHOLDS = (1.0, 2.0, 5.0)
#: regimes: phi bands (lo, hi], hi None = no bound; gap bands [lo, hi) in h
PHI_BANDS = ((0.0, 0.2, "phi <= 0.2"), (0.2, 0.3, "0.2 < phi <= 0.3"), (0.3, 0.4, "0.3 < phi <= 0.4"),
             (0.4, None, "phi > 0.4"))
GAP_BANDS = ((1.0, None, "gap >= 1 h"), (0.25, 1.0, "0.25 h <= gap < 1 h"), (0.0, 0.25, "gap < 0.25 h"))


@dataclass(frozen=True)
class Gauge:
    """One measured quantity of the guide: its key, its title, how its error is defined, the x axis
    of its figure panel, its regimes (phi or gap bands), its table's columns, and what it measures."""
    key: str
    title: str
    error: str
    x: str
    regime: str
    columns: str
    what: str

    def data(self):
        """The gauge as the page reads it, with the bands of its regime."""
        bands = GAP_BANDS if self.regime == "gap" else PHI_BANDS
        return {**asdict(self), "bands": [list(b) for b in bands]}


GAUGES = (
    Gauge("eta_r", "eta_r in region A of production configurations", "(eta_r[fdm] - eta_r[ref]) / eta_r[ref]", "phi",
          "phi", "band", "the relative viscosity of region A (Eqs. 28-29) of stored production / Fig. 23 configurations, "
          "fdm on the Table 1 mesh against the boundary-fitted reference (P3, A's sides as mesh edges); a cell is one "
          "run's mean over its configurations (+- their spread), or one phi band of the production-accuracy "
          "configurations"),
    Gauge("array", "Square array of fixed cylinders: drag", "(F[fdm] - F[ref]) / F[ref]", "phi", "phi", "phi",
          "one fixed disk per periodic cell, mean velocity 1: the drag against the converged periodic reference "
          "(boundary-fitted, and boundary-integral values); resolution 'R/h ~ k' = the grid chosen for that R/h at "
          "each phi, 'grid N' = N elements per cell side at every phi"),
    Gauge("random", "Random periodic cell: per-disk force (rms)", "rms_i |F_i[fdm] - F_i[ref]| / mean_i |F_i[ref]|",
          "r_over_h", "phi", "r_over_h", "fixed disks at random in the periodic cell: the rms over the disks of "
          "|F_i[fdm] - F_i[ref]| over the mean |F_ref| (a magnitude: no sign)"),
    Gauge("single", "Single disk (the Section 5 test): particle part of the bulk stress",
          "(bulk_xx[fdm] - bulk_xx[ref]) / particle_xx[ref]", "r_over_h", "phi", "r_over_h",
          "one fixed disk in pure strain in the unit box: the bulk stress against the converged boundary-fitted "
          "reference, over the reference's particle contribution"),
    Gauge("pair", "Free pair near contact: separation velocity", "(v_n[fdm] - v_n[ref]) / |U2 - U1|[ref]", "gap_h", "gap",
          "gap_h", "two free disks in the box, line of centres along x, at surface gaps 4 h to 0.1 h: the separation "
          "velocity against the boundary-fitted reference, over the reference's |U2 - U1|; the regimes are gap bands "
          "(the pair has no phi)"),
)


def _sources(cells, cost):
    paths = [c["source"] for c in cells] + [c["source"] for c in cost["relative"]] + \
        [c["source"] for c in cost["steps"]] + [cost["h2"]["source"]] + [c["source"] for c in cost["single"]] + \
        ["runs/reports/nc_opt_fig23.json", "runs/viscosity_curve_table/results.csv"]
    return [{"path": p, "report": owner(p), "command": command_of(p), "measured_by": measured_by(p)}
            for p in dict.fromkeys(paths)]


def analyse():
    """Every measured error of the stored reports as cells, the costs, the cross-checks between
    sources that measured the same point, and the sources with their commands (plain data)."""
    raw = [c for read in READERS for c in read()]
    cells, checks = dedupe(raw)
    cost = costs()
    return {"gauges": [g.data() for g in GAUGES],
            "thresholds": list(THRESHOLDS), "cells": cells, "cross_checks": checks, "costs": cost,
            "settings": nc_settings(), "sources": _sources(cells, cost), "command": COMMAND}
