"""The dask sweep machinery: a tiny grid of smoke runs on a LocalCluster, a restart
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
    # the report ends with the peak RSS of writing it, once (rewritten, not appended to)
    md = (tmp_path / "tiny.md").read_text()
    assert md.count("Peak RSS while writing") == 1
    peak = float(md.rsplit("Peak RSS while writing", 1)[1].split(":")[1].split("MB")[0])
    assert 50 < peak < 4000          # python + numpy + matplotlib, far below a run's solve peak


def test_bad_sweep_files(tmp_path):
    with pytest.raises(SceneError, match=r"unknown key\(s\) \['colour'\] in \[\[points\]\] #0"):
        sweep_from_dict({"sweep": {"base": BASE}, "points": [{"colour": 1}]})
    with pytest.raises(SceneError, match="no runs"):
        sweep_from_dict({"sweep": {"base": BASE}})
    with pytest.raises(SceneError, match="not found"):
        read_sweep(str(tmp_path / "nope.toml"))
    with pytest.raises(SceneError, match="duplicate run points"):
        sweep_from_dict({"sweep": {"base": BASE}, "points": [{"n_particles": 3}, {"n_particles": 3}]})
    with pytest.raises(SceneError, match="note"):
        sweep_from_dict({"sweep": {"base": BASE, "note": 3}, "points": [{"n_particles": 3}]})
    assert sweep_from_dict({"sweep": {"base": BASE, "note": "why"}, "points": [{"n_particles": 3}]}).note == "why"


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


def _one_point(tmp_path, **sweep):
    with open(BASE, "rb") as f:
        base = tomllib.load(f)
    d = {"sweep": {"name": "stop", "output": str(tmp_path / "runs"), "n_steps": 8, **sweep}, "case": base,
         "points": [{"n_particles": 4, "radius": 0.08}]}
    return sweep_from_dict(d)


def test_early_stop_rule_stops_at_min_steps_only_when_the_se_is_small(tmp_path):
    """Fig. 23 campaign rule: stop at >= min_steps once SE(eta_r) <= stop_se eta_r, checked every
    chunk steps; a stopped run counts as finished and is not run again."""
    import json

    from fdm.production.sweep import finished, run_point, stopped

    loose = _one_point(tmp_path / "a", min_steps=4, stop_se=0.5, chunk=2)      # any SE passes
    (_, case), = loose.runs
    r = run_point(case, loose.n_steps, loose.stop)
    assert r["steps"] == 4 and r["stopped"] and finished(case, loose.n_steps)
    rec = stopped(case)
    assert rec["step"] == 4 and rec["eta_r_se"] <= 0.5 * rec["eta_r"]
    with open(os.path.join(case["run"]["output"], "stopped.json")) as f:
        assert json.load(f)["rule"]["min_steps"] == 4
    assert run_point(case, loose.n_steps, loose.stop)["ran_steps"] == 0

    strict = _one_point(tmp_path / "b", min_steps=4, stop_se=1e-12, chunk=2)   # never small enough
    (_, case), = strict.runs
    r = run_point(case, strict.n_steps, strict.stop)
    assert r["steps"] == 8 and not r["stopped"] and stopped(case) is None
    with pytest.raises(SceneError, match="needs both"):
        _one_point(tmp_path / "c", min_steps=4)


def test_case_point_reuses_a_run_folder_as_it_is(tmp_path):
    """A `case = "file.toml"` point takes that case (its name and output folder), no overrides."""
    with open(BASE, "rb") as f:
        base = tomllib.load(f)
    case_file = tmp_path / "mine.toml"
    text = open(BASE).read().replace('output = "out/suspension_smoke"', f'output = "{tmp_path / "mine_out"}"')
    case_file.write_text(text)
    sw = sweep_from_dict({"sweep": {"name": "c", "output": str(tmp_path / "runs"), "n_steps": 2}, "case": base,
                          "points": [{"case": str(case_file)}, {"n_particles": 4, "radius": 0.08}]})
    (n0, c0), (n1, c1) = sw.runs
    assert n0 == "suspension_smoke" and c0["run"]["output"] == str(tmp_path / "mine_out")
    assert c1["run"]["output"] == os.path.join(str(tmp_path / "runs"), n1)
    with pytest.raises(SceneError, match="takes no overrides"):
        sweep_from_dict({"sweep": {"n_steps": 2}, "case": base, "points": [{"case": str(case_file), "dt": 0.01}]})


PHI = np.array([0.08, 0.13, 0.19, 0.26, 0.33])


def _row(n, ph, steps):
    from reporting import sweep_report as SR

    return {"run": f"n{n}_phi{ph}", "n_particles": n, "radius": 0.03, "nc": 20, "steps": steps, "stopped": False,
            "discarded": 10, "phi": ph, "phi_se": 0.001, "eta_r": float(SR.kd(ph, 0.62)), "eta_r_se": 0.005,
            "eps_eff": 0.5 - 0.05 * ph, "eps_eff_se": 0.001, "sdiff": 3.0, "d_h": 0.1, "d_v": 0.09,
            "overlaps_per_step": 1.0, "s_per_step": 2.0}


def _results():
    return [_row(150, x, 2000) for x in PHI[:4]] + [_row(225, 0.3, 2000), _row(225, 0.2, 500), _row(20, 0.03, 2000)]


def test_fig23_fits_recover_known_curves():
    """Krieger-Dougherty and exponential fits on synthetic points of known parameters, and the
    chi^2 inflation of the SE for points off the curve."""
    from reporting import sweep_report as SR

    phi, se = PHI, np.full(PHI.size, 0.005)
    p, dp, chi2, dp_stat = SR.fit(phi, SR.kd(phi, 0.62), se, SR.kd)
    assert abs(p - 0.62) < 1e-4 and dp < 0.05 and chi2 < 1e-6 and dp == dp_stat   # exact points: no inflation
    b, db, _, _ = SR.fit(phi, SR.expo(phi, 7.0), se, SR.expo)
    assert abs(b - 7.0) < 1e-3
    (pm, _), (k, sk), c2 = SR.fit_kd_free(phi, (1 - phi / 0.62) ** (-2.4 * 0.62), se)
    assert abs(pm - 0.62) < 1e-4 and abs(k - 2.4) < 1e-3 and c2 < 1e-6 and sk > 0
    # points off the curve by +-2 SE alternately: chi^2/dof near 4 n/(n - 1), the SE inflated by its root
    off = SR.expo(phi, 7.0) + 2 * se * np.array([1, -1, 1, -1, 1])
    q = SR.fit(phi, off, se, SR.expo)
    resid = (off - SR.expo(phi, q.value)) / se
    assert abs(q.chi2_dof - resid @ resid / 4) < 1e-9 and 3.0 < q.chi2_dof < 5.5
    assert abs(q.se - q.se_stat * np.sqrt(q.chi2_dof)) < 1e-12


def test_fig23_report_marks_partial_points_and_gives_the_225_verdict(tmp_path):
    """PARTIAL marking, the sweep file's note, the 225-vs-150 verdict and the eps_eff line of the report."""
    from types import SimpleNamespace

    from reporting import sweep_report as SR

    sw = SimpleNamespace(report=str(tmp_path / "vc.md"), n_steps=2000, target_steps=2000, name="t", stop=None,
                         note="N_c by the\n   paper's rule.", runs=[("x", {"flow": {"eps": 0.5}})])
    SR.write_report(sw, _results())
    text = (tmp_path / "vc.md").read_text()
    assert "**PARTIAL**: n225_phi0.2 (500/2000 steps)" in text
    assert "Design (from the sweep file): N_c by the paper's rule." in text
    import re

    # on the 150-disk curve: consistent with the fit, and with the chord between phi 0.26 and (none above: outside)
    assert re.search(r"\| n225_phi0.3 \| .* = [+-]0\.0 \(consistent\) \| outside the 150-disk range \|", text)
    # eps_eff = 0.5 - 0.05 phi exactly: the line is recovered, 0.5 - 0.05 * 0.277 = 0.48615 at the paper's phi
    assert "eps_eff = (0.5000 +- " in text and "(-0.0500 +- " in text and "chi^2/dof 0.00 (at 0.277: 0.486" in text
    # held at the imposed rate of the sweep's runs ([flow] eps = 0.5)
    assert "held at the imposed eps = 0.5 at phi = 0 (no disk in A): eps_eff = 0.5 + (-0.0500 +- " in text
    assert (tmp_path / "vc.png").exists()


