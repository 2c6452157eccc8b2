"""Ring retraction of the near-contact model 'table' (`fdm.description.retract_points`):
what it moves, that it moves continuously, and that it makes the grid's squeeze resistance of a
close pair independent of the grid alignment (the reason it exists)."""
from __future__ import annotations

import numpy as np
import pytest

import fdm
from fdm.lubrication import Lubrication, retraction_band
from fdm.description import held_points as ring
from fdm.description import in_band
from fdm.scene import Box, Particle, Scene

R, H = 0.03, 0.01


def _scene(gap, angle=0.0, offset=(0.0, 0.0), third=True, lub=None, squeeze=False):
    n = np.array([np.cos(np.radians(angle)), np.sin(np.radians(angle))])
    m, d = np.array(offset) * H, R + 0.5 * gap
    v = tuple(0.5 * n) if squeeze else (0.0, 0.0)
    ps = [Particle(centre=tuple(m - d * n), radius=R, velocity=v),
          Particle(centre=tuple(m + d * n), radius=R, velocity=tuple(-np.array(v)))]
    if third:
        ps.append(Particle(centre=(0.0, 0.3), radius=R))
    return Scene(description="ring", domain=Box(nx=100, ny=100), eps=0.0 if squeeze else 0.5, particles=tuple(ps), lubrication=lub)


def test_only_points_within_the_band_move_inwards_and_stay_inside():
    w = 3.0
    sc = _scene(0.5 * H)
    a, b = ring(sc), ring(sc, retract=w)
    moved = np.hypot(*(a.points - b.points).T) > 0
    assert moved.any() and not moved[a.owner == 2].any()          # the far particle keeps its ring
    c = sc.centres
    for i, j in ((0, 1), (1, 0)):
        own = a.owner == i
        dist = np.hypot(*(a.points[own] - c[j]).T) - R          # distance to the other surface
        assert np.array_equal(moved[own], dist < w * H)
        rb = np.hypot(*(b.points[own] - c[i]).T)
        assert np.all(rb <= R * (1 + 1e-12)) and np.all(rb >= 0.5 * R * (1 - 1e-12))
        new = np.hypot(*(b.points[own][moved[own]] - c[j]).T) - R
        assert np.all((new >= w * H * (1 - 1e-9)) | np.isclose(rb[moved[own]], 0.5 * R))
    assert np.array_equal(ring(_scene(3.5 * H)).points, ring(_scene(3.5 * H), retract=w).points)


def test_the_unheld_band_is_where_the_points_moved_and_has_the_lens_area():
    """`in_band` (a distance test) marks the circle points `retract_points` (a ray intersection)
    moves, and the masked disk rule of the fluid/particle split integrates the lens
    P_0 cap {|x - X_1| < R + w} (circle-circle intersection area) within 1% (measured
    -0.1% at 2 h, +0.5% at 1.6 h; the lens stays outside 0.5 R there)."""
    from fdm.quadrature import disk_rule

    for gap in (0.5, 1.6, 2.0):
        sc = _scene(gap * H)
        a, b = ring(sc), ring(sc, retract=3.0)
        moved = np.hypot(*(a.points - b.points).T) > 0
        assert moved.any() and np.array_equal(in_band(sc, 3.0, a.points, a.owner), moved)
    for gap in (1.6, 2.0):
        sc = _scene(gap * H)
        fs = fdm.Solver(sc).fixed
        P, W = disk_rule(fs.grid.xlines, fs.grid.ylines, sc.centres[0], R)
        m = in_band(sc, 3.0, P, np.zeros(len(W), int))
        r1, r2, d = R, R + 3.0 * H, 2 * R + gap * H
        lens = (r1 ** 2 * np.arccos((d * d + r1 * r1 - r2 * r2) / (2 * d * r1))
                + r2 ** 2 * np.arccos((d * d + r2 * r2 - r1 * r1) / (2 * d * r2))
                - 0.5 * np.sqrt((-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2)))
        assert W[m].sum() == pytest.approx(lens, rel=0.01)
    assert not in_band(_scene(3.5 * H), 3.0, a.points, a.owner).any()


def test_the_band_widens_with_the_radius_where_half_a_radius_exceeds_3_h():
    """Band(3, 0.5) = max(3 h, R / 2): at R/h = 10 (R = 0.05 on 200x200) a pair 4 h apart is
    retracted (band 5 h), with a fixed 3 h band it is not; at R/h = 3 both are 3 h."""
    from fdm.description import Band

    h = 1.0 / 200
    d = 0.05 + 2.0 * h
    sc = Scene(description="ring", domain=Box(nx=200, ny=200), eps=0.5, particles=(Particle(centre=(-d, 0.0), radius=0.05),
                                                              Particle(centre=(d, 0.0), radius=0.05)))
    base = ring(sc).points
    assert np.array_equal(ring(sc, retract=3.0).points, base)
    moved = np.hypot(*(ring(sc, retract=Band(3.0, 0.5)).points - base).T) > 0
    assert moved.sum() >= 2
    assert retraction_band(Scene(description="ring", lubrication=Lubrication(model="grid"))) == Band(2.5, 0.5)
    assert Band(3.0, 0.5).width(3.0) == 3.0 and Band(3.0, 0.5).width(10.0) == 5.0


def test_retraction_is_continuous_in_the_gap():
    gaps = np.linspace(3.2, 2.8, 9) * H              # across the band edge w = 3 h
    pts = [ring(_scene(g, third=False), retract=3.0).points for g in gaps]
    base = [ring(_scene(g, third=False)).points for g in gaps]
    steps = [np.abs((p1 - b1) - (p0 - b0)).max() for p0, p1, b0, b1 in zip(pts, pts[1:], base, base[1:])]
    assert max(steps) < 0.1 * H                      # no jump: displacement grows from zero


def _squeeze_force(gap, angle, offset, lub):
    res = fdm.solve(_scene(gap, angle, offset, third=False, lub=lub, squeeze=True))
    n = np.array([np.cos(np.radians(angle)), np.sin(np.radians(angle))])
    f = res.fields["forces"]
    return 0.5 * float((f[1] - f[0]) @ n)


@pytest.mark.slow
@pytest.mark.parametrize("gap_h", [0.1])
def test_retracted_rings_resolve_a_close_pair_alike_in_every_alignment(gap_h):
    """Measured (reports/near_contact_table.md): with the paper's rings the squeeze force of one
    pair at 0.25 h differs by 11% of the reference between these two alignments (80.8 vs 106.5,
    F_ref 224), at 0.1 h by 25% of it; retracted (by 3 h, and by the default 2.5 h), by under 1%."""
    import bfm_reference

    ref = bfm_reference.solve(_scene(gap_h * H, third=False, squeeze=True), h_surface=R / 10, order=3,
                              estimate=False)
    f_ref = 0.5 * float(ref.info["particle_forces"][1][0] - ref.info["particle_forces"][0][0])
    al = [(0.0, (0.0, 0.0)), (0.0, (0.37, 0.21))]
    paper = [_squeeze_force(gap_h * H, a, o, None) for a, o in al]
    grid = [_squeeze_force(gap_h * H, a, o, Lubrication(model="grid")) for a, o in al]
    assert abs(paper[0] - paper[1]) > 0.1 * f_ref
    assert abs(grid[0] - grid[1]) < 0.01 * f_ref
