"""Stored report data (`reporting.store`): what a computed report keeps comes back
unchanged, what cannot be kept is refused by name, and a case's report rendered from its stored
data is the report its run wrote (byte for byte)."""
import filecmp
import json

import numpy as np
import pytest

from reporting import store


def test_round_trip_keeps_types_and_values(tmp_path):
    data = {"rows": [{"err": -0.0123, "grid": 50, "nan": float("nan"), "inf": -float("inf")}],
            "fdm": {50: {"drag": 1.5}, 100: {"drag": 1.25}}, "pair": (1, "a", 2.5),
            "a": np.arange(6, dtype=np.float64).reshape(2, 3) / 7, "i": np.array([1, 2], dtype=np.int64),
            "flag": np.bool_(True), "n": np.int32(7), "x": np.float32(0.5), "none": None}
    path = store.save("demo", data, 12.5, "cmd --here", folder=str(tmp_path))
    json.load(open(path))                              # plain JSON (no NaN tokens)
    back, elapsed, cmd = store.load("demo", folder=str(tmp_path))
    assert (elapsed, cmd) == (12.5, "cmd --here")
    assert back["fdm"] == {50: {"drag": 1.5}, 100: {"drag": 1.25}}   # int keys survive
    assert back["pair"] == (1, "a", 2.5) and isinstance(back["pair"], tuple)
    assert np.isnan(back["rows"][0]["nan"]) and back["rows"][0]["inf"] == -np.inf
    assert back["a"].shape == (2, 3) and back["a"].dtype == np.float64
    assert np.array_equal(back["a"], data["a"])                     # bit for bit
    assert back["i"].dtype == np.int64 and list(back["i"]) == [1, 2]
    assert back["flag"] is True and back["n"] == 7 and back["x"] == 0.5 and back["none"] is None


def test_live_objects_are_refused_with_their_path(tmp_path):
    with pytest.raises(store.StoreError, match=r"data\['rows'\]\[0\]\['solver'\]: a object cannot be stored"):
        store.save("bad", {"rows": [{"solver": object()}]}, 1.0, "c", folder=str(tmp_path))
    assert not store.exists("bad", folder=str(tmp_path))


def test_missing_and_broken_files_name_the_fix(tmp_path):
    with pytest.raises(store.StoreError, match="no stored data .*fdm report nothing --solve"):
        store.load("nothing", folder=str(tmp_path))
    (tmp_path / "broken.json").write_text("{not json")
    with pytest.raises(store.StoreError, match="is not a stored report .*fdm report broken --solve"):
        store.load("broken", folder=str(tmp_path))


def test_case_report_rendered_from_store_is_the_written_one(tmp_path):
    """`reporting.case_command.run_case` keeps `run`'s data; `render_case` writes the same Markdown
    from it."""
    from reporting import case_command as cases

    a, b = tmp_path / "a", tmp_path / "b"
    _, paths = cases.run_case("stress_split", quick=True, out=str(a))
    assert paths[-1] == str(a / "stress_split.json")
    cases.render_case("stress_split", folder=str(a), out=str(b))
    assert filecmp.cmp(a / "stress_split.md", b / "stress_split.md", shallow=False)
