"""The memory gate (`fdm.production.memory`) on hand-made rss_mb series, and the column a real run writes."""
import json
import os

import numpy as np

from fdm.production.memory import line, summary


def test_growth_after_step_50_against_hand_values():
    step = np.arange(300)
    flat = {"step": step, "rss_mb": np.where(step < 45, 900.0, 1000.0)}     # start-up below, then flat
    s = summary(flat)
    assert (s["reference_mb"], s["last_mb"], s["growth"], s["max_mb"], s["steps"]) == (1000.0, 1000.0, 0.0, 1000.0, 300)
    assert "within the 10%" in line(flat)
    grows = {"step": step, "rss_mb": 1000.0 + 2.0 * step}     # 2 MB a step: peak 1120 at step 60, 1598 at the end
    s = summary(grows)
    assert s["reference_mb"] == 1120.0 and s["last_mb"] == 1598.0
    assert abs(s["growth"] - (1598.0 / 1120.0 - 1)) < 1e-15 and "ABOVE" in line(grows)
    # too short to say, or a series from before the column (nan): no verdict
    assert summary({"step": step[:50], "rss_mb": np.ones(50)}) is None
    assert summary({"step": step, "rss_mb": np.full(300, np.nan)}) is None and line({"step": step}) == ""


def test_a_run_logs_its_peak_rss_per_step_and_the_end_of_run_peak(tmp_path):
    from fdm.production.run import case_from_dict, read_series, run_case
    from fdm.io import load_toml

    d = load_toml("cases/suspension_smoke.toml", "case")
    d["run"].update({"output": str(tmp_path / "run"), "snapshots": "", "snapshot_every": 0, "report": "", "plots": False})
    _, csv = run_case(case_from_dict(d), steps=3, progress=False)
    rss = read_series(csv)["rss_mb"]
    # a process that has imported numpy, scipy and skfem and solved a system holds > 50 MB,
    # and no 3-step smoke run comes near 10 GB
    assert rss.shape == (3,) and np.all((rss > 50) & (rss < 10_000))
    with open(os.path.join(str(tmp_path / "run"), "memory.json")) as f:
        rec = json.load(f)
    assert rec["steps"] is None and 50 < rec["end_of_run_peak_mb"] < 10_000
