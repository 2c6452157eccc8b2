"""Model 'table' of the near-contact correction: the shipped table of the grid's own
resistance, its interpolation and limits, and free pairs against the boundary-fitted reference
at R/h = 3 and 5, gaps h and h/4, in a grid alignment that is not one of the table's."""
from __future__ import annotations

import json

import numpy as np
import pytest

import bfm_reference
import fdm
from fdm.errors import SceneError
from fdm.io import scene_from_dict
from fdm.lubrication import TABLE_PATH, GridTable, Lubrication, pairs
from fdm.scene import Box, Particle, Scene

TABLE = Lubrication(model="table")
#: a grid alignment the table was not measured in (cases/near_contact_table.ALIGNMENTS)
ANGLE, OFFSET = 15.0, (0.23, -0.31)


def _pair(radius, gap_h, lub, grid=100):
    h = 1.0 / grid
    n = np.array([np.cos(np.radians(ANGLE)), np.sin(np.radians(ANGLE))])
    m, d = np.array(OFFSET) * h, radius + 0.5 * gap_h * h
    return Scene(description="ring", domain=Box(nx=grid, ny=grid), eps=0.5, compute=("bulk", "split"), lubrication=lub,
                 particles=(Particle(centre=tuple(m - d * n), radius=radius, free=True),
                            Particle(centre=tuple(m + d * n), radius=radius, free=True))), n


def test_shipped_table_is_complete_and_names_its_script():
    with open(TABLE_PATH) as fh:
        d = json.load(fh)
    assert d["command"] == ".venv/bin/fdm case near_contact_table"
    shape = (len(d["r_over_h"]), len(d["gap_over_h"]))
    for key in GridTable.KEYS:
        v = np.array(d[key])
        assert v.shape == shape and np.all(np.isfinite(v)), key
    # the retracted rings resolve the gap alike in every alignment: the spread of what they
    # resolve is small beside the correction it enters (c_n in the same units) up to 0.6 h
    # (measured: at most 6.2%, R/h 1.5). At 1 h, 1.5 h inside the 2.5 h band, it is up to 22%
    # (R/h 2; 19% at R/h 1.5, 12% at R/h 4; with the 3 h band at most 10%): the price of the
    # narrower band, which the free-pair targets of reports/near_contact.md still absorb.
    G, sp = np.array(d["G"]), np.array(d["G_spread"])
    gaps, r_h = np.array(d["gap_over_h"]), np.array(d["r_over_h"])
    cn = 1.5 * np.pi * np.sqrt(r_h[:, None]) * gaps[None, :] ** -1.5     # c_n h / (eta 2 a*), 2 a* = R
    below = gaps <= 0.6
    assert np.all(sp[:, below] < 0.1 * cn[:, below])
    assert np.all(sp[:, gaps == 1.0] < 0.25 * cn[:, gaps == 1.0])


def test_interpolation_hits_the_nodes_tapers_to_zero_and_refuses_outside():
    tab = GridTable.load()
    r, g = np.meshgrid(tab.r_over_h, tab.gap_over_h, indexing="ij")
    out = tab(r, g)
    for key in GridTable.KEYS:
        assert np.allclose(out[key], tab.values[key], rtol=1e-12, atol=1e-12), key
    assert np.all(out["w"][:, :-1] == 1.0) and np.all(out["w"][:, -1] == 0.0)
    mid = 0.5 * (tab.gap_over_h[-2] + tab.gap_over_h[-1])
    assert 0.0 < tab(3.0, mid)["w"] < 1.0
    # below the smallest gap every entry is held
    g0 = tab.gap_over_h[0]
    assert tab(3.0, g0 / 10)["G"] == pytest.approx(tab(3.0, g0)["G"], rel=1e-12)
    with pytest.raises(SceneError, match="R/h"):
        _pair(0.005, 1.0, TABLE)                   # R/h = 0.5
    with pytest.raises(SceneError, match="drive"):
        Scene(description="ring", domain=Box(nx=100, ny=100), boundary_velocity=lambda x, y: (x, -y), lubrication=TABLE,
              particles=(Particle(centre=(-0.04, 0.0), radius=0.03, free=True),
                         Particle(centre=(0.04, 0.0), radius=0.03, free=True)))


def test_no_correction_beyond_the_table_and_file_settings():
    sc, _ = _pair(0.03, 8.5, TABLE)             # beyond the table (8 h)
    assert pairs(sc).n_pairs == 0
    sc, _ = _pair(0.03, 1.0, TABLE)
    pc = pairs(sc)
    assert pc.n_pairs == 1 and pc.drive is not None and np.allclose(pc.drive[0, :3], -pc.drive[0, 3:])
    assert pairs(_pair(0.03, 1.0, Lubrication(model="table", drive=False))[0]).drive is None
    base = {"domain": {"kind": "box", "n": 100},
            "particles": [{"centre": [-0.04, 0.0], "radius": 0.03, "free": True},
                          {"centre": [0.04, 0.0], "radius": 0.03, "free": True}]}
    sc = scene_from_dict({**base, "lubrication": {"enabled": True, "model": "table", "drive": False}})
    assert sc.lubrication == Lubrication(model="table", drive=False)
    with pytest.raises(SceneError):
        scene_from_dict({**base, "lubrication": {"enabled": True, "model": "tabel"}})


@pytest.fixture(scope="module", params=[(0.03, 1.0), (0.03, 0.25), (0.05, 1.0), (0.05, 0.25)],
                ids=lambda p: f"R{p[0]}-gap{p[1]}h")
