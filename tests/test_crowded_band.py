"""The crowded retraction band (`fdm.description.Band.crowded`, `crowding`): an isolated pair keeps
the wide band and its table, a disk with a second close neighbour gets the narrow band and its
table, continuously between; and the bad inputs are refused by name."""
from __future__ import annotations

import numpy as np
import pytest

import fdm
from fdm.description import DESCRIPTIONS, Band, Description, crowding, held_points, retraction_pairs
from fdm.errors import SceneError
from fdm.lubrication import Lubrication

R, H = 0.05, 0.01                        # R/h = 5 on 100x100: wide max(2.5 h, R/2) = 2.5 h, narrow 1.5 h
CROWDED = DESCRIPTIONS["ring1.25_c1.5"]


def _row(third_gap_h, description=CROWDED, lubrication=None):
    """Disks i, j 0.5 h apart on the x axis and a third, k, `third_gap_h` beyond j (None: absent)."""
    xs = [-R - 0.25 * H, R + 0.25 * H]
    if third_gap_h is not None:
        xs.append(xs[1] + 2 * R + third_gap_h * H)
    return fdm.scenes.box([(x, 0.0) for x in xs], radius=R, grid=100, compute=(),
                          lubrication=lubrication or False).replace(description=description)


def test_crowding_follows_the_second_neighbour_and_sets_the_band_between_wide_and_narrow():
    """j's second neighbour k at 2 h is inside j's 2.5 h band: crowded (band 1.5 h); at 5 h, twice
    the band: isolated (2.5 h); at 3.75 h, halfway (2 h). i has one neighbour only, but its pair
    with j takes j's crowding."""
    assert CROWDED.band == Band(2.5, 0.5, crowded=Band(1.5, 0.25))
    for gap_k, s, w in ((2.0, 1.0, 1.5), (3.75, 0.5, 2.0), (5.0, 0.0, 2.5), (None, 0.0, 2.5)):
        sc = _row(gap_k)
        np.testing.assert_allclose(crowding(sc, CROWDED.band, [0], [1]), [s], atol=1e-12)
        i, j, width = retraction_pairs(sc, CROWDED.band)
        pair = (i == 0) & (j == 1)
        np.testing.assert_allclose(width[pair] / H, [w], atol=1e-9)
    # the paper's ring has no crowded band: the same row, the wide band alone
    assert np.all(crowding(_row(2.0, DESCRIPTIONS["ring"]), DESCRIPTIONS["ring"].band, [0], [1]) == 0.0)


def test_the_points_move_continuously_as_a_third_disk_closes_in():
    """The band narrows linearly with the crowding, so the retracted points of j move by a small
    fraction of h for each 0.02 h step of k (a switch of band would jump them by about 1 h)."""
    prev, jumps = None, []
    for gap_k in np.arange(6.0, 1.5, -0.02):
        pts = held_points(_row(gap_k), retract=CROWDED.band).points
        if prev is not None and len(pts) == len(prev):
            jumps.append(np.abs(pts - prev).max() / H)
        prev = pts
    assert len(jumps) > 200 and max(jumps) < 0.05, max(jumps)


def test_a_crowded_description_solves_as_its_wide_sibling_alone_and_its_narrow_one_in_a_cluster():
    """With the table model: the free pair alone is solved exactly as by the description of the
    wide band (ring1.25), and a row of three disks 0.5 h apart (both pairs crowded) exactly as by
    the description of the narrow band (ring1.25_b1.5), tables included."""
    lub = Lubrication(model="table")
    for third, sibling in ((None, "ring1.25"), (0.5, "ring1.25_b1.5")):
        mine = fdm.solve(_row(third, lubrication=lub), keep_fields=False).rigid
        theirs = fdm.solve(_row(third, DESCRIPTIONS[sibling], lubrication=lub), keep_fields=False).rigid
        np.testing.assert_allclose(mine, theirs, rtol=1e-9, atol=1e-12 * np.abs(theirs).max())
    # and not as the other sibling: the band matters here
    other = fdm.solve(_row(0.5, DESCRIPTIONS["ring1.25"], lubrication=lub), keep_fields=False).rigid
    assert np.abs(mine - other).max() > 1e-3 * np.abs(other).max()


def test_the_crowded_band_is_refused_half_given_or_without_tables():
    with pytest.raises(SceneError, match="give crowded_retract and crowded_retract_radius together"):
        Description("x", ring_density=1.25, crowded_retract=1.5)
    with pytest.raises(SceneError, match="crowded_retract must be > 0"):
        Description("x", crowded_retract=0.0, crowded_retract_radius=0.25)
    odd = Description("odd", ring_density=1.1, crowded_retract=1.5, crowded_retract_radius=0.25)
    with pytest.raises(SceneError, match="no named description holds its points"):
        _row(0.5, odd, lubrication=Lubrication(model="table"))
    from cases.near_contact_table import measure_description

    with pytest.raises(SceneError, match="blends the tables of 'ring1.25' and 'ring1.25_b1.5'"):
        measure_description(CROWDED)


def test_a_scene_file_sets_the_crowded_band(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('[domain]\nnx = 40\nny = 40\n[[particles]]\ncentre = [0.0, 0.0]\nradius = 0.1\n'
                 '[description]\nname = "ring1.25"\ncrowded_retract = 1.5\ncrowded_retract_radius = 0.25\n')
    from fdm.io import read_scene

    d = read_scene(str(f)).description
    assert d.band == Band(2.5, 0.5, crowded=Band(1.5, 0.25)) and d.sibling(d.band.crowded).name == "ring1.25_b1.5"
