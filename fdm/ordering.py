"""Fill-reducing orderings of the saddle-point system that reuse the fixed fluid part.

97% of the unknowns (velocity and pressure on the fixed mesh) never change; only the
multiplier rows of Eq. (18) and the rigid unknowns of Eqs. (13)-(14) move with the particles.
So the fluid block is ordered once (METIS nested dissection, computed by PARDISO's own
analysis of the fixed block, `fluid_positions`) and every configuration only inserts its
multipliers into that ordering (`insert_multipliers`):

- multiplier row i goes right after the latest-ordered fluid unknown it touches: when it is
  eliminated, all of its fluid neighbours are, so its (zero) diagonal has become the nonzero
  Schur complement -c_i^T K^-1 c_i and PARDISO needs no perturbed pivot for it (measured on the
  150-particle Table 1 scene: 5 perturbed pivots instead of 5988 with METIS of the whole
  matrix);
- rigid unknowns (couple to all multipliers of their particle) go last.

Measured on that scene (245,852 unknowns, 2 cores): analysis 0.8 s instead of 3-4 s for
METIS of the whole matrix each step, same numeric factorization cost, same answers to
round-off. Written by hand because no library inserts rows into an existing ordering.

Convention (checked against the factor size, the reverse reading needs 50x the memory):
PARDISO's ``perm`` array, returned (iparm 5 = 2) and taken (iparm 5 = 1), holds at 0-based
position k the 1-based ORIGINAL index of the unknown eliminated k-th.
"""
from __future__ import annotations

import numpy as np

ORDERINGS = ("fixed-fluid", "metis-each-step", "amd-each-step")


def fluid_positions(F):
    """Elimination position of every fluid unknown under METIS of the fixed block `F`
    (upper triangle, CSR): ``pos[j]`` = position of unknown j (computed once per mesh)."""
    from .backends import Pardiso

    order = Pardiso.analysis_order(F)
    pos = np.empty(order.size, dtype=np.int64)
    pos[order] = np.arange(order.size)
    return pos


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
