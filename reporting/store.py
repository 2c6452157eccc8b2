"""What a report computed, kept as JSON so that the report renders again without solving.

A computed report is ``analyse() -> data`` followed by ``render(data, out_dir, made)``
(`reporting.registry`); `save` writes ``data``
(with the wall time of the computation and the command that made it) to one JSON file and `load`
gives it back unchanged, so ``fdm report NAME`` renders the same page from the stored file. JSON
has no arrays, tuples, non-string keys or NaN, so they are tagged:

    numpy array     {"__ndarray__": nested list, "dtype": "float64"}
    tuple           {"__tuple__": [...]}
    dict whose keys are not all strings   {"__items__": [[key, value], ...]}
    nan, +-inf      {"__float__": "nan" | "inf" | "-inf"}

Anything else (a Scene, a Result, a function) is refused with its path in the data named, so a
computation that keeps live objects is caught when it is stored, not when it is re-read.
"""
from __future__ import annotations

import datetime as _dt
import json
import math
import os
from collections import namedtuple

import numpy as np

from fdm.errors import SceneError
from fdm.outputs import write_whole

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
#: where the computed reports keep their data (one file per report)
STORE = os.path.join(ROOT, "runs", "reports")


#: how stored data was made: the command and its wall seconds (pages quote both)
Made = namedtuple("Made", "command elapsed")


class StoreError(SceneError):
    """A value that cannot be stored, or a stored file that cannot be read back (a SceneError:
    the CLI prints it in one line, without a traceback)."""


def path_of(name, folder=None):
    return os.path.join(folder or STORE, f"{name}.json")


def _float(x):
    if math.isfinite(x):
        return x
    return {"__float__": "nan" if math.isnan(x) else ("inf" if x > 0 else "-inf")}


def encode(obj, where="data"):
    """A JSON-ready copy of ``obj`` (tags in the module docstring)."""
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, (int, np.integer)) and not isinstance(obj, bool):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return _float(float(obj))
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind not in "biuf":
            raise StoreError(f"{where}: arrays of dtype {obj.dtype} are not stored")
        return {"__ndarray__": [encode(v, where) for v in obj.ravel().tolist()], "dtype": str(obj.dtype),
                "shape": list(obj.shape)}
    if isinstance(obj, tuple):
        return {"__tuple__": [encode(v, f"{where}[{i}]") for i, v in enumerate(obj)]}
    if isinstance(obj, (list, range)):
        return [encode(v, f"{where}[{i}]") for i, v in enumerate(obj)]
    if isinstance(obj, dict):
        if all(isinstance(k, str) for k in obj):
            return {k: encode(v, f"{where}[{k!r}]") for k, v in obj.items()}
        return {"__items__": [[encode(k, where), encode(v, f"{where}[{k!r}]")] for k, v in obj.items()]}
    raise StoreError(f"{where}: a {type(obj).__name__} cannot be stored (keep numbers, strings, "
                     "lists, dicts and arrays in what a report computes)")


def decode(obj):
    """The inverse of `encode`."""
    if isinstance(obj, list):
        return [decode(v) for v in obj]
    if not isinstance(obj, dict):
        return obj
    if "__float__" in obj:
        return float(obj["__float__"])
    if "__ndarray__" in obj:
        flat = np.array([decode(v) for v in obj["__ndarray__"]], dtype=obj["dtype"])
        return flat.reshape(obj["shape"])
    if "__tuple__" in obj:
        return tuple(decode(v) for v in obj["__tuple__"])
    if "__items__" in obj:
        return {decode(k) if not isinstance(k, list) else tuple(decode(k)): decode(v)
                for k, v in obj["__items__"]}
    return {k: decode(v) for k, v in obj.items()}


def save(name, data, elapsed, command, folder=None):
    """Write ``data`` of report ``name`` whole or not at all (`fdm.outputs.write_whole`: a full
    disk is a one-line error and the file stored before is kept) and return the path."""
    path = path_of(name, folder)
    body = {"report": name, "command": command, "elapsed_s": float(elapsed),
            "saved": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "data": encode(data)}
    text = json.dumps(body, indent=1, allow_nan=False) + "\n"
    try:
        os.makedirs(os.path.dirname(path), exist_ok=True)
    except OSError as exc:
        raise StoreError(f"report store {os.path.dirname(path)!r} cannot be created ({exc.strerror or exc})") from None
    return write_whole(path, text)


def load(name, folder=None, report=None):
    """(data, elapsed_s, command) of report ``name`` as `save` wrote them (``report``: the
    registered report that keeps several such files, named in the error)."""
    path = path_of(name, folder)
    report = report or name
    if not os.path.isfile(path):
        raise StoreError(f"report {name!r} has no stored data ({os.path.relpath(path, ROOT)}); "
                         f"compute it with: .venv/bin/fdm report {report} --solve")
    try:
        with open(path) as f:
            body = json.load(f)
        return decode(body["data"]), float(body["elapsed_s"]), body["command"]
    except OSError as e:
        raise StoreError(f"{os.path.relpath(path, ROOT)} cannot be read ({e.strerror or e}); recompute it "
                         f"with: .venv/bin/fdm report {report} --solve") from None
    except (ValueError, KeyError, TypeError, AttributeError, IndexError, RecursionError) as e:
        raise StoreError(f"{os.path.relpath(path, ROOT)} is not a stored report ({type(e).__name__}: "
                         f"{' '.join(str(e).split())[:200]}); recompute it with: .venv/bin/fdm report {report} "
                         "--solve") from None


def exists(name, folder=None):
    return os.path.isfile(path_of(name, folder))
