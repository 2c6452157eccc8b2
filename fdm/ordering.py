"""Fill-reducing orderings of the saddle-point system that reuse the fixed fluid part.

97% of the unknowns (velocity and pressure on the fixed mesh) never change; only the
multiplier rows of Eq. (18) and the rigid unknowns of Eqs. (13)-(14) move with the particles.
So the fluid block is ordered once (METIS nested dissection, computed by PARDISO's own
analysis of the fixed block, `fluid_positions`) and every configuration only inserts its
multipliers into that ordering (`insert_multipliers`):

- multiplier row i goes right after the latest-ordered fluid unknown it touches: when it is
  eliminated, all of its fluid neighbours are, so its (zero) diagonal has become the nonzero
  Schur complement -c_i^T K^-1 c_i and PARDISO needs no perturbed pivot for it (the perturbed
  pivots of both orderings on the 150-particle Table 1 scene: `reports/performance.md`);
- rigid unknowns (couple to all multipliers of their particle) go last;
- the same rule holds in the fluid block itself: METIS leaves a few pressure unknowns ahead of
  all of their velocity neighbours (exact zero pivots: 2 on the 250x250 box, 55 on 300x300,
  21 on 400x400, 97 on the Table 1 mesh at h/2), and `delay_zero_pivots` moves each right
  after its latest neighbour.

On that scene the analysis is a fraction of that of METIS of the whole matrix each step, at
about the same numeric factorization cost and with the same answers to round-off (stage times
of both: `reports/performance.md`). Written by hand because no library inserts rows into an existing ordering.

Convention (checked against the factor size, the reverse reading needs 50x the memory):
PARDISO's ``perm`` array, returned (iparm 5 = 2) and taken (iparm 5 = 1), holds at 0-based
position k the 1-based ORIGINAL index of the unknown eliminated k-th.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

ORDERINGS = ("fixed-fluid", "metis-each-step", "amd-each-step")


def fluid_positions(F):
    """Elimination position of every fluid unknown under METIS of the fixed block `F`
    (upper triangle, CSR), zero pivots moved away (`delay_zero_pivots`): ``pos[j]`` = position
    of unknown j (computed once per mesh; the move costs ~1-2 s on 800k unknowns, METIS ~15 s)."""
    from .backends import Pardiso

    return delay_zero_pivots(Pardiso.analysis_order(F), F)


def _zero_rows(F):
    """(rows, indptr, cols): the zero-diagonal unknowns of the symmetric `F` (upper triangle,
    CSR) and, in CSR form, their neighbours (nonzero off-diagonal couplings, both triangles)."""
    F = sp.csr_matrix(F)
    n = F.shape[0]
    zero = F.diagonal() == 0
    rows = np.flatnonzero(zero)
    idx = np.full(n, -1, dtype=np.int64)
    idx[rows] = np.arange(rows.size)
    R = np.repeat(np.arange(n, dtype=np.int64), np.diff(F.indptr))
    C = F.indices.astype(np.int64)
    ok = (F.data != 0) & (R != C)
    up = ok & zero[R]                     # entries of a zero row (upper part)
    lo = ok & zero[C]                     # entries of a zero column (the lower part, mirrored)
    r = np.concatenate([idx[R[up]], idx[C[lo]]])
    c = np.concatenate([C[up], R[lo]])
    o = np.argsort(r, kind="stable")
    indptr = np.zeros(rows.size + 1, dtype=np.int64)
    np.cumsum(np.bincount(r, minlength=rows.size), out=indptr[1:])
    return rows, indptr, c[o]


def _neighbour_range(pos, rows, indptr, cols):
    """Earliest and latest position among the neighbours of each of `rows` (n and -1 when none)."""
    n = pos.size
    first = np.full(rows.size, n, dtype=np.int64)
    last = np.full(rows.size, -1, dtype=np.int64)
    has = np.diff(indptr) > 0
    if cols.size:
        p = pos[cols]
        first[has] = np.minimum.reduceat(p, indptr[:-1][has])
        last[has] = np.maximum.reduceat(p, indptr[:-1][has])
    return first, last


def delay_zero_pivots(order, F, max_passes=4):
    """Positions (``pos[j]``) of the elimination order `order` of the symmetric `F` (upper
    triangle, CSR) after moving every unknown with a zero diagonal that `order` eliminates
    before all of its neighbours to right after its latest-ordered neighbour.

    Such an unknown (a pressure node whose velocity neighbours all come later) meets an exact
    zero pivot, which PARDISO can only perturb (and then refines the solve, iparm 7 = 2).
    METIS of the Q2-Q1 block leaves a few of them: measured 2 on the 250x250 box, 55 on
    300x300, 21 on 400x400, 97 on the Table 1 mesh at h/2. Moved after its neighbours its pivot
    is the Schur complement -b^T K^-1 b < 0, the rule `insert_multipliers` uses for the
    multipliers. On the 300x300 box
    the perturbed pivots go from 56 to 1 (1x1 pivoting), the solve phase from 1.6 to 1.1 s,
    and the pressure level of the answer no longer drifts (bulk stress xx = -yy to 1e-8
    instead of 4e-6). This alone does not rescue Bunch-Kaufman there (`fdm.backends.Pardiso.
    tries`). Only these few unknowns move and all their couplings are local, so the fill
    does not change measurably (L: 123.5M nonzeros either way on 300x300).
    """
    n = F.shape[0]
    order = np.asarray(order, dtype=np.int64)
    pos = np.empty(n, dtype=np.int64)
    pos[order] = np.arange(n)
    rows, indptr, cols = _zero_rows(F)
    for _ in range(max_passes):
        first, last = _neighbour_range(pos, rows, indptr, cols)
        early = (pos[rows] < first) & (last >= 0)
        if not early.any():
            break
        key = 2 * pos
        key[rows[early]] = 2 * last[early] + 1
        pos[np.argsort(key, kind="stable")] = np.arange(n)
    return pos


def zero_pivots(pos, F):
    """Number of zero-diagonal unknowns of `F` that the positions `pos` eliminate before all
    of their neighbours (exact zero pivots; `delay_zero_pivots` leaves none)."""
    pos = np.asarray(pos, dtype=np.int64)
    rows, indptr, cols = _zero_rows(F)
    first, last = _neighbour_range(pos, rows, indptr, cols)
    return int(np.count_nonzero((pos[rows] < first) & (last >= 0)))


def insert_multipliers(pos, U, n_lam, n_rigid):
    """Elimination order (original index at each position, 0-based) of a configuration's
    system `U` whose first `n_lam` unknowns are multipliers, the next `n_rigid` rigid unknowns
    and the rest the fluid unknowns ordered by `pos` (module docstring)."""
    m = n_lam + n_rigid
    top = U[:n_lam]
    rows = np.repeat(np.arange(n_lam), np.diff(top.indptr))
    cols = top.indices
    fluid = cols >= m
    last = np.full(n_lam, -1, dtype=np.int64)   # a row touching no fluid unknown goes first
    np.maximum.at(last, rows[fluid], pos[cols[fluid] - m])
    key = np.empty(U.shape[0], dtype=np.int64)
    key[m:] = 2 * pos
    key[:n_lam] = 2 * last + 1
    key[n_lam:m] = 2 * pos.size + 1
    return np.argsort(key, kind="stable")