def test_eps_eff_trend_recovers_lines_and_bends():
    from types import SimpleNamespace

    from reporting import sweep_report as SR

    done = [r for r in _results() if r["steps"] >= 2000]
    lin = SR.eps_eff_trend(done)
    (a, sa), (b, sb) = lin.coef
    assert abs(b + 0.05) < 1e-9 and abs(a - 0.5) < 1e-10 and abs(lin.at[0] - 0.48615) < 1e-10 and sb > 0
    # held at 0.5 at phi = 0, with a phi^2 term: b = -0.05, c = 0 recovered
    q = SR.eps_eff_trend(done, degree=2, fixed=0.5)
    assert len(q.coef) == 2 and abs(q.coef[0][0] + 0.05) < 1e-9 and abs(q.coef[1][0]) < 1e-8
    assert abs(q.at[0] - 0.48615) < 1e-10 and q.chi2_dof < 1e-12
    # a bent curve: 0.5 - 0.02 phi - 0.1 phi^2 with SEs 0.001; the line misses it, the quadratic does not
    bent = [{"phi": x, "eps_eff": 0.5 - 0.02 * x - 0.1 * x * x, "eps_eff_se": 1e-3} for x in (0.03, 0.1, 0.2, 0.3, 0.4)]
    assert SR.eps_eff_trend(bent).chi2_dof > 1.0 and SR.eps_eff_trend(bent, degree=2, fixed=0.5).chi2_dof < 1e-12
    assert SR.eps_eff_trend(bent[:2], degree=2) is None             # too few points for a chi^2
    assert SR.imposed_eps(SimpleNamespace(runs=[("a", {"flow": {"eps": 0.5}}), ("b", {"flow": {"eps": 0.5}})])) == 0.5
    assert SR.imposed_eps(SimpleNamespace(runs=[("a", {"flow": {"eps": 0.5}}), ("b", {"flow": {"eps": 1.0}})])) is None
    assert SR.imposed_eps(SimpleNamespace()) is None


