"""Rigid-ring collocation (Eq. 18): N_c equally spaced points per particle and the rigid-body map
U + omega x (x_k - X). Which points hold a particle (inner rings, their retraction from close
neighbours and covering by overlapping ones) is `fdm.description`; the rows that evaluate the Q2
velocity at them are `fdm.mesh.eval_rows`.

Point k of particle i sits at X_i + R_i (cos a_k, sin a_k), a_k = pi/2 + theta_i + 2 pi k / N_c
(theta = 0: the first point at the top, Fig. 5). Everything is vectorised over all points of
all particles; only these rows change when particles move.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

@dataclass(frozen=True)
class Ring:
    """All points that hold the particles of a scene (`fdm.description.held_points`).

    Attributes
    ----------
    points : (n_points, 2) positions x_k
    owner : (n_points,) particle index of each point
    offsets : (n_particles + 1,) start of each particle's points
    inner : (n_points,) bool or None
        True for the interior points of a held-interior description (`fdm.description`);
        None: every point is on a ring.
    """

    points: np.ndarray
    owner: np.ndarray
    offsets: np.ndarray
    inner: Optional[np.ndarray] = None


def ring_points(scene):
    """The rings of every particle (Eq. 18): N_c points on each circle, vectorised."""
    n = len(scene.particles)
    ncs = np.array([scene.nc_of(i) for i in range(n)], dtype=np.int64)
    offsets = np.concatenate([[0], np.cumsum(ncs)])
    owner = np.repeat(np.arange(n), ncs)
    k = np.arange(offsets[-1]) - offsets[owner]
    theta = np.array([p.theta for p in scene.particles], dtype=float)
    a = 0.5 * np.pi + theta[owner] + 2.0 * np.pi * k / ncs[owner]
    c, r = scene.centres, scene.radii
    pts = c[owner] + r[owner, None] * np.stack([np.cos(a), np.sin(a)], axis=1)
    return Ring(points=pts.reshape(-1, 2), owner=owner, offsets=offsets)


def rigid_map(scene, rg):
    """Rigid-body velocity matrix G (2 n_points x 3 n_free) and the prescribed rigid velocity
    of fixed particles at each point (2 n_points,): u(x_k) = U + omega x (x_k - X) (Eq. 4)."""
    free = scene.free
    rel = rg.points - scene.centres[rg.owner]
    # column of (U, V, omega) of each point's owner, -1 for fixed particles
    col0 = np.full(len(scene.particles), -1, dtype=np.int64)
    col0[free] = 3 * np.arange(free.sum())
    c = col0[rg.owner]
    sel = c >= 0
    pts = np.flatnonzero(sel)
    rows = np.concatenate([2 * pts, 2 * pts, 2 * pts + 1, 2 * pts + 1])
    cols = np.concatenate([c[sel], c[sel] + 2, c[sel] + 1, c[sel] + 2])
    vals = np.concatenate([np.ones(pts.size), -rel[sel, 1], np.ones(pts.size), rel[sel, 0]])
    U = np.array([p.velocity for p in scene.particles], dtype=float).reshape(-1, 2)[rg.owner]
    om = np.array([p.omega for p in scene.particles], dtype=float)[rg.owner]
    prescribed = np.stack([U[:, 0] - om * rel[:, 1], U[:, 1] + om * rel[:, 0]], axis=1)
    prescribed[sel] = 0.0
    return (rows, cols, vals), prescribed.ravel(), 3 * int(free.sum())
