"""Particle descriptions: which points hold each rigid disk, and how close pairs and overlaps
change them.

The paper describes a disk by its boundary alone: N_c collocation points on the circle (Eq. 18).
In the continuous problem the fluid inside the ring then moves rigidly; on the fixed grid it is
held only at the points, so a pressure difference across the disk drives fluid through it (a
weaker obstacle: `reports/particle_description.md` measures how much). A description with a held
interior adds inner rings of points at chosen depths below the surface, every point on the same
rigid body (Eq. 4), so Eqs. 15-18 keep their form: each point is one more row of C - G q = 0, and
the multipliers of the inner points enter Eq. 25 and the particle part (Eqs. 23, 26) exactly as
those of the ring (the bulk stress is the moment of all multipliers).

What a solve asks here once per configuration (`held_points`):
1. the ring (`fdm.rigid_ring`, Eq. 18) and the inner rings of the description;
2. near-contact retraction (`retract_points`, the table model of
   `fdm.lubrication`): ring points move inwards away from a close neighbour; inner points inside
   the band that the retracted ring leaves unheld (`in_band`) are dropped, so the
   band is unheld for every description. A description may narrow the band where a disk has a
   second close neighbour (`Band.crowded`, `crowding`);
3. overlaps (`drop_covered`): every point inside another disk is dropped.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from .errors import SceneError
from .geometry import pair_gaps
from .rigid_ring import Ring, ring_points
from .validate import finite, show

#: the innermost radius (in R) a retracted point moves to (`retract_points`)
R_MIN = 0.5
#: default band of the near-contact retraction (models 'table' and 'grid' of `fdm.lubrication`):
#: max(RETRACT h, RETRACT_R R); the ring's shipped table is measured with it. 2.5 h rather than 3 h:
#: at R/h = 3 it brings eta_r in A of the production configurations closer to the reference with a
#: smaller spread, for a somewhat larger worst error of the free pair (reports/retraction_width.md)
RETRACT = 2.5
RETRACT_R = 0.5


@dataclass(frozen=True)
class Band:
    """Width of the retraction band of a close pair: max(`h` element sizes, `radius` times the
    pair's 2 a* = 2 R_i R_j / (R_i + R_j), i.e. R for equal disks). A float means Band(h=float).

    `crowded`, where set, is the band of a crowded pair: one of whose disks has a second
    neighbour inside its band (`crowding`). A disk retracted from two or more neighbours loses
    most of what holds it, and a narrower band keeps more of it; an isolated pair keeps the wide
    band, whose near-contact resistance depends least on how the grid falls. Between the two the
    width moves linearly with the crowding, so the points move continuously."""

    h: float
    radius: float = 0.0
    crowded: Optional["Band"] = None

    @classmethod
    def of(cls, x):
        return x if isinstance(x, cls) else cls(h=float(x))

    @property
    def alone(self):
        """This band without its crowded band (the band of an isolated pair)."""
        return Band(self.h, self.radius)

    def width(self, r_over_h, crowding=0.0):
        """The band in element sizes h for a pair whose 2 a* / h is `r_over_h`, at `crowding`
        (0: isolated, 1: crowded; `crowding`), linear between the two bands."""
        r_over_h = np.asarray(r_over_h, float)
        wide = np.maximum(self.h, self.radius * r_over_h)
        if self.crowded is None:
            return wide
        s = np.asarray(crowding, float)
        return (1.0 - s) * wide + s * self.crowded.width(r_over_h)

    def reach(self, scene):
        """An upper bound of every pair's band in length units (candidate pairs)."""
        bands = (self,) if self.crowded is None else (self.alone, self.crowded)
        h, r = scene.domain.h_max, float(np.max(scene.radii))
        return max(max(b.h * h, b.radius * r) for b in bands)


#: the fields of a `Description` that set its retraction band (`Description.band`)
BAND_KEYS = ("retract", "retract_radius", "crowded_retract", "crowded_retract_radius")

#: inner rings closer to the centre than this many h hold nothing useful (a single point's
#: neighbourhood) and are left out
MIN_INNER_RADIUS_H = 0.5


@dataclass(frozen=True)
class Description:
    """How a disk is held: the paper's ring (Eq. 18) plus inner rings of points.

    Parameters
    ----------
    name : str
        Label of the description (reports and result files quote it).
    depths : tuple of float
        Depth below the surface of each inner ring, in local element sizes h (ring k has radius
        R - depths[k] h); () is the paper's ring alone.
    fractions : tuple of float
        Further inner rings at these fractions of R (radius f R, 0 < f < 1): a ring that scales
        with the disk instead of with the grid.
    density : float
        Points per element along an inner ring, relative to the ring's default rule: an inner
        ring of radius r gets the even count 2 ceil(density pi r / h) (at least 4).
    min_r_over_h : float
        Disks with R/h below this keep the ring alone (a held interior over-constrains a disk
        only a few elements across).
    ring_density : float
        Points per element along the ring for a particle without its own N_c: the default rule
        2 ceil(ring_density pi R / h) (`fdm.scene.default_nc`; 1.0 is the ring's rule).
    inset : float
        The ring's points sit at R - inset h instead of on the circle (0: Eq. 18). The grid holds
        the fluid rigidly a fraction of an element beyond the points; an inset ring moves that
        reach back onto the surface.
    retract, retract_radius : float or None
        The near-contact retraction band of this description, max(retract h, retract_radius R)
        (`band`; models 'table' and 'grid' of `fdm.lubrication`); None: the defaults `RETRACT`,
        `RETRACT_R`. A description's near-contact table is measured with its band.

    Examples
    --------
    The paper's ring and one inner ring one element below the surface, on a disk of R/h = 5:

    >>> from fdm.description import Description, n_points
    >>> disk = (fdm.Particle((0.0, 0.0), 0.05),)
    >>> ring = fdm.Scene(particles=disk, description="ring")
    >>> inner = fdm.Scene(particles=disk, description=Description(name="inner", depths=(1.0,)))
    >>> int(n_points(ring)[0]), int(n_points(inner)[0])
    (32, 58)
    """

    name: str = "ring"
    depths: Tuple[float, ...] = ()
    density: float = 1.0
    min_r_over_h: float = 0.0
    inset: float = 0.0
    ring_density: float = 1.0
    fractions: Tuple[float, ...] = ()
    retract: Optional[float] = None
    retract_radius: Optional[float] = None
    crowded_retract: Optional[float] = None
    crowded_retract_radius: Optional[float] = None

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise SceneError(f"description name must be a non-empty string, got {show(self.name)}")
        try:
            depths = tuple(float(d) for d in self.depths)
        except (TypeError, ValueError):
            raise SceneError(f"description {self.name!r}: depths must be a list of numbers, got {show(self.depths)}") from None
        for d in depths:
            finite("description depth", d)
            if d <= 0:
                raise SceneError(f"description {self.name!r}: every depth must be > 0 (in h), got {show(self.depths)}")
        object.__setattr__(self, "depths", depths)
        try:
            fractions = tuple(float(f) for f in self.fractions)
        except (TypeError, ValueError):
            raise SceneError(f"description {self.name!r}: fractions must be a list of numbers, got {show(self.fractions)}") from None
        if not all(0 < f < 1 for f in fractions):
            raise SceneError(f"description {self.name!r}: every fraction must be in (0, 1), got {show(self.fractions)}")
        object.__setattr__(self, "fractions", fractions)
        finite("description density", self.density)
        finite("description min_r_over_h", self.min_r_over_h)
        finite("description ring_density", self.ring_density)
        if not (self.density > 0 and self.ring_density > 0):
            raise SceneError(f"description {self.name!r}: density and ring_density must be > 0, "
                             f"got {show(self.density)}, {show(self.ring_density)}")
        finite("description inset", self.inset)
        if not 0 <= self.inset < 1:
            raise SceneError(f"description {self.name!r}: inset must be in [0, 1) h, got {show(self.inset)}")
        for key in BAND_KEYS:
            v = getattr(self, key)
            if v is not None:
                finite(f"description {key}", v)
                if v < 0 or (key.endswith("retract") and v <= 0):
                    raise SceneError(f"description {self.name!r}: {key} must be "
                                     f"{'>= 0' if key.endswith('radius') else '> 0'}, got {show(v)}")
        if (self.crowded_retract is None) != (self.crowded_retract_radius is None):
            raise SceneError(f"description {self.name!r}: give crowded_retract and crowded_retract_radius together, "
                             f"got {show(self.crowded_retract)} and {show(self.crowded_retract_radius)}")
        if self.min_r_over_h < 0:
            raise SceneError(f"description {self.name!r}: min_r_over_h must be >= 0, got {show(self.min_r_over_h)}")
        if not (depths or fractions) and (self.density != 1.0 or self.min_r_over_h != 0.0):
            # both act on the inner rings only: a layout without any would silently ignore them
            raise SceneError(f"description {self.name!r}: density and min_r_over_h set the inner rings, and this "
                             f"layout has none (give depths or fractions, or leave them out)")

    @property
    def is_ring(self):
        """True for the paper's description (no interior points) with the default retraction band."""
        return (not self.depths and not self.fractions and not self.inset and self.ring_density == 1.0
                and all(getattr(self, k) is None for k in BAND_KEYS))

    @property
    def band(self):
        """The near-contact retraction band (`Band`) of this description, with its crowded band."""
        crowded = None if self.crowded_retract is None else Band(float(self.crowded_retract),
                                                                  float(self.crowded_retract_radius))
        return Band(h=RETRACT if self.retract is None else float(self.retract),
                    radius=RETRACT_R if self.retract_radius is None else float(self.retract_radius), crowded=crowded)

    def sibling(self, band):
        """The named description (`DESCRIPTIONS`) with this one's points and `band` alone (no crowded
        band): whose near-contact table serves this description at that band."""
        band = Band.of(band)
        points = {k: v for k, v in self.as_dict().items() if k != "name" and k not in BAND_KEYS}
        for d in DESCRIPTIONS.values():
            mine = {k: v for k, v in d.as_dict().items() if k != "name" and k not in BAND_KEYS}
            if mine == points and d.band == band.alone:
                return d
        raise SceneError(f"description {self.name!r}: no named description holds its points with the band "
                         f"max({band.h:g} h, {band.radius:g} R) alone, whose near-contact table it needs; name one in "
                         "fdm.description.DESCRIPTIONS and measure its table (python -m cases.near_contact_table)")

    def inner_counts(self, radius, h):
        """(radii, counts) of the inner rings of a disk of `radius` on elements of size `h`."""
        if not (self.depths or self.fractions) or radius / h < self.min_r_over_h:
            return [], []
        radii = [radius - d * h for d in self.depths] + [f * radius for f in self.fractions]
        radii = [r for r in radii if r >= MIN_INNER_RADIUS_H * h]
        return radii, [max(4, 2 * int(math.ceil(self.density * math.pi * r / h - 1e-9))) for r in radii]

    def as_dict(self):
        """The fields as plain data (the band only where the description sets its own)."""
        out = {"name": self.name, "depths": list(self.depths), "density": self.density,
               "min_r_over_h": self.min_r_over_h, "inset": self.inset,
               "ring_density": self.ring_density, "fractions": list(self.fractions)}
        out.update({k: getattr(self, k) for k in BAND_KEYS if getattr(self, k) is not None})
        return out


#: the named descriptions (`Scene(description="inner")`, `[description] name = "inner"`)
DESCRIPTIONS = {
    "ring": Description("ring"),
    "inner": Description("inner", depths=(1.0,)),
    "inner_half": Description("inner_half", depths=(0.5,)),
    "two_inner": Description("two_inner", depths=(1.0, 2.0)),
    "ring1.25": Description("ring1.25", ring_density=1.25),
    "ring1.25_b1.5": Description("ring1.25_b1.5", ring_density=1.25, retract=1.5, retract_radius=0.25),
    "ring1.25_i0.05_b1.5": Description("ring1.25_i0.05_b1.5", ring_density=1.25, inset=0.05, retract=1.5,
                                       retract_radius=0.25),
    "ring1.25_i0.05_b2": Description("ring1.25_i0.05_b2", ring_density=1.25, inset=0.05, retract=2.0,
                                     retract_radius=0.35),
    "ring1.25_i0.025_b2": Description("ring1.25_i0.025_b2", ring_density=1.25, inset=0.025, retract=2.0,
                                      retract_radius=0.35),
    "ring1.25_i0.025_b1.5": Description("ring1.25_i0.025_b1.5", ring_density=1.25, inset=0.025, retract=1.5,
                                        retract_radius=0.25),
    # the wide band for isolated pairs, the narrow one where a disk has a second close neighbour
    "ring1.25_c1.5": Description("ring1.25_c1.5", ring_density=1.25, crowded_retract=1.5,
                                 crowded_retract_radius=0.25),
    "ring1.25_i0.05_b2_c1.5": Description("ring1.25_i0.05_b2_c1.5", ring_density=1.25, inset=0.05, retract=2.0,
                                          retract_radius=0.35, crowded_retract=1.5, crowded_retract_radius=0.25),
    "ring1.25_i0.025_b2_c1.5": Description("ring1.25_i0.025_b2_c1.5", ring_density=1.25, inset=0.025, retract=2.0,
                                           retract_radius=0.35, crowded_retract=1.5, crowded_retract_radius=0.25),
}
DEFAULT = "ring1.25_i0.025_b2_c1.5"


def description_of(value):
    """A `Description` from one, a preset name, or None (the default)."""
    if value is None:
        return DESCRIPTIONS[DEFAULT]
    if isinstance(value, Description):
        return value
    if isinstance(value, str):
        if value not in DESCRIPTIONS:
            raise SceneError(f"unknown particle description {show(value)}; named ones: {sorted(DESCRIPTIONS)}")
        return DESCRIPTIONS[value]
    raise SceneError(f"description must be an fdm.description.Description or one of {sorted(DESCRIPTIONS)}, "
                     f"got {type(value).__name__}")


def interior_points(scene):
    """Inner-ring points of every particle: (points (m, 2), owner (m,)), vectorised over rings.

    Ring k of a disk has its first point half a spacing after the disk's first ring point, so
    inner and outer points interleave, and an even count keeps the up-down and left-right
    mirror symmetry of the ring."""
    own, rad, cnt = _inner_rings(scene)
    if not own.size:
        return np.zeros((0, 2)), np.zeros(0, np.int64)
    ring_of = np.repeat(np.arange(cnt.size), cnt)
    k = np.arange(cnt.sum()) - np.repeat(np.cumsum(cnt) - cnt, cnt)
    theta = np.array([p.theta for p in scene.particles], float)[own]
    a = 0.5 * np.pi + theta[ring_of] + 2.0 * np.pi * (k + 0.5) / cnt[ring_of]
    owner = own[ring_of]
    pts = scene.centres[owner] + rad[ring_of, None] * np.stack([np.cos(a), np.sin(a)], axis=1)
    return pts, owner


def _inner_rings(scene):
    """(owner, radius, point count) of every inner ring of the scene's description, (m,) each."""
    desc = scene.description
    own, rad, cnt = [], [], []
    if desc.depths or desc.fractions:
        for i, p in enumerate(scene.particles):
            radii, counts = desc.inner_counts(p.radius, scene.domain.h_at(*p.centre))
            own += [i] * len(radii)
            rad += radii
            cnt += counts
    return np.asarray(own, np.int64), np.asarray(rad, float), np.asarray(cnt, np.int64)


def n_points(scene):
    """Points per particle before retraction and covering (n,): ring plus interior."""
    n = len(scene.particles)
    ring = np.array([scene.nc_of(i) for i in range(n)], np.int64)
    own, _, cnt = _inner_rings(scene)
    return ring + np.bincount(own, weights=cnt, minlength=n).astype(np.int64)


def held_points(scene, drop_covered=False, min_keep=3, retract=None):
    """Every point that holds a particle of `scene`, grouped by particle (`fdm.rigid_ring.Ring`;
    `Ring.inner` marks the interior points).

    Parameters
    ----------
    scene : fdm.Scene
    drop_covered : bool
        Drop the points of particle i strictly inside another particle j (Section 7: "the
        overlapping leads to a single bigger particle"); a particle that would keep fewer than
        `min_keep` points keeps all of them.
    retract : float, Band or None
        The retraction band of a retracting near-contact model (`fdm.lubrication`); None leaves
        the points where the description puts them.
    """
    rg = _inset(scene, ring_points(scene))
    several = len(scene.particles) > 1
    if retract is not None and several:
        rg = retract_points(scene, rg, retract)
    ipts, iown = interior_points(scene)
    keep_inner = np.ones(iown.size, bool)
    if retract is not None and several and iown.size:
        keep_inner = ~in_band(scene, retract, ipts, iown)
    rg = _merge(rg, ipts[keep_inner], iown[keep_inner], len(scene.particles))
    if not drop_covered or not several:
        return rg
    keep = ~covered(scene, rg)
    kept = np.bincount(rg.owner, weights=keep, minlength=len(scene.particles))
    keep |= (kept < min_keep)[rg.owner]
    return rg if keep.all() else _select(rg, keep, len(scene.particles))


def _inset(scene, rg):
    """The ring moved radially to R - inset h (`Description.inset`)."""
    inset = scene.description.inset
    if not inset or not scene.particles:
        return rg
    r = scene.radii
    h = np.array([scene.domain.h_at(*c) for c in scene.centres])
    scale = ((r - inset * h) / r)[rg.owner]
    c = scene.centres[rg.owner]
    return Ring(points=c + (rg.points - c) * scale[:, None], owner=rg.owner, offsets=rg.offsets, inner=rg.inner)


def _merge(rg, pts, owner, n):
    """Ring points and interior points in one `Ring`, grouped by owner (ring points first)."""
    if not owner.size:
        return rg
    all_owner = np.concatenate([rg.owner, owner])
    inner = np.concatenate([np.zeros(rg.owner.size, bool), np.ones(owner.size, bool)])
    order = np.argsort(all_owner, kind="stable")
    return _grouped(np.concatenate([rg.points, pts])[order], all_owner[order], inner[order], n)


def _select(rg, keep, n):
    """The points of `rg` where `keep`."""
    return _grouped(rg.points[keep], rg.owner[keep], None if rg.inner is None else rg.inner[keep], n)


def _grouped(points, owner, inner, n):
    """A `Ring` of points already sorted by owner (its offsets from the owners)."""
    offsets = np.concatenate([[0], np.cumsum(np.bincount(owner, minlength=n))])
    return Ring(points=points, owner=owner, offsets=offsets, inner=inner)


# ------------------------------------------------ near-contact retraction and overlap covering
def retraction_pairs(scene, width):
    """Ordered pairs (i, j) of particles closer than their band w (`width`: a `Band` or a width in
    h; h at the pair's midpoint) and that w, (m,) each: the bands of `retract_points` (i's points
    near j's surface)."""
    band = Band.of(width)
    c, r = scene.centres, scene.radii
    g = pair_gaps(c, r)
    i, j = np.nonzero(g < band.reach(scene))
    if not i.size:                                            # ordered pairs, both directions
        return i, j, np.zeros(0)
    mid = 0.5 * (c[i] + c[j])
    h = np.array([scene.domain.h_at(*m) for m in mid])
    s = crowding(scene, band, i, j, gaps=g)
    w = band.width(2 * r[i] * r[j] / (r[i] + r[j]) / h, s) * h
    near = g[i, j] < w
    return i[near], j[near], w[near]


#: a disk is crowded (`crowding` 1) when its second-nearest neighbour is inside the wide band, and
#: not at all (0) beyond CROWDED_REACH times that band; linear between
CROWDED_REACH = 2.0


def crowding(scene, band, i, j, gaps=None):
    """The crowding in [0, 1] of the pairs (i, j), (m,) each, for `band` (`Band`): the larger of
    its two disks' clip((CROWDED_REACH - q2) / (CROWDED_REACH - 1), 0, 1), q2 the disk's
    second-smallest gap to a neighbour in units of that pair's wide band (h at the disk's
    centre). Zero everywhere for a band without a crowded one. Continuous in the positions."""
    i, j = np.asarray(i, np.int64), np.asarray(j, np.int64)
    n = len(scene.particles)
    if Band.of(band).crowded is None or n < 3 or not i.size:
        return np.zeros(i.size)
    c, r = scene.centres, scene.radii
    g = pair_gaps(c, r) if gaps is None else gaps
    h = np.array([scene.domain.h_at(*x) for x in c])
    two_a = 2.0 * np.multiply.outer(r, r) / np.add.outer(r, r)
    q = g / (band.alone.width(two_a / h[:, None]) * h[:, None])
    q2 = np.partition(q, 1, axis=1)[:, 1]                     # the diagonal is +inf
    s_disk = np.clip((CROWDED_REACH - q2) / (CROWDED_REACH - 1.0), 0.0, 1.0)
    return np.maximum(s_disk[i], s_disk[j])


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
