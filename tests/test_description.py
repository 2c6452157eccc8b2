"""Particle descriptions with a held interior (`fdm.description`): the points each layout puts
where, how retraction, covering, the periodic cell and the region borders treat them, the scene
file, and the stress formulas (Eqs. 23, 25, 26) with interior multipliers against independent
values (the exact cylinder-in-strain solution, the converged boundary-fitted reference, the
published square-array drag)."""
from __future__ import annotations

import math
import os

import numpy as np
import pytest

import fdm
from fdm.description import DESCRIPTIONS, Description, held_points, interior_points, n_points
from fdm.errors import SceneError
from fdm.description import Band, in_band
from fdm.scene import Box, Particle, Periodic, Scene, ThreeLayer

INNER = Description("inner", depths=(1.0,))
TWO = Description("two", depths=(0.5, 1.5))
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _disk(description, grid=50, radius=0.05, theta=0.0, centre=(0.0, 0.0)):
    return Scene(domain=Box(nx=grid, ny=grid), description=description,
                 particles=(Particle(centre=centre, radius=radius, theta=theta),))


def test_inner_rings_sit_at_their_depths_with_even_counts_and_mirror_symmetry():
    h = 1.0 / 50
    sc = _disk(TWO)
    pts, own = interior_points(sc)
    r = np.hypot(*pts.T)
    radii = sorted(set(np.round(r, 12)))
    assert np.allclose(radii, [0.05 - 1.5 * h, 0.05 - 0.5 * h])
    for rk in radii:
        ring = pts[np.isclose(r, rk)]
        n = len(ring)
        assert n % 2 == 0 and n == max(4, 2 * math.ceil(math.pi * rk / h - 1e-9))
        # up-down and left-right mirror images of the ring are points of the ring
        for mirror in (np.array([1, -1]), np.array([-1, 1])):
            d = np.hypot(*(ring[:, None, :] * mirror - ring[None, :, :]).T)
            assert d.min(axis=0).max() < 1e-12
    rg = held_points(sc)
    assert rg.points.shape[0] == n_points(sc)[0] == sc.nc_of(0) + len(pts)
    assert rg.inner.sum() == len(pts) and not rg.inner[:sc.nc_of(0)].any()


def test_the_ring_description_is_the_papers_ring():
    from fdm.description import DEFAULT

    assert _disk(None).description is DESCRIPTIONS[DEFAULT]
    sc = _disk("ring")
    assert sc.description is DESCRIPTIONS["ring"] and sc.description.is_ring
    rg = held_points(sc)
    assert rg.inner is None and rg.points.shape[0] == sc.nc_of(0) == 16
    assert np.allclose(np.hypot(*rg.points.T), 0.05)


def test_min_r_over_h_keeps_small_disks_on_the_ring_alone():
    d = Description("big_only", depths=(1.0,), min_r_over_h=3.0)
    assert len(interior_points(_disk(d, grid=50))[0]) == 0          # R/h = 2.5
    assert len(interior_points(_disk(d, grid=100))[0]) > 0          # R/h = 5
    # a ring deeper than the disk holds nothing
    assert len(interior_points(_disk(Description("deep", depths=(2.4,)), grid=50))[0]) == 0


@pytest.mark.parametrize("kw, msg", [({"depths": (-1.0,)}, "depth"), ({"depths": "ab"}, "depth"),
                                     ({"density": 0.0}, "density"), ({"inset": 1.5}, "inset"),
                                     ({"min_r_over_h": -1.0}, "min_r_over_h"), ({"name": ""}, "name"),
                                     ({"density": 0.5}, "has none"), ({"min_r_over_h": 3.0}, "has none"),
                                     ({"retract": 0.0}, "retract must be > 0"),
                                     ({"retract_radius": -0.1}, "retract_radius must be >= 0"),
                                     ({"retract": float("nan")}, "retract")])
def test_bad_layouts_are_refused(kw, msg):
    with pytest.raises(SceneError, match=msg):
        Description(**{"name": "x", **kw})


def test_unknown_names_and_types_are_refused():
    with pytest.raises(SceneError, match="unknown particle description"):
        _disk("nosuch")
    with pytest.raises(SceneError, match="description must be"):
        _disk(3.0)


