"""Checkpoints of a dynamics run: the `fdm.dynamics.State` in one small .npz file.

Arrays (centres, theta, AB2 history, Euler flags) are stored as float64/bool, so a resumed
run starts from bit-identical data; the scalars and the relocation RNG state
(`Generator.bit_generator.state`) are stored as a JSON string. Files are written to a
temporary name and renamed, so a run killed while writing leaves the previous checkpoint.
"""
from __future__ import annotations

import json
import os

import numpy as np

from .dynamics import State
from .errors import SceneError

VERSION = 1


def save(path, state, meta=None):
    """Write `state` (and a JSON-serialisable `meta` dict) to `path` atomically."""
    info = {"version": VERSION, "step": int(state.step), "t": float(state.t), "relocations": int(state.relocations),
            "clamps": int(state.clamps), "rng": state.rng.bit_generator.state, "meta": meta or {}}
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = f"{path}.tmp.npz"
    np.savez(tmp, centres=state.centres, theta=state.theta, prev=state.prev, euler=state.euler,
             info=np.array(json.dumps(info)))
    os.replace(tmp, path)


def load(path):
    """Read a checkpoint; returns (State, meta dict)."""
    if not os.path.exists(path):
        raise SceneError(f"checkpoint {path!r} not found (nothing to resume)")
    with np.load(path, allow_pickle=False) as z:
        info = json.loads(str(z["info"]))
        if info.get("version") != VERSION:
            raise SceneError(f"checkpoint {path!r} has version {info.get('version')}, expected {VERSION}")
        rs = info["rng"]
        rng = np.random.Generator(getattr(np.random, rs["bit_generator"])())
        rng.bit_generator.state = rs
        st = State(step=info["step"], t=info["t"], centres=z["centres"].copy(), theta=z["theta"].copy(),
                   prev=z["prev"].copy(), euler=z["euler"].copy(), rng=rng, relocations=info["relocations"],
                   clamps=info["clamps"])
    return st, info["meta"]
