"""Pair geometry of disks, shared by the scene checks, the collocation rings, the lubrication
correction and the dynamics (its own module so that none of them imports another for it)."""
from __future__ import annotations

import numpy as np


def pair_gaps(centres, radii):
    """Surface gaps d_ij - R_i - R_j of all pairs, (n, n), +inf on the diagonal."""
    c = np.asarray(centres, float).reshape(-1, 2)
    r = np.asarray(radii, float)
    gap = np.hypot(c[:, None, 0] - c[None, :, 0], c[:, None, 1] - c[None, :, 1]) - (r[:, None] + r[None, :])
    np.fill_diagonal(gap, np.inf)
    return gap
