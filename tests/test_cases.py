"""Regression gates of the Section 5 validation cases (cases/).

They run the `--quick` variants of the cases (the same code as `fdm case NAME`, smaller sweeps)
and compare with the boundary-fitted reference computed at test time
(`bfm_reference.converged_paper_reference`, ~1.5 s, cached in-process) or with the exact
solution (`fdm.exact`); no expected value is hard-coded except the tolerances, each justified
in its test's docstring by what the paper reports and what we measured (reports/<case>.md).
"""
from __future__ import annotations

import math
import os

import numpy as np
import pytest

from cases import _common as C
from cases import exact_strain, local_fields, nc_convergence, rotation_invariance, stress_split


@pytest.fixture(scope="module")
def ref():
    return C.ref_values()


def test_particle_error_definition(ref):
    """err = (bulk_xx - ref bulk_xx) / ref particle_xx against values known without the code:
    the reference fluid part is exactly 2 eta eps = 1 (2 eta <D> = 2 eta E by the divergence
    theorem, <p>_f = 0 by the antisymmetry of p; bfm_reference.md: 1 +- 1e-7), so a bulk stress
    of 1 (no particle contribution at all) is an error of -100%, and the unbounded Einstein value
    1 + 4 pi a^2 eta eps / A (exact.stresslet) is 0-6% low (the walls raise the particle part,
    test_bfm_reference.test_paper_single; measured -3.2%). Dividing by the bulk instead of the
    particle part, or a sign error, fails both. (x - ref) / p of the reference itself is 0 by
    construction and says nothing, so it is not asserted."""
    assert abs(ref["fluid_xx"] - 1.0) < 1e-6
    assert abs(C.particle_error(1.0) + 1.0) < 1e-4      # (fluid - 1) / particle < 1e-6 / 0.016
    einstein = 4 * np.pi * C.PAPER["radius"] ** 2 * C.PAPER["eta"] * C.PAPER["eps"]
    assert -0.06 < C.particle_error(1.0 + einstein) < 0.0, C.particle_error(1.0 + einstein)
    b = ref["bulk_xx"] + 0.01 * ref["particle_xx"]
    assert abs(((b - 1) / (ref["bulk_xx"] - 1) - 1) - C.particle_error(b)) < 1e-4


def test_nc_convergence_100(ref):
    """Fig. 4, 100x100. The paper: underestimation at small N_c, N_c,opt ~ 28 (about one point
    per element, 2 pi R/h = 31.4), and a plateau ~2% above the reference at large N_c.
    Gates: err(N_c = 24) < 0 (measured -2.5%); N_c,opt within 15% of one point per element
    (the paper's 28 is 11% below 31.4; we measure 34, 8% above); error at N_c,opt below 1%
    (measured 0.4%); plateau (N_c >= 1.5 x 2 pi R/h) mean error in [1%, 3%] (paper ~2%,
    measured ~1.9%)."""
    data = nc_convergence.run(quick=True)
    s = data["summary"][100]
    rows = {r["nc"]: r for r in data["scans"][100]}
    assert rows[24]["err"] < 0
    assert abs(s["nc_opt"] - s["n_one"]) <= 0.15 * s["n_one"], s
    assert abs(s["err_opt"]) < 0.01
    assert 0.01 <= s["plateau_mean"] <= 0.03, s
    for r in rows.values():
        assert r["residual"] < 1e-10
        assert abs(r["bulk_yy"] + r["bulk_xx"]) < 0.1 * ref["particle_xx"]  # |yy| ~ xx (symmetry)


@pytest.mark.slow
def test_nc_convergence_50():
    """Fig. 4, 50x50 (even N_c 8..44, ~10 s). The paper: N_c,opt ~ 15 and a plateau ~6% at
    large N_c. Gates: N_c,opt within 15% of one point per element (15.7; measured 16) and the
    plateau (N_c >= 24) mean error in [4%, 8%] (measured 6.2%)."""
    rows = nc_convergence.scan(50, range(8, 45, 2))
    s = nc_convergence.analyse(rows, C.PAPER["radius"], 50)
    assert abs(s["nc_opt"] - s["n_one"]) <= 0.15 * s["n_one"], s
    assert 0.04 <= s["plateau_mean"] <= 0.08, s


