"""cases.radius_accuracy's bookkeeping: which logged steps are measured and how a run's
snapshots combine into the correction the sweep report applies (the solves themselves are the
reference and fdm, tested elsewhere)."""
import json

import numpy as np
import pytest


def test_snapshot_steps_pick_thirds_of_the_run(tmp_path, monkeypatch):
    from cases import radius_accuracy as RA
    from fdm.production.checkpoint import PositionLog

    class S:  # the fields PositionLog.add reads
        def __init__(self, step):
            self.step, self.centres, self.theta = step, np.zeros((2, 2)), np.zeros(2)

    log_ = PositionLog(str(tmp_path), 2)
    for k in range(10, 1710, 10):
        log_.add(S(k))
    assert RA.snapshot_steps(str(tmp_path), 1700) == [570, 1130]   # 566.7 and 1133.3, to the logged 10
    assert RA.snapshot_steps(str(tmp_path), 1000) == [330, 670]
    monkeypatch.setattr(RA, "SNAPSHOTS", 1)
    assert RA.snapshot_steps(str(tmp_path), 1000) == []


def _cfg(step, ref, fdm_, phi):
    reg = lambda e: {"eta_r": e, "dev": 2 * e, "eps_eff": 0.5}                     # noqa: E731
    return {"name": "r", "n": 150, "radius": 0.04, "nc": 26, "step": step, "phi_A": phi, "moved": 0,
            "ref_P3": {"region": reg(ref), "particle_dev": 1.0, "seconds": 200.0},
            "fdm_h_off": {"region": reg(fdm_), "particle_dev": 1.0, "seconds": 10.0}}


def test_by_run_mean_and_spread():
    from reporting.pages import radius_accuracy as RA

    # errors -2%, -4%, -6% (fdm / ref - 1): mean -4%, std (ddof 1) 2%
    cfgs = [_cfg(670, 2.0, 1.96, 0.36), _cfg(1330, 2.5, 2.4, 0.37), _cfg(2000, 3.0, 2.82, 0.38)]
    (r,) = RA.by_run(cfgs)
    assert r["snapshots"] == 3 and r["steps"] == [670, 1330, 2000]
    assert r["eta_r_A"] == pytest.approx(-0.04, abs=1e-14) and r["eta_r_A_std"] == pytest.approx(0.02, abs=1e-14)
    assert r["dev_A"] == pytest.approx(-0.04, abs=1e-14) and r["phi"] == pytest.approx(0.37)
    (one,) = RA.by_run(cfgs[:1])
    assert one["snapshots"] == 1 and one["eta_r_A_std"] is None


def test_report_feeds_the_sweep_report(tmp_path):
    """The JSON written by radius_accuracy is read back by sweep_report.measured_by_run."""
    from cases.radius_accuracy import QUOTED, SNAPSHOTS
    from reporting import sweep_report as SR
    from reporting.pages import radius_accuracy as RA

    cfgs = [_cfg(670, 2.0, 1.96, 0.36), _cfg(2000, 3.0, 2.82, 0.38)]
    RA.write(cfgs, str(tmp_path), QUOTED)
    meas = SR.measured_by_run(str(tmp_path / "radius_accuracy.json"))
    assert set(meas) == {"r"} and meas["r"]["snapshots"] == 2
    assert meas["r"]["eta_r_A"] == pytest.approx(-0.04) and meas["r"]["eta_r_A_std"] == pytest.approx(np.sqrt(8e-4))
    assert "PARTIAL" in (tmp_path / "radius_accuracy.md").read_text()
    assert json.loads((tmp_path / "radius_accuracy.json").read_text())["snapshots_per_run"] == SNAPSHOTS


# ------------------------------------------------------------ the table-model version
def _tcfg(name, step, ref, fdm_, phi, fine=None, rigid_err=0.0):
    reg = lambda e: {"eta_r": e, "dev": 2 * e, "eps_eff": 0.5}                     # noqa: E731
    rig = [[1.0, 0.0, 0.1], [0.0, 1.0, -0.1], [0.5, 0.5, 0.0]]
    d = {"name": name, "n": 3, "radius": 0.035, "step": step, "phi_A": phi, "moved": 1,
         "min_gap_run_over_h": -0.05, "min_gap_over_h": 0.1, "gap_over_h": [0.1, 0.1, 3.0], "near_05h": [1, 1, 0],
         "ref_P3": {"region": reg(ref), "particle_dev": 1.0, "bulk_dev": 2.0, "rigid": rig, "seconds": 200.0, "ndof": 10},
         "fdm_h_table": {"region": reg(fdm_), "particle_dev": 1.0, "bulk_dev": 2.0, "seconds": 10.0,
                         "rigid": [[1.0 + rigid_err, 0.0, 0.1], [0.0, 1.0, -0.1], [0.5, 0.5, 0.0]]}}
    if fine is not None:
        d["fdm_h2_table"] = {"region": reg(fine), "particle_dev": 1.0, "bulk_dev": 2.0, "seconds": 50.0, "rigid": rig}
    return d


