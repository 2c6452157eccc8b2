"""Gates of the lubrication correction (`fdm.lubrication`).

The analytic coefficients are checked against the boundary-fitted reference (prescribed motion,
quiescent fluid), the correction's algebra (symmetry, semi-definiteness, rigid-motion invariance,
cut-off continuity, cap) on its own, and the cut-off model's gate (free pair at gap = h on
100x100 within 5% of the reference) end to end.
"""
import functools

import numpy as np
import pytest

import bfm_reference
import fdm
from fdm.errors import SceneError
from fdm.io import scene_from_dict
from fdm.lubrication import Lubrication, c_normal, c_tangential, cutoff_gap, pairs
from fdm.scene import Box, Particle, Scene
from fdm.scenes import box

#: the cut-off model, named (the default model is the table)
CUTOFF = Lubrication(model="cutoff")

R = 0.05
A_STAR = R / 2


def _moving_pair(gap, v1, w1):
    """Particle 1 moves with (v1, w1), particle 2 with (-v1, w1), quiescent box (eps = 0)."""
    d = R + gap / 2
    return Scene(description="ring", domain=Box(nx=10, ny=10), eps=0.0,
                 particles=(Particle(centre=(-d, 0.0), radius=R, velocity=v1, omega=w1),
                            Particle(centre=(d, 0.0), radius=R, velocity=(-v1[0], -v1[1]), omega=w1)))


@functools.lru_cache(maxsize=None)
def _reference(gap, v1, w1, order=3):
    """Reference solve of `_moving_pair` on h_surface = R/10 (cached: the thin-gap check and
    the squeeze asymptotics share the gap 0.0005 solve)."""
    return bfm_reference.solve(_moving_pair(gap, v1, w1), h_surface=R / 10, order=order, estimate=False)


@pytest.mark.slow
def test_reference_resolves_a_thin_gap():
    """The reference refines a gap of 0.01 R (the thinnest of the asymptotic test) to gap/2: its
    squeeze force changes by less than 1e-3 from P3 to P4 on that mesh (measured 5.7e-5; 2.1e-4
    at 0.02 R), so it can check the coefficients."""
    f3 = _reference(0.0005, (0.5, 0.0), 0.0).info["particle_forces"][0][0]
    f4 = _reference(0.0005, (0.5, 0.0), 0.0, order=4).info["particle_forces"][0][0]
    assert abs(f3 / f4 - 1) < 1e-3, (f3, f4)


@pytest.mark.parametrize("mode", ["squeeze", pytest.param("shear", marks=pytest.mark.slow),
                                  pytest.param("rotation", marks=pytest.mark.slow)])
def test_asymptotic_coefficients_match_the_reference(mode):
    """The reference force/torque divided by the analytic coefficient tends to 1 as the gap
    closes, and its distance from 1 shrinks at the order of the next term of the expansion
    (squeeze: relative O(delta); shear and rotation: relative O(delta^(1/2))). Measured orders
    1.00, 0.47, 0.56; the gate (within 0.25 of the expansion's order) is already about the
    measured order minus 0.3 or tighter (lower ends 0.75, 0.25, 0.25)."""
    gaps = (0.002, 0.0005)
    ratios = []
    for gap in gaps:
        if mode == "squeeze":       # closing speed 1
            res = _reference(gap, (0.5, 0.0), 0.0)
            value, coef = -res.info["particle_forces"][0][0], c_normal(gap, A_STAR, 1.0)
        elif mode == "shear":       # tangential surface-speed difference 1, S = 0
            res = _reference(gap, (0.0, 0.5), 0.0)
            value, coef = -res.info["particle_forces"][0][1], c_tangential(gap, A_STAR, 1.0)
        else:                       # both rotate with omega = 1: Delta = -2 R, torque 2 R^2 c_t
            res = _reference(gap, (0.0, 0.0), 1.0)
            value, coef = -np.ravel(res.info["particle_torques"])[0], 2 * R * R * c_tangential(gap, A_STAR, 1.0)
        ratios.append(value / coef)
    dev = np.array(ratios) - 1.0
    assert np.all(dev > 0), ratios          # the regular part adds to the singular one
    order = np.log(dev[0] / dev[1]) / np.log(gaps[0] / gaps[1])
    expected = 1.0 if mode == "squeeze" else 0.5
    assert abs(order - expected) < 0.25, (ratios, order)
    assert dev[1] < (0.03 if mode == "squeeze" else 0.1), ratios


