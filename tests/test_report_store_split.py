"""The five computed reports split into ``analyse -> data`` and ``render(data, out_dir, made)``:
data of the shape `analyse` returns renders to the same bytes before and after a
round trip through `reporting.store`, and the registry's `data_of` reads the stored file (no solve).
Synthetic numbers, no solve: seconds."""
import importlib
import os

import numpy as np
import pytest

from reporting import registry, store

RNG = np.random.default_rng(0)


def _stress():
    return RNG.normal(size=(2, 2))


def _bfm_data():
    paper = [{"order": o, "d": d, "hs": 0.05 / d, "ndof": 1000 * o * d, "bulk": _stress(), "fluid": _stress(),
              "particle": _stress(), "direct": _stress(), "two_eta_D_minus_two_eta_E": 1e-15, "inverse": "pardiso",
              "timings": {k: float(RNG.uniform(0.01, 2)) for k in ("mesh", "assemble", "solve", "post", "total")}}
             for o in (2, 3) for d in (4, 8, 16)]
    exact = [[o, d, 0.05 / d, 500 * d, 1e-3 / d ** o, 1e-2 / d ** (o - 1), 1e-4, 2e-4, 0.5 * d]
             for o in (2, 3) for d in (4, 8)]
    return {"paper": paper, "exact": exact}


def _offsets_data(m):
    offs = sorted([(x, y) for x in m.CELL for y in m.CELL] + list(m.NEAR), key=lambda o: (o[1], o[0]))
    return {"v_ref": 0.01687, "rows": [{"offset": o, "off": float(RNG.normal(0, 0.05)),
                                        "table": float(RNG.normal(0, 0.03))} for o in offs]}


def _alignments_data(m):
    names = ["off", "cutoff", "table", "table-nodrive"]
    return {"radius": 0.03, "grid": 100, "names": names,
            "rows": [{"gap": g, "angle": a, "offset": off, "errors": {n: float(RNG.normal(0, 0.05)) for n in names}}
                     for g in (4.0, 0.5) for a, off in m.ALIGNMENTS]}


def _trajectory(n, steps):
    pf = RNG.normal(size=(steps + 1, n, 2)) * 0.1
    return {"pf": pf, "pr": pf + 1e-4, "vf": RNG.normal(size=(steps, n, 3)), "vr": RNG.normal(size=(steps, n, 3)),
            "sf": RNG.uniform(1, 2, steps), "sr": RNG.uniform(0.3, 1, steps), "max_diff": 2.7e-4,
            "displacement": 0.116, "rel_diff": 0.0024, "sep_f": RNG.uniform(0.14, 0.3, steps + 1),
            "sep_r": RNG.uniform(0.14, 0.3, steps + 1), "vel_rel": 0.0077}


def _dynamic_data():
    return {"pair": _trajectory(2, 4), "five": _trajectory(5, 3),
            "costs": {2: (1.6, 0.42, 0.15), 5: (1.9, 0.93, float("nan")), 150: (4.2, 30.6, 14.4)}}


def _setup(name, tmp_path, monkeypatch):
    """The page module with its store sent to tmp_path/store; returns (page module, data, report
    file names); the data's shape is read from the study module (the registry's analyse)."""
    (tmp_path / "reports").mkdir()
    monkeypatch.setattr(store, "STORE", str(tmp_path / "store"))
    m = importlib.import_module(registry.BY_NAME[name].render.partition(":")[0])
    s = importlib.import_module(registry.BY_NAME[name].analyse.partition(":")[0])
    if name == "bfm_convergence":
        return m, _bfm_data(), ["bfm_reference.md", "bfm_convergence.png"]
    if name == "nc_opt_fig23":
        rows = [{"R": R, "nc_opt": 10 + 4 * i, "err_opt": -0.02 + 0.01 * i, "default": 14 + 2 * i,
                 "err_default": 0.04 - 0.01 * i} for i, R in enumerate(s.RADII)]
        return m, {"grid": 100, "rows": rows}, ["nc_opt_fig23.md"]
    if name == "near_contact_offsets":
        return m, _offsets_data(s), ["near_contact_offsets.md", "near_contact_offsets.png"]
    if name == "near_contact_alignments":
        return m, _alignments_data(s), ["near_contact_alignments_r3.md"]
    return m, _dynamic_data(), ["dynamic_crosscheck.md", "dynamic_crosscheck.png"]


NAMES = ("bfm_convergence", "nc_opt_fig23", "near_contact_offsets", "near_contact_alignments", "dynamic_crosscheck")