def test_table_snapshot_steps_follow_the_runs_phi(tmp_path, monkeypatch):
    """6 fixed steps at phi >= 0.3, 3 below, only those already logged."""
    from cases import radius_accuracy_table as T
    from fdm.production.checkpoint import PositionLog

    class S:
        def __init__(self, step):
            self.step, self.centres, self.theta = step, np.zeros((2, 2)), np.zeros(2)

    log_ = PositionLog(str(tmp_path), 2)
    for k in range(10, 810, 10):
        log_.add(S(k))
    monkeypatch.setattr(T, "run_phi", lambda folder: 0.41)
    assert T.steps_of(str(tmp_path)) == [250, 400, 550, 700]
    monkeypatch.setattr(T, "run_phi", lambda folder: 0.2)
    assert T.steps_of(str(tmp_path)) == [400, 700]


def test_table_report_order_richardson_and_the_sweep_bands(tmp_path):
    """Errors -4% at h, -1% at h/2: observed order 2, Richardson 2 f(h/2) - f(h) = ref (1 + 0.02);
    the JSON gives the sweep report one band per run and the mean over runs."""
    from cases.radius_accuracy_table import QUOTED
    from reporting.pages import radius_accuracy_table as TR
    from reporting import sweep_report as SR

    a = [_tcfg("a", 250, 3.0, 2.88, 0.41, fine=2.97, rigid_err=0.01), _tcfg("a", 400, 3.0, 2.94, 0.42, fine=2.97)]
    b = [_tcfg("b", 400, 2.0, 2.0, 0.20), _tcfg("b", 700, 2.0, 1.98, 0.22)]
    (f1, f2) = TR.fine_rows(a)
    assert f1["order"] == pytest.approx(2.0) and f1["err_richardson"] == pytest.approx(0.02)
    assert f2["order"] == pytest.approx(1.0)
    TR.write(a + b, str(tmp_path), QUOTED)
    sysm = SR.systematic_from_runs(str(tmp_path / "radius_accuracy_table.json"))
    m, sd, of, info = sysm
    assert of == "eta_r" and [round(x["mean"], 12) for x in info["eta_r_by_phi"]] == [-0.005, -0.03]
    assert m == pytest.approx(-0.0175) and sd == pytest.approx(np.std([-0.005, -0.03], ddof=1))
    assert SR.systematic_at(sysm, 0.3125)[0] == pytest.approx(-0.0175)      # halfway: phi 0.21 and 0.415
    pp = json.loads((tmp_path / "radius_accuracy_table.json").read_text())["per_particle"]
    near = pp["by_neighbours"][1]                                            # one neighbour closer than 0.5 h
    assert near["n"] == 4 and near["du_max"] == pytest.approx(0.01)          # the 0.01 error of disk 0, step 250


def test_a_one_snapshot_run_borrows_the_largest_measured_spread(tmp_path):
    """A run with one snapshot has no spread of its own: its band takes the largest spread of the
    runs that have one (marked borrowed), so the sweep's interpolated SE stays finite."""
    from cases.radius_accuracy_table import QUOTED
    from reporting.pages import radius_accuracy_table as TR
    from reporting import sweep_report as SR

    a = [_tcfg("a", 250, 3.0, 2.88, 0.41), _tcfg("a", 400, 3.0, 2.94, 0.42)]       # -4% and -2%
    b = [_tcfg("b", 400, 2.0, 1.98, 0.20)]                                            # one snapshot
    TR.write(a + b, str(tmp_path), QUOTED)
    sysm = SR.systematic_from_runs(str(tmp_path / "radius_accuracy_table.json"))
    band_b, band_a = sysm[3]["eta_r_by_phi"]
    assert band_b["n"] == 1 and band_b.get("std_borrowed") and band_b["std"] == pytest.approx(band_a["std"])
    assert band_a["std"] == pytest.approx(np.std([-0.04, -0.02], ddof=1)) and not band_a.get("std_borrowed")
    assert np.isfinite(SR.systematic_at(sysm, 0.3)[1])
