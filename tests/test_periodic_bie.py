"""The boundary-integral reference for the square array (`bfm_reference.periodic_bie`):
its periodic Stokeslet (Ewald-independent, periodic, divergence-free, continuous minus the free
one), its exponential convergence in the number of points, and its dilute limit against the
published expansion of Hasimoto (1959) / Sangani & Acrivos (1982),

    F / (eta U) = 4 pi / (-ln(phi)/2 - 0.738 + phi - 0.887 phi^2 + 2.039 phi^3 + ...),

whose coefficients are printed to three decimals (tolerances: that rounding, said per test). The
comparison with the finite-element reference is in tests/test_periodic.py."""
import math

import numpy as np
import pytest

from bfm_reference.periodic_bie import BIE_SPLIT, _fourier_between, drag, stokeslet
from fdm.errors import SceneError

PTS = np.array([[0.31, -0.12], [-0.45, 0.27], [0.05, 0.49], [0.2, 0.2]])


def test_stokeslet_does_not_depend_on_the_ewald_split():
    """Measured agreement of xi = 2, 3, 4: 4e-17 absolute (values ~0.05)."""
    g = [np.array(stokeslet(PTS[:, 0], PTS[:, 1], xi=xi, n_images=5, n_modes=12)) for xi in (2.0, 3.0, 4.0)]
    assert np.abs(g[0] - g[1]).max() < 1e-13 and np.abs(g[2] - g[1]).max() < 1e-13
    # the split `drag` uses (nearest images only, modes as one matrix product) on one point set
    x, y = PTS[:, 0] * 0.98, PTS[:, 1] * 0.98
    dx, dy = x[:, None] - x[None, :], y[:, None] - y[None, :]
    fast = np.array(stokeslet(dx, dy, xi=BIE_SPLIT["xi"], n_images=BIE_SPLIT["n_images"], n_modes=0,
                             minus_free=True)) + \
        np.array(_fourier_between(x, y, BIE_SPLIT["xi"], BIE_SPLIT["n_modes"]))
    assert np.abs(fast - np.array(stokeslet(dx, dy, minus_free=True))).max() < 1e-13


def test_stokeslet_is_periodic_symmetric_and_divergence_free():
    g = np.array(stokeslet(PTS[:, 0], PTS[:, 1]))
    for shift in ((1.0, 0.0), (0.0, -1.0), (2.0, 1.0)):
        assert np.abs(np.array(stokeslet(PTS[:, 0] + shift[0], PTS[:, 1] + shift[1])) - g).max() < 1e-12
    assert np.abs(np.array(stokeslet(-PTS[:, 0], -PTS[:, 1])) - g).max() < 1e-13     # even in x
    # d_i G_ij = 0 by central differences (error O(e^2) ~ 1e-10 at e = 1e-5)
    e = 1e-5
    gxp, gxm = (np.array(stokeslet(PTS[:, 0] + s, PTS[:, 1])) for s in (e, -e))
    gyp, gym = (np.array(stokeslet(PTS[:, 0], PTS[:, 1] + s)) for s in (e, -e))
    div_x = (gxp[0] - gxm[0] + gyp[1] - gym[1]) / (2 * e)        # d_x G_xx + d_y G_yx
    div_y = (gxp[1] - gxm[1] + gyp[2] - gym[2]) / (2 * e)        # d_x G_xy + d_y G_yy
    scale = np.abs(gxp[0] - gxm[0]).max() / (2 * e)
    assert np.abs(div_x).max() < 1e-6 * scale and np.abs(div_y).max() < 1e-6 * scale


def test_minus_free_is_the_periodic_minus_the_free_stokeslet_and_finite_at_zero():
    x, y = PTS[:, 0] * 0.1, PTS[:, 1] * 0.1
    r2 = x * x + y * y
    free = np.array([(-0.5 * np.log(r2) + x * x / r2), x * y / r2, (-0.5 * np.log(r2) + y * y / r2)]) / (4 * math.pi)
    assert np.abs(np.array(stokeslet(x, y)) - free - np.array(stokeslet(x, y, minus_free=True))).max() < 1e-12
    near = np.array(stokeslet(np.array([1e-7]), np.array([0.0]), minus_free=True))
    at0 = np.array(stokeslet(np.array([0.0]), np.array([0.0]), minus_free=True))
    assert np.all(np.isfinite(at0)) and np.abs(near - at0).max() < 1e-9


def test_drag_converges_exponentially_in_the_number_of_points():
    """phi = 0.7 (gap 0.056): successive differences 64 -> 128 -> 256 -> 512 measured 1.7e2, 7.8e-2,
    2.7e-8: each doubling gains more than a factor 1e3 (an algebraic rule would gain 2-16)."""
    v = [drag(0.7, n)[0] for n in (64, 128, 256, 512)]
    d = np.abs(np.diff(v))
    assert d[1] < 1e-3 * d[0] and d[2] < 1e-5 * d[1], d


def test_dilute_limit_reproduces_the_published_expansion():
    """C(phi) = -ln(phi)/2 + phi - 4 pi eta U / F tends to Hasimoto's 0.738 (measured 0.7381680);
    the rest, fitted as a phi^2 + b phi^3 + c phi^4 on phi = 0.005, 0.01, 0.02, gives a = -0.88714
    and b = 2.0384 against the printed -0.887 and 2.039 (b within 2e-3: its fit moves by 1e-3 with
    the phi chosen)."""
    c0 = -0.5 * math.log(1e-6) + 1e-6 - 4 * math.pi / drag(1e-6, 64)[0]
    assert abs(c0 - 0.738) <= 0.0005
    ph = np.array([0.005, 0.01, 0.02])
    r = 4 * math.pi / np.array([drag(p, 64)[0] for p in ph]) - (-0.5 * np.log(ph) - c0 + ph)
    a, b, _ = np.linalg.solve(np.stack([ph ** 2, ph ** 3, ph ** 4], 1), r)
    assert abs(a + 0.887) <= 0.0005 and abs(b - 2.039) <= 2e-3, (a, b)


@pytest.mark.parametrize("kw, match", [({"phi": 0.8}, "phi must be in"), ({"phi": 0.0}, "phi must be in"),
                                       ({"phi": 0.3, "n_points": 33}, "even integer")])
def test_bad_input(kw, match):
    with pytest.raises(SceneError, match=match):
        drag(**kw)
