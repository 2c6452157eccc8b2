"""Rigid-ring collocation (Eq. 18): N_c equally spaced points per particle, their retraction
from close neighbours and covering by overlapping ones, and the rigid-body map
U + omega x (x_k - X). Which points a particle description holds is `fdm.description`; the
rows that evaluate the Q2 velocity at them are `fdm.mesh.eval_rows`.

Point k of particle i sits at X_i + R_i (cos a_k, sin a_k), a_k = pi/2 + theta_i + 2 pi k / N_c
(theta = 0: the first point at the top, Fig. 5). Everything is vectorised over all points of
all particles; only these rows change when particles move.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from .geometry import pair_gaps

#: the innermost radius (in R) a retracted point moves to (`retract_points`)
R_MIN = 0.5


@dataclass(frozen=True)
class Band:
    """Width of the retraction band of a close pair: max(`h` element sizes, `radius` times the
    pair's 2 a* = 2 R_i R_j / (R_i + R_j), i.e. R for equal disks). A float means Band(h=float)."""

    h: float
    radius: float = 0.0

    @classmethod
    def of(cls, x):
        return x if isinstance(x, cls) else cls(h=float(x))

    def width(self, r_over_h):
        """The band in element sizes h for a pair whose 2 a* / h is `r_over_h`."""
        return np.maximum(self.h, self.radius * np.asarray(r_over_h, float))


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


def retraction_pairs(scene, width):
    """Ordered pairs (i, j) of particles closer than their band w (`width`: a `Band` or a width in
    h; h at the pair's midpoint) and that w, (m,) each: the bands of `retract_points` (i's points
    near j's surface)."""
    band = Band.of(width)
    c, r = scene.centres, scene.radii
    g = pair_gaps(c, r)
    i, j = np.nonzero(g < np.maximum(band.h * scene.domain.h_max, band.radius * np.maximum.outer(r, r)))
    if not i.size:                                            # ordered pairs, both directions
        return i, j, np.zeros(0)
    mid = 0.5 * (c[i] + c[j])
    h = np.array([scene.domain.h_at(*m) for m in mid])
    w = band.width(2 * r[i] * r[j] / (r[i] + r[j]) / h) * h
    near = g[i, j] < w
    return i[near], j[near], w[near]


def retract_points(scene, rg, width, r_min=R_MIN):
    """Move every point of particle i that lies closer than the band w (`width` h, or a `Band`)
    to the surface of a neighbour j radially inwards, to where its distance from that surface is w (at most to
    `r_min` R_i); the fictitious fluid inside a disk moves rigidly, so an interior point is as
    valid a rigid constraint as one on the circle (not in the paper).

    Why: in a gap narrower than an element the grid's own squeeze resistance depends on where
    the nodes and the ring points fall (one pair in four alignments, column 'off' of
    reports/near_contact_alignments_r3.md); with the points kept w apart it sees every gap below
    w as a gap of about w, resolved nearly alike whatever the alignment
    (reports/near_contact_table.md, per alignment), and
    `fdm.lubrication` adds the rest as a measured function of gap and R/h. The move is continuous
    in the positions (zero where the distance reaches w), so the dynamics stay smooth.

    The part of disk i that the moved points no longer hold (`in_band`) is fluid-like: the grid
    resolves the gap flow there, and the fluid/particle split counts it as fluid."""
    c, r = scene.centres, scene.radii
    i, j, w = retraction_pairs(scene, width)
    if not i.size:
        return rg
    counts = rg.offsets[i + 1] - rg.offsets[i]
    k = _ranges(rg.offsets[i], counts)                       # point index of each (pair, point)
    pi, pj, pw = np.repeat(i, counts), np.repeat(j, counts), np.repeat(w, counts)
    rel = rg.points[k] - c[pi]
    rad = np.hypot(rel[:, 0], rel[:, 1])
    e = rel / rad[:, None]
    D = c[pj] - c[pi]
    ed = np.einsum("ij,ij->i", e, D)
    disc = ed * ed - np.einsum("ij,ij->i", D, D) + (r[pj] + pw) ** 2
    hit = (ed > 0) & (disc > 0)
    # the ray X_i + s e enters the band |x - X_j| < R_j + w at s = ed - sqrt(disc)
    s_in = np.where(hit, ed - np.sqrt(np.where(hit, disc, 0.0)), np.inf)
    target = np.full(rg.points.shape[0], np.inf)
    np.minimum.at(target, k, np.maximum(s_in, r_min * r[pi]))
    moved = np.isfinite(target)
    rel_all = rg.points - c[rg.owner]
    rad_all = np.hypot(rel_all[:, 0], rel_all[:, 1])
    scale = np.where(moved, np.minimum(1.0, target / rad_all), 1.0)
    return Ring(points=c[rg.owner] + rel_all * scale[:, None], owner=rg.owner, offsets=rg.offsets, inner=rg.inner)


def in_band(scene, width, points, owner, r_min=R_MIN):
    """True for each point x of particle `owner` inside the part of its disk that
    `retract_points` leaves unheld: |x - X_j| < R_j + w for a band pair (i, j) and
    |x - X_i| > r_min R_i (the points stop at r_min R_i). Vectorised over (point, pair)."""
    c, r = scene.centres, scene.radii
    out = np.zeros(len(owner), bool)
    i, j, w = retraction_pairs(scene, width)
    if not i.size:
        return out
    order = np.argsort(owner, kind="stable")
    start = np.searchsorted(owner[order], np.arange(len(r) + 1))
    counts = start[i + 1] - start[i]
    k = order[_ranges(start[i], counts)]
    pi, pj, pw = np.repeat(i, counts), np.repeat(j, counts), np.repeat(w, counts)
    x = points[k]
    hit = (np.hypot(*(x - c[pj]).T) < r[pj] + pw) & (np.hypot(*(x - c[pi]).T) > r_min * r[pi])
    out[k[hit]] = True
    return out


def _ranges(start, count):
    """The ranges start[m] ... start[m] + count[m] - 1, concatenated (vectorised)."""
    return np.repeat(start - (np.cumsum(count) - count), count) + np.arange(count.sum())


def covered(scene, rg):
    """Boolean mask of the points of `rg` that lie strictly inside a particle other than their
    owner (only pairs of overlapping particles are examined)."""
    c, r = scene.centres, scene.radii
    ov = pair_gaps(c, r) < 0
    out = np.zeros(rg.points.shape[0], dtype=bool)
    for i, j in zip(*np.nonzero(ov)):
        sl = slice(rg.offsets[i], rg.offsets[i + 1])
        q = rg.points[sl]
        out[sl] |= np.hypot(q[:, 0] - c[j, 0], q[:, 1] - c[j, 1]) < r[j] * (1.0 - 1e-9)
    return out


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
    n_pts = rg.points.shape[0]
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