def _random_pair_blocks(seed=0):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(5):
        r1, r2 = rng.uniform(0.03, 0.06, 2)
        ang = rng.uniform(0, 2 * np.pi)
        n = np.array([np.cos(ang), np.sin(ang)])
        gap = rng.uniform(0.001, 0.01)
        c1 = rng.uniform(-0.2, 0.2, 2)
        c2 = c1 + (r1 + r2 + gap) * n
        sc = Scene(description="ring", domain=Box(nx=100, ny=100), lubrication=Lubrication(model="cutoff", tangential=True),
                   particles=(Particle(centre=tuple(c1), radius=r1, free=True),
                              Particle(centre=tuple(c2), radius=r2, free=True)))
        out.append((sc, pairs(sc)))
    return out


def test_blocks_are_symmetric_semidefinite_and_rigid_motion_invariant():
    for sc, pc in _random_pair_blocks():
        assert pc.n_pairs == 1
        B = pc.blocks[0]
        assert np.allclose(B, B.T, rtol=0, atol=1e-12 * np.abs(B).max())
        ev = np.linalg.eigvalsh(B)
        assert ev.min() > -1e-12 * ev.max()
        assert np.sum(ev > 1e-9 * ev.max()) == 3          # squeeze, shear, rotation modes
        c = sc.centres
        pivot = np.array([0.3, -0.1])
        for U, om in (((1.0, -2.0), 0.0), ((0.0, 0.0), 1.0), ((0.5, 0.2), -3.0)):
            q = np.concatenate([[U[0] - om * (c[k, 1] - pivot[1]), U[1] + om * (c[k, 0] - pivot[0]), om]
                                for k in range(2)])
            assert np.abs(B @ q).max() < 1e-10 * np.abs(B).max() * np.abs(q).max(), (U, om)


# Hand values for an equal pair R = 0.05 (a* = R/2, 2 a* = 0.05) on 100x100 (h = 0.01), eta = 1,
# from the formulas of the `fdm.lubrication` docstring (re-derived: gap profile
# delta + s^2/(2 a*), Reynolds flux V s, F = 12 eta V int s^2/h^3 ds = (3 pi/2) eta (2a*/delta)^1.5 V):
#   c_n(delta) = (3 pi / 2) (0.05 / delta)^(3/2)
#   default cut-off: c_n(delta_c) = beta eta 2 a* / h = 5 * 5 = 25, so
#   delta_c = 0.05 (3 pi / 50)^(2/3) = 0.0164375626 (1.64 h)
C_N_0004 = 208.26013772617        # c_n(0.004) = (3 pi / 2) 12.5^1.5
C_N_CAP = 13328.648814475         # c_n(0.01 a*) = c_n(2.5e-4) = (3 pi / 2) 200^1.5
DELTA_C = 0.016437562597676       # delta_c above
CUT_VALUE = 25.0                  # c_n(delta_c)


def test_coefficients_match_hand_values_and_the_wall_limit():
    assert c_normal(0.004, A_STAR, 1.0) == pytest.approx(C_N_0004, rel=1e-12)
    assert c_normal(0.004, A_STAR, 3.0) == pytest.approx(3 * C_N_0004, rel=1e-12)    # linear in eta
    # cylinder next to a plane (a2 -> inf, a* -> a): 3 sqrt(2) pi (a/delta)^(3/2), here a/delta = 50
    assert c_normal(0.001, R, 1.0) == pytest.approx(3 * 2 ** 0.5 * np.pi * 50 ** 1.5, rel=1e-12)
    # tangential: pi (2 a*/delta)^(1/2) = pi sqrt(12.5); wall limit of the translation force
    # 2 c_t = 2 sqrt(2) pi (a/delta)^(1/2)
    assert c_tangential(0.004, A_STAR, 1.0) == pytest.approx(11.107207345395915, rel=1e-12)
    assert 2 * c_tangential(0.001, R, 1.0) == pytest.approx(2 * 2 ** 0.5 * np.pi * 50 ** 0.5, rel=1e-12)
    assert cutoff_gap(Lubrication(model="cutoff"), A_STAR, 0.01) == pytest.approx(DELTA_C, rel=1e-12)
    # the 2/3 power: a grid twice as fine has a cut-off 2^(2/3) h / 2 smaller in units of h
    assert cutoff_gap(Lubrication(model="cutoff"), A_STAR, 0.005) == pytest.approx(DELTA_C / 2 ** (2 / 3), rel=1e-12)
    assert cutoff_gap(Lubrication(model="cutoff", cutoff=2.5), A_STAR, 0.01) == pytest.approx(0.025, rel=1e-12)
    assert cutoff_gap(Lubrication(model="series"), A_STAR, 0.01) == pytest.approx(0.08, rel=1e-12)


