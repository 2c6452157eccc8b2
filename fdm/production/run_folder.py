"""A run folder owns its run: the lock that keeps a second writer out, the test
for an existing run that `fdm run` must not start over silently, and the record of the case
file the run was started with (``case.toml``).

The lock is ``run.lock`` in the output folder, created atomically (``O_CREAT | O_EXCL``) and
holding the pid, the host and the start time as JSON (and, on Linux, the process start time,
so that a pid reused after a reboot or in a new container is not taken for the run). A lock
whose pid is not alive on this host is stale (a killed run): it is reported in the log and
taken over. A lock from another
host cannot be checked and refuses the start. The lock is removed when the run ends, also on
an exception (`RunLock` is a context manager).

Imports: the standard library, `fdm.errors` and `fdm.outputs` only.
"""
from __future__ import annotations

import dataclasses
import json
import logging
import os
import socket
import time

from ..errors import SceneError

log = logging.getLogger(__name__)

LOCK = "run.lock"
CASE_COPY = "case.toml"
#: the early-stop record of a sweep run (`fdm.production.sweep`)
STOP_FILE = "stopped.json"
RUN_FILES = ("series.csv", "checkpoint.npz", "positions.npz")
UNREADABLE_GRACE_S = 60.0   # a lock file still empty/unparsable after this long is stale


def existing_run(folder):
    """Names of the files of a run already in `folder` (empty list: none)."""
    return [f for f in RUN_FILES if os.path.exists(os.path.join(folder, f))]


def _alive(pid):
    """True if process `pid` exists on this host (owned by anyone)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    except OSError:
        return False
    return True


def _start_ticks(pid):
    """Start time of process `pid` in clock ticks since boot (Linux /proc), or None: tells a
    reused pid from the process that wrote a lock."""
    try:
        with open(f"/proc/{int(pid)}/stat") as f:
            return int(f.read().rsplit(")", 1)[1].split()[19])
    except (OSError, ValueError, IndexError):
        return None


def _reused(rec):
    """True if the lock's pid is alive but is not the process that wrote it (start times differ)."""
    then, now = rec.get("pid_start"), _start_ticks(rec["pid"])
    return isinstance(then, int) and now is not None and now != then


def output_of(case_dict):
    """The run folder of a run's case dict (``[run] output``, default ``out/<name>``)."""
    out = case_dict["run"].get("output")
    return out if out is not None else os.path.join("out", case_dict["run"]["name"])


def steps_done(case_dict):
    """Steps a run has completed according to its checkpoint (0 if none)."""
    from . import checkpoint

    ck = os.path.join(output_of(case_dict), "checkpoint.npz")
    if not os.path.exists(ck):
        return 0
    state, _ = checkpoint.load(ck)
    return int(state.step)


def stopped(case_dict):
    """The early-stop record of a run (dict) or None."""
    p = os.path.join(output_of(case_dict), STOP_FILE)
    if not os.path.exists(p):
        return None
    with open(p) as f:
        return json.load(f)


def _lock_record(path):
    """The lock file's record, or None if it is empty/unparsable; FileNotFoundError if gone."""
    with open(path) as f:
        text = f.read()
    try:
        rec = json.loads(text)
    except ValueError:
        return None
    return rec if isinstance(rec, dict) and isinstance(rec.get("pid"), int) else None


def _live(rec):
    """True if the lock's process (same host) still runs and is the one that wrote it."""
    return _alive(rec["pid"]) and not _reused(rec)


def holder(folder):
    """Who runs `folder` now: "running (pid P, since T)" for a live lock on this host, "locked on
    host H" for another host's lock (it cannot be checked from here), None when no live run holds it."""
    try:
        rec = _lock_record(os.path.join(folder, LOCK))
    except OSError:
        return None
    if rec is None:
        return None
    if rec.get("host") != socket.gethostname():
        return f"locked on host {rec.get('host')!r}"
    return f"running (pid {rec['pid']}, since {rec.get('started')})" if _live(rec) else None


