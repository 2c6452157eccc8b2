"""The first PARDISO variant holds at scale.

The fixed fluid ordering moves the pressure unknowns that METIS eliminates before all of their
velocity neighbours (exact zero pivots) after them (`fdm.ordering.delay_zero_pivots`), and the
fixed-fluid path tries 1x1 diagonal pivoting first (`Pardiso.variant_order`): Bunch-Kaufman
ended at residual 4.8e-2 on the 300x300 box. The 300x300 solve itself is `slow`;
benchmarks/at_scale.py records it (benchmarks/baselines/at_scale.json).
"""
import numpy as np
import pytest
import scipy.sparse as sp

import fdm
from fdm import backends
from fdm.backends import Pardiso
from fdm.ordering import delay_zero_pivots, zero_pivots


def _saddle():
    """Upper triangle of [[K, B^T], [B, 0]]: velocities 0..3 (K SPD tridiagonal), pressures 4, 5
    (p4 couples to u0, u1; p5 to u2, u3)."""
    K = sp.diags([[4.0] * 4, [-1.0] * 3], [0, 1], shape=(4, 4))
    B = sp.csr_matrix(np.array([[1.0, -1.0, 0, 0], [0, 0, 1.0, -1.0]]))
    Z = sp.csr_matrix((np.zeros(2), (np.arange(2), np.arange(2))), shape=(2, 2))
    return sp.bmat([[K, B.T], [None, Z]], format="csr")


def test_zero_pivots_are_moved_after_their_latest_neighbour():
    F = _saddle()
    order = np.array([4, 0, 2, 1, 5, 3])            # p4 first (a zero pivot), p5 after u2 (fine)
    pos0 = np.empty(6, dtype=np.int64)
    pos0[order] = np.arange(6)
    assert zero_pivots(pos0, F) == 1
    pos = delay_zero_pivots(order, F)
    assert sorted(pos) == list(range(6)) and zero_pivots(pos, F) == 0
    new = np.argsort(pos)
    assert list(new) == [0, 2, 1, 4, 5, 3]           # p4 right after u1, its latest neighbour; the rest keep their order


def test_an_order_without_zero_pivots_is_kept():
    F = _saddle()
    order = np.array([0, 1, 4, 2, 3, 5])
    pos = delay_zero_pivots(order, F)
    assert list(np.argsort(pos)) == list(order)


def test_fixed_fluid_ordering_has_no_zero_pivots():
    s = fdm.Solver(fdm.scenes.paper_single(grid=40, nc=None))
    assert zero_pivots(s.fluid_positions, s.fixed.F) == 0


def test_variant_order_depends_on_the_ordering():
    """With a user ordering 1x1 diagonal pivoting (iparm 21 = 0) goes first and every variant
    tried before weighted matching keeps the ordering; PARDISO's own orderings keep
    Bunch-Kaufman first. Each order tries every variant once."""
    with_perm, own = Pardiso.variant_order(np.arange(3)), Pardiso.variant_order(None)
    assert Pardiso.variants[with_perm[0]][21] == 0 and Pardiso.takes_perm[with_perm[0]]
    assert Pardiso.variants[own[0]][21] == 1
    for o in (with_perm, own):
        assert sorted(o) == list(range(len(Pardiso.variants)))
        assert Pardiso.variants[o[-1]][13] == 1      # weighted matching (drops the ordering) last


def test_small_solve_takes_the_first_variant():
    before = backends.FALLBACKS["fallbacks"]
    r = fdm.solve(fdm.scenes.paper_single(grid=40, nc=None))
    assert r.residual < 1e-12 and r.info["variant"] == Pardiso.variant_order(np.arange(1))[0]
    assert backends.FALLBACKS["fallbacks"] == before


@pytest.mark.slow
def test_first_variant_holds_on_the_300_box():
    """800k unknowns, ~15 s and ~3 GB: with Bunch-Kaufman first the first variant ended at 4.8e-2."""
    before = backends.FALLBACKS["fallbacks"]
    r = fdm.solve(fdm.scenes.paper_single(grid=300, nc=None), keep_fields=False)
    assert r.residual < 1e-12
    assert backends.FALLBACKS["fallbacks"] == before
