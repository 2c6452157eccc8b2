"""The settings guide (reports/settings.md): its cells are the stored numbers of their sources,
each with the command of the report that owns it; render writes the page and the figure; the
recommendation picks the cheapest setting within a target and names the regimes none reaches."""
import json
import os
import re

import pytest

from reporting import settings_data
from reporting.pages import settings_guide as S
from reporting.registry import BY_NAME, ROOT


@pytest.fixture(scope="module")
def data():
    return settings_data.analyse()


def _stored(rel):
    with open(os.path.join(ROOT, rel)) as f:
        return json.load(f)


def _one(data, **want):
    hits = [c for c in data["cells"] if all(
        abs(c[k] - v) < 1e-9 if isinstance(v, float) else c[k] == v for k, v in want.items())]
    assert len(hits) == 1, (want, hits)
    return hits[0]


def test_cells_are_the_stored_numbers_with_their_owners_command(data):
    run = next(r for r in _stored("reports/radius_accuracy.json")["runs"] if r["name"] == "n_particles225_radius0.02_nc10")
    c = _one(data, gauge="eta_r", source="reports/radius_accuracy.json", phi=run["phi"])
    assert c["err_pct"] == pytest.approx(100 * run["eta_r_A"], rel=1e-12)
    assert c["std_pct"] == pytest.approx(100 * run["eta_r_A_std"], rel=1e-12)
    assert c["nc"] == run["nc"] and c["model"] == "none" and c["description"] == "ring"
    assert c["command"] == BY_NAME["radius_accuracy"].command(solve=True)

    row = next(r for r in _stored("reports/periodic_array.json")["rows"] if r["phi"] == 0.3)
    c = _one(data, gauge="array", description="ring", resolution="grid 100", phi=0.3)
    assert c["err_pct"] == pytest.approx(100 * row["fdm"]["100"]["err"], rel=1e-12)
    assert c["command"] == BY_NAME["periodic_array"].command(solve=True)

    rnd = _stored("runs/particle_description/ring1.25.json")["random"]["100"]
    c = _one(data, gauge="random", description="ring1.25", r_over_h=rnd["r_over_h"])
    assert c["err_pct"] == pytest.approx(100 * rnd["rms"], rel=1e-12) and not c["signed"]
    assert c["source"] == "runs/particle_description/ring1.25.json"
    assert c["command"] == BY_NAME["particle_description"].command(solve=True)


def test_render_writes_the_page_and_the_figure(data, tmp_path):
    paths = S.render(data, str(tmp_path))
    assert sorted(os.path.basename(p) for p in paths) == ["settings.md", "settings.png"]
    page = (tmp_path / "settings.md").read_text()
    assert "## Recommendation per regime" in page and settings_data.COMMAND in page
    assert BY_NAME["near_contact"].command(solve=True) in page
    assert (tmp_path / "settings.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _synthetic():
    band = [[0.0, 0.2, "dilute"], [0.2, None, "dense"]]
    gauge = {"key": "g", "title": "g", "regime": "phi", "bands": band}

    def cell(desc, model, rh, phi, err, std=None):
        return {"gauge": "g", "description": desc, "model": model, "nc_rule": "default", "nc": 20,
                "resolution": f"R/h {rh:g}", "r_over_h": rh, "phi": phi, "gap_h": None, "err_pct": err,
                "std_pct": std, "n": 1, "signed": True, "source": "x.json", "command": "c"}

    cells = [cell("ring", "none", 2.0, 0.1, 1.5),          # cheapest grid, over 1%
             cell("ring1.25", "none", 2.5, 0.1, 0.3, std=0.8),  # mean within 1%, not with its spread
             cell("ring", "none", 3.0, 0.1, -0.8),         # within 1%: the pick
             cell("ring", "none", 3.0, 0.15, 0.9),
             cell("ring", "table", 3.0, 0.1, 0.7),         # same R/h, measured dearer
             cell("ring", "none", 6.0, 0.1, 0.1),          # more accurate, finer grid
             cell("ring", "none", 3.0, 0.3, -3.0),         # dense: nothing within 1%
             cell("ring", "table", 6.0, 0.35, 2.5)]
    relative = [{"description": "ring", "model": "none", "ratio": 1.0}, {"description": "ring1.25", "model": "none", "ratio": 1.0},
                {"description": "ring", "model": "table", "ratio": 1.3}]
    return {"gauges": [gauge], "cells": cells, "costs": {"relative": relative}, "thresholds": [1.0, 5.0]}


def test_the_recommendation_picks_the_cheapest_within_the_target_and_names_what_none_reaches():
    rec = S.recommend(_synthetic())
    dilute, dense = rec
    pick = dilute["picks"]["1"]
    assert (pick["r_over_h"], pick["model"]) == (3.0, "none") and pick["worst_pct"] == pytest.approx(0.9)
    # the cheaper R/h 2.5 setting reads 0.3% but +- 0.8 over its configurations: not within 1%
    assert dilute["best"]["description"] == "ring" and dilute["picks"]["5"]["r_over_h"] == 2.0
    assert dilute["best"]["r_over_h"] == 6.0
    assert dense["picks"]["1"] is None and dense["picks"]["5"]["r_over_h"] == 3.0
    assert [r["regime"] for r in S.no_setting(rec, "1")] == ["dense"]


def test_headline_states_numbers(data):
    h = S.headline(data)
    assert "eta_r" in h and len(re.findall(r"\d+\.\d+%", h)) >= 4