def test_rotation_invariance(ref):
    """Figs. 5-6, N_c = 30 on 100x100. The paper: bulk stress 'nearly independent' of theta and
    matching the reference. theta = pi/15 is the theta = 0 configuration relabelled, so those two
    must agree to solver round-off (gate 1e-4 of the particle part; measured 2e-6). The spread over
    theta (measured 2.3% of the particle part on these 4 angles, 2.9% on the 11 of the report) is
    gated below 4%, and every angle within 3% of the reference (the large-N_c plateau level of
    Fig. 4; measured at most 1.8%)."""
    data = rotation_invariance.run(quick=True)
    assert data["period_diff"] < 1e-4
    assert data["spread_xx"] < 0.04
    assert all(abs(r["err"]) < 0.03 for r in data["rows"])


def test_stress_split(ref):
    """Figs. 7-8. (1) The split's finding: fdm's fluid part (Eq. 26) is below the reference by
    exactly 2 eta (1/A) int_P D (the discrete D leaking into the ring): on the symmetric
    100x100 N_c = 28 test, fluid + 2 eta int_P D / A equals the reference fluid part to 1e-6
    (measured 2e-8) while the leak itself is > 1e-4 (measured 2.7e-4, paper: 'about 1e-5').
    (2) Particle part (Eq. 23) within 3% of the reference at every theta (the Fig. 4 plateau
    level). (3) Quadrature: fdm's deterministic disk rule agrees with a converged one to 1e-12
    (it is exact per polynomial piece); 10,000-point Monte Carlo, as in the paper, has a
    statistical error that cannot be below 1e-8 (measured ~3e-5 on the pressure integral)."""
    data = stress_split.run(quick=True)
    h = [r for r in data["hrows"] if r["grid"] == 100 and r["nc"] == 28][0]
    assert abs(h["fluid_noD"] - ref["fluid_xx"]) < 1e-6
    assert h["dleak"] > 1e-4
    for r in data["rows"]:
        assert abs(r["particle_xx"] - ref["particle_xx"]) < 0.03 * ref["particle_xx"]
    q = data["quad"]
    assert q["det_p_err"] < 1e-12 and q["det_D_err"] < 1e-12
    assert q["mc_p_rms"] > 1e-8


def test_local_fields():
    """Fig. 3 (100x100, N_c = 28). The paper: fdm velocity matches the reference, is ~0 inside;
    the pressure matches far away and departs ~0.01 (one element) from the surface.
    Gates: departure distance (|dp| > 5% of |p_ref(R)|) between h/4 and 2h (measured 0.75 h);
    max |speed| difference outside below 3% of max speed (measured 1%, at the surface kink);
    speed inside below 2% of the max speed on the axis (0.25 at x = 0.5; measured 1.3%, i.e.
    0.12 eps R: the ring pins the velocity only at its points); pressure difference for x > 0.2 below
    1% of |p_ref(R)| ~ 2 (measured 2e-3)."""
    d = local_fields.run(quick=True)
    h = d["h"]
    assert h / 4 <= d["departure"][0.05] <= 2 * h
    assert d["speed_err_max"] < 0.03
    assert d["speed_inside_max"] < 0.02 * np.nanmax(d["speed_ref"])
    assert d["far"] < 0.01 * abs(d["p_surface_ref"])


def test_exact_strain():
    """Exact cylinder in strain. bfm P2 on a graded mesh must show its textbook orders (velocity
    L2 ~ 3, pressure L2 ~ 2): measured 2.89 / 1.93 on the quick meshes a/2, a/4 (2.99 / 1.95 on
    a/4..a/16 in reports/bfm_reference.md), gates 0.3 below: 2.59 and 1.63. fdm cannot (the
    velocity has a gradient jump inside cut elements, whose error over r > a is O(h) to O(h^1.5),
    Girault & Glowinski 1995): the paper reports no order; measured 1.16 fitted on 25..100
    (pairwise 1.63, 0.70), gated at the theoretical first order (measured - 0.3 = 0.86 would be
    looser). The bulk deviatoric stress is within 1% of the exact value at 100x100 (measured
    0.64%)."""
    d = exact_strain.run(quick=True)
    assert d["bfm"]["orders"]["u_l2"][1] > 2.89 - 0.3, d["bfm"]["orders"]["u_l2"]
    assert d["bfm"]["orders"]["p_l2"][1] > 1.93 - 0.3, d["bfm"]["orders"]["p_l2"]
    u = [r["u_l2"] for r in d["fdm"]["rows"]]
    assert all(a > b for a, b in zip(u, u[1:]))
    assert d["fdm"]["orders"]["u_l2"][1] > 1.0, d["fdm"]["orders"]["u_l2"]
    assert d["fdm"]["rows"][-1]["bulk_err"] < 0.01


