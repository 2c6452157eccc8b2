"""Short-range lubrication correction for close pairs of particles (not in the paper).

A fixed grid cannot resolve the fluid in a gap narrower than about an element, so the
near-contact resistance of a pair saturates at what the grid sees. This module adds, below a
cut-off gap delta_c of the order of the element size h (`cutoff_gap`), the analytic lubrication
resistance of two circular cylinders MINUS its value at the cut-off (the approach of resolved lattice-Boltzmann
and CFD-DEM codes, e.g. Nguyen & Ladd, Phys. Rev. E 66, 046708 (2002)), so that the correction
vanishes continuously at delta_c. It is a symmetric positive semi-definite matrix R added to the
rigid-body rows of the saddle-point system (the force and torque balance of Eqs. 13-14 become
hydrodynamic + lubrication = 0 with F_lub = -R q), see `fdm.assemble.build_system`.

Derivation (2D Reynolds lubrication, viscosity mu, radii a1, a2, gap delta << a, reduced radius
a* = a1 a2 / (a1 + a2); n the unit vector from centre 1 to centre 2, t = n rotated by +90 deg;
local gap h(s) = delta + s^2 / (2 a*) along the tangent coordinate s; integrals
J_n = int ds / (1 + xi^2)^n with s = sqrt(2 a* delta) xi: J_1 = pi, J_2 = pi/2, J_3 = 3 pi/8)::

    squeeze   V_n = (U_1 - U_2) . n (closing speed); flux q = V_n s, dp/ds = -12 mu V_n s / h^3,
              F = int p ds = 12 mu V_n int s^2/h^3 ds = (3 pi / 2) mu (2 a* / delta)^(3/2) V_n
    tangent   surface speeds at the gap W_1 = U_1.t + a_1 omega_1, W_2 = U_2.t - a_2 omega_2;
              Reynolds with the moving gap shape, d/ds(h^3 p'/(12 mu)) = s [ (W_1 + W_2)/(2 a*)
              - U_1.t/a_1 - U_2.t/a_2 ], zero mean pressure gradient, gives the dissipation
              Phi = pi mu sqrt(2 a* / delta) (Delta^2 + S^2),
              Delta = W_2 - W_1,  S = (a_1 - a_2)/(a_1 + a_2) (U_1.t - U_2.t) + a_1 omega_1 - a_2 omega_2

The tangential (shear and rotation) resistance of cylinders grows like delta^(-1/2) (spheres:
logarithmically); both forms are rigid-motion invariant (a pair translating or rotating as one
body has Delta = S = 0). For a cylinder next to a plane (a_2 -> inf) they reduce to
3 sqrt(2) pi mu V (a/delta)^(3/2) (normal), 2 sqrt(2) pi mu U (a/delta)^(1/2) (parallel
translation) and 2 sqrt(2) pi mu a^2 omega (a/delta)^(1/2) (rotation torque), the classical
cylinder-wall forms (Jeffrey & Onishi, Q. J. Mech. Appl. Math. 34 (1981) 129; quoted from memory,
the paper was not available here). The coefficients are not fitted; the independent check is
the boundary-fitted reference: `tests/test_lubrication.py` checks all three against it (the
ratio tends to 1 with the order of the next term).

Resistance matrix of a pair over q = (U_1, V_1, omega_1, U_2, V_2, omega_2)::

    R = dc_n(delta) d_n d_n^T + dc_t(delta) (d_D d_D^T + d_S d_S^T),   dc = c(delta_eff) - c(delta_c)
    d_n = (n, 0, -n, 0),  d_D = (-t, -d_1, t, -d_2),  d_S = (k t, d_1, -k t, -d_2),  k = (a_1 - a_2)/(a_1 + a_2)
    c_n = (3 pi / 2) mu (2 a* / delta)^(3/2),   c_t = pi mu (2 a* / delta)^(1/2)

with the lever arms d_i = a_i (1 + delta / (a_1 + a_2)) (= a_i to the order of the theory) to the
common gap point, so that d_1 + d_2 is the centre distance and a pair moving as one rigid body
(any translation and rotation) has R q = 0 exactly, not only to O(delta).

Model 'series' (`Lubrication(model='series')`) replaces c(delta) - c(delta_c) of the squeeze mode by
B(delta) - B(delta_far) with B = c_n^2 / (c_n + beta eta 2 a* / h): the grid's own squeeze
resistance modelled as the analytic one in series with its ceiling (see `Lubrication`).

Model 'table' (`Lubrication(model='table')`) subtracts what the grid resolves as
measured instead of a constant: G(gap/h, R/h), the grid-resolved squeeze resistance of a pair
(c_n - (F_ref - F_fdm) of a prescribed squeeze against the boundary-fitted reference), is read
from the package table `fdm/data/near_contact_table.json` (made by `cases/near_contact_table.py`,
mean over four grid alignments), and the squeeze correction is c_n(gap) - G eta 2 a* / h, zero
beyond the table's largest gap and tapered smoothly to zero over its last interval. Optionally
(`drive=True`, the default) it also adds the driving force the grid misses on a close pair in
the imposed elongation, T(gap/h, R/h) eta R (n . E . n) along the line of centres (T from held
pairs in the same table; E the imposed rate of Eq. 5: in a suspension the local rate differs).
Because the grid's own resistance at sub-element gaps depends on where the nodes and ring points
fall (one pair in four alignments, column 'off' of `reports/near_contact_alignments_r3.md`),
the 'table' model also retracts the collocation points from close neighbours
(`fdm.description.retract_points`, band `GridTable.band` = max(2.5 h, R/2); the R/2 term widens
the band at large R/h, where a band of a few h leaves the squeeze force at 4 h dependent on the
alignment, see `cases/near_contact_table.py`): the grid then resolves every gap below that width like one of
about that width, nearly the same in any alignment, and the table (measured with the same
retraction) restores the squeeze, shear (Delta) and roll (S) resistance the rings no longer
give: c - G for each, G the tabulated grid part. Below the smallest tabulated gap the entries
are held; R/h outside the table is refused when the scene is built.

Overlap and contact: delta_eff = max(delta, delta_min) with delta_min = `Lubrication.min_gap`
times a*, so the correction is capped at its value at delta_min (documented cap; the solve stays
well-posed because R is bounded and semi-definite). Pairs with one fixed particle contribute
their free-free block to the matrix and the coupling to the prescribed velocity to the right-hand
side; pairs of two fixed particles are left out (nothing moves).

Bulk stress: the lubrication forces are non-zero net forces on the resolved particles, so the
multipliers carry -F_lub and Eq. (25) already contains their pair stresslet; `pair_stresslet`
computes it separately, (1/A) sum over pairs r_ij F_ij, reported as ``result.lubrication_stress``
(a part of the bulk stress, not added to it again). With retracted rings ('table', 'grid') the
fluid/particle split leaves the unheld band of each disk to the fluid part
(`fdm.stress.interior_integrals`): the grid resolves the gap flow there, and counting that band
as particle would book the gap flow's stress to the particle part (the bulk stress is the same
either way; the particle part as it stands: `reports/production_accuracy.md`).
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .errors import SceneError
from .options import LUBRICATION_MODELS
from .description import crowding
from .geometry import pair_gaps


#: the largest squeeze resistance the grid resolves, in units of eta (2 a*) / h (see `cutoff_gap`)
GRID_RESISTANCE = 5.0
#: default range (in h) of the 'series' model
SERIES_RANGE = 8.0
#: the grid's measured near-contact resistance (model 'table'; cases/near_contact_table.py)
TABLE_PATH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "near_contact_table.json")
#: the near-contact models, from the one list of options (`fdm.options.LUBRICATION_MODELS`)
MODELS = LUBRICATION_MODELS


@dataclass(frozen=True)
class Lubrication:
    """Settings of the lubrication correction (a Scene option, off by default).

    Accuracy of every model against the boundary-fitted reference: `reports/near_contact.md` (a
    held and a free pair over gaps 4 h - 0.1 h, by grid and R/h), `reports/near_contact_offsets.md`
    and `reports/near_contact_alignments_r3.md` (the pair's position on the grid) and
    `reports/production_accuracy.md` (eta_r and the particle part on 12 production
    configurations). Model 'cutoff' at R/h < 2 (R = 0.03 on 50x50): the uncorrected grid is
    already too slow there and the correction makes it slower: not advised.

    Parameters
    ----------
    model : {'table', 'cutoff', 'series', 'grid'}
        'table' (default: the setting closest to the reference in the reports above; defined for
        R/h inside the measured table, a scene outside it is refused with the alternatives
        named). 'cutoff': c_n(gap) - c_n(delta_c), zero above delta_c. 'series': the grid's
        resolved squeeze resistance is modelled as the analytic one in series with its ceiling
        G = beta eta 2 a* / h, so the correction is
        B(gap) = c_n^2 / (c_n + G) (-> c_n - G at contact, -> c_n^2 / G far away), minus its
        value at ``cutoff`` (default 8 h) so that it still vanishes continuously. Measured in
        `reports/near_contact.md`: 'series' has the smaller worst case on fine grids (it also
        corrects 1.5-4 h, where the grid is already under-resolved on 200x200) but is too slow
        at every gap, 'cutoff' is closest at gap = h and further off elsewhere. 'table': analytic
        minus the grid-resolved squeeze resistance as measured (`GridTable`, module docstring),
        on rings retracted from close neighbours (`fdm.description.retract_points`). 'grid': the
        retracted rings alone, no added force (what the table is measured on).
    cutoff : float or None
        Models 'cutoff' and 'series' only (refused with the others): cut-off gap in units of the
        local element size h (the correction is zero for gaps >= cutoff * h). None (default):
        the rule of `cutoff_gap` ('cutoff'), 8 ('series').
    grid_resistance : float
        beta, the grid's squeeze-resistance ceiling in units of eta 2 a* / h (`cutoff_gap`).
    min_gap : float
        Cap: gaps below ``min_gap * a*`` (contact, overlap) use the resistance at that gap.
    tangential : bool
        Include the shear/rotation modes (delta^(-1/2)). Off by default: measured on 100x100
        (prescribed motion, `reports/near_contact.md`), the grid already has the full tangential
        resistance at 2 h and too much below h, so adding the analytic one double-counts it;
        the squeeze mode is the one the grid misses.
    drive : bool
        Model 'table' only: also add the driving force the grid misses on a close pair in the
        imposed elongation (needs the flow of Eq. 5, not a custom boundary velocity).
    retract : float or None
        Models 'table' and 'grid': a fixed band width w (in h) of the ring retraction. None: the
        band the table was measured with ('table'), the particle description's band
        (`fdm.description.Description.band`, 'grid'); `retraction_band` resolves it for a scene.

    Examples
    --------
    >>> from fdm.lubrication import Lubrication, retraction_band
    >>> disk = (fdm.Particle((0, 0), 0.05),)
    >>> Lubrication().model, retraction_band(fdm.Scene(particles=disk, lubrication=Lubrication(), description="ring"))
    ('table', Band(h=2.5, radius=0.5, crowded=None))
    >>> Lubrication(model="table", cutoff=2.0)
    Traceback (most recent call last):
    ...
    fdm.errors.SceneError: lubrication cutoff = 2.0 applies to the models 'cutoff' and 'series', not to 'table' (the default model is 'table'): name the model, e.g. model = "cutoff"
    """

    model: str = "table"
    cutoff: Optional[float] = None
    grid_resistance: float = GRID_RESISTANCE
    min_gap: float = 0.01
    tangential: bool = False
    drive: bool = True
    retract: Optional[float] = None

    def __post_init__(self):
        if self.model not in MODELS:
            raise SceneError(f"lubrication model must be one of {MODELS}, got {self.model!r}")
        for name in ("cutoff", "grid_resistance", "min_gap", "retract"):
            v = getattr(self, name)
            if v is None and name in ("cutoff", "retract"):
                continue
            if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) \
                    or not np.isfinite(v) or v <= 0:
                raise SceneError(f"lubrication {name} must be a finite positive number, got {v!r}")
        for name in ("tangential", "drive"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise SceneError(f"lubrication {name} must be true or false, got {getattr(self, name)!r}")
        if self.cutoff is not None and self.model not in ("cutoff", "series"):
            raise SceneError(f"lubrication cutoff = {self.cutoff!r} applies to the models 'cutoff' and 'series', "
                             f"not to {self.model!r} (the default model is 'table'): name the model, "
                             "e.g. model = \"cutoff\"")


def retraction_band(scene):
    """The ring retraction band (`fdm.description.Band`) of the scene's near-contact model, or
    None (no retracting model: the points stay where the description puts them): the model's
    fixed ``retract``, else the band the description's table was measured with ('table') or the
    description's band ('grid')."""
    from .description import Band

    lub = scene.lubrication
    if lub is None or lub.model not in ("table", "grid"):
        return None
    if lub.retract is not None:
        return Band(h=float(lub.retract))
    if lub.model == "table":
        GridTable.load(scene.description)         # refuses a table measured with another band
    return scene.description.band


def table_path(description=None):
    """Where the near-contact table of a particle description lives (`TABLE_PATH` for the ring)."""
    if description is None or description.is_ring:
        return TABLE_PATH
    return os.path.join(os.path.dirname(TABLE_PATH), f"near_contact_table_{description.name}.json")


class GridTable:
    """The measured grid resistance of `TABLE_PATH` on its (R/h, gap/h) grid, interpolated
    bilinearly in (R/h, log gap/h). Below the smallest tabulated gap every entry is held (with
    the rings retracted the grid sees any gap below the band width as one of about that width,
    so what it resolves no longer changes: reports/near_contact_table.md); beyond the largest
    the correction is zero, reached smoothly over the last gap interval."""

    _loaded = None
    #: the tables of descriptions other than the ring, by name (`load`)
    _described = {}
    KEYS = ("G", "T", "Gs", "Gr")

    def __init__(self, path=TABLE_PATH):
        with open(path) as fh:
            d = json.load(fh)
        self.description = d.get("description")
        self.r_over_h = np.asarray(d["r_over_h"], float)
        self.gap_over_h = np.asarray(d["gap_over_h"], float)
        self.values = {k: np.asarray(d[k], float) for k in self.KEYS}
        from .description import Band

        self.retract = float(d["retract"])
        self.band = Band(h=self.retract, radius=float(d.get("retract_radius", 0.0)))
        if not all(np.all(np.isfinite(v)) for v in self.values.values()):
            raise SceneError(f"{path}: the near-contact table has missing entries; regenerate it with "
                             f"{d.get('command', 'fdm case near_contact_table')}")

    @classmethod
    def load(cls, description=None):
        """The table of a particle description (`fdm.description`): the ring's (`TABLE_PATH`),
        or the one measured for that description's layout; a description without one is refused
        (the grid's resistance depends on which points hold the disks)."""
        if description is None or description.is_ring:
            if cls._loaded is None:
                cls._loaded = cls()
            return cls._loaded
        if description.band.crowded is not None:               # the wide band's table (`blend`)
            return cls.load(description.sibling(description.band.alone))
        name = description.name
        if name not in cls._described:
            path = table_path(description)
            if not os.path.exists(path):
                raise SceneError(f"Lubrication(model='table') has no near-contact table for the particle description "
                                 f"{name!r} ({os.path.basename(path)}); measure it with: .venv/bin/python -m "
                                 f"cases.near_contact_table --description {name}, or use another model")
            tab, ring = cls(path), cls.load()
            if not np.array_equal(tab.gap_over_h, ring.gap_over_h):
                # the largest gap is the model's (`cutoff_gap`), read without the scene
                raise SceneError(f"{path}: measured on another gap grid than {TABLE_PATH}")
            from .description import Description

            tab.layout = None if tab.description is None else Description(**tab.description)
            cls._described[name] = tab
        tab = cls._described[name]
        if tab.layout != description:
            raise SceneError(f"the near-contact table {os.path.basename(table_path(description))} was measured for the "
                             f"layout {tab.description}, not {description.as_dict()}; measure it again for this layout")
        if tab.band != description.band:
            raise SceneError(f"the near-contact table {os.path.basename(table_path(description))} was measured with the "
                             f"retraction band max({tab.band.h:g} h, {tab.band.radius:g} R), not the description's "
                             f"max({description.band.h:g} h, {description.band.radius:g} R); measure it again")
        return tab

    @classmethod
    def blend(cls, description, r_over_h, gap_over_h, crowding):
        """The table entries (`__call__`) of a description at pairs of `crowding` (`fdm.description.crowding`):
        with a crowded band, linear between the tables of its wide and its crowded band, as the band
        itself (`fdm.description.Band.width`); else its one table."""
        out = cls.load(description)(r_over_h, gap_over_h)
        band = description.band if description is not None else None
        if band is None or band.crowded is None:
            return out
        tight = cls.load(description.sibling(band.crowded))(r_over_h, gap_over_h)
        s = np.asarray(crowding, float)
        return {k: (1.0 - s) * v + s * tight[k] for k, v in out.items()}

    @property
    def max_gap(self):
        return float(self.gap_over_h[-1])

    def check(self, r_over_h, what="a particle"):
        r_over_h = np.asarray(r_over_h, float)
        lo, hi = self.r_over_h[0], self.r_over_h[-1]
        bad = (r_over_h < lo - 1e-9) | (r_over_h > hi + 1e-9)
        if np.any(bad):
            raise SceneError(f"Lubrication(model='table') (the default model) is tabulated for R/h in "
                             f"[{lo:g}, {hi:g}]; {what} has R/h = {float(r_over_h[bad].ravel()[0]):.3g}: name another "
                             "model (model = 'cutoff' or 'series'), switch lubrication off, or extend the table "
                             "(fdm case near_contact_table)")

    def __call__(self, r_over_h, gap_over_h):
        """({key: value} for G [eta 2 a* / h], T [eta R eps], Gs, Gr [eta], and the taper weight w
        (1 inside the table, smooth to 0 over its last gap interval)."""
        r, x = np.asarray(r_over_h, float), np.asarray(gap_over_h, float)
        self.check(r)
        i = np.clip(np.searchsorted(self.r_over_h, r) - 1, 0, self.r_over_h.size - 2)
        fr = np.clip((r - self.r_over_h[i]) / (self.r_over_h[i + 1] - self.r_over_h[i]), 0.0, 1.0)
        lx = np.log(self.gap_over_h)
        lxc = np.log(np.clip(x, self.gap_over_h[0], self.gap_over_h[-1]))
        j = np.clip(np.searchsorted(lx, lxc) - 1, 0, lx.size - 2)
        fx = (lxc - lx[j]) / (lx[j + 1] - lx[j])
        out = {k: (1 - fr) * ((1 - fx) * B[i, j] + fx * B[i, j + 1]) + fr * ((1 - fx) * B[i + 1, j] + fx * B[i + 1, j + 1])
               for k, B in self.values.items()}
        t = np.clip((x - self.gap_over_h[-2]) / (self.gap_over_h[-1] - self.gap_over_h[-2]), 0.0, 1.0)
        out["w"] = 1.0 - t * t * (3.0 - 2.0 * t)
        return out


def check_scene(scene):
    """Refuse a scene the 'table' model cannot serve (called when the Scene is built)."""
    lub = scene.lubrication
    if lub is None or lub.model != "table" or not scene.particles:
        return
    tab = GridTable.load(scene.description)
    if lub.retract is not None and retraction_band(scene) != tab.band:
        raise SceneError(f"Lubrication(model='table', retract={lub.retract!r}): the table was measured with "
                         f"the band max({tab.band.h:g} h, {tab.band.radius:g} R); regenerate it "
                         "(fdm case near_contact_table) to change it")
    r = scene.radii
    h = np.array([scene.domain.h_at(*c) for c in scene.centres])
    tab.check(r / h, "a particle")
    if lub.drive and scene.boundary_velocity is not None:
        raise SceneError("Lubrication(model='table', drive=True) adds the drive of the imposed elongation "
                         "(Eq. 5); with a custom boundary_velocity set drive=False")


def cutoff_gap(lub, a_star, h):
    """Cut-off gap delta_c of a pair (reduced radius a*, local element size h).

    Default rule: the grid resolves the squeeze resistance of a pair up to about
    beta eta (2 a*) / h (beta = `GRID_RESISTANCE`; the number of elements along the particle
    sets it), so the correction starts where the analytic resistance exceeds that,
    c_n(delta_c) = beta eta 2 a* / h, i.e. delta_c = 2 a* (3 pi h / (2 beta 2 a*))^(2/3)
    (R = 0.05: 1.3 h, 1.6 h, 2.1 h on 50x50, 100x100, 200x200). beta = 5 is measured, not fitted
    to the free-pair results: it is what the grid resolves of the squeeze force in the
    prescribed-motion test of `cases.near_contact` (c_n - (F_ref - F_fdm) at gaps 0.5-1 h,
    table "grid-resolved squeeze resistance" of `reports/near_contact.md`).
    """
    if lub.cutoff is not None:
        return lub.cutoff * np.asarray(h, float)
    if lub.model == "series":
        return SERIES_RANGE * np.asarray(h, float)
    if lub.model == "table":
        return GridTable.load().max_gap * np.asarray(h, float)
    two_a = 2.0 * np.asarray(a_star, float)
    return two_a * (1.5 * np.pi * np.asarray(h, float) / (lub.grid_resistance * two_a)) ** (2.0 / 3.0)


def c_normal(delta, a_star, eta):
    """Squeeze resistance (3 pi / 2) eta (2 a* / delta)^(3/2) of two cylinders."""
    return 1.5 * np.pi * eta * (2.0 * a_star / delta) ** 1.5


def c_tangential(delta, a_star, eta):
    """Shear/rotation dissipation coefficient pi eta (2 a* / delta)^(1/2) of two cylinders."""
    return np.pi * eta * np.sqrt(2.0 * a_star / delta)


@dataclass
class PairCorrection:
    """The close pairs of one configuration and their 6x6 resistance blocks."""

    i: np.ndarray          # (m,) first particle of each pair
    j: np.ndarray          # (m,) second particle
    gap: np.ndarray        # (m,) surface gap (negative = overlap)
    blocks: np.ndarray     # (m, 6, 6) over (U_i, V_i, omega_i, U_j, V_j, omega_j)
    drive: Optional[np.ndarray] = None   # (m, 6) force/torque added on (i, j), model 'table'

    @property
    def n_pairs(self):
        return int(self.i.size)


def pairs(scene):
    """Close pairs of `scene` with their correction blocks (empty without the option)."""
    lub = scene.lubrication
    n = len(scene.particles)
    empty = PairCorrection(np.zeros(0, int), np.zeros(0, int), np.zeros(0), np.zeros((0, 6, 6)))
    if lub is None or n < 2 or lub.model == "grid":
        return empty
    c, r, free = scene.centres, scene.radii, scene.free
    gap = pair_gaps(c, r)
    iu, ju = np.triu_indices(n, 1)
    a_star = r[iu] * r[ju] / (r[iu] + r[ju])
    # candidates: the cut-off grows with h, so the largest element size bounds it (this keeps the
    # per-pair element-size lookup off the n^2 pairs of a suspension step)
    keep = (free[iu] | free[ju]) & (gap[iu, ju] < cutoff_gap(lub, a_star, scene.domain.h_max))
    iu, ju, a_star = iu[keep], ju[keep], a_star[keep]
    g = gap[iu, ju]
    mid = 0.5 * (c[iu] + c[ju])
    h = np.array([scene.domain.h_at(*m) for m in mid])
    dc_ = cutoff_gap(lub, a_star, h)
    close = g < dc_
    if not close.any():
        return empty
    iu, ju, g, dc_, a_star, h = iu[close], ju[close], g[close], dc_[close], a_star[close], h[close]
    a1, a2 = r[iu], r[ju]
    d = c[ju] - c[iu]
    nv = d / np.hypot(d[:, 0], d[:, 1])[:, None]
    tv = np.stack([-nv[:, 1], nv[:, 0]], axis=1)
    g_eff = np.maximum(g, lub.min_gap * a_star)
    eta = scene.eta
    m = iu.size
    z = np.zeros(m)
    dn = np.stack([nv[:, 0], nv[:, 1], z, -nv[:, 0], -nv[:, 1], z], axis=1)
    drive = None
    ct_d = ct_s = None
    if lub.model == "table":
        # analytic minus what this grid resolves, as measured (GridTable); r_eff = R for equal disks
        r_eff = 2.0 * a_star
        s = crowding(scene, retraction_band(scene), iu, ju, gaps=gap)     # the points' own crowding
        tab = GridTable.blend(scene.description, r_eff / h, g_eff / h, s)
        w = tab["w"]
        cn = np.maximum(c_normal(g_eff, a_star, eta) - tab["G"] * eta * r_eff / h, 0.0) * w
        ct = c_tangential(g_eff, a_star, eta)
        ct_d = np.maximum(ct - tab["Gs"] * eta, 0.0) * w       # the retracted rings lose these too
        ct_s = np.maximum(ct - tab["Gr"] * eta, 0.0) * w
        if lub.drive:
            f = tab["T"] * eta * r_eff * scene.eps * (nv[:, 0] ** 2 - nv[:, 1] ** 2) * w   # n . E . n of Eq. 5
            drive = -f[:, None] * dn      # pulls the pair apart along n when n . E . n > 0
    else:
        if lub.model == "series":
            ceiling = lub.grid_resistance * eta * 2.0 * a_star / h

            def squeeze(gap):
                c = c_normal(gap, a_star, eta)
                return c * c / (c + ceiling)
        else:
            def squeeze(gap):
                return c_normal(gap, a_star, eta)
        cn = np.maximum(squeeze(g_eff) - squeeze(dc_), 0.0)
    blocks = cn[:, None, None] * dn[:, :, None] * dn[:, None, :]
    if lub.tangential and ct_d is None:
        ct_d = ct_s = np.maximum(c_tangential(g_eff, a_star, eta) - c_tangential(dc_, a_star, eta), 0.0)
    if ct_d is not None:
        k = (a1 - a2) / (a1 + a2)
        # lever arms to the common gap point (d1 + d2 = centre distance): exact rigid-motion invariance
        d1, d2 = a1 * (1.0 + g / (a1 + a2)), a2 * (1.0 + g / (a1 + a2))
        dD = np.stack([-tv[:, 0], -tv[:, 1], -d1, tv[:, 0], tv[:, 1], -d2], axis=1)
        dS = np.stack([k * tv[:, 0], k * tv[:, 1], d1, -k * tv[:, 0], -k * tv[:, 1], -d2], axis=1)
        blocks += (ct_d[:, None, None] * dD[:, :, None] * dD[:, None, :]
                   + ct_s[:, None, None] * dS[:, :, None] * dS[:, None, :])
    return PairCorrection(i=iu, j=ju, gap=g, blocks=blocks, drive=drive)


def rigid_block(scene, pc):
    """The correction in the rigid unknowns of the free particles.

    Returns
    -------
    (rows, cols, vals), rhs
        COO triplets of the upper triangle of R over the 3 n_free rigid unknowns (0-based within
        that block), and the right-hand side -R_fc q_c from the prescribed velocity of fixed
        partners plus the drive of model 'table' (3 n_free,).
    """
    free = scene.free
    n_free = int(free.sum())
    rhs = np.zeros(3 * n_free)
    if pc.n_pairs == 0:
        e = np.zeros(0, dtype=np.int64)
        return (e, e, np.zeros(0)), rhs
    col0 = np.full(len(scene.particles), -1, dtype=np.int64)
    col0[free] = 3 * np.arange(n_free)
    # global index of each of the 6 local unknowns (-1 = fixed particle)
    first = np.concatenate([np.repeat(col0[pc.i][:, None], 3, 1), np.repeat(col0[pc.j][:, None], 3, 1)], axis=1)
    idx = np.where(first >= 0, first + np.tile(np.arange(3), 2), -1)
    q = np.array([(*p.velocity, p.omega) for p in scene.particles], dtype=float)
    qloc = np.concatenate([q[pc.i], q[pc.j]], axis=1)
    qloc[idx >= 0] = 0.0                                  # only prescribed (fixed) velocities
    fixed_rhs = -np.einsum("mab,mb->ma", pc.blocks, qloc)  # (m, 6)
    if pc.drive is not None:
        fixed_rhs = fixed_rhs + pc.drive
    ok = idx >= 0
    np.add.at(rhs, idx[ok], fixed_rhs[ok])
    rr = np.broadcast_to(idx[:, :, None], pc.blocks.shape)
    cc = np.broadcast_to(idx[:, None, :], pc.blocks.shape)
    sel = (rr >= 0) & (cc >= 0) & (rr <= cc)
    return (rr[sel], cc[sel], pc.blocks[sel]), rhs


def _pair_wrench(pc, rigid):
    """Force and torque -R q (+ the drive of model 'table') of each pair on its two particles, (m, 6)."""
    q = np.concatenate([rigid[pc.i], rigid[pc.j]], axis=1)
    f = -np.einsum("mab,mb->ma", pc.blocks, q)
    return f if pc.drive is None else f + pc.drive


def pair_forces(scene, pc, rigid):
    """Lubrication force and torque on every particle, (n, 3): F = -R q per pair."""
    out = np.zeros((len(scene.particles), 3))
    if pc.n_pairs == 0:
        return out
    f = _pair_wrench(pc, rigid)
    np.add.at(out, pc.i, f[:, :3])
    np.add.at(out, pc.j, f[:, 3:])
    return out


def pair_tractions(scene, pc, rigid):
    """The unresolved gap traction of each pair as point forces at its contact point: a dict of
    ``i``, ``j`` (m,), ``force_i``, ``force_j`` (m, 2) and ``contact`` (m, 2), the middle of the
    gap on the line of centres.

    The multipliers of a particle in a corrected pair carry -F_lub, so its multiplier moment
    <lambda, x> holds -F_lub X_i: summed over both particles of a pair this is the pair
    stresslet, but a per-particle stress (Eq. 28 counts the disks with their centre in A) also
    needs the moment of the gap traction itself, F_lub x_c, as the traction moment of a
    boundary-fitted solution has it (`fdm.production.region.region_stress`)."""
    f = _pair_wrench(pc, rigid)
    c, r = scene.centres, scene.radii
    d = c[pc.j] - c[pc.i]
    nv = d / np.hypot(d[:, 0], d[:, 1])[:, None]
    contact = c[pc.i] + (r[pc.i] + 0.5 * pc.gap)[:, None] * nv
    return {"i": pc.i, "j": pc.j, "force_i": f[:, :2], "force_j": f[:, 3:5], "contact": contact}


def pair_stresslet(scene, pc, rigid, area):
    """Pair stresslet of the lubrication forces, (1/A) sum over pairs of F_ij (X_j - X_i)^T with
    F_ij the force on i (row = force component, column = position, as `fdm.result`), (2, 2).

    Eq. (25) already contains it (the multipliers of each particle carry -F_lub; the moment of
    the unresolved gap tractions themselves is O(gap F) and is neglected): it is reported as the
    lubrication part of the bulk stress, not added again."""
    if pc.n_pairs == 0:
        return np.zeros((2, 2))
    f = _pair_wrench(pc, rigid)[:, :2]
    r = scene.centres[pc.j] - scene.centres[pc.i]
    return np.einsum("mi,mj->ij", f, r) / area
