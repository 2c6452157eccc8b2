"""One list of options (`fdm.options`): the readers accept every key it lists with its listed
default, refuse what it does not list, check names against its tuples, and the generated
reference page lists every key."""
from __future__ import annotations

import os
import sys

import pytest

from fdm import options as O
from fdm.errors import SceneError
from fdm.io import scene_from_dict
from fdm.production.run import case_from_dict
from fdm.production.sweep import sweep_from_dict

BASE = {"domain": {"kind": "box", "n": 20}, "particles": [{"centre": [0.0, 0.0], "radius": 0.1}]}


def _with(table, key, value):
    d = {k: (list(v) if isinstance(v, list) else dict(v)) for k, v in BASE.items()}
    if table == "particles":
        d["particles"] = [{**BASE["particles"][0], key: value}]
    elif table == "random":
        d["random"] = {"n_particles": 2, "radius": 0.05, key: value}
    elif table == "lubrication":
        d["lubrication"] = {"enabled": True, "model": "cutoff" if key == "cutoff" else "table", key: value}
        d["particles"] = [{"centre": [-0.2, 0.0], "radius": 0.1}, {"centre": [0.2, 0.0], "radius": 0.1}]
    else:
        d.setdefault(table, {})[key] = value
    return d


def _listed(table):
    return [(table, k, o.default) for k, o in O.SCENE[table].items() if o.default is not None]


@pytest.mark.parametrize("table,key,default", [t for tb in O.SCENE if tb != "domain" for t in _listed(tb)])
def test_every_listed_scene_key_is_read_with_its_listed_default(table, key, default):
    value = list(default) if isinstance(default, tuple) else default
    scene_from_dict(_with(table, key, value))


@pytest.mark.parametrize("kind", list(O.DOMAINS))
def test_every_domain_kind_and_its_listed_defaults(kind):
    keys = {k: (list(o.default) if isinstance(o.default, tuple) else o.default)
            for k, o in O.DOMAINS[kind].items() if o.default is not None}
    d = {"domain": {"kind": kind, **keys}}
    assert type(scene_from_dict(d).domain).__name__ == {"box": "Box", "periodic": "Periodic",
                                                         "three_layer": "ThreeLayer"}[kind]


def test_unlisted_keys_and_names_are_refused_naming_the_list():
    with pytest.raises(SceneError, match="nosuch"):
        scene_from_dict(_with("compute", "nosuch", True))
    with pytest.raises(SceneError, match="cutoff.*series.*table.*grid|table.*cutoff.*series.*grid"):
        scene_from_dict(_with("lubrication", "model", "nosuch"))
    # every listed model is read from a scene file (the list the solver checks, fdm.lubrication.MODELS)
    from fdm.lubrication import MODELS
    assert MODELS == O.LUBRICATION_MODELS
    for m in O.LUBRICATION_MODELS:
        assert scene_from_dict(_with("lubrication", "model", m)).lubrication.model == m


def test_run_and_sweep_keys_come_from_the_list(tmp_path):
    run = {k: o.default for k, o in O.RUN.items() if o.default is not None}
    case = case_from_dict({**BASE, "run": {**run, "output": str(tmp_path / "run")}})
    assert case.run["n_steps"] == O.RUN["n_steps"].default
    with pytest.raises(SceneError, match="nosuch"):
        case_from_dict({**BASE, "run": {"nosuch": 1}})
    base = {"domain": {"kind": "three_layer", "nxA": 20, "nyA": 20, "nxB": 5, "nyB": 5, "nxC": 2, "nyC": 2},
            "random": {"n_particles": 2, "radius": 0.08}}
    sw = sweep_from_dict({"sweep": {"name": "s", "output": str(tmp_path / "s"), "chunk": O.SWEEP["chunk"].default},
                          "case": base, "points": [{k: v for k, v in (("n_particles", 3), ("seed", 1))}]})
    assert len(sw.runs) == 1
    with pytest.raises(SceneError, match="nosuch"):
        sweep_from_dict({"sweep": {"nosuch": 1}, "case": base, "points": [{"n_particles": 3}]})


def test_the_reference_page_lists_every_key():
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "docs"))
    from generate import file_format_page

    page = file_format_page()
    for tables in (O.SCENE, O.DOMAINS, {"run": O.RUN, "sweep": O.SWEEP, "points": O.SWEEP_POINT}):
        for opts in tables.values():
            for key in opts:
                assert f"| `{key}` |" in page, key
