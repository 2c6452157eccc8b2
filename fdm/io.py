"""Scene files (TOML) and result files (JSON).

A scene file reads like a figure caption::

    [domain]            # kind = "box" (lx, ly, nx, ny), "three_layer" (Table 1 names) or
                        # "periodic" (lx, ly, nx, ny, mean_velocity = [1.0, 0.0]; fdm.periodic)
    kind = "box"
    lx = 1.0
    nx = 100
    [fluid]
    eta = 1.0
    [flow]
    eps = 0.5
    pressure_corner = "bottom-left"
    [[particles]]       # repeat; or a [random] table: n_particles, radius, seed, free, nc
    centre = [0.0, 0.0]
    radius = 0.05
    nc = 28
    theta = 0.0
    free = false
    [compute]
    split = true
    backend = "pardiso"  # optional
    allow_overlap = false
    [lubrication]       # optional near-contact correction (fdm.lubrication); absent = off
    enabled = true
    model = "table"     # default; or "cutoff", "series", "grid" (fdm.options.LUBRICATION_MODELS)
    cutoff = 2.0        # models cutoff/series only, in element sizes h (default: fdm.lubrication.cutoff_gap)
    grid_resistance = 5.0   # beta of the default cut-off rule
    min_gap = 0.01      # cap, in reduced radii a*
    tangential = false  # shear/rotation modes (off by default, see fdm.lubrication)
    drive = true        # model "table": add the drive the grid misses (needs the flow of Eq. 5)
    retract = 3.0       # models "table"/"grid": ring retraction band, in h (default: the table's)
    [description]       # optional: which points hold each disk (fdm.description); absent = default
    name = "ring"       # a named description (fdm.description.DESCRIPTIONS); the keys below
    depths = [1.0]      #   override its layout: inner-ring depths in h, inner rings at fractions
    fractions = [0.5]   #   of R, points per element on the inner rings and on the ring, ring
    density = 1.0       #   inset in h, the smallest R/h that gets interior points
    ring_density = 1.0
    inset = 0.0
    min_r_over_h = 0.0
    retract = 2.5       #   its near-contact retraction band max(retract h, retract_radius R)
    retract_radius = 0.5
    crowded_retract = 1.5       # and the band of a crowded pair (a disk with a second close
    crowded_retract_radius = 0.25   #   neighbour), both or neither

Every key is listed, with its kind, default and meaning, in `fdm.options.SCENE`, and
type-checked against it (`fdm.validate`): booleans must be TOML booleans, integers integers,
numbers finite; unknown keys are refused, and so is a file without a [domain], [[particles]] or
[random] table (a [domain] alone is a particle-free box). Errors are one-line SceneErrors naming
the table and key.
"""
from __future__ import annotations

import json
import tomllib

from .errors import SceneError
from .scene import Box, Particle, Periodic, Scene, ThreeLayer
from .scenes import random_centres
from .options import DOMAINS, SCENE, spec
from .validate import cap, check_table, check_tables, check_value, regular_file, show

_DOMAIN = {kind: spec(keys) for kind, keys in DOMAINS.items()}
_PARTICLE = spec(SCENE["particles"])
_RANDOM = spec(SCENE["random"])
_LUBRICATION = spec(SCENE["lubrication"])
_DESCRIPTION = spec(SCENE["description"])
_TOP = tuple(SCENE)


