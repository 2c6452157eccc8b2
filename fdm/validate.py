"""Input checks shared by scene, case and sweep files: typed TOML tables, capped value echoes,
the value checks of the Scene dataclasses, the size estimate of a domain and the largest time
step of a run.

A table spec maps each allowed key to a kind::

    "bool"  "int"  "float"  "str"  "vec2"      (a float accepts an int; "vec2" = [x, y])
    "floats"                                    (a list of finite numbers, possibly empty)
    "int>0"  "int>=0"  "float>0"  "float>=0"    (bounds)
    ("a", "b")                                  (one of these strings)

Booleans must be booleans and integers integers (``free = "false"``, ``n = 2.7`` are errors),
floats finite; unknown keys are refused. Every failure raises `fdm.errors.SceneError` naming the
table and the key; echoed values are capped (`show`). Imports only numpy and `fdm.errors`.
"""
from __future__ import annotations

import math
import os
import reprlib

import numpy as np

from .errors import SceneError

#: refuse domains estimated above this many grid unknowns (env FDM_MAX_UNKNOWNS overrides)
MAX_UNKNOWNS = 3_000_000
#: largest magnitude of an input number, and smallest of a positive one: the system multiplies
#: inputs together (eta eps, eta U / R, lengths squared ...), so each must stay far enough inside
#: double precision (1.8e308) that a product of a few of them cannot overflow (an eta of 1e300
#: would give inf stresses and no error)
MAX_MAGNITUDE = 1e100
MIN_POSITIVE = 1e-100
#: largest input file read (a TOML scene, case or sweep file is a few kB)
MAX_FILE_BYTES = 50 * 2 ** 20
#: peak memory per grid unknown of a PARDISO solve, bytes (measured peak RSS: 4.2 kB on a 150x150
#: box, 204k unknowns, 0.80 GiB; 4.1 kB on 300x300, 813k unknowns, 3.1 GiB)
BYTES_PER_UNKNOWN = 4200

_repr = reprlib.Repr()
_repr.maxstring = _repr.maxother = 60
_repr.maxlist = _repr.maxtuple = _repr.maxdict = 8


def show(value, width=80):
    """repr of `value` capped at `width` characters (a 200 kB value is never echoed whole)."""
    s = repr(value) if isinstance(value, str) and len(value) < width else _repr.repr(value)
    return s if len(s) <= width else s[: width - 3] + "..."


def cap(text, width=80):
    """`text` cut to `width` characters (with '...') and put on one line."""
    text = " ".join(str(text).split())
    return text if len(text) <= width else text[: width - 3] + "..."


def _is_int(v):
    return isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_))


def _is_num(v):
    return _is_int(v) or isinstance(v, (float, np.floating))


_WHAT = {"bool": "true or false (a TOML boolean, not a string)", "int": "an integer", "float": "a finite number",
         "str": "a string", "vec2": "a pair of finite numbers [x, y]",
         "floats": "a list of finite numbers [a, b, ...]"}
_BOUNDS = {"": lambda v: True, ">0": lambda v: v > 0, ">=0": lambda v: v >= 0}


def _describe(base, bound):
    if bound == ">0":
        return f"a positive {'integer' if base == 'int' else 'number'}"
    return _WHAT[base] + (" >= 0" if bound else "")


def check_value(name, value, kind):
    """Check one value against `kind` (see the module docstring); returns it converted
    (float for "float", tuple of floats for "vec2", bool for "bool")."""
    if isinstance(kind, tuple):
        if not isinstance(value, str) or value not in kind:
            raise SceneError(f"{name} must be one of {list(kind)}, got {show(value)}")
        return value
    base, sep, rest = kind.partition(">")
    ok = _BOUNDS[sep + rest]
    if base == "bool" and isinstance(value, (bool, np.bool_)):
        return bool(value)
    if base == "str" and isinstance(value, str):
        return value
    if base == "int" and _is_int(value) and ok(value):
        return int(value)
    if base == "float" and _is_num(value) and math.isfinite(value) and ok(value):
        return float(_in_range(name, value))
    if base == "vec2" and isinstance(value, (list, tuple, np.ndarray)) and len(value) == 2 \
            and all(_is_num(v) and math.isfinite(v) for v in value):
        return tuple(float(_in_range(name, v)) for v in value)
    if base == "floats" and isinstance(value, (list, tuple)) and all(_is_num(v) and math.isfinite(v) for v in value):
        return tuple(float(_in_range(name, v)) for v in value)
    if base not in _WHAT:
        raise ValueError(f"unknown kind {kind!r} in a table spec")
    raise SceneError(f"{name} must be {_describe(base, sep + rest)}, got {show(value)}")