def test_retraction_drops_the_interior_points_of_the_unheld_band():
    """A close pair with the table model's band: the ring points move inwards, the interior
    points inside the band the retracted ring leaves unheld are dropped, none stays there,
    and the far sides keep theirs."""
    h = 0.01
    R, gap = 0.04, 0.2 * h
    sc = Scene(domain=Box(nx=100, ny=100), description=INNER, allow_overlap=True,
               particles=(Particle(centre=(-R - gap / 2, 0.0), radius=R), Particle(centre=(R + gap / 2, 0.0), radius=R)))
    band = Band(h=2.5)
    plain, retracted = held_points(sc), held_points(sc, retract=band)
    assert retracted.inner.sum() < plain.inner.sum()
    inner = retracted.inner
    assert not in_band(sc, band, retracted.points[inner], retracted.owner[inner]).any()
    far = plain.points[plain.inner & (plain.owner == 0)][:, 0] < -R
    assert far.sum() == (retracted.points[inner & (retracted.owner == 0)][:, 0] < -R).sum()


def test_covered_points_of_overlapping_disks_are_dropped_inner_ones_too():
    R = 0.05
    sc = Scene(domain=Box(nx=100, ny=100), description=INNER, allow_overlap=True,
               particles=(Particle(centre=(-0.8 * R, 0.0), radius=R), Particle(centre=(0.8 * R, 0.0), radius=R)))
    rg = held_points(sc, drop_covered=True)
    c = sc.centres
    for i, j in ((0, 1), (1, 0)):
        mine = rg.points[rg.owner == i]
        assert (np.hypot(*(mine - c[j]).T) >= R * (1 - 1e-9)).all()
    assert rg.inner.sum() < held_points(sc).inner.sum()
    assert np.all(np.diff(rg.owner) >= 0) and rg.offsets[-1] == rg.points.shape[0]


def test_scene_file_selects_a_named_or_custom_description(tmp_path):
    from fdm.io import read_scene

    base = "[domain]\nn = 50\n[[particles]]\ncentre = [0.0, 0.0]\nradius = 0.05\n"
    p = tmp_path / "s.toml"
    p.write_text(base + '[description]\nname = "inner"\n')
    assert read_scene(p).description is DESCRIPTIONS["inner"]
    p.write_text(base + '[description]\nname = "inner"\ndepths = [0.5, 1.5]\ndensity = 0.5\n')
    d = read_scene(p).description
    assert (d.name, d.depths, d.density) == ("inner", (0.5, 1.5), 0.5)
    for bad, msg in (('depths = 1.0', "list of finite numbers"), ('deep = [1.0]', "unknown key"),
                     ('name = "nosuch"', "unknown particle description")):
        p.write_text(base + "[description]\n" + bad + "\n")
        with pytest.raises(SceneError, match=msg):
            read_scene(p)


@pytest.mark.slow
def test_exact_strain_with_a_held_interior():
    """Eq. 25 with interior multipliers against the exact cylinder-in-strain bulk stress: the
    error falls with h at better than first order (measured 1.37 on 50 -> 100 -> 200 with one
    inner ring at 1 h, +5.5%, +1.7%, +0.8%; the ring alone: 1.17, +0.9%, -0.6%, -0.2%) and is
    within 2% at 100x100."""
    from cases import exact_strain as E

    want, s_xx = E.exact_bulk_dev()
    errs = []
    for g in (50, 100, 200):
        r = fdm.solve(E.scene(g).replace(description=INNER), split=False, keep_fields=False)
        errs.append(abs(0.5 * (r.bulk_stress[0, 0] - r.bulk_stress[1, 1]) - want) / s_xx)
    order = -np.polyfit(np.log([50, 100, 200]), np.log(errs), 1)[0]
    assert order > 1.2, (order, errs)
    assert errs[1] < 0.02, errs


def test_split_with_a_held_interior_against_the_reference():
    """Eqs. 23, 26 with interior multipliers: the particle part of the Section 5 test on
    100x100 against the converged reference within 3% (measured +2.4%; the ring +0.7%), and the
    held interior takes the discrete strain out of the disk: 2 eta int_P D / A, the fluid
    part's leak into the ring (reports/stress_split.md), is 0.49 times the ring's (gate 0.6)."""
    from cases import _common as C

    ref = C.ref_values()
    sc = fdm.scenes.paper_single(grid=100, nc=None).replace(compute=("bulk", "split"))
    ring, held = fdm.solve(sc), fdm.solve(sc.replace(description=INNER))
    assert abs(held.particle_stress[0, 0] / ref["particle_xx"] - 1) < 0.03
    leak = lambda r: abs(r.info["interior_D"][0][0])  # noqa: E731
    assert leak(held) < 0.6 * leak(ring), (leak(held), leak(ring))