def test_every_case_is_a_registered_report_and_unknown_ones_are_refused():
    """`fdm case NAME [--quick]` takes exactly the cases of `cases`, each of which the report
    registry can make (`fdm report NAME`, tests/test_reports_registry.py); an unknown name is a
    KeyError that lists the known ones."""
    import argparse

    import cases
    from reporting import case_command
    from reporting.registry import BY_NAME

    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers(dest="cmd")
    case_command.add_commands(sub)
    a = ap.parse_args(["case", "nc_convergence", "--quick"])
    assert (a.name, a.quick) == ("nc_convergence", True)
    for name in cases.CASES + cases.LONG:
        r = BY_NAME[name]
        assert r.render is not None and (r.analyse or r.load) and f"reports/{name}.md" in r.outputs, name
    with pytest.raises(KeyError, match="known: nc_convergence"):
        cases.load("no_such_case")


@pytest.mark.slow
def test_speed_vs_error_quick(tmp_path):
    """Speed vs error (timings are machine dependent, so only definedness is gated): the quick
    run finishes, every error is finite, and the report states a verdict at 1% and 0.1%."""
    from reporting import case_command

    data, paths = case_command.run_case("speed_vs_error", quick=True, out=str(tmp_path))
    assert all(math.isfinite(r["err"]) and r["time"] > 0 for r in data["single"]["rows"])
    text = open(paths[0]).read()
    assert "error <= 1%" in text and "error <= 0.1%" in text


def test_hard_cases_defined(ref):
    """Hard cases that must give defined results. An overlap (gap -0.25 h, allowed
    explicitly) solves to finite stresses with residual < 1e-10 (measured 3e-15) and the
    reference refuses to mesh it with a SceneError instead of returning garbage; N_c = max_nc
    (4 points per element; on 50x50 here to keep the gate fast) is solvable with residual
    < 1e-10 and overestimates the particle contribution (the paper: overestimation at large
    N_c; measured +17% on 50x50 against its +6% plateau, +12% on 100x100 in
    reports/hard_cases.md), and max_nc + 1 is refused."""
    from cases import hard_cases

    over = hard_cases.pair(-0.25, quick=True)
    assert over["finite"] and over["residual"] < 1e-10
    assert "bfm refuses: SceneError" in over["note"]
    row, refused = hard_cases.max_nc_case(grid=50)
    assert refused
    assert row["finite"] and row["residual"] < 1e-10
    assert row["err"] > 0


@pytest.mark.slow
def test_hard_cases_quick():
    """Thin gaps h and 0.25 h and corner-versus-centre placement, each against a bfm reference
    computed now (P3, h_surface = R/8; P3 and P4 agree to ~1e-5 of the particle part there):
    fdm within 3% of the particle contribution (the Fig. 4 plateau level; measured -1.3%, -0.1%,
    -0.6%, +0.4%), finite, residual < 1e-10."""
    from cases import hard_cases

    data = hard_cases.run(quick=True)
    for r in data["rows"]:
        assert r["finite"] and r["residual"] < 1e-10
        if r["err"] is not None and not r["case"].startswith("N_c = max_nc"):
            assert abs(r["err"]) < 0.03, r


@pytest.mark.slow
def test_near_contact_quick(tmp_path, monkeypatch):
    """The gap-sweep case runs end to end and its gate row holds.

    The quick sweep without its far row (gap 4 h: one more reference and three fdm solves on
    100x100, ~7 s): that a pair beyond the cut-off gets no correction and the same solution is
    tests/test_lubrication.py::test_far_apart_pairs_are_unchanged."""
    from cases import near_contact

    monkeypatch.setitem(near_contact.QUICK, "gaps", (1.0,))
    data = near_contact.run(quick=True)
    from reporting.registry import BY_NAME, render_page
    from reporting.store import Made

    pngs = render_page(BY_NAME["near_contact"], data, str(tmp_path), Made("cmd", 0.0))
    assert (tmp_path / "near_contact.md").exists() and all(os.path.exists(p) for p in pngs)
    g = near_contact.gate_row(data)
    assert g["off"]["err_n"] > 0.3 and abs(g["on"]["err_n"]) < 0.05
    # the measurement the default GRID_RESISTANCE = 5 rests on (reports/near_contact.md: 4.23 at
    # gap h on 100x100, 4.2-5.8 over 0.5-1 h): if the grid's resolved squeeze resistance drifts
    # far from it, the default cut-off is no longer justified
    assert data["calibration"] and 3.0 < data["calibration"][0]["beta"] < 7.0, data["calibration"]
    over = [r for r in data["rows"] if r["gap_h"] < 0]
    assert over and all(r["on"]["finite"] and r["on"]["residual"] < 1e-8 for r in over)


