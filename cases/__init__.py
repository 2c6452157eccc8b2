"""Validation cases of Section 5: the studies. `load(name)` imports one.

Every case is a module of this package with a docstring naming the paper's figure, a few
module-level parameters (those of the figure caption) and ``run(quick) -> data`` (the analysis:
plain data). Its page (``render``, ``headline``) is `reporting.pages.<case>`; ``fdm case NAME``
(`reporting.case_command`) runs the study, keeps the data (`reporting.store`) and writes the page,
and every report, these included, is made by `fdm report` (`reporting.registry`). No module of
this package imports `reporting` (tests/test_layering.py).
"""
from __future__ import annotations

import importlib

#: report order of `fdm report`
CASES = ("nc_convergence", "rotation_invariance", "stress_split", "local_fields", "exact_strain",
         "speed_vs_error", "hard_cases", "near_contact", "periodic_array")
#: cases of hours, run on their own (`fdm case NAME`, resumable), not by `fdm report`
LONG = ("production_accuracy", "near_contact_table")


def load(name):
    if name not in CASES + LONG:
        raise KeyError(f"unknown case {name!r}; known: {', '.join(CASES + LONG)}")
    return importlib.import_module(f"{__name__}.{name}")