def test_held_interior_in_the_periodic_cell_wraps_and_beats_the_ring_on_the_array():
    """A disk across the cell's sides holds its interior through the wrap (moved by whole
    elements so that it meets the grid as before, its drag is the centred one's to 1e-9), and on the square array at phi 0.2, R/h 3 (grid 7),
    the held interior is within 2% of the published drag where the ring is -6% (measured
    -0.3% and -5.9%, reports/particle_description.md)."""
    from cases.particle_description import BIE
    from fdm.scenes import periodic_array

    phi = 0.2
    g = round(3 / math.sqrt(phi / math.pi))
    drag = {}
    for name, d in (("ring", "ring"), ("inner", INNER)):
        drag[name] = fdm.solve(periodic_array(phi, grid=g).replace(description=d)).force[0, 0]
    h = 1.0 / g
    assert g % 2 == 0                                  # the centre and the cell's corner are nodes
    shifted = fdm.solve(periodic_array(phi, grid=g, centre=(0.5 - 2.0 * h, 0.5 - h)).replace(description=INNER))
    assert shifted.info["n_interior"] > 0
    assert abs(shifted.force[0, 0] / drag["inner"] - 1) < 1e-9
    assert abs(drag["inner"] / BIE[phi] - 1) < 0.02
    assert drag["ring"] / BIE[phi] - 1 < -0.04


def test_exact_strain_with_a_held_interior_on_two_grids():
    """The fast form of the convergence test above: the error falls from 50 to 100 and is
    within 2% at 100x100 (measured +5.5%, +1.7%)."""
    from cases import exact_strain as E

    want, s_xx = E.exact_bulk_dev()
    errs = [abs(0.5 * (r.bulk_stress[0, 0] - r.bulk_stress[1, 1]) - want) / s_xx
            for r in (fdm.solve(E.scene(g).replace(description=INNER), split=False, keep_fields=False) for g in (50, 100))]
    assert errs[1] < 0.5 * errs[0] and errs[1] < 0.02, errs


def test_a_disk_across_the_region_border_keeps_its_interior_points():
    dom = ThreeLayer(nxA=50, nyA=50, nxB=12, nyB=12, nxC=4, nyC=4)
    x = 0.5 + 0.01       # centre just past A's side, disk across the A/B border
    sc = Scene(domain=dom, description=INNER, particles=(Particle(centre=(x, 0.0), radius=0.05, free=True),))
    r = fdm.solve(sc)
    assert r.info["n_interior"] == len(interior_points(sc)[0]) > 0
    assert np.isfinite(r.rigid).all() and r.residual < 1e-10


def test_a_run_with_the_default_description_and_its_table_model_relocates(tmp_path):
    """The smoke dynamics (12 disks, R/h 1.6) without the case file's pinned ring: the default
    description with the table near-contact model (its two bands' tables, the crowded band) runs
    through relocations, and its checkpoint records the description."""
    import tomllib

    from fdm.description import DEFAULT
    from fdm.production.checkpoint import physics_record
    from fdm.production.run import case_from_dict, run_case

    with open(os.path.join(ROOT, "cases", "suspension_smoke.toml"), "rb") as f:
        d = tomllib.load(f)
    d.pop("description")
    d["run"].update({"output": str(tmp_path / "out"), "snapshots": "", "snapshot_every": 0, "report": "",
                     "plots": False, "n_steps": 12})
    case = case_from_dict({**d, "lubrication": {"enabled": True, "model": "table"}}, "smoke.toml")
    assert case.scene.description is DESCRIPTIONS[DEFAULT]
    state, _ = run_case(case, progress=False)
    assert state.step == 12 and state.relocations > 0 and np.isfinite(state.centres).all()
    assert physics_record(case.scene, d["run"])["description"]["name"] == DEFAULT


def test_a_run_with_a_held_interior_relocates_and_refuses_a_resume_with_another_description(tmp_path):
    """The smoke dynamics (12 disks, R/h 1.6, three-layer domain) with one inner ring: the run
    finishes with relocations, the checkpoint records the description, and resuming it with the
    paper's ring is refused as other physics."""
    import tomllib

    from fdm.production.run import case_from_dict, run_case

    with open(os.path.join(ROOT, "cases", "suspension_smoke.toml"), "rb") as f:
        d = tomllib.load(f)
    d["run"].update({"output": str(tmp_path / "out"), "snapshots": "", "snapshot_every": 0, "report": "",
                     "plots": False, "n_steps": 12})
    held = case_from_dict({**d, "description": {"name": "inner"}}, "smoke.toml")
    assert held.scene.description is DESCRIPTIONS["inner"]
    state, _ = run_case(held, progress=False)
    assert state.step == 12 and state.relocations > 0 and np.isfinite(state.centres).all()
    ring = case_from_dict(d, "smoke.toml")
    with pytest.raises(SceneError, match="other physics.*description"):
        run_case(ring, resume=True, steps=13, progress=False)


