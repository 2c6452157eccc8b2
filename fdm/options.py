"""The one list of every option of the scene, case and sweep files, and of the names they accept.

The readers (`fdm.io.scene_from_dict`, `fdm.production.run.case_from_dict`,
`fdm.production.sweep`) type-check each table against these specs, the near-contact model and the
domain kind are checked against these tuples, and the reference page of the documentation
(`docs/conf.py`) is generated from them, so a key added here is read, checked and documented
at once.

An option is ``Option(kind, default, help)``; `kind` is a kind of `fdm.validate.check_value`
("int>0", "float>=0", "bool", "str", "vec2", "floats") or a tuple of accepted names.
"""
from __future__ import annotations

from typing import NamedTuple

from .description import DEFAULT as _DEFAULT_DESCRIPTION


class Option(NamedTuple):
    kind: object
    default: object
    help: str


#: near-contact models (`fdm.lubrication.Lubrication`): 'table' is the default
LUBRICATION_MODELS = ("table", "cutoff", "series", "grid")
#: what a solve computes (`Scene.compute`)
COMPUTE = ("bulk", "split")
#: the corners where the pressure is pinned (`Scene.pressure_corner`)
CORNERS = ("bottom-left", "bottom-right", "top-left", "top-right")

_BOX = {
    "lx": Option("float>0", 1.0, "width of the box"),
    "ly": Option("float>0", 1.0, "height of the box"),
    "nx": Option("int>0", 100, "elements along x"),
    "ny": Option("int>0", 100, "elements along y"),
    "L": Option("float>0", None, "sets lx and ly at once"),
    "n": Option("int>0", None, "sets nx and ny at once"),
}
_THREE_LAYER = {f"{q}{r}": Option("int>0" if q.startswith("n") else "float>0", None,
                                  f"{'elements' if q.startswith('n') else 'length'} of region {r} along "
                                  f"{q[-1]} (Table 1; default: `fdm.ThreeLayer`'s, the paper's)")
                for r in "ABC" for q in ("lx", "ly", "nx", "ny")}

#: [domain] keys by kind
DOMAINS = {
    "box": _BOX,
    "three_layer": _THREE_LAYER,
    "periodic": {**_BOX, "mean_velocity": Option("vec2", (1.0, 0.0), "imposed mean velocity of the cell")},
}

#: the tables of a scene file, key -> Option; [domain] is by kind (`DOMAINS`)
SCENE = {
    "domain": {"kind": Option(tuple(DOMAINS), "box", "box, three_layer (Table 1) or periodic")},
    "fluid": {"eta": Option("float>0", 1.0, "viscosity eta")},
    "flow": {"eps": Option("float", 0.5, "elongation rate of Eq. (5)"),
             "pressure_corner": Option(CORNERS, "bottom-left", "corner where p = 0")},
    "particles": {
        "centre": Option("vec2", None, "centre X_i (required)"),
        "radius": Option("float>0", None, "radius R_i (required)"),
        "nc": Option("int>0", None, "collocation points N_c (Eq. 18); default: the description's rule"),
        "theta": Option("float", 0.0, "angle of the first point from the top of the disk, rad"),
        "free": Option("bool", False, "force- and torque-free (Eqs. 13-14); false: prescribed motion"),
        "velocity": Option("vec2", (0.0, 0.0), "prescribed velocity of a fixed disk"),
        "omega": Option("float", 0.0, "prescribed angular velocity of a fixed disk"),
    },
    "random": {
        "n_particles": Option("int>=0", None, "number of disks placed at random without overlap (required)"),
        "radius": Option("float>0", None, "their radius (required)"),
        "seed": Option("int>=0", 0, "seed of the placement"),
        "free": Option("bool", True, "force- and torque-free"),
        "nc": Option("int>0", None, "N_c of every disk; default: the description's rule"),
    },
    "compute": {
        "split": Option("bool", False, "also the fluid/particle split (Eqs. 23, 26)"),
        "backend": Option("str", None, "linear solver (`fdm backends`); default: the best available"),
        "allow_overlap": Option("bool", False, "accept overlapping disks (their covered points are dropped)"),
    },
    "lubrication": {
        "enabled": Option("bool", None, "switch the near-contact model on (an absent table: off)"),
        "model": Option(LUBRICATION_MODELS, "table", "near-contact model (`fdm.lubrication.Lubrication`)"),
        "cutoff": Option("float>0", None, "models cutoff and series: cut-off gap in h"),
        "grid_resistance": Option("float>0", 5.0, "the grid's squeeze-resistance ceiling beta"),
        "min_gap": Option("float>0", 0.01, "smallest gap used, in reduced radii a*"),
        "tangential": Option("bool", False, "also the shear and rotation modes"),
        "drive": Option("bool", True, "model table: add the drive of the elongation the grid misses"),
        "retract": Option("float>0", None, "models table and grid: retraction band in h (default: the table's)"),
    },
    "description": {
        "name": Option("str", _DEFAULT_DESCRIPTION, "a named description (`fdm.description.DESCRIPTIONS`; the "
                       "paper's ring: \"ring\")"),
        "depths": Option("floats", (), "inner rings at these depths below the surface, in h"),
        "fractions": Option("floats", (), "inner rings at these fractions of R"),
        "density": Option("float>0", 1.0, "points per element on the inner rings"),
        "ring_density": Option("float>0", 1.0, "points per element on the ring: N_c = 2 ceil(d pi R / h)"),
        "inset": Option("float>=0", 0.0, "the ring at R - inset h"),
        "min_r_over_h": Option("float>=0", 0.0, "smallest R/h that gets interior points"),
        "retract": Option("float>0", None, "near-contact retraction band max(retract h, retract_radius R), in h "
                          "(default: fdm.description.RETRACT)"),
        "retract_radius": Option("float>=0", None, "the band's part in R (default: fdm.description.RETRACT_R)"),
        "crowded_retract": Option("float>0", None, "the band of a crowded pair (a disk with a second close "
                                  "neighbour), in h; with crowded_retract_radius"),
        "crowded_retract_radius": Option("float>=0", None, "the crowded band's part in R"),
    },
}

