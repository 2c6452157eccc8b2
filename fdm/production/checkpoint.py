"""Checkpoints of a dynamics run: the `fdm.production.dynamics.State` in one small .npz file, the record
of the physics it belongs to, and the rolling log of particle positions.

Arrays (centres, theta, AB2 history, Euler flags) are stored as float64/bool, so a resumed
run starts from bit-identical data; the scalars and the relocation RNG state
(`Generator.bit_generator.state`) are stored as a JSON string. Files are written to a
temporary name, fsynced and renamed (and the folder fsynced), so a run killed while writing
leaves the previous checkpoint.

Version 2 adds, in the meta dict written by `fdm.production.run.run_case`, the physics record
of the case (`physics_record`: everything that changes the trajectory, as a flat readable
dict) and its hash; `verify` compares it with the case of a resume and names what changed.
Version 1 checkpoints (meta: name, n_particles, dt, case) are still read; `verify` checks what
they hold and warns that the rest could not be verified.

``positions.npz`` beside the checkpoint holds the particle positions of every checkpoint step
(steps (k,), centres (k, n, 2) and theta (k, n) as float32), rewritten atomically each time
(`save_positions`, `load_positions`).

Imports: numpy, `fdm.production.dynamics.State`, `fdm.errors`, `fdm.outputs`.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import os
import zipfile

import numpy as np

from .dynamics import State
from ..errors import SceneError

log = logging.getLogger(__name__)

VERSION = 2
READS = (1, 2)
ARRAYS = ("centres", "theta", "prev", "euler", "info")
INFO_KEYS = ("version", "step", "t", "relocations", "clamps", "rng", "meta")
POSITIONS = "positions.npz"
# [run] options that change the trajectory (the others: output paths, n_steps, plots, ...)
RUN_PHYSICS = ("dt", "seed", "max_draws", "repulsion_range", "repulsion_stiffness")


def _fsync_dir(folder):
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:  # platforms without directory handles
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _write_npz(path, **arrays):
    """np.savez to a temporary file, fsync, rename over `path`, fsync the folder
    (`fdm.outputs.write_whole`: a full disk is a one-line SceneError, the old file is kept)."""
    from ..outputs import write_whole

    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    write_whole(path, lambda f: np.savez(f, **arrays), binary=True)
    _fsync_dir(folder)


def _open_npz(path, what):
    """np.load of an .npz archive, with one-line SceneErrors for empty, foreign and damaged files."""
    if not os.path.exists(path):
        raise SceneError(f"{what} {path!r} not found (nothing to resume)")
    if os.path.isdir(path):
        raise SceneError(f"{what} {path!r} is a directory, not a file")
    from ..validate import regular_file

    regular_file(path, what.split(" ")[0], max_bytes=2 ** 40)   # a FIFO would block np.load
    if os.path.getsize(path) == 0:
        raise SceneError(f"{what} {path!r} is empty (0 bytes): restore it or start over with --overwrite")
    with open(path, "rb") as f:
        magic = f.read(4)
    if magic != b"PK\x03\x04":
        raise SceneError(f"{what} {path!r} is not an .npz archive (corrupt file): restore it or start over with "
                         "--overwrite")
    try:
        return np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise SceneError(f"{what} {path!r} is truncated or corrupt ({type(exc).__name__}: {exc}): restore it or "
                         "start over with --overwrite") from None


def save(path, state, meta=None):
    """Write `state` (and a JSON-serialisable `meta` dict) to `path` atomically and durably."""
    info = {"version": VERSION, "step": int(state.step), "t": float(state.t), "relocations": int(state.relocations),
            "clamps": int(state.clamps), "rng": state.rng.bit_generator.state, "meta": meta or {}}
    _write_npz(path, centres=state.centres, theta=state.theta, prev=state.prev, euler=state.euler,
               info=np.array(json.dumps(info)))


def load_info(path):
    """Read a checkpoint; returns (State, info dict: version, step, ..., meta).

    Raises SceneError (one line) for a missing, empty, foreign, truncated or incomplete file."""
    z = _open_npz(path, "checkpoint")
    try:
        with z:
            missing = [k for k in ARRAYS if k not in z.files]
            if missing:
                raise SceneError(f"checkpoint {path!r} lacks the arrays {missing} (not a checkpoint of fdm run?)")
            info = json.loads(str(z["info"]))
            if not isinstance(info, dict):
                raise SceneError(f"checkpoint {path!r}: its info record is not a dict")
            if info.get("version") not in READS:
                raise SceneError(f"checkpoint {path!r} has version {info.get('version')!r}, this fdm reads {READS}")
            missing = [k for k in INFO_KEYS if k not in info]
            if missing:
                raise SceneError(f"checkpoint {path!r} lacks the entries {missing} in its info record")
            arr = {k: z[k].copy() for k in ARRAYS[:-1]}
    except SceneError:
        raise
    except (OSError, ValueError, EOFError, KeyError, TypeError, zipfile.BadZipFile) as exc:
        raise SceneError(f"checkpoint {path!r} is truncated or corrupt ({type(exc).__name__}: {exc}): restore it "
                         "or start over with --overwrite") from None
    n = arr["centres"].shape[0] if arr["centres"].ndim == 2 else -1
    want = {"centres": (n, 2), "theta": (n,), "prev": (n, 3), "euler": (n,)}
    bad = {k: arr[k].shape for k in want if arr[k].shape != want[k]}
    if n < 0 or bad:
        raise SceneError(f"checkpoint {path!r} has inconsistent array shapes {bad or arr['centres'].shape}")
    try:
        rs = info["rng"]
        rng = np.random.Generator(getattr(np.random, rs["bit_generator"])())
        rng.bit_generator.state = rs
        st = State(step=int(info["step"]), t=float(info["t"]), centres=arr["centres"], theta=arr["theta"],
                   prev=arr["prev"], euler=arr["euler"].astype(bool), rng=rng, relocations=int(info["relocations"]),
                   clamps=int(info["clamps"]))
    except (AttributeError, KeyError, TypeError, ValueError) as exc:
        raise SceneError(f"checkpoint {path!r} has an invalid state record ({type(exc).__name__}: {exc})") from None
    if not isinstance(info["meta"], dict):
        raise SceneError(f"checkpoint {path!r}: its meta record is not a dict")
    return st, info


def load(path):
    """Read a checkpoint; returns (State, meta dict)."""
    st, info = load_info(path)
    return st, info["meta"]


# ------------------------------------------------------------------ the physics of a case
def _plain(v):
    """JSON-ready value: numpy scalars/arrays to Python, tuples to lists."""
    if isinstance(v, (np.generic,)):
        return v.item()
    if isinstance(v, (tuple, list, np.ndarray)):
        return [_plain(x) for x in v]
    return v


def _uniform(values):
    """One value if all particles share it, else the list."""
    vals = [_plain(v) for v in values]
    return vals[0] if all(v == vals[0] for v in vals) else vals


def _canon(v):
    """Value for comparison and hashing: every number a float (TOML 1 and 1.0 are the same)."""
    if isinstance(v, bool) or v is None or isinstance(v, str):
        return v
    if isinstance(v, (int, float)):
        return float(v)
    if isinstance(v, list):
        return [_canon(x) for x in v]
    if isinstance(v, dict):
        return {k: _canon(x) for k, x in sorted(v.items())}
    return repr(v)


def physics_record(scene, run):
    """Flat, readable dict of everything that changes the trajectory of a run.

    Parameters
    ----------
    scene : fdm.Scene of the case (its particles at t = 0)
    run : dict of the case's [run] options (`RUN_PHYSICS` are taken)

    The initial centres enter as a digest (``sha256:...`` of the positions rounded to 1e-12;
    they follow from the [random] seed or the [[particles]] table), the radii, N_c and theta
    as one value when all particles share it, else the list; the particle description
    (`fdm.description`) unless it is the paper's ring. Not included: n_steps, output
    paths, plots, report, backend (changes round-off only), checkpoint and snapshot intervals.
    """
    rec = {"domain.kind": type(scene.domain).__name__}
    rec.update({f"domain.{f.name}": _plain(getattr(scene.domain, f.name)) for f in dataclasses.fields(scene.domain)})
    rec.update({"eta": float(scene.eta), "eps": float(scene.eps), "pressure_corner": scene.pressure_corner,
                "boundary_velocity": None if scene.boundary_velocity is None
                else getattr(scene.boundary_velocity, "__qualname__", repr(scene.boundary_velocity))})
    lub = scene.lubrication
    rec["lubrication"] = (None if lub is None
                          else {f.name: _plain(getattr(lub, f.name)) for f in dataclasses.fields(lub)})
    if not scene.description.is_ring:      # absent for the paper's ring: older records stay valid
        rec["description"] = scene.description.as_dict()
    ps = scene.particles
    c = np.round(np.array([p.centre for p in ps], dtype=float).reshape(-1, 2), 12) + 0.0   # +0.0: no -0.0
    rec.update({"n_particles": len(ps), "radius": _uniform(p.radius for p in ps), "nc": _uniform(p.nc for p in ps),
                "theta": _uniform(p.theta for p in ps), "free": _uniform(p.free for p in ps),
                "initial_centres": "sha256:" + hashlib.sha256(np.ascontiguousarray(c).tobytes()).hexdigest()[:16]})
    rec.update({f"run.{k}": _plain(run.get(k)) for k in RUN_PHYSICS})
    return rec


def physics_hash(record):
    """sha256 of the canonical JSON of a physics record."""
    canon = {k: _canon(v) for k, v in record.items()}
    return hashlib.sha256(json.dumps(canon, sort_keys=True).encode()).hexdigest()


def _short(v, limit=60):
    s = repr(v)
    return s if len(s) <= limit else s[: limit - 12] + f"... ({len(s)} chars)"


def changes(old, new, limit=6, prefix=""):
    """'key: old -> new' for every key whose value differs (missing keys shown as <absent>;
    dicts on both sides compared key by key); at most `limit` entries, then '... N more'."""
    out = []
    for k in list(old) + [k for k in new if k not in old]:
        a, b = old.get(k, "<absent>"), new.get(k, "<absent>")
        if isinstance(a, dict) and isinstance(b, dict):
            out += changes(a, b, limit=None, prefix=f"{prefix}{k}.")
        elif _canon(a) != _canon(b):
            out.append(f"{prefix}{k}: {_short(a)} -> {_short(b)}")
    if limit is not None and len(out) > limit:
        out = out[:limit] + [f"... {len(out) - limit} more"]
    return out


def verify(path, state, info, record):
    """Check that the checkpoint read from `path` (`load_info`) belongs to a case with physics
    `record` (`physics_record`); raise SceneError naming what changed.

    Returns True if the physics was fully verified, False for a checkpoint without a physics
    record (version 1): then n_particles and dt (and the radii, if stored) are checked, the
    number of particles in the state too, and a warning is logged."""
    meta = info["meta"]
    n = record["n_particles"]
    if state.centres.shape[0] != n:
        raise SceneError(f"checkpoint {path!r} holds {state.centres.shape[0]} particles, the case has {n}: "
                         "it belongs to another case (start over with --overwrite)")
    old = meta.get("physics")
    if isinstance(old, dict):
        if meta.get("physics_hash") == physics_hash(record):
            return True
        diff = changes(old, record)
        if not diff:   # same values, other hash: a record written by another fdm version
            log.warning("checkpoint %s: physics hash differs but every recorded value matches", path)
            return True
        raise SceneError(f"checkpoint {path!r} was written for other physics: {'; '.join(diff)} "
                         "(restore the case or start over with --overwrite)")
    legacy = {"n_particles": meta.get("n_particles", "<absent>"), "run.dt": meta.get("dt", "<absent>")}
    new = {"n_particles": n, "run.dt": record["run.dt"]}
    if "radii" in meta:
        legacy["radius"], new["radius"] = _uniform(meta["radii"]), record["radius"]
    diff = changes(legacy, new)
    if diff:
        raise SceneError(f"checkpoint {path!r} was written for other physics: {'; '.join(diff)} "
                         "(restore the case or start over with --overwrite)")
    log.warning("checkpoint %s (version %s) has no physics record: only %s checked, the rest of the physics "
                "could not be verified; the next checkpoint records it", path, info.get("version"), sorted(legacy))
    return False


# ------------------------------------------------------------------ positions of every checkpoint
def _positions_path(folder):
    return os.path.join(folder, POSITIONS)


def load_positions(folder):
    """The positions log of a run folder: dict of steps (k,) int64, centres (k, n, 2) and theta
    (k, n) float32, one entry per checkpoint step. Raises SceneError if absent or damaged."""
    path = _positions_path(folder)
    z = _open_npz(path, "positions log")
    try:
        with z:
            missing = [k for k in ("steps", "centres", "theta") if k not in z.files]
            if missing:
                raise SceneError(f"positions log {path!r} lacks the arrays {missing}")
            out = {k: z[k].copy() for k in ("steps", "centres", "theta")}
    except SceneError:
        raise
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile) as exc:
        raise SceneError(f"positions log {path!r} is truncated or corrupt ({type(exc).__name__}: {exc})") from None
    k = out["steps"].shape[0]
    if out["centres"].shape[:1] != (k,) or out["theta"].shape[:1] != (k,):
        raise SceneError(f"positions log {path!r} has inconsistent shapes "
                         f"{[out[a].shape for a in ('steps', 'centres', 'theta')]}")
    return out


class PositionLog:
    """The positions of every checkpoint step, kept in memory and rewritten atomically
    (`save_positions` layout) each time one is added."""

    def __init__(self, folder, n):
        self.path, self.n = _positions_path(folder), int(n)
        self.steps, self.centres, self.theta = [], [], []

    @classmethod
    def resume(cls, folder, n, step):
        """The log of a resumed run: entries after checkpoint `step` dropped (absent file: empty)."""
        log_ = cls(folder, n)
        if not os.path.exists(log_.path):
            return log_
        old = load_positions(folder)
        if old["centres"].shape[1:] != (n, 2):
            raise SceneError(f"positions log {log_.path!r} holds {old['centres'].shape[1:]} centres, the run has "
                             f"{n} particles")
        keep = old["steps"] <= step
        log_.steps = [int(s) for s in old["steps"][keep]]
        log_.centres = list(old["centres"][keep])
        log_.theta = list(old["theta"][keep])
        return log_

    def add(self, state):
        """Record `state` (replacing an entry of the same step) and rewrite the file."""
        if self.steps and self.steps[-1] == state.step:
            self.steps.pop(), self.centres.pop(), self.theta.pop()
        self.steps.append(int(state.step))
        self.centres.append(np.asarray(state.centres, np.float32))
        self.theta.append(np.asarray(state.theta, np.float32))
        _write_npz(self.path, steps=np.array(self.steps, np.int64),
                   centres=np.array(self.centres, np.float32).reshape(-1, self.n, 2),
                   theta=np.array(self.theta, np.float32).reshape(-1, self.n))
