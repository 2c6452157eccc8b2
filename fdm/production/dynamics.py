"""Suspension dynamics in the three-layer domain (Sections 3.3, 6.1; Figs. 10-11).

One time step::

    state (X^n, theta^n, U^{n-1}) --Scene.with_particles--> Solver.solve --> U^n, omega^n
        --measure--> time-series row n
        --advance (Eq. 19 Euler / Eq. 20 Adams-Bashforth 2, per particle)--> X^{n+1}
        --relocate (outflow side of B -> random inflow side of B)--> state n+1

Rules (documented here and in `relocate`):

- Euler (Eq. 19) for a particle on the first step and on the step right after it was
  relocated; Adams-Bashforth 2 (Eq. 20) otherwise. The angle theta (collocation offset of
  Eq. 18) is integrated from omega with the same scheme.
- A particle whose disk crosses an outflow side of B (|x| + R > lxA/2 + lxB for eps > 0) is
  moved to a random inflow side (y = +-(lyA/2 + lyB - R), tangent inside it), at a uniform
  random x in [-(bx - R), bx - R]; a draw that overlaps another particle is rejected, and after
  `max_draws` rejections `SceneError` is raised. C stays particle-free.
- A disk pushed across an inflow side by the hydrodynamic interactions (rare) is put back
  tangent to it (counted as a clamp).
- Contact: overlaps are tolerated (no repulsion, as the paper); the solve drops the
  collocation points of a particle that lie inside another (`fdm.description.held_points`).
  Optionally (off by default, the paper's footnote 1) a Glowinski-type short-range repulsion
  (`repulsion`) is added to the force balance of the particles.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import SceneError
from ..geometry import pair_gaps
from ..scene import Particle

log = logging.getLogger(__name__)


@dataclass
class State:
    """Everything the time loop needs to continue (what a checkpoint stores).

    Attributes
    ----------
    step : index n of the configuration held
    t : time t^n
    centres : (n, 2) X^n
    theta : (n,) collocation offset angles theta^n
    prev : (n, 3) U, V, omega at step n-1 (the Adams-Bashforth history)
    euler : (n,) bool, True where the next update must be Euler (first step, just relocated)
    relocations, clamps : counters
    rng : numpy Generator of the relocation draws
    """

    step: int
    t: float
    centres: np.ndarray
    theta: np.ndarray
    prev: np.ndarray
    euler: np.ndarray
    rng: np.random.Generator
    relocations: int = 0
    clamps: int = 0

    @classmethod
    def initial(cls, centres, thetas=None, seed=0):
        """State at t = 0: every particle starts with an Euler step (Eq. 19)."""
        c = np.array(centres, dtype=float).reshape(-1, 2)
        n = c.shape[0]
        th = np.zeros(n) if thetas is None else np.array(thetas, dtype=float)
        return cls(step=0, t=0.0, centres=c, theta=th, prev=np.zeros((n, 3)), euler=np.ones(n, bool),
                   rng=np.random.default_rng(seed))


def integrate(x, v, v_prev, euler, dt):
    """Explicit update of positions (or angles), Eqs. (19)-(20), per particle.

    Parameters
    ----------
    x : (n, k) current values X^n
    v, v_prev : (n, k) rates at steps n and n-1
    euler : (n,) bool, Euler (Eq. 19) where True, Adams-Bashforth 2 (Eq. 20) elsewhere
    dt : float

    Returns
    -------
    (n, k) X^{n+1}
    """
    rate = np.where(np.asarray(euler)[:, None], v, 1.5 * v - 0.5 * v_prev)
    return x + dt * rate


def advance(state, rigid, dt):
    """Move every particle with its rigid velocity `rigid` (n, 3) = (U, V, omega)^n."""
    rigid = np.asarray(rigid, float)
    xy = integrate(state.centres, rigid[:, :2], state.prev[:, :2], state.euler, dt)
    th = integrate(state.theta[:, None], rigid[:, 2:], state.prev[:, 2:], state.euler, dt)[:, 0]
    return replace(state, step=state.step + 1, t=state.t + dt, centres=xy, theta=np.mod(th, 2 * np.pi),
                   prev=rigid.copy(), euler=np.zeros(len(xy), bool))


def tangent(b, r):
    """Largest centre coordinate c <= b - r with c + r <= b in floating point (a disk tangent
    inside the side x = b; plain b - r overshoots by one ulp for ~1% of values)."""
    c = np.asarray(b - r, float).copy()
    bad = c + r > b
    while np.any(bad):
        c = np.where(bad, np.nextafter(c, -np.inf), c)
        bad = c + r > b
    return c


def _axes(eps):
    """(outflow axis, inflow axis) of u = eps x, v = -eps y."""
    return (0, 1) if eps >= 0 else (1, 0)


def relocate(state, radii, half, eps, max_draws=1000):
    """Relocate the particles that crossed an outflow side of B (Figs. 10-11), in place.

    Parameters
    ----------
    state : State (its centres, euler flags, counters and rng are updated)
    radii : (n,) radii
    half : (bx, by) half-widths of the A+B square
    eps : imposed elongation rate (sign picks the outflow sides)
    max_draws : rejected (overlapping) draws allowed per relocated particle

    Returns
    -------
    (m,) indices of the relocated particles
    """
    out_ax, in_ax = _axes(eps)
    c, r = state.centres, np.asarray(radii, float)
    moved = np.flatnonzero(np.abs(c[:, out_ax]) + r > half[out_ax])
    for i in moved:
        for _ in range(max_draws):
            new = np.empty(2)
            new[in_ax] = state.rng.choice([-1.0, 1.0]) * tangent(half[in_ax], r[i])
            lim = tangent(half[out_ax], r[i])
            new[out_ax] = state.rng.uniform(-lim, lim)
            gap = np.hypot(c[:, 0] - new[0], c[:, 1] - new[1]) - (r + r[i])
            gap[i] = np.inf
            if gap.min() >= 0.0:
                break
        else:
            raise SceneError(f"relocation of particle {int(i)} (radius {r[i]}) failed: {max_draws} random "
                             f"positions on the inflow sides of B all overlap other particles (too crowded?)")
        log.debug("relocated particle %d from %s to %s", i, c[i], new)
        c[i] = new
        state.euler[i] = True
        state.relocations += 1
    over = np.abs(c[:, in_ax]) + r > half[in_ax]
    if over.any():
        c[over, in_ax] = np.sign(c[over, in_ax]) * tangent(half[in_ax], r[over])
        state.clamps += int(over.sum())
        log.info("put %d particle(s) back inside an inflow side of B", int(over.sum()))
    return moved


@dataclass
class Dynamics:
    """Fixed data of a run: the scene template, the time step and the relocation rule.

    Parameters
    ----------
    scene : fdm.Scene whose particles give the radii and N_c (positions are replaced)
    dt : float
    max_draws : int, see `relocate`
    backend : str or None
    repulsion_range, repulsion_stiffness : float
        Range rho and stiffness k of `repulsion`; rho = 0 (default) switches it off.
    ordering : str
        PARDISO ordering of the `fdm.solver.Solver` the run holds ('fixed-fluid' default).
    solver : fdm.solver.Solver or None
        A solver for the scene's domain / fluid / flow to reuse (built here if None).
    """

    scene: object
    dt: float
    max_draws: int = 1000
    backend: str = None
    repulsion_range: float = 0.0
    repulsion_stiffness: float = 1.0
    ordering: str = "fixed-fluid"
    solver: object = None
    radii: np.ndarray = field(init=False)

    @staticmethod
    def check(scene, dt):
        """The cheap checks of a run (before any assembly): dt > 0, free particles."""
        if not dt > 0:
            raise SceneError(f"time step dt must be positive, got {dt!r}")
        if not scene.particles:
            raise SceneError("a dynamics run needs particles")
        if not scene.free.all():
            raise SceneError("a dynamics run needs free particles (free = true)")

    def __post_init__(self):
        self.check(self.scene, self.dt)
        self.radii = self.scene.radii
        self.scene = self.scene.replace(allow_overlap=True)
        if self.solver is None:
            from ..solver import Solver

            self.solver = Solver(self.scene, backend=self.backend, ordering=self.ordering)
        self.solver.check(self.scene)

    def scene_at(self, state):
        """The Scene of configuration `state` (same domain / fluid / flow: the solver's)."""
        parts = [Particle(centre=tuple(c), radius=p.radius, nc=p.nc, theta=float(th), free=True)
                 for c, th, p in zip(state.centres, state.theta, self.scene.particles)]
        return self.scene.with_particles(parts)

    def step(self, state):
        """Solve configuration n, then move to n+1. Returns (new state, fdm Result)."""
        f = None
        if self.repulsion_range > 0:
            f = repulsion(state.centres, self.radii, self.repulsion_range, self.repulsion_stiffness)
        res = self.solver.solve(self.scene_at(state), keep_fields=True, external_force=f)
        new = advance(state, res.rigid, self.dt)
        relocate(new, self.radii, self.scene.domain.particle_half, self.scene.eps, self.max_draws)
        return new, res


def overlaps(centres, radii):
    """Number of overlapping pairs and the smallest gap d_ij - R_i - R_j."""
    c = np.asarray(centres, float)
    r = np.asarray(radii, float)
    if len(r) < 2:
        return 0, float("inf")
    g = pair_gaps(c, r)[np.triu_indices(len(r), 1)]
    return int((g < 0).sum()), float(g.min())


def repulsion(centres, radii, rho, k):
    """Short-range repulsive force between particles (Glowinski et al. type), (n, 3).

    F_i = sum_j k ((R_i + R_j + rho - d_ij) / rho)^2 (X_i - X_j) / d_ij for d_ij < R_i + R_j + rho,
    zero otherwise (no torque). It acts on gaps below rho and grows quadratically; with it the
    force balance (Eqs. 13-14) reads hydrodynamic + F_i = 0 (`fdm.solver.solve(external_force=)`).
    """
    c = np.asarray(centres, float)
    r = np.asarray(radii, float)
    d = c[:, None, :] - c[None, :, :]
    dist = np.hypot(d[..., 0], d[..., 1])
    np.fill_diagonal(dist, np.inf)
    s = np.clip((r[:, None] + r[None, :] + rho - dist) / rho, 0.0, None)
    w = k * s * s / np.where(dist > 0, dist, np.inf)
    f = np.zeros((len(r), 3))
    f[:, :2] = np.einsum("ij,ijk->ik", w, d)
    return f
