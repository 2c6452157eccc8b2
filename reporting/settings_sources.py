"""The stored files the settings guide reads (`reporting.settings_data`) and, for each, the
registered report that owns it and the command that regenerates it (`reporting.registry`)."""
from __future__ import annotations

import csv
import fnmatch
import functools
import json
import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
#: the guide's own report, which owns none of its sources
NAME = "settings"


def path_of(rel):
    return os.path.join(ROOT, rel)


def read_json(rel):
    with open(path_of(rel)) as f:
        return json.load(f)


def read_csv(rel):
    with open(path_of(rel)) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def _reads(rel, pattern):
    """True when the registry input `pattern` (a path, a folder or a glob) covers the file `rel`."""
    return rel == pattern or rel.startswith(pattern.rstrip("/") + "/") or fnmatch.fnmatch(rel, pattern)


@functools.lru_cache(maxsize=None)
def owner(rel):
    """Name of the registered report that owns the stored file `rel`: the one that writes it, else
    the reader named after the file's folder or stem, else the first that reads it (None: none)."""
    from .registry import REPORTS

    reports = [r for r in REPORTS if r.name != NAME]
    writers = [r for r in reports if rel in r.outputs]
    if writers:
        return writers[0].name
    readers = [r for r in reports if any(_reads(rel, p) for p in r.inputs)]
    parts = set(os.path.splitext(rel)[0].split("/"))
    pick = [r for r in readers if r.name in parts] or readers
    return pick[0].name if pick else None


def command_of(rel):
    """The command that regenerates the stored file `rel`: its owner's ``command(solve=True)``."""
    from .registry import BY_NAME

    name = owner(rel)
    return BY_NAME[name].command(solve=True) if name else "(no registered report)"


def measured_by(rel):
    """The command a stored file records as having made it, where it records one."""
    if "*" in rel or not os.path.isfile(path_of(rel)):
        return None
    if rel.endswith(".csv"):
        with open(path_of(rel)) as f:
            first = f.readline().strip()
        return first.lstrip("# ").strip() if first.startswith("#") else None
    body = read_json(rel)
    return body.get("command") or body.get("cmd") if isinstance(body, dict) else None