def scene_from_dict(d):
    """Build a validated `Scene` from the dict of a scene file (every key type-checked,
    `fdm.validate`); a scene without [domain], [[particles]] or [random] is refused."""
    from .backends import names

    bad = set(d) - set(_TOP)
    if bad:
        raise SceneError(f"unknown key(s) {show(sorted(bad))} in [top level]; allowed: {sorted(_TOP)}")
    dom = d.get("domain", {})
    kind = check_value("[domain] kind", dom.get("kind", "box"), tuple(DOMAINS)) if isinstance(dom, dict) else ""
    dom = check_table("domain", dom, {"kind": "str", **_DOMAIN.get(kind, {})})
    dom.pop("kind", None)
    if "n" in dom:
        n = dom.pop("n")
        dom.setdefault("nx", n)
        dom.setdefault("ny", n)
    if "L" in dom:
        L = dom.pop("L")
        dom.setdefault("lx", L)
        dom.setdefault("ly", L)
    domain = {"box": Box, "periodic": Periodic}.get(kind, ThreeLayer)(**dom)
    fluid = check_table("fluid", d.get("fluid", {}), spec(SCENE["fluid"]))
    flow = check_table("flow", d.get("flow", {}), spec(SCENE["flow"]))
    comp = check_table("compute", d.get("compute", {}), {**spec(SCENE["compute"]), "backend": tuple(names())})
    parts = [Particle(**p) for p in check_tables("particles", d.get("particles", []), _PARTICLE, ("centre", "radius"))]
    if "random" in d:
        r = check_table("random", d["random"], _RANDOM, ("n_particles", "radius"))
        for c in random_centres(r["n_particles"], r["radius"], domain.particle_half, seed=r.get("seed", 0)):
            parts.append(Particle(centre=tuple(c), radius=r["radius"], nc=r.get("nc"), free=r.get("free", True)))
    lub = check_table("lubrication", d.get("lubrication", {}), _LUBRICATION)
    if not any(k in d for k in ("domain", "particles", "random")):
        raise SceneError("the scene is empty: it has no [domain], [[particles]] or [random] table "
                         "(a particle-free box needs at least a [domain] table)")
    description = _description(check_table("description", d.get("description", {}), _DESCRIPTION))
    lubrication = None
    if lub.pop("enabled", bool(lub)):
        from .lubrication import Lubrication

        lubrication = Lubrication(**lub)
    return Scene(domain=domain, particles=tuple(parts), eta=fluid.get("eta", 1.0), eps=flow.get("eps", 0.5),
                 pressure_corner=flow.get("pressure_corner", "bottom-left"),
                 compute=("bulk", "split") if comp.get("split", False) else ("bulk",),
                 allow_overlap=comp.get("allow_overlap", False), backend=comp.get("backend"),
                 lubrication=lubrication, description=description)


def _description(table):
    """The `fdm.description.Description` of a [description] table: the named one (the default
    without a name), with the layout keys given overriding it; None for an absent table."""
    if not table:
        return None
    from dataclasses import replace

    from .description import DESCRIPTIONS, DEFAULT, description_of

    name = table.pop("name", None)
    base = description_of(name if name is None or not table else DESCRIPTIONS.get(name, DESCRIPTIONS[DEFAULT]))
    if not table:
        return base
    return replace(base, name=name or "custom", **table)


def load_toml(path, what="scene"):
    """Read a TOML file; a missing, unreadable, non-UTF-8, empty or malformed file raises a
    one-line SceneError naming `what` and the path."""
    name = show(str(path), 200)
    regular_file(path, what)
    try:
        with open(path, "rb") as f:
            d = tomllib.load(f)
    except FileNotFoundError:
        raise SceneError(f"{what} file {name} not found") from None
    except IsADirectoryError:
        raise SceneError(f"{what} file {name} is a directory, not a TOML file") from None
    except PermissionError:
        raise SceneError(f"{what} file {name} is not readable (permission denied)") from None
    except UnicodeDecodeError as exc:
        raise SceneError(f"{what} file {name} is not a text (UTF-8) file: byte {exc.start} is invalid") from None
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{what} file {name} is not valid TOML: {cap(str(exc), 200)}") from None
    except OSError as exc:
        raise SceneError(f"{what} file {name} cannot be read: {exc.strerror or exc}") from None
    if not d:
        raise SceneError(f"{what} file {name} is empty (no tables or keys)")
    return d


def read_scene(path):
    """Read and validate a TOML scene file."""
    return scene_from_dict(load_toml(path, "scene"))


def write_result(result, path):
    """Write `result.summary()` as JSON (re-readable with `read_result`), whole or not at all
    (`fdm.outputs.write_whole`: a full disk is a one-line SceneError and the old file is kept)."""
    from .outputs import write_whole

    text = json.dumps(result.summary(), indent=2)
    write_whole(path, text)


def read_result(path):
    with open(path) as f:
        return json.load(f)