def test_a_description_carries_its_retraction_band():
    """The band of the near-contact retraction is the description's: the defaults for the ring,
    its own where it sets one (then it is no longer the ring, whose table it cannot use); the
    'grid' model retracts by it, and the points move by it (a narrower band moves fewer)."""
    from fdm.description import RETRACT, RETRACT_R
    from fdm.lubrication import Lubrication, retraction_band

    narrow = Description("narrow", ring_density=1.25, retract=1.5, retract_radius=0.25)
    assert DESCRIPTIONS["ring"].band == Band(RETRACT, RETRACT_R) == Band(2.5, 0.5)
    assert narrow.band == Band(1.5, 0.25) and not Description("r", retract=2.5).is_ring
    assert Description(**narrow.as_dict()) == narrow and "retract" not in DESCRIPTIONS["ring1.25"].as_dict()
    h, R = 0.01, 0.05
    pair = Scene(domain=Box(nx=100, ny=100), description=narrow, lubrication=Lubrication(model="grid"),
                 particles=(Particle(centre=(-R - h / 2, 0.0), radius=R), Particle(centre=(R + h / 2, 0.0), radius=R)))
    assert retraction_band(pair) == Band(1.5, 0.25)
    assert retraction_band(pair.replace(lubrication=Lubrication(model="grid", retract=4.0))) == Band(4.0)
    assert retraction_band(pair.replace(lubrication=None)) is None
    base = held_points(pair).points
    moved = {w: int((np.hypot(*(held_points(pair, retract=w).points - base).T) > 1e-12).sum())
             for w in (Band(1.5, 0.25), Band(2.5, 0.5))}
    assert 0 < moved[Band(1.5, 0.25)] < moved[Band(2.5, 0.5)], moved


def test_a_table_measured_with_another_band_is_refused(tmp_path, monkeypatch):
    """A description's table is read only for the band it was measured with."""
    import json

    import fdm.lubrication as L

    d = DESCRIPTIONS["ring1.25"]
    with open(L.table_path(d)) as f:
        tab = json.load(f)
    narrow = Description("ring1.25", ring_density=1.25, retract=1.5, retract_radius=0.0)
    monkeypatch.setattr(L, "table_path", lambda desc=None: str(tmp_path / "t.json") if desc is not None and not desc.is_ring else L.TABLE_PATH)
    (tmp_path / "t.json").write_text(json.dumps({**tab, "description": narrow.as_dict()}))   # band still 2.5 h
    monkeypatch.setattr(L.GridTable, "_described", {})
    pair = dict(centres=[(-0.052, 0.0), (0.052, 0.0)], radius=0.05, grid=100, lubrication=L.Lubrication(model="table"),
                description="ring")
    with pytest.raises(SceneError, match=r"retraction band max\(2.5 h, 0.5 R\), not the description's max\(1.5 h, 0 R\)"):
        fdm.scenes.box(**pair).replace(description=narrow)
    (tmp_path / "t.json").write_text(json.dumps({**tab, "description": narrow.as_dict(), "retract": 1.5, "retract_radius": 0.0}))
    monkeypatch.setattr(L.GridTable, "_described", {})
    assert L.retraction_band(fdm.scenes.box(**pair).replace(description=narrow)) == Band(1.5, 0.0)


def test_the_table_model_takes_the_table_of_the_description():
    """The near-contact table was measured for a layout: the ring's serves the ring, a
    description without its own table is refused (its grid resistance differs), and a table
    measured for another layout under the same name is refused."""
    import dataclasses

    from fdm.lubrication import GridTable, Lubrication, table_path

    pair = dict(centres=[(-0.052, 0.0), (0.052, 0.0)], radius=0.05, grid=100, lubrication=Lubrication(model="table"))
    fdm.scenes.box(**pair)                                               # the ring: its table
    fdm.scenes.box(**pair).replace(description="ring1.25")               # the shipped ring1.25 table
    with pytest.raises(SceneError, match="no near-contact table for the particle description 'two'"):
        fdm.scenes.box(**pair).replace(description=TWO)
    for name in [n for n, d in DESCRIPTIONS.items() if not d.is_ring and os.path.exists(table_path(d))]:
        other = dataclasses.replace(DESCRIPTIONS[name], ring_density=DESCRIPTIONS[name].ring_density * 1.2)
        GridTable._described.pop(name, None)
        with pytest.raises(SceneError, match="was measured for the layout"):
            fdm.scenes.box(**pair).replace(description=other)
        GridTable._described.pop(name, None)