def test_correction_vanishes_continuously_at_the_cutoff_and_is_capped_in_overlap():
    """Squeeze entry of the block = c_n(gap) - c_n(delta_c) below the cut-off, the hand values above."""

    def block(gap, **kw):
        d = R + gap / 2
        sc = box([(-d, 0.0), (d, 0.0)], description="ring", radius=R, grid=100, allow_overlap=gap <= 0,
                 lubrication=Lubrication(model="cutoff", **kw))
        pc = pairs(sc)
        return pc.blocks[0] if pc.n_pairs else np.zeros((6, 6))

    assert np.all(block(DELTA_C * (1 + 1e-9)) == 0)
    near = np.abs(block(DELTA_C * (1 - 1e-6))).max()
    assert 0 < near < 1e-4 * np.abs(block(0.5 * DELTA_C)).max()
    # n = e_x: the block is c (e1 - e4)(e1 - e4)^T
    B = block(0.004, tangential=False)
    assert B[0, 0] == pytest.approx(C_N_0004 - CUT_VALUE, rel=1e-9)
    assert B[0, 3] == pytest.approx(-(C_N_0004 - CUT_VALUE), rel=1e-9)
    assert np.count_nonzero(B) == 4
    assert block(0.012, cutoff=1.0)[0, 0] == 0 and block(0.012, cutoff=1.3)[0, 0] > 0
    # contact and overlap: the value at the cap gap min_gap a* = 2.5e-4, finite
    assert np.array_equal(block(0.0), block(-0.004))       # the same capped numbers (no solve involved)
    assert np.all(np.isfinite(block(-0.004, tangential=True)))
    assert block(-0.004, tangential=False)[0, 0] == pytest.approx(C_N_CAP - CUT_VALUE, rel=1e-9)


def test_series_model_limits_and_continuity():
    """'series': B = c_n^2 / (c_n + G) minus B at 8 h, G = beta eta 2 a* / h = 25; B -> c_n - G at
    contact. Hand values: c_n(0.003) = (3 pi/2)(50/3)^1.5 = 320.6375, B = 297.4457;
    c_n(0.08) = (3 pi/2) 0.625^1.5 = 2.32842, B = 0.198385; c_n(3e-4) = (3 pi/2)(500/3)^1.5 =
    10139.447, B = 10114.508 (= c_n - G + G^2/(c_n + G))."""

    def entry(gap):
        d = R + gap / 2
        pc = pairs(box([(-d, 0.0), (d, 0.0)], description="ring", radius=R, grid=100, lubrication=Lubrication(model="series")))
        return pc.blocks[0][0, 0] if pc.n_pairs else 0.0

    assert entry(0.003) == pytest.approx(297.24732609733, rel=1e-9)
    assert entry(0.08 * (1 + 1e-9)) == 0 and 0 < entry(0.08 * (1 - 1e-6)) < 1e-6
    # near contact the series form is the analytic resistance minus the grid's ceiling
    assert entry(3e-4) == pytest.approx(10114.309794239, rel=1e-9)
    assert entry(3e-4) == pytest.approx(10139.447 - 25.0 - 0.198385, rel=1e-5)       # G^2/c_n = 6e-6
    with pytest.raises(SceneError):
        Lubrication(model="spline")