@pytest.mark.parametrize("name", NAMES)
def test_stored_data_renders_the_same_bytes(name, tmp_path, monkeypatch):
    m, data, outs = _setup(name, tmp_path, monkeypatch)
    r = registry.BY_NAME[name]
    out = tmp_path / "reports"
    cmd = f".venv/bin/fdm report {name} --solve"
    paths = registry.render_page(r, data, str(out), store.Made(cmd, 12.3))
    assert sorted(os.path.basename(p) for p in paths) == sorted(outs)
    first = {f: (out / f).read_bytes() for f in outs}
    store.save(r.store_name, data, 12.3, cmd)
    for f in outs:
        os.remove(out / f)
    stored, made = registry.data_of(r)
    registry.render_page(r, stored, str(out), made)
    for f in outs:
        assert (out / f).read_bytes() == first[f], f
    md = first[outs[0]].decode() if outs[0].endswith(".md") else first[outs[1]].decode()
    assert cmd in md


@pytest.mark.parametrize("name", NAMES)
def test_stored_report_without_data_says_how_to_compute_it(name, tmp_path, monkeypatch):
    _setup(name, tmp_path, monkeypatch)
    with pytest.raises(store.StoreError, match=f"fdm report {name} --solve"):
        registry.data_of(registry.BY_NAME[name])


def test_each_computed_report_is_analysed_by_the_registry():
    """`fdm report NAME --solve` analyses (the registry's call, with the report's params) and the
    stored command is that one."""
    for name in NAMES:
        r = registry.BY_NAME[name]
        assert r.computes and r.command(True) == f".venv/bin/fdm report {name} --solve"
        assert callable(registry.resolve(r.analyse)) and callable(registry.resolve(r.render))
    assert registry.BY_NAME["near_contact_alignments"].store_name == "near_contact_alignments_r3"


def test_the_registry_runs_analyse_store_render(tmp_path, monkeypatch):
    """`make(report, solve=True)` analyses with the report's params, stores the data and renders
    it; `make(report)` renders the same data from the store without analysing; a report with a
    ``load`` renders what it loads and keeps nothing in the store."""
    monkeypatch.setattr(store, "STORE", str(tmp_path / "store"))
    monkeypatch.setattr(registry, "ROOT", str(tmp_path))
    seen = []

    def analyse(n):
        seen.append(n)
        return {"n": n, "a": np.arange(3.0)}

    def render(data, out_dir, made):
        path = os.path.join(out_dir, "fake.md")
        os.makedirs(out_dir, exist_ok=True)
        with open(path, "w") as f:
            f.write(f"{data['n']} {data['a'].tolist()} {made.command}\n")
        return [path]

    r = registry.Report("fake", "a test report", ("reports/fake.md",), analyse=analyse, params={"n": 2}, render=render)
    assert registry.make(r, solve=True) == [str(tmp_path / "reports" / "fake.md")]
    first = (tmp_path / "reports" / "fake.md").read_text()
    assert first == "2 [0.0, 1.0, 2.0] .venv/bin/fdm report fake --solve\n" and seen == [2]
    registry.make(r)
    assert (tmp_path / "reports" / "fake.md").read_text() == first and seen == [2]
    loaded = registry.Report("fake2", "loads", ("reports/fake.md",), load=lambda: {"n": 5, "a": np.zeros(1)},
                             render=render)
    registry.make(loaded, solve=True)
    assert (tmp_path / "reports" / "fake.md").read_text() == "5 [0.0] .venv/bin/fdm report fake2\n"
    assert not store.exists("fake2")


def test_the_page_gets_the_constants_its_study_quotes(tmp_path, monkeypatch):
    """The study module's ``QUOTED`` reaches the page as ``data["quoted"]`` (solved or rendered
    from the store alike) and is not stored with the data."""
    import sys
    import types

    monkeypatch.setattr(store, "STORE", str(tmp_path / "store"))
    monkeypatch.setattr(registry, "ROOT", str(tmp_path))
    study = types.ModuleType("fake_study")
    study.QUOTED = {"grid": 7}
    monkeypatch.setitem(sys.modules, "fake_study", study)

    def analyse():
        return {"n": 1}

    analyse.__module__ = "fake_study"
    seen = []

    def render(data, out_dir, made):
        seen.append(data)
        return []

    r = registry.Report("fake", "quotes", ("reports/fake.md",), analyse=analyse, render=render)
    registry.make(r, solve=True)
    registry.make(r)
    assert seen == [{"n": 1, "quoted": {"grid": 7}}] * 2
    assert store.load("fake")[0] == {"n": 1}
    assert registry.page_data(registry.Report("bare", "quotes nothing", (), render=render), {"n": 1}) == {"n": 1}
