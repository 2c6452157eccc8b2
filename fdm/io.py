"""Scene files (TOML) and result files (JSON).

A scene file reads like a figure caption::

    [domain]            # kind = "box" (lx, ly, nx, ny) or "three_layer" (Table 1 names)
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
    model = "cutoff"    # or "series" (fdm.lubrication.Lubrication)
    cutoff = 2.0        # optional, in element sizes h (default: fdm.lubrication.cutoff_gap)
    grid_resistance = 5.0   # beta of the default cut-off rule
    min_gap = 0.01      # cap, in reduced radii a*
    tangential = false  # shear/rotation modes (off by default, see fdm.lubrication)
"""
from __future__ import annotations

import json
import tomllib

from .errors import SceneError
from .scene import Box, Particle, Scene, ThreeLayer
from .scenes import random_centres

_DOMAIN_KEYS = {"box": ("lx", "ly", "nx", "ny"),
                "three_layer": ("lxA", "lyA", "nxA", "nyA", "lxB", "lyB", "nxB", "nyB", "lxC", "lyC", "nxC", "nyC")}
_PARTICLE_KEYS = ("centre", "radius", "nc", "theta", "free", "velocity", "omega")


def _check_keys(where, given, allowed):
    bad = set(given) - set(allowed)
    if bad:
        raise SceneError(f"unknown key(s) {sorted(bad)} in [{where}]; allowed: {sorted(allowed)}")


def scene_from_dict(d):
    """Build a validated `Scene` from the dict of a scene file."""
    _check_keys("top level", d, ("domain", "fluid", "flow", "particles", "random", "compute", "lubrication"))
    dom = dict(d.get("domain", {}))
    kind = dom.pop("kind", "box")
    if kind not in _DOMAIN_KEYS:
        raise SceneError(f"[domain] kind must be one of {sorted(_DOMAIN_KEYS)}, got {kind!r}")
    if kind == "box" and "n" in dom:
        n = dom.pop("n")
        dom.setdefault("nx", n)
        dom.setdefault("ny", n)
    if kind == "box" and "L" in dom:
        L = dom.pop("L")
        dom.setdefault("lx", L)
        dom.setdefault("ly", L)
    _check_keys("domain", dom, _DOMAIN_KEYS[kind])
    domain = (Box if kind == "box" else ThreeLayer)(**dom)
    fluid, flow, comp = d.get("fluid", {}), d.get("flow", {}), d.get("compute", {})
    _check_keys("fluid", fluid, ("eta",))
    _check_keys("flow", flow, ("eps", "pressure_corner"))
    _check_keys("compute", comp, ("split", "backend", "allow_overlap"))
    parts = []
    for i, p in enumerate(d.get("particles", [])):
        _check_keys(f"particles #{i}", p, _PARTICLE_KEYS)
        if "centre" not in p or "radius" not in p:
            raise SceneError(f"particle #{i} needs 'centre' and 'radius', got {p}")
        parts.append(Particle(**p))
    if "random" in d:
        r = d["random"]
        _check_keys("random", r, ("n_particles", "radius", "seed", "free", "nc"))
        for c in random_centres(int(r["n_particles"]), float(r["radius"]), domain.particle_half, seed=int(r.get("seed", 0))):
            parts.append(Particle(centre=tuple(c), radius=float(r["radius"]), nc=r.get("nc"), free=bool(r.get("free", True))))
    lub = dict(d.get("lubrication", {}))
    _check_keys("lubrication", lub, ("enabled", "model", "cutoff", "grid_resistance", "min_gap", "tangential"))
    lubrication = None
    if lub.pop("enabled", bool(lub)):
        from .lubrication import Lubrication

        lubrication = Lubrication(**lub)
    return Scene(domain=domain, particles=tuple(parts), eta=fluid.get("eta", 1.0), eps=flow.get("eps", 0.5),
                 pressure_corner=flow.get("pressure_corner", "bottom-left"),
                 compute=("bulk", "split") if comp.get("split", False) else ("bulk",),
                 allow_overlap=bool(comp.get("allow_overlap", False)), backend=comp.get("backend"),
                 lubrication=lubrication)


def load_toml(path, what="scene"):
    """Read a TOML file; a missing or malformed file raises SceneError naming `what`."""
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise SceneError(f"{what} file {str(path)!r} not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{what} file {str(path)!r} is not valid TOML: {exc}") from None


def read_scene(path):
    """Read and validate a TOML scene file."""
    d = load_toml(path, "scene")
    try:
        return scene_from_dict(d)
    except TypeError as exc:  # wrong value types reaching the dataclasses
        raise SceneError(f"scene file {path!r}: {exc}") from None


def write_result(result, path):
    """Write `result.summary()` as JSON (re-readable with `read_result`)."""
    with open(path, "w") as f:
        json.dump(result.summary(), f, indent=2)


def read_result(path):
    with open(path) as f:
        return json.load(f)