def check_table(where, table, spec, required=()):
    """Check the TOML table `where` ('run' or '[run]') against `spec` (key -> kind); returns a
    new dict of the converted values. Unknown keys, missing `required` keys and wrong kinds
    raise SceneError."""
    where = where if where.startswith("[") else f"[{where}]"
    if not isinstance(table, dict):
        raise SceneError(f"{where} must be a table, got {show(table)}")
    bad = set(table) - set(spec)
    if bad:
        raise SceneError(f"unknown key(s) {show(sorted(bad))} in {where}; allowed: {sorted(spec)}")
    missing = [k for k in required if k not in table]
    if missing:
        raise SceneError(f"{where} needs {missing}, got keys {show(sorted(table))}")
    return {k: check_value(f"{where} {k}", v, spec[k]) for k, v in table.items()}


def check_tables(where, tables, spec, required=()):
    """An array of tables (``[[where]]``): each entry checked by `check_table`."""
    if not isinstance(tables, list):
        raise SceneError(f"[[{where}]] must be an array of tables, got {show(tables)}")
    return [check_table(f"[[{where}]] #{i}", t, spec, required) for i, t in enumerate(tables)]


# ------------------------------------------------------------------ values of the Scene dataclasses
def finite(name, value):
    """`value` (number or array) as floats; SceneError naming `name` unless all numbers are finite."""
    try:
        arr = np.asarray(value)
    except ValueError:
        arr = np.asarray(None)
    if arr.dtype.kind not in "iuf":   # no strings, booleans or objects
        raise SceneError(f"{name} must be a number, got {show(value)}")
    if not np.all(np.isfinite(arr)):
        raise SceneError(f"{name} must be finite, got {show(value)}")
    return _in_range(name, arr).astype(float)


def _in_range(name, value):
    """`value` (number or array) unless a number's magnitude exceeds `MAX_MAGNITUDE` or a
    nonzero one is below `MIN_POSITIVE` (products of inputs would overflow or underflow)."""
    a = np.abs(np.asarray(value, float))
    big, tiny = a > MAX_MAGNITUDE, (a > 0) & (a < MIN_POSITIVE)
    if np.any(big) or np.any(tiny):
        bad = float(np.asarray(value, float)[big | tiny].ravel()[0])
        raise SceneError(f"{name} = {bad:.3g} is out of range: every input number must have a magnitude "
                         f"between {MIN_POSITIVE:g} and {MAX_MAGNITUDE:g} (or be 0), else products of the "
                         "inputs overflow or underflow double precision")
    return value


def regular_file(path, what, max_bytes=MAX_FILE_BYTES):
    """SceneError unless `path` is a regular file of at most `max_bytes` (a FIFO, a device or a
    socket given as an input file would block or never end; a missing path is left to the
    caller's open, which reports it)."""
    import stat

    try:
        st = os.stat(path)
    except OSError:
        return
    if stat.S_ISDIR(st.st_mode):
        return                                   # the caller's open reports a directory
    if not stat.S_ISREG(st.st_mode):
        kind = ("a FIFO (named pipe)" if stat.S_ISFIFO(st.st_mode) else "a character device" if stat.S_ISCHR(st.st_mode)
                else "a block device" if stat.S_ISBLK(st.st_mode) else "a socket" if stat.S_ISSOCK(st.st_mode)
                else "not a regular file")
        raise SceneError(f"{what} file {show(str(path), 200)} is {kind}, not a regular file")
    if st.st_size > max_bytes:
        raise SceneError(f"{what} file {show(str(path), 200)} is {st.st_size / 2 ** 20:.0f} MB, larger than the "
                         f"{max_bytes / 2 ** 20:.0f} MB an input file may be")


def positive(name, value):
    """SceneError unless `value` is a finite number > 0."""
    if np.ndim(finite(name, value)) or not value > 0:
        raise SceneError(f"{name} must be positive, got {show(value)}")