#: [run] of a case file (`fdm run`)
RUN = {
    "name": Option("str", None, "run name (default: the case file's name)"),
    "dt": Option("float>0", 0.05, "time step (capped so that no disk crosses the relocation band)"),
    "n_steps": Option("int>0", 100, "steps to run"),
    "checkpoint_every": Option("int>0", 10, "steps between checkpoints"),
    "snapshot_every": Option("int>=0", 0, "steps between VTK snapshots (0: none)"),
    "seed": Option("int>=0", 0, "seed of the random relocation"),
    "output": Option("str", None, "run folder (default: out/<name>)"),
    "snapshots": Option("str", "", "VTK snapshot folder ('' : none)"),
    "report": Option("str", "", "run report written at the end ('' : none)"),
    "max_draws": Option("int>0", 1000, "tries to place a relocated disk"),
    "plots": Option("bool", True, "write the run's plots"),
    "backend": Option("str", None, "linear solver (`fdm backends`)"),
    "repulsion_range": Option("float>=0", 0.0, "range of the short repulsion, in R (0: none)"),
    "repulsion_stiffness": Option("float>=0", 1.0, "its stiffness"),
}

#: [sweep] of a sweep file (`fdm sweep`)
SWEEP = {
    "name": Option("str", "sweep", "sweep name"),
    "base": Option("str", None, "case file the points start from (or an inline [case] table)"),
    "output": Option("str", None, "folder of the run folders and results.csv (default: runs/<name>)"),
    "report": Option("str", "", "the sweep's report ('' : none)"),
    "n_steps": Option("int>0", None, "steps of every run (default: the base case's)"),
    "workers": Option("int>0", None, "LocalCluster workers, one MKL thread each (default: --workers, else one per 2 cores)"),
    "min_steps": Option("int>0", None, "early stop: the fewest steps a run makes (with stop_se)"),
    "stop_se": Option("float>0", None, "early stop: once SE(eta_r) <= stop_se eta_r (with min_steps)"),
    "chunk": Option("int>0", 100, "steps between early-stop checks"),
    "note": Option("str", "", "free text printed in the report"),
}

#: keys a [[points]] entry or a [grid] axis of a sweep may set
SWEEP_POINT = {
    "n_particles": Option("int>0", None, "number of disks"),
    "radius": Option("float>0", None, "their radius"),
    "seed": Option("int>=0", None, "placement seed"),
    "run_seed": Option("int>=0", None, "relocation seed"),
    "dt": Option("float>0", None, "time step"),
    "nc": Option("int>0", None, "N_c"),
    "case": Option("str", None, "another case file for this point"),
}


def spec(table):
    """``{key: kind}`` of a table of `SCENE`, `RUN`, `SWEEP` or `SWEEP_POINT` (what `fdm.validate` checks)."""
    return {k: o.kind for k, o in table.items()}
