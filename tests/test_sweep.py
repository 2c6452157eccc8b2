"""The dask sweep machinery (issue 6): a tiny grid of smoke runs on a LocalCluster, a restart
that skips finished runs, and an interrupted run that the sweep resumes to the same
trajectory as an uninterrupted one."""
import copy
import os
import tomllib

import numpy as np
import pytest

from fdm.errors import SceneError
from fdm.production.run import case_from_dict, read_series, run_case
from fdm.production.sweep import read_sweep, run_sweep, sweep_from_dict

BASE = "cases/suspension_smoke.toml"
DETERMINISTIC = ["step", "t", "phi", "sxx", "syy", "sxy", "eps_eff", "eta_r", "relocations", "d_h", "d_v"]


def _sweep(tmp_path, n_steps, **extra):
    with open(BASE, "rb") as f:
        base = tomllib.load(f)
    d = {"sweep": {"name": "tiny", "output": str(tmp_path / "runs"), "report": str(tmp_path / "tiny.md"),
                   "n_steps": n_steps, "workers": 2, **extra},
         "case": base, "grid": {"n_particles": [4, 6], "radius": [0.08]}}
    return sweep_from_dict(d)


def test_sweep_runs_skips_finished_and_resumes_interrupted(tmp_path):
    sw = _sweep(tmp_path, 3)
    names = [n for n, _ in sw.runs]
    assert names == ["n_particles4_radius0.08", "n_particles6_radius0.08"]
    # interrupt one run: only 1 of its 3 steps done before the sweep starts
    interrupted = copy.deepcopy(sw.runs[1][1])
    run_case(case_from_dict(copy.deepcopy(interrupted)), steps=1, progress=False)
    res = run_sweep(sw, progress=False)
    assert [r["steps"] for r in res] == [3, 3]
    assert [r["ran_steps"] for r in res] == [3, 2]
    assert all(np.isfinite(r["eta_r"]) and r["eta_r"] > 1 for r in res)
    assert os.path.exists(tmp_path / "runs" / "results.csv") and os.path.exists(tmp_path / "tiny.md")
    # the resumed run equals an uninterrupted one (to round-off: the dask worker runs MKL with
    # another thread count than this process, so PARDISO's sums are ordered differently)
    straight = copy.deepcopy(interrupted)
    straight["run"]["output"] = str(tmp_path / "straight")
    run_case(case_from_dict(straight), steps=3, progress=False)
    a = read_series(tmp_path / "runs" / names[1] / "series.csv")
    b = read_series(tmp_path / "straight" / "series.csv")
    for k in DETERMINISTIC:
        assert np.allclose(a[k], b[k], rtol=1e-9, atol=1e-12), k
    # restart: nothing left to run
    mt = os.path.getmtime(tmp_path / "runs" / names[0] / "series.csv")
    res2 = run_sweep(sw, progress=False)
    assert [r["ran_steps"] for r in res2] == [0, 0]
    assert os.path.getmtime(tmp_path / "runs" / names[0] / "series.csv") == mt
    assert [r["eta_r"] for r in res2] == [r["eta_r"] for r in res]


def test_bad_sweep_files(tmp_path):
    with pytest.raises(SceneError, match=r"unknown key\(s\) \['colour'\] in \[\[points\]\] #0"):
        sweep_from_dict({"sweep": {"base": BASE}, "points": [{"colour": 1}]})
    with pytest.raises(SceneError, match="no runs"):
        sweep_from_dict({"sweep": {"base": BASE}})
    with pytest.raises(SceneError, match="not found"):
        read_sweep(str(tmp_path / "nope.toml"))
    with pytest.raises(SceneError, match="duplicate run points"):
        sweep_from_dict({"sweep": {"base": BASE}, "points": [{"n_particles": 3}, {"n_particles": 3}]})


def test_only_keeps_the_other_started_runs_in_the_results(tmp_path):
    """`fdm sweep --only A` must not drop the other runs that have steps on disk from results.csv
    and the report (it did, and the viscosity-curve report lost two points)."""
    from fdm.production.sweep import merge_results, run_point

    sw = _sweep(tmp_path, 2)
    (n0, c0), (n1, c1) = sw.runs
    run_case(case_from_dict(copy.deepcopy(c1)), steps=2, progress=False)     # run B exists on disk
    only_a = run_point(c0, 2)                                                # `--only A`
    merged = merge_results(sw.runs, [only_a])
    assert [r["run"] for r in merged] == [n0, n1]
    assert merged[0] is only_a and merged[1]["ran_steps"] == 0 and merged[1]["steps"] == 2
    fresh = _sweep(tmp_path / "other", 2)
    assert [r["run"] for r in merge_results(fresh.runs, [run_point(fresh.runs[0][1], 1)])] == [n0]