def positive_int(name, value):
    """`value` as an int; SceneError unless it is a whole number >= 1 (not a bool or string)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not np.isfinite(value) or int(value) != value or value < 1:
        raise SceneError(f"{name} must be a positive integer, got {show(value)}")
    return int(value)


def boolean(name, value):
    """`value` as a bool; SceneError unless it is a bool or numpy bool (not "no")."""
    if not isinstance(value, (bool, np.bool_)):
        raise SceneError(f"{name} must be True or False, got {show(value)}")
    return bool(value)


def pair(name, value):
    """`value` as a tuple of 2 finite floats."""
    arr = finite(name, value)
    if arr.shape != (2,):
        raise SceneError(f"{name} needs 2 components, got {show(value)}")
    return tuple(arr.tolist())


# ------------------------------------------------------------------ size before meshing
def grid_counts(domain):
    """(vertices, elements) of the fdm mesh of a Box or ThreeLayer (`fdm.mesh.build`), without
    building it: the tensor grid of the particle region plus, for the three-layer domain, nC
    rings of trapezoids around its perimeter."""
    if hasattr(domain, "nxA"):
        nx, ny = domain.nxA + 2 * domain.nxB, domain.nyA + 2 * domain.nyB
        ring = domain.nxC * 2 * (nx + ny)
    else:
        nx, ny, ring = domain.nx, domain.ny, 0
    return (nx + 1) * (ny + 1) + ring, nx * ny + ring


def estimate_size(domain):
    """Unknowns and memory of the fdm grid of `domain` (before any particle rows).

    Q2 velocity: 2 (V + E + F) nodes = 2 (2 V + 2 F - 1) (Euler, E = V + F - 1 on a simply
    connected quad mesh; a box gives 2 (2 nx + 1)(2 ny + 1)); Q1 pressure: V.

    Returns
    -------
    (n_unknowns, GiB) : int, float (GiB from `BYTES_PER_UNKNOWN`)
    """
    v, f = grid_counts(domain)
    n = 2 * (2 * v + 2 * f - 1) + v
    return n, n * BYTES_PER_UNKNOWN / 2**30


def max_unknowns():
    """The size limit: env FDM_MAX_UNKNOWNS if set, else `MAX_UNKNOWNS`."""
    env = os.environ.get("FDM_MAX_UNKNOWNS")
    if env is None:
        return MAX_UNKNOWNS
    try:
        return int(env)
    except ValueError:
        raise SceneError(f"environment FDM_MAX_UNKNOWNS must be an integer, got {show(env)}") from None


def check_size(domain):
    """Refuse a domain whose grid is estimated above `max_unknowns` (SceneError with the estimate)."""
    n, gib = estimate_size(domain)
    limit = max_unknowns()
    if n > limit:
        raise SceneError(f"the fdm grid of {domain} would have about {n:.3g} unknowns ({gib:.3g} GiB to solve), "
                         f"above the limit {limit:.3g}; set FDM_MAX_UNKNOWNS (or fdm.validate.MAX_UNKNOWNS) to allow it")


# ------------------------------------------------------------------ time step of a run
def max_time_step(domain, eps):
    """Largest dt at which a particle cannot cross the whole relocation band in one step.

    A free particle moves with about the imposed flow, at most |eps| b per unit time at the
    outflow side b of the A+B square, so one step moves it |eps| dt b. It must not exceed the
    width w of B along the outflow axis (three-layer domain); for a box, where particles are
    relocated at the box sides, w = b (the whole half-box). Returns (dt_max, w, b); inf if eps = 0.
    """
    ax = 0 if eps >= 0 else 1
    b = domain.particle_half[ax]
    w = (domain.lxB, domain.lyB)[ax] if hasattr(domain, "lxB") else b
    return (w / (abs(eps) * b) if eps else math.inf), w, b


def check_time_step(dt, scene, where="[run] dt"):
    """SceneError if `dt` exceeds `max_time_step` of the scene's domain and eps."""
    dt_max, w, b = max_time_step(scene.domain, scene.eps)
    if dt > dt_max:
        raise SceneError(f"{where} = {show(dt)} is too large: a particle near the outflow side moves "
                         f"|eps| dt b = {abs(scene.eps) * dt * b:.3g} in one step, more than the relocation band "
                         f"width {w:g} (eps = {scene.eps:g}, b = {b:g}); dt must be at most {dt_max:.4g}")