def test_far_apart_pairs_are_unchanged():
    """Beyond the cut-off the linear system is the same bit for bit (the solutions then agree to
    round-off only, PARDISO is not bit-reproducible between calls)."""
    from fdm import lubrication
    from fdm.assemble import build_system, fixed_system
    from fdm.description import held_points as ring

    d = R + 0.02                                           # gap 0.04 = 2 h on 50x50 > cut-off
    sc_off = box([(-d, 0.0), (d, 0.0)], description="ring", radius=R, grid=50, compute=("bulk",))
    sc_on = box([(-d, 0.0), (d, 0.0)], description="ring", radius=R, grid=50, compute=("bulk",), lubrication=CUTOFF)
    systems = [build_system(fixed_system(sc), sc, ring(sc), lubrication.rigid_block(sc, lubrication.pairs(sc)))
               for sc in (sc_off, sc_on)]
    assert (systems[0].U != systems[1].U).nnz == 0 and np.array_equal(systems[0].b, systems[1].b)
    off = fdm.solve(sc_off, keep_fields=False)
    on = fdm.solve(sc_on, keep_fields=False)
    assert on.info["n_lubrication_pairs"] == 0
    assert np.allclose(on.rigid, off.rigid, rtol=1e-10, atol=1e-14)
    assert off.lubrication_stress is None and np.all(on.lubrication_stress == 0)


@pytest.fixture(scope="module")
def gate():
    """Free pair R = 0.05 at gap = h on 100x100 (the cut-off model's gate)."""
    d = R + 0.005
    ref = bfm_reference.solve(box([(-d, 0.0), (d, 0.0)], description="ring", radius=R, grid=100), h_surface=R / 10, order=3, estimate=False)
    off = fdm.solve(box([(-d, 0.0), (d, 0.0)], description="ring", radius=R, grid=100, compute=("bulk",)), keep_fields=False)
    on = fdm.solve(box([(-d, 0.0), (d, 0.0)], description="ring", radius=R, grid=100, compute=("bulk",), lubrication=CUTOFF))
    vsep = [r.rigid[1, 0] - r.rigid[0, 0] for r in (ref, off, on)]
    return ref, off, on, vsep


def test_separation_velocity_at_gap_h_within_5_percent(gate):
    _, _, on, (v_ref, v_off, v_on) = gate
    assert on.info["n_lubrication_pairs"] == 1
    assert v_off / v_ref - 1 > 0.3          # the under-resolved gap the correction is for
    assert abs(v_on / v_ref - 1) < 0.05, (v_on, v_ref)


def test_lubrication_stress_is_the_pair_stresslet_carried_by_the_multipliers(gate):
    """Eq. (25) contains the pair stresslet through the net multiplier force of each particle:
    (1/A) sum_i (sum of lambda of i) X_i^T equals (1/A) sum_pairs r_ij F_ij."""
    _, _, on, _ = gate
    A = on.scene.area
    from_lambda = np.einsum("ki,kj->ij", on.fields["forces"], on.scene.centres) / A
    assert np.allclose(on.lubrication_stress, from_lambda, rtol=1e-6, atol=1e-12)
    assert on.lubrication_stress[0, 0] > 0          # resisting separation raises sigma_xx
    F = on.fields["lubrication_force"]
    assert np.allclose(F[0], -F[1]) and F[0, 0] > 0  # equal and opposite, pulling 1 towards 2
    # by hand: squeeze only, n = e_x, c = c_n(0.01) - c_n(delta_c) = (3 pi/2) 5^1.5 - 25 = 27.68611;
    # force on 1 = c (U_2 - U_1) e_x, arm X_2 - X_1 = 2 R + h = 0.11, A = 1
    vsep = on.rigid[1, 0] - on.rigid[0, 0]
    assert F[0, 0] == pytest.approx(27.68611048280545 * vsep, rel=1e-9)
    assert on.lubrication_stress[0, 0] == pytest.approx(27.68611048280545 * vsep * 0.11 / A, rel=1e-9)
    assert np.abs(on.lubrication_stress.ravel()[1:]).max() < 1e-12 * on.lubrication_stress[0, 0]


def test_overlapping_pair_with_correction_solves():
    d = R - 0.00125
    res = fdm.solve(box([(-d, 0.0), (d, 0.0)], description="ring", radius=R, grid=100, compute=("bulk",), allow_overlap=True,
                        lubrication=CUTOFF), keep_fields=False)
    assert res.residual < 1e-8 and np.all(np.isfinite(res.rigid)) and np.all(np.isfinite(res.bulk_stress))
    assert res.info["n_lubrication_pairs"] == 1