def test_versus_fit_and_the_model_free_chord():
    from reporting import sweep_report as SR

    # a point off the curve by 3 of its SEs (the fit's and the phi SE add to it): 'different'
    r = _row(225, 0.25, 2000)
    r["eta_r"] += 0.015
    d, se = SR.versus_fit(r, (0.62, 0.0))
    assert abs(d - 0.015) < 1e-12 and se > 0.005 and abs(d / se) < 3.0
    d0, se0 = SR.versus_fit({**r, "phi_se": 0.0}, (0.62, 0.0))
    assert abs(se0 - 0.005) < 1e-12            # no phi SE, exact fit: the run's SE alone
    # the model-free comparison, by hand: ln eta_r on the chord between two points
    a = {"phi": 0.1, "eta_r": 1.2, "eta_r_se": 0.01, "phi_se": 0.0}
    b_ = {"phi": 0.2, "eta_r": 1.5, "eta_r_se": 0.02, "phi_se": 0.0}
    q = {"phi": 0.125, "eta_r": 1.3, "eta_r_se": 0.005, "phi_se": 0.0}
    e, d, s_, width = SR.versus_local(q, [b_, a])
    assert abs(e - 1.2 ** 0.75 * 1.5 ** 0.25) < 1e-12 and abs(d - (1.3 - e)) < 1e-12 and abs(width - 0.1) < 1e-12
    assert abs(s_ - np.hypot(0.005, e * np.hypot(0.75 * 0.01 / 1.2, 0.25 * 0.02 / 1.5))) < 1e-12
    assert SR.versus_local({**q, "phi": 0.25}, [a, b_]) is None