@pytest.mark.parametrize("phi, ring_err", [(0.2, -0.025), (0.3, -0.052)])
def test_dense_ring_holds_the_square_array_at_r_over_h_6(phi, ring_err):
    """The square array at R/h 6 against the boundary-integral drag (anchors/square_array_drag.md):
    the ring with 1.25 points per element ("ring1.25") within 1% (measured +0.08% at phi 0.2,
    +0.06% at 0.3), where the paper's ring leaks (measured -2.5%, -5.2%: gated at half of it)."""
    from cases.particle_description import BIE
    from fdm.scenes import periodic_array

    g = round(6 / math.sqrt(phi / math.pi))
    err = {d: fdm.solve(periodic_array(phi, grid=g).replace(description=d)).force[0, 0] / BIE[phi] - 1
           for d in ("ring", "ring1.25")}
    assert abs(err["ring1.25"]) < 0.01, err
    assert err["ring"] < 0.5 * ring_err, err


#: the library's default description (`fdm.description.DEFAULT`) as measured by
#: `cases.particle_description` (runs/particle_description/<name>.json): the square array at R/h 6
#: (no near-contact model) and two stored dense Fig. 23 snapshots with its table
DEFAULT_MEASURED = {
    "ring1.25_i0.025_b2_c1.5": {"array": {0.2: -0.0090, 0.3: -0.0175},
                                "snapshots": {"n_particles225_radius0.035": 0.0035, "n_particles150_radius0.04": 0.0068}},
}


@pytest.mark.parametrize("phi, ring_err", [(0.2, -0.025), (0.3, -0.052)])
def test_the_default_description_on_the_square_array_at_r_over_h_6(phi, ring_err):
    """The default description on the square array at R/h 6 against the boundary-integral drag
    (anchors/square_array_drag.md): it leaks less than the paper's ring (measured -2.5%, -5.2%:
    gated at 0.8 of it) and stays where it was measured (`DEFAULT_MEASURED`, within 0.2 points)."""
    from cases.particle_description import BIE
    from fdm.description import DEFAULT
    from fdm.scenes import periodic_array

    g = round(6 / math.sqrt(phi / math.pi))
    err = fdm.solve(periodic_array(phi, grid=g)).force[0, 0] / BIE[phi] - 1
    assert abs(err) < 0.8 * abs(ring_err) and abs(err - DEFAULT_MEASURED[DEFAULT]["array"][phi]) < 0.002, err


def _default_dense():
    from fdm.description import DEFAULT

    return (DEFAULT, DEFAULT_MEASURED[DEFAULT]["snapshots"], 0.01)


@pytest.mark.slow
@pytest.mark.parametrize("description, measured, bound", [
    ("ring1.25", {"n_particles225_radius0.035": -0.0138, "n_particles150_radius0.04": 0.0056}, 0.02),
    ("ring1.25_i0.05_b1.5", {"n_particles225_radius0.035": -0.0063, "n_particles150_radius0.04": -0.0041}, 0.01),
    _default_dense()])
def test_dense_ring_with_its_table_on_two_stored_dense_snapshots(description, measured, bound):
    """Two stored Fig. 23 configurations (runs/radius_accuracy_table: 225 disks R 0.035 and 150
    disks R 0.04, step 1000, phi in A 0.39 and 0.37), eta_r in A (Eq. 28) against their stored P3
    reference, each description with its own near-contact table: "ring1.25" within 2%,
    "ring1.25_i0.05_b1.5" and the default within 1% (``measured``: runs/particle_description; the
    runs' ring with its table: -2.68% and -0.47%)."""
    import json

    from cases.production_accuracy import scene
    from fdm.lubrication import Lubrication
    from fdm.production.region import region_stress

    solver = None
    for name, want in measured.items():
        with open(os.path.join(ROOT, "runs", "radius_accuracy_table", f"{name}_step1000.json")) as f:
            d = json.load(f)
        sc = scene(d["centres"], radius=d["radius"], lubrication=Lubrication(model="table")).replace(description=description)
        solver = solver or fdm.Solver(sc)
        err = region_stress(solver.solve(sc)).eta_r / d["ref_P3"]["region"]["eta_r"] - 1
        assert abs(err) < bound and abs(err - want) < 0.002, (name, err)