def free_pair(request):
    radius, gap_h = request.param
    sc, n = _pair(radius, gap_h, None)
    ref = bfm_reference.solve(sc, h_surface=radius / 10, order=3, estimate=False)
    out = {"n": n, "ref": ref}
    for key, lub in (("off", None), ("table", TABLE)):
        out[key] = fdm.solve(_pair(radius, gap_h, lub)[0])
    return request.param, out


def _separation(res, n):
    return float((res.rigid[1, :2] - res.rigid[0, :2]) @ n)


def test_table_model_separation_velocity_against_the_reference(free_pair):
    (radius, gap_h), d = free_pair
    v_ref, v_off, v_tab = (_separation(d[k], d["n"]) for k in ("ref", "off", "table"))
    e_off, e_tab = v_off / v_ref - 1, v_tab / v_ref - 1
    assert abs(e_tab) < abs(e_off), (e_off, e_tab)  # the paper's rings: -6% to +270% here
    assert abs(e_tab) < GATES[(radius, gap_h)], (e_off, e_tab)


def test_table_model_particle_stress_against_the_reference(free_pair):
    """The particle part of P_xx - P_yy (Eq. 23) with the unheld bands of the retracted rings
    counted as fluid: measured +1.30%, +1.70%, +0.82%, +0.79% (with the 3 h band counted as
    particle, as before: +4.42%, +3.12%, +2.20%, +1.40%; the paper's rings +2.91%, -1.80%, +0.01%,
    -3.64%)."""
    _, d = free_pair
    dev = [float(d[k].particle_stress[0, 0] - d[k].particle_stress[1, 1]) for k in ("ref", "table")]
    assert abs(dev[1] / dev[0] - 1) < 0.02, dev


def test_table_model_stress_is_carried_by_the_multipliers(free_pair):
    """The drive and the squeeze force reach the bulk stress through the multipliers (Eq. 25)."""
    _, d = free_pair
    res = d["table"]
    A = res.scene.area
    from_lambda = np.einsum("ki,kj->ij", res.fields["forces"], res.scene.centres) / A
    assert np.allclose(res.lubrication_stress, from_lambda, rtol=1e-6, atol=1e-12)
    F = res.fields["lubrication_force"]
    assert np.allclose(F[0, :2], -F[1, :2])       # equal and opposite forces (torques need not be)


#: |error| gates of the separation velocity (measured at this alignment with the band max(2.5 h, R/2):
#: -0.3%, +0.8%, +3.8%, +1.4%; R/h 5 at gap h is gated at its near-contact target 5%
#: (`cases.near_contact.TARGETS`): the 2.5 h band trades accuracy there for eta_r of the production
#: configurations, reports/retraction_width.md)
GATES = {(0.03, 1.0): 0.02, (0.03, 0.25): 0.02, (0.05, 1.0): 0.05, (0.05, 0.25): 0.03}


def test_a_row_measured_for_another_band_is_measured_again_with_its_stored_references(tmp_path, monkeypatch):
    """`cases.near_contact_table.run` re-measures a stored row whose retraction band differs from
    the ring's (`fdm.description.RETRACT`; rows stored before the band was recorded count as 3 h) with fdm only: the reference
    forces are kept, and the fdm forces are those of the new band (checked against a direct
    solve of the same pair)."""
    import cases.near_contact_table as T

    store = tmp_path / "r_over_h3.json"
    fake = {"r_over_h": 3.0, "gap_h": 1.0, "grid": 100, "c_n": 0.0, "c_t": 0.0,    # no 'retract': 3 h
            **{m: [{"angle": 0.0, "offset": [0.0, 0.0], "f_fdm": 0.0, "f_ref": 10.0 + k, "value": 0.0,
                    "fdm_s": 0.0}] for k, m in enumerate(T.MODES)}}
    store.write_text(json.dumps([fake]))
    for name, value in (("STORE", str(tmp_path)), ("R_OVER_H", (3.0,)), ("GAPS", (1.0,)),
                        ("ALIGNMENTS", T.ALIGNMENTS[:1])):
        monkeypatch.setattr(T, name, value)
    monkeypatch.setattr("fdm.description.RETRACT", 2.0)          # the ring's band changed
    (r,) = T.run()["rows"]
    assert r["retract"] == 2.0 and json.loads(store.read_text())[0]["retract"] == 2.0
    for k, m in enumerate(T.MODES):
        (a,) = r[m]
        assert a["f_ref"] == 10.0 + k                       # kept, not solved again
        sc, n, t = T.pair(0.03, 1.0, 0.0, (0.0, 0.0), m, grid=100)
        assert sc.lubrication.retract == 2.0
        res = fdm.solve(sc)
        assert a["f_fdm"] == pytest.approx(T._measure(m, res.fields["forces"], T._fdm_torques(res), n, t), rel=1e-9)


def test_the_rows_of_a_description_are_measured_with_its_band():
    """`cases.near_contact_table.band_of`: the ring's rows with max(2.5 h, R/2), a description's
    with its own band, and its table records that band (what `GridTable.load` checks)."""
    import cases.near_contact_table as T
    from fdm.description import Description

    narrow = Description("narrow", ring_density=1.25, retract=1.5, retract_radius=0.25)
    assert (T.band_of(3.0), T.band_of(10.0)) == (2.5, 5.0)
    assert (T.band_of(3.0, narrow), T.band_of(10.0, narrow)) == (1.5, 2.5)
    sc, _, _ = T.pair(0.03, 1.0, 0.0, (0.0, 0.0), "squeeze", description=narrow)
    assert sc.lubrication.retract == 1.5
    empty = {"rows": [], "r_over_h": [3.0], "gaps": [1.0]}
    assert (T.table(empty, narrow)["retract"], T.table(empty, narrow)["retract_radius"]) == (1.5, 0.25)
    assert (T.table(empty)["retract"], T.table(empty)["retract_radius"]) == (2.5, 0.5)