def _bands(tmp_path):
    import json

    a = {"configurations": 4, "of": 4, "particle_relative_error": 0.03, "particle_relative_error_std": 0.01,
         "eta_r_relative_error": -0.004, "eta_r_relative_error_std": 0.012,
         "eta_r_by_phi": [{"phi": 0.1, "phi_min": 0.08, "phi_max": 0.12, "n": 2, "mean": 0.01, "std": 0.002,
                           "dev_mean": 0.02, "dev_std": 0.004},
                          {"phi": 0.3, "phi_min": 0.28, "phi_max": 0.32, "n": 2, "mean": -0.02, "std": 0.01,
                           "dev_mean": -0.01, "dev_std": 0.006}],
         "settings": {"fdm_h_off": {"dev_A_mean": -0.003, "dev_A_std": 0.009}}}
    path = tmp_path / "pa.json"
    path.write_text(json.dumps(a))
    return a, path


def test_systematic_error_follows_phi_between_the_bands_and_is_held_beyond(tmp_path):
    """`systematic_at` interpolates the per-band error of the production-accuracy JSON linearly
    in phi and holds it beyond the bands; the report's cell marks extrapolated runs; without bands
    (or for the particle-part fallback) the all-configuration value is used."""
    import json

    from reporting import sweep_report as SR

    a, path = _bands(tmp_path)
    sysm = SR.systematic(str(path))
    assert sysm[2] == "eta_r" and sysm[0] == -0.004
    m, sd = SR.systematic_at(sysm, 0.2)            # half-way: (0.01 - 0.02) / 2, (0.002 + 0.01) / 2
    assert abs(m + 0.005) < 1e-15 and abs(sd - 0.006) < 1e-15
    assert SR.systematic_at(sysm, 0.02)[0] == 0.01 and SR.systematic_at(sysm, 0.45)[0] == -0.02
    dm, ds = SR.systematic_at(sysm, 0.25, "dev")     # 3/4 of the way: 0.02 - 0.75 * 0.03, 0.004 + 0.75 * 0.002
    assert abs(dm + 0.0025) < 1e-15 and abs(ds - 0.0055) < 1e-15
    assert SR.systematic_at(sysm, None, "dev") == (-0.003, 0.009)
    # what the report's gray bars and its 'systematic' column draw: |error at phi| times eta_r
    assert SR.systematic_cell({"phi": 0.2, "eta_r": 1.5}, sysm) == "-0.0075 +- 0.0090"
    row = {"phi": 0.45, "eta_r": 2.0}
    assert SR.systematic_cell(row, sysm) == "-0.0400 +- 0.0200 (extrapolated)"
    assert "extrapolated" not in SR.systematic_cell({"phi": 0.29, "eta_r": 2.0}, sysm)
    del a["eta_r_by_phi"]
    a["eta_r_relative_error"] = None                               # partial region references
    path.write_text(json.dumps(a))
    part = SR.systematic(str(path))
    assert part[2] == "particle" and SR.systematic_at(part, 0.3) == (0.03, 0.01)
    # a particle-part error multiplies eta_r - 1: 3% of 1.0 at phi 0.3
    assert SR.systematic_cell({"phi": 0.3, "eta_r": 2.0}, part).startswith("+0.0300 +- 0.0100")