def test_production_configuration_gate():
    """fdm against the reference (P2 R/10) on one production configuration (the
    20-disk dilute run's last checkpoint, Table 1 mesh, R = 0.03 on h = 0.01, N_c 19), computed
    here. Measured: particle part of the deviatoric bulk stress +2.83% (the single disk at this
    R/h and N_c is +2.0%, reports/nc_convergence.md), rigid velocities 0.04% median / 0.10% max;
    the correction changes nothing at these gaps (all > 2 h). eta_r in region A (Eqs. 28-29): +0.11%."""
    from cases.production_accuracy import run
    from reporting.pages.production_accuracy import errors

    d = run(quick=True)["configs"][0]
    e = errors(d, ref="ref_P2")
    off, lub = e["fdm_h_off"], e["fdm_h_lub"]
    assert 0.015 < off["particle_dev"] < 0.04, off["particle_dev"]
    assert abs(off["bulk_dev"]) < 2e-3
    assert np.median(off["du"]) < 2e-3 and max(off["du"]) < 5e-3
    assert abs(lub["particle_dev"] - off["particle_dev"]) < 1e-6
    # Eq. 28-29 in region A against the reference's exact region integrals (A's sides are mesh
    # edges there): eta_r +0.114%, eps_eff -0.009% when the gate was set
    assert 0.0008 < off["eta_r_A"] < 0.0015, off["eta_r_A"]
    assert abs(off["eps_eff_A"]) < 3e-4, off["eps_eff_A"]


def test_separate_pushes_overlaps_apart_inside_the_region():
    """Overlapping production pairs are pushed apart along their line of centres to the minimum
    gap, staying inside A+B; separated disks are not touched."""
    from cases.production_accuracy import MIN_GAP, R, separate
    from fdm.geometry import pair_gaps

    c = np.array([[0.0, 0.0], [0.05, 0.0], [0.0, 0.055], [0.4, 0.4], [0.0, 0.72 + 1e-8]])
    s, moved = separate(c)
    g = pair_gaps(s, np.full(len(s), R))
    assert g.min() >= MIN_GAP - 1e-12 and moved == 3
    assert np.array_equal(s[3], c[3]) and abs(s[4, 1]) <= 0.75 - R
    # the pushed pair 0-1 moved apart along x only, symmetrically
    assert abs(s[0, 1] - c[0, 1]) < 0.02 and s[1, 0] - s[0, 0] >= 2 * R + MIN_GAP - 1e-12