def test_tangential_modes_are_off_by_default_and_can_be_switched_on():
    d = R + 0.002
    sc = box([(-d, 0.0), (d, 0.0)], description="ring", radius=R, grid=100, lubrication=CUTOFF)
    assert np.linalg.matrix_rank(pairs(sc).blocks[0]) == 1                  # squeeze only
    sc = box([(-d, 0.0), (d, 0.0)], description="ring", radius=R, grid=100, lubrication=Lubrication(model="cutoff", tangential=True))
    assert np.linalg.matrix_rank(pairs(sc).blocks[0]) == 3


def test_scene_file_switches_it_on_and_rejects_bad_settings():
    base = {"domain": {"kind": "box", "n": 20},
            "particles": [{"centre": [-0.06, 0.0], "radius": 0.05, "free": True},
                          {"centre": [0.06, 0.0], "radius": 0.05, "free": True}]}
    assert scene_from_dict(base).lubrication is None
    sc = scene_from_dict({**base, "lubrication": {"enabled": True, "model": "cutoff", "cutoff": 2.0}})
    assert sc.lubrication == Lubrication(model="cutoff", cutoff=2.0)
    assert scene_from_dict({**base, "lubrication": {"enabled": False, "model": "cutoff", "cutoff": 2.0}}).lubrication is None
    for bad in ({"cutoff": -1.0}, {"min_gap": 0.0}, {"cutof": 1.0}, {"tangential": "yes"},
                {"grid_resistance": float("nan")}):
        with pytest.raises(SceneError):
            scene_from_dict({**base, "lubrication": {"enabled": True, "model": "cutoff", **bad}})
    with pytest.raises(SceneError):
        box([(0.0, 0.0)], lubrication="on")


def test_default_model_is_the_table_and_the_cutoff_needs_its_model_named():
    """`Lubrication()`, `lubrication=True` and `[lubrication] enabled = true` all mean the table
    model; a cut-off given without its model, or a scene outside the table's R/h
    range, is refused with the alternatives named."""
    assert Lubrication().model == "table"
    d = R + 0.002
    assert box([(-d, 0.0), (d, 0.0)], description="ring", radius=R, grid=100, lubrication=True).lubrication == Lubrication(model="table")
    base = {"domain": {"kind": "box", "n": 100},
            "particles": [{"centre": [-d, 0.0], "radius": R, "free": True},
                          {"centre": [d, 0.0], "radius": R, "free": True}]}
    assert scene_from_dict({**base, "lubrication": {"enabled": True}}).lubrication.model == "table"
    with pytest.raises(SceneError, match="applies to the models 'cutoff' and 'series'"):
        Lubrication(cutoff=2.0)
    with pytest.raises(SceneError, match="applies to the models 'cutoff' and 'series'"):
        scene_from_dict({**base, "lubrication": {"enabled": True, "cutoff": 2.0}})
    # R/h = 0.05 * 20 = 1 is below the table (1.5 .. 10): refused, the other models named
    with pytest.raises(SceneError, match="model = 'cutoff' or 'series'"):
        box([(-0.06, 0.0), (0.06, 0.0)], radius=0.05, grid=20, lubrication=True)
    assert box([(-0.06, 0.0), (0.06, 0.0)], radius=0.05, grid=20, lubrication=CUTOFF).lubrication.model == "cutoff"


def test_every_shipped_case_with_lubrication_names_its_model():
    """A shipped case file with lubrication names its model: the physics of its stored run must
    not depend on what `enabled = true` alone means."""
    import glob
    import tomllib

    named = {}
    for path in sorted(glob.glob("cases/*.toml")):
        with open(path, "rb") as f:
            d = tomllib.load(f)
        for lub in (d.get("lubrication"), d.get("case", {}).get("lubrication")):
            if lub and lub.get("enabled", True):
                assert "model" in lub, f"{path}: [lubrication] without a model"
                named[path] = lub["model"]
    assert named == {"cases/suspension_150_lub.toml": "cutoff", "cases/viscosity_curve_table.toml": "table",
                     "cases/viscosity_curve_table_dilute.toml": "table", "cases/viscosity_curve_ring125.toml": "table"}