def test_a_run_measured_at_its_own_radius_takes_its_own_error(tmp_path):
    """cases.radius_accuracy's JSON: one snapshot (its error, the band spread at its phi) or
    several (their mean and their own spread); the corrected eta_r and SE follow."""
    import json

    from reporting import sweep_report as SR

    _, path = _bands(tmp_path)
    sysm = SR.systematic(str(path))
    # a run whose own configuration was measured (cases.radius_accuracy): its error, the band spread
    mpath = tmp_path / "ra.json"
    mpath.write_text(json.dumps({"h": 0.01, "configs": [{"name": "r02", "radius": 0.02, "eta_r_A": -0.015,
                                                          "dev_A": -0.012}]}))
    meas = SR.measured_by_run(str(mpath))
    own = {"run": "r02", "phi": 0.2, "eta_r": 1.5, "eta_r_se": 0.004}
    assert SR.run_systematic(own, sysm, meas) == (-0.015, 0.006, "measured at R = 0.02, 1 snapshot")
    assert SR.run_systematic(own, sysm, meas, "dev")[0] == -0.012
    assert SR.systematic_cell(own, sysm, measured=meas) == "-0.0225 +- 0.0090 (measured at R = 0.02, 1 snapshot)"
    assert SR.run_systematic({**own, "run": "other"}, sysm, meas)[:2] == SR.systematic_at(sysm, 0.2)
    c = SR.corrected(own, sysm, meas)                              # 1.5 / 0.985, SE with 0.006 of it
    assert abs(c["eta_r"] - 1.5 / 0.985) < 1e-14 and abs(c["eta_r_se"] - np.hypot(0.004, 0.006 * 1.5 / 0.985)) < 1e-14
    assert SR.measured_by_run(str(tmp_path / "none.json")) == {}
    # several snapshots of the run (the 'runs' entry): their mean, and their own spread
    mpath.write_text(json.dumps({"h": 0.01, "configs": [], "runs": [
        {"name": "r02", "radius": 0.02, "snapshots": 3, "eta_r_A": -0.02, "eta_r_A_std": 0.004,
         "dev_A": -0.018, "dev_A_std": 0.003},
        {"name": "r04", "radius": 0.04, "snapshots": 1, "eta_r_A": -0.03, "eta_r_A_std": None,
         "dev_A": -0.02, "dev_A_std": None}]}))
    meas = SR.measured_by_run(str(mpath))
    assert SR.run_systematic(own, sysm, meas) == (-0.02, 0.004, "measured at R = 0.02, 3 snapshots")
    assert SR.run_systematic(own, sysm, meas, "dev")[:2] == (-0.018, 0.003)
    one_ = SR.run_systematic({**own, "run": "r04"}, sysm, meas)    # one snapshot: the band spread at phi 0.2
    assert one_ == (-0.03, 0.006, "measured at R = 0.04, 1 snapshot")


def test_chunks_of_a_point_share_one_solver_and_match_an_uninterrupted_run(tmp_path, monkeypatch):
    """The early-stop chunks of a sweep point reuse one Dynamics (Solver, fixed blocks,
    fluid ordering) instead of assembling per chunk, and the series equals that of one
    uninterrupted `fdm run` of the same case (to round-off), with the rss_mb column logged."""
    import fdm.solver
    from fdm.production.sweep import run_point

    built = []
    init = fdm.solver.Solver.__init__
    monkeypatch.setattr(fdm.solver.Solver, "__init__", lambda self, *a, **k: (built.append(1), init(self, *a, **k))[1])
    strict = _one_point(tmp_path / "chunks", min_steps=4, stop_se=1e-12, chunk=2)   # chunks 4, 6, 8
    (_, case), = strict.runs
    run_point(case, strict.n_steps, strict.stop)
    assert len(built) == 1
    one = copy.deepcopy(case)
    one["run"]["output"] = str(tmp_path / "one")
    run_case(case_from_dict(one), steps=8, progress=False)
    a = read_series(os.path.join(case["run"]["output"], "series.csv"))
    b = read_series(os.path.join(one["run"]["output"], "series.csv"))
    for k in DETERMINISTIC:
        np.testing.assert_allclose(a[k], b[k], rtol=1e-9, atol=1e-12, err_msg=k)
    assert a["rss_mb"].shape == (8,) and np.all(a["rss_mb"] > 50)     # a peak RSS in MB, per step


def test_a_table_model_sweep_is_not_corrected_with_the_paper_methods_systematic(tmp_path):
    """The fixed-grid systematic of reports/radius_accuracy.json was measured with the paper's
    method; the table campaign must not borrow it."""
    from reporting.sweep_report import near_contact_model, systematic_sources

    table, paper = read_sweep("cases/viscosity_curve_table.toml"), read_sweep("cases/viscosity_curve.toml")
    assert near_contact_model(table) == "table" and near_contact_model(paper) is None
    assert systematic_sources(None) == (os.path.join("reports", "production_accuracy.json"),
                                        os.path.join("reports", "radius_accuracy.json"))
    assert systematic_sources("table")[1] == os.path.join("reports", "radius_accuracy_table.json")