def test_eta_r_error_is_banded_by_the_area_fraction_in_A():
    """`by_phi` puts each configuration in its band of phi in A (Eq. 27; disks well inside
    A = [-0.5, 0.5]^2, so phi = n pi R^2) and averages the eta_r-in-A errors per band."""
    from cases.production_accuracy import R, phi_A
    from reporting.pages.production_accuracy import PHI_BANDS, by_phi

    def cfg(n):     # n disks on a grid inside A, 0.1 apart
        k = np.arange(n)
        c = np.stack([-0.45 + 0.1 * (k % 10), -0.45 + 0.1 * (k // 10)], axis=1)
        return {"centres": c.tolist(), "phi_A": phi_A(c, R)}

    cfgs = [cfg(20), cfg(30), cfg(70), cfg(72), cfg(100)]
    phis = [n * np.pi * R * R for n in (20, 30, 70, 72, 100)]      # 0.057, 0.085, 0.198, 0.204, 0.283
    assert [sum(lo <= p < hi for lo, hi in PHI_BANDS[i:i + 1]) for i, p in zip((0, 0, 1, 1, 2), phis)] == [1] * 5
    E = [{"fdm_h_off": {"eta_r_A": v, "dev_A": 2 * v}} for v in (0.001, 0.003, 0.002, -0.002, -0.02)]
    b = by_phi(cfgs, E)
    assert [x["n"] for x in b] == [2, 2, 1]
    assert np.allclose([x["mean"] for x in b], [0.002, 0.0, -0.02], atol=1e-15)
    # sample std (ddof 1, `fdm.production.statistics.spread`): |a - b| / sqrt(2) for a pair, 0 for one
    assert np.allclose([x["std"] for x in b], [0.002 / np.sqrt(2), 0.004 / np.sqrt(2), 0.0], atol=1e-15)
    assert np.allclose([x["dev_mean"] for x in b], [0.004, 0.0, -0.04], atol=1e-15)
    assert np.allclose([x["phi"] for x in b], [np.mean(phis[:2]), np.mean(phis[2:4]), phis[4]], rtol=1e-12)


def test_production_accuracy_report_from_the_stored_configurations(tmp_path):
    """The report half on the committed results (no solve): every configuration, the phi bands
    in the JSON that the viscosity-curve report reads, and one eta_r-in-A error recomputed here
    from the raw stored numbers."""
    import json

    from cases.production_accuracy import stored
    from reporting.registry import BY_NAME, render_page
    from reporting.store import Made

    data = stored()
    assert len(data["configs"]) == data["total"] == 12
    render_page(BY_NAME["production_accuracy"], data, str(tmp_path), Made("cmd", 0.0))
    text = (tmp_path / "production_accuracy.md").read_text()
    assert "All 12 configurations done." in text and "12 of 12 configurations have the reference's region" in text
    d = next(c for c in data["configs"] if c["name"] == "s225_step300")
    e = d["fdm_h_off"]["region"]["eta_r"] / d["ref_P3"]["region"]["eta_r"] - 1.0
    row = next(line for line in text.splitlines() if line.startswith("| s225_step300 | 0."))
    assert f"{100 * e:+.2f}%" in row.split("|")[7]
    err = {k: [abs(c[k]["particle_dev"] / c["ref_P3"]["particle_dev"] - 1) for c in data["configs"]]
           for k in ("fdm_h_off", "fdm_h_table")}
    closer = sum(t < o for t, o in zip(err["fdm_h_table"], err["fdm_h_off"]))
    row = next(line for line in text.splitlines() if line.startswith("| h_table | ") and "of 12" in line)
    assert row.split("|")[7].strip() == f"{closer} of 12"
    js = json.loads((tmp_path / "production_accuracy.json").read_text())
    assert js["eta_r_A_configurations"] == 12 and len(js["eta_r_by_phi"]) == 3
    assert [b["n"] for b in js["eta_r_by_phi"]] == [3, 4, 5]
    assert (tmp_path / "production_accuracy.png").exists()


def test_radius_accuracy_report_from_the_stored_configurations(tmp_path):
    """The fixed-grid error at the other Fig. 23 radii (cases.radius_accuracy), from the committed
    results (no solve): one eta_r-in-A error and its run's snapshot mean and spread recomputed here
    from the raw stored numbers, the rows of the JSON the viscosity-curve report reads."""
    import json

    from cases.radius_accuracy import RUNS, SNAPSHOTS, load
    from reporting.registry import BY_NAME, render_page

    data = load()
    cfgs = data["configs"]
    assert 1 <= len(cfgs) <= len(RUNS) * SNAPSHOTS
    render_page(BY_NAME["radius_accuracy"], data, str(tmp_path), None)
    text = (tmp_path / "radius_accuracy.md").read_text()
    d = cfgs[0]
    e = d["fdm_h_off"]["region"]["eta_r"] / d["ref_P3"]["region"]["eta_r"] - 1.0
    row = next(line for line in text.splitlines() if line.startswith(f"| {d['name']} | {d['step']} |"))
    assert f"{100 * e:+.2f}%" in row.split("|")[7]
    same = [c["fdm_h_off"]["region"]["eta_r"] / c["ref_P3"]["region"]["eta_r"] - 1.0
            for c in cfgs if c["name"] == d["name"]]
    run_row = next(line for line in text.splitlines() if line.startswith(f"| {d['name']} | {d['n']} |"))
    cell = f"{100 * sum(same) / len(same):+.2f}%"
    if len(same) > 1:
        m = sum(same) / len(same)
        cell += f" +- {100 * (sum((x - m) ** 2 for x in same) / (len(same) - 1)) ** 0.5:.2f}%"
    assert run_row.split("|")[8].strip() == cell
    with open(os.path.join("reports", "production_accuracy.json")) as f:
        b = json.load(f)["eta_r_by_phi"][-1]                  # the R = 0.03 bands beside
    assert f"phi {b['phi_min']:.2f}-{b['phi_max']:.2f}: {100 * b['mean']:+.2f}%" in text
    js = json.loads((tmp_path / "radius_accuracy.json").read_text())
    assert [c["name"] for c in js["configs"]] == [c["name"] for c in cfgs]
    assert abs(js["configs"][0]["eta_r_A"] - e) < 1e-15