class RunLock:
    """``with RunLock(folder):`` holds ``folder/run.lock`` for the duration of a run.

    Raises SceneError (one line) if a live run holds the folder; takes over a stale lock."""

    def __init__(self, folder, what="fdm run"):
        self.folder, self.what = folder, what
        self.path = os.path.join(folder, LOCK)
        self.record = None

    def _holder(self):
        """The lock's record, or None if the file is empty/unparsable; FileNotFoundError if gone."""
        return _lock_record(self.path)

    def _try_create(self):
        try:
            fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            return False
        with os.fdopen(fd, "w") as f:
            json.dump(self.record, f)
            f.flush()
            os.fsync(f.fileno())
        return True

    def acquire(self):
        self.record = {"pid": os.getpid(), "host": socket.gethostname(), "pid_start": _start_ticks(os.getpid()),
                       "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "by": self.what}
        try:
            for _ in range(3):
                if self._try_create():
                    return self
                try:
                    rec = self._holder()
                    age = time.time() - os.path.getmtime(self.path)
                except FileNotFoundError:  # released between our two calls: try again
                    continue
                if rec is None:
                    if age < UNREADABLE_GRACE_S:
                        raise SceneError(f"run folder {self.folder!r} is being claimed by another run "
                                         f"({self.path!r} is still empty); try again in a minute")
                    why = f"an unreadable lock file ({age:.0f} s old)"
                elif rec.get("host") != self.record["host"]:
                    raise SceneError(f"run folder {self.folder!r} is locked by pid {rec['pid']} on host "
                                     f"{rec.get('host')!r} (since {rec.get('started')}), which cannot be checked from "
                                     f"here: delete {self.path!r} only if that run is dead")
                elif _live(rec):
                    raise SceneError(f"run folder {self.folder!r} is in use by another run (pid {rec['pid']} on "
                                     f"{rec.get('host')}, since {rec.get('started')}): wait for it or stop it; "
                                     "two writers would corrupt the series")
                else:
                    gone = "its pid now belongs to another process" if _alive(rec["pid"]) else "not running"
                    why = f"a stale lock of pid {rec['pid']} on {rec.get('host')} (since {rec.get('started')}, {gone})"
                log.warning("run folder %s: %s; taking it over", self.folder, why)
                try:
                    os.remove(self.path)
                except FileNotFoundError:
                    pass
        except OSError as exc:
            raise SceneError(f"run folder {self.folder!r}: cannot create the lock {self.path!r} "
                             f"({exc.strerror or exc})") from None
        raise SceneError(f"run folder {self.folder!r}: could not take the lock {self.path!r} (contended)")

    def release(self):
        """Remove the lock if it is still ours."""
        if self.record is None:
            return
        try:
            rec = self._holder()
            if rec is not None and rec.get("pid") == self.record["pid"] and rec.get("host") == self.record["host"]:
                os.remove(self.path)
            else:
                log.warning("run folder %s: the lock is no longer ours (%s), left in place", self.folder, rec)
        except FileNotFoundError:
            log.warning("run folder %s: the lock %s disappeared during the run", self.folder, self.path)
        finally:
            self.record = None

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release()
        return False


# ------------------------------------------------------------------ the case the run was started with
def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"no TOML form for {v!r}")


def _table(name, d, array=False):
    lines = [f"[[{name}]]" if array else f"[{name}]"]
    lines += [f"{k} = {_toml_value(v)}" for k, v in d.items() if v is not None]
    return lines


def case_toml(scene, run):
    """A TOML case file equivalent to `scene` + the [run] options `run` (explicit [[particles]]),
    for a case built in Python that has no file of its own."""
    dom = {"kind": "box" if type(scene.domain).__name__ == "Box" else "three_layer"}
    dom.update({f.name: getattr(scene.domain, f.name) for f in dataclasses.fields(scene.domain)})
    out = ["# written by fdm run: the case of this run folder (built in Python, particles explicit)"]
    if scene.boundary_velocity is not None:
        out.append(f"# boundary_velocity = {scene.boundary_velocity!r} is not expressible in a case file")
    out += _table("domain", dom) + _table("fluid", {"eta": scene.eta})
    out += _table("flow", {"eps": scene.eps, "pressure_corner": scene.pressure_corner})
    out += _table("compute", {"split": "split" in scene.compute, "backend": scene.backend,
                              "allow_overlap": scene.allow_overlap})
    if scene.lubrication is not None:
        lub = {"enabled": True}
        lub.update({f.name: getattr(scene.lubrication, f.name) for f in dataclasses.fields(scene.lubrication)})
        out += _table("lubrication", lub)
    out += _table("run", run)
    for p in scene.particles:
        out += _table("particles", {"centre": list(p.centre), "radius": p.radius, "nc": p.nc, "theta": p.theta,
                                    "free": p.free, "velocity": list(p.velocity), "omega": p.omega}, array=True)
    return "\n".join(out) + "\n"


def record_case(folder, text):
    """Write `text` (the case file of the run) to ``folder/case.toml`` atomically
    (`fdm.outputs.write_whole`); returns the path."""
    from ..outputs import write_whole

    return write_whole(os.path.join(folder, CASE_COPY), text)
