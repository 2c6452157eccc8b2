"""Entry points through which the packages above fdm plug into it (pyproject.toml), so that fdm
imports none of them: CLI subcommands (``fdm.commands``), the references the demo
prints (``fdm.references``), and the renderers of a finished run (``fdm.run_report``) and of a
sweep (``fdm.sweep_report``)."""
from __future__ import annotations

import logging

log = logging.getLogger(__name__)

COMMANDS = "fdm.commands"
REFERENCES = "fdm.references"
RUN_REPORT = "fdm.run_report"
SWEEP_REPORT = "fdm.sweep_report"


def entry_points(group):
    """The entry points of `group`, by name."""
    from importlib.metadata import entry_points as eps

    return sorted(eps(group=group), key=lambda e: e.name)


def plugin(group, name=None):
    """The object that entry point `name` of `group` names (the first one if `name` is None),
    or None (with a log line) if it is not installed or does not import."""
    for ep in entry_points(group):
        if name is None or ep.name == name:
            try:
                return ep.load()
            except ImportError as exc:
                log.warning("%s %s (%s) does not import: %s", group, ep.name, ep.value, exc)
                return None
    return None