def test_compare_report_footnote_and_closest_approach(tmp_path, monkeypatch):
    """reports/viscosity_curve_compare: the closest approach after the transient from a run's
    series, and the footnote-1 verdict counts the points beyond 2 combined SEs."""
    from reporting import viscosity_curve_compare as V
    from reporting.pages import viscosity_curve_compare as page

    d = tmp_path / "out" / "r"
    d.mkdir(parents=True)
    (d / "series.csv").write_text("step,min_gap\n0,-0.5\n5,0.02\n10,-0.004\n15,0.01\n")
    monkeypatch.setattr(V, "ROOT", str(tmp_path))
    assert V.closest_approach("out", "r", 5) == -0.004 and np.isnan(V.closest_approach("out", "none", 0))
    P, T = (lab for lab, _ in V.SWEEPS)
    rows = [{P: {"done": True}, T: {"done": True}, "diff": 0.1, "diff_se": 2.5, "diff_c": 0.05, "diff_c_se": 1.0},
            {P: {"done": True}, T: {"done": False}, "diff": 0.3, "diff_se": 6.0}]
    text = page._footnote(rows, (P, T))
    assert "over 1 point(s) finished by both" in text and "2.5 combined SEs raw, 1.0 corrected" in text
    assert "1 raw point(s) beyond 2 SE" in text
    assert "not testable yet" in page._footnote(rows[1:], (P, T))


def test_status_reads_the_run_folders(tmp_path, capsys):
    """`fdm sweep FILE --status`: steps, state (resumable / running / stopped / not started), the
    recent pace and the compute left, from the run folders alone."""
    import json
    import socket

    from fdm.production.run_folder import _start_ticks
    from fdm.production.sweep_status import lines, status

    sw = _sweep(tmp_path, 3)
    (n0, c0), (n1, c1) = sw.runs
    run_case(case_from_dict(copy.deepcopy(c0)), steps=2, progress=False)
    rows = {r["run"]: r for r in status(sw)}
    assert (rows[n0]["done"], rows[n0]["left"], rows[n0]["state"], rows[n0]["estimated"]) == (2, 1, "resumable", False)
    pace = float(np.median(read_series(tmp_path / "runs" / n0 / "series.csv")["t_step"]))
    assert rows[n0]["pace"] == pace
    # not started: the pace of the started run (the only one), marked estimated
    assert (rows[n1]["done"], rows[n1]["state"], rows[n1]["estimated"], rows[n1]["pace"]) == (0, "not started", True, pace)
    # a live lock of this process: running; a stop record: finished
    lock = {"pid": os.getpid(), "host": socket.gethostname(), "pid_start": _start_ticks(os.getpid()), "started": "now"}
    (tmp_path / "runs" / n0 / "run.lock").write_text(json.dumps(lock))
    (tmp_path / "runs" / n1).mkdir()
    (tmp_path / "runs" / n1 / "stopped.json").write_text(json.dumps({"step": 2}))
    rows = {r["run"]: r for r in status(sw)}
    assert rows[n0]["state"].startswith(f"running (pid {os.getpid()}")
    assert rows[n1]["state"] == "finished (stopped at 2 by the SE rule)" and rows[n1]["left"] == 0
    out = lines(sw, workers=2)
    assert out[0].startswith("sweep tiny: 1/2 runs finished") and out[-1].startswith("left: at most")
    hours = float(out[-1].split("at most ")[1].split(" worker-hours")[0])
    assert hours == round(pace / 3600, 1)


def test_memory_plot_draws_runs_with_an_rss_column(tmp_path):
    """The sweep report's memory figure: drawn from each run folder's rss_mb, skipped without it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from types import SimpleNamespace

    from reporting.pages.viscosity_sweep import plot_memory
    from reporting.sweep_data import memory_series

    (tmp_path / "a").mkdir()
    steps = np.arange(200)
    rows = "\n".join(f"{s},{1000 + 0.1 * s}" for s in steps)
    (tmp_path / "a" / "series.csv").write_text("step,rss_mb\n" + rows + "\n")
    png = tmp_path / "m.png"
    runs = [{"run": "a", "rss_ref_mb": 1006.0}]
    assert plot_memory(plt, str(png), memory_series(str(tmp_path), runs), runs) and png.stat().st_size > 1000
    runs = [{"run": "a", "rss_ref_mb": float("nan")}]
    assert not plot_memory(plt, str(tmp_path / "n.png"), memory_series(str(tmp_path), runs), runs)
    assert not (tmp_path / "n.png").exists()
