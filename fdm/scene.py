"""The solver-neutral description of one configuration: domain, fluid, flow, particles and
what to compute.

A `Scene` is a frozen dataclass, validated when it is built; both `fdm.solve` and
`bfm_reference.solve` take it. It holds geometry and physics only (plus the fdm grid
resolution, which the boundary-fitted reference ignores): meshes are built by the solvers.

Paper references: Eq. (5) imposed planar elongation, Eqs. (13)-(14) free particles,
Eq. (18) rigid-ring collocation (N_c points, first point at angle pi/2 + theta), Table 1 the
three-layer domain.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Callable, Optional, Tuple, Union

import numpy as np

from . import options
from .errors import SceneError
from .geometry import pair_gaps  # noqa: F401  (re-exported: fdm.scene.pair_gaps)
from .validate import boolean, check_size, finite, pair, positive, positive_int, show

#: smallest disk-wall gap of a box, in elements h (`Box.wall_gap`)
WALL_GAP_ELEMENTS = 1.0
#: the sign of (x, y) of each corner where the pressure may be pinned (`fdm.options.CORNERS`)
CORNERS = dict(zip(options.CORNERS, ((-1, -1), (1, -1), (-1, 1), (1, 1))))
COMPUTE = set(options.COMPUTE)


@dataclass(frozen=True)
class Particle:
    """A rigid disk.

    Parameters
    ----------
    centre : (float, float)
        Centre X_i.
    radius : float
        Radius R_i (> 0).
    nc : int or None
        Number of collocation points N_c (Eq. 18); None picks the default for the mesh
        (`default_nc`).
    theta : float
        Angular offset (rad) of the first collocation point from the top of the disk
        (the paper's Fig. 5: theta = 0 puts the first point at the highest point).
    free : bool
        True: force- and torque-free (U, V, omega are unknowns, Eqs. 13-14).
        False: fixed, moving with the prescribed `velocity` and `omega` (no rigid unknowns).
    velocity, omega
        Prescribed rigid motion of a fixed particle.

    Examples
    --------
    >>> fdm.Particle(centre=(0.1, 0.0), radius=0.05, free=True)
    Particle(centre=(0.1, 0.0), radius=0.05, nc=None, theta=0.0, free=True, velocity=(0.0, 0.0), omega=0.0)
    """

    centre: Tuple[float, float]
    radius: float
    nc: Optional[int] = None
    theta: float = 0.0
    free: bool = False
    velocity: Tuple[float, float] = (0.0, 0.0)
    omega: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "centre", pair("particle centre", self.centre))
        object.__setattr__(self, "velocity", pair("particle velocity", self.velocity))
        object.__setattr__(self, "free", boolean("particle free", self.free))
        finite("particle omega", self.omega)
        finite("particle theta", self.theta)
        positive("particle radius", self.radius)
        if self.nc is not None:
            object.__setattr__(self, "nc", positive_int("particle nc", self.nc))


class _UniformGrid:
    """What a uniform nx x ny grid on [-lx/2, lx/2] x [-ly/2, ly/2] answers (`Box`, `Periodic`)."""

    @property
    def half(self):
        """Half-widths of the outer boundary."""
        return (0.5 * self.lx, 0.5 * self.ly)

    def h_at(self, x, y):
        """Element size (max of the two directions) at a point of the particle region."""
        return max(self.lx / self.nx, self.ly / self.ny)

    @property
    def h_max(self):
        """Largest `h_at` over the particle region."""
        return self.h_at(0.0, 0.0)

    def region(self, x, y):
        """Region tag of points: 'A' everywhere inside the domain."""
        return np.full(np.shape(x), "A", dtype="<U1")


@dataclass(frozen=True)
class Box(_UniformGrid):
    """A single rectangle [-lx/2, lx/2] x [-ly/2, ly/2] with a uniform nx x ny fdm grid
    (the paper's Section 5 test: lx = ly = 1, 50x50 or 100x100).

    >>> box = fdm.Box(nx=50, ny=50)
    >>> box.h_max, box.half
    (0.02, (0.5, 0.5))
    """

    lx: float = 1.0
    ly: float = 1.0
    nx: int = 100
    ny: int = 100

    def __post_init__(self):
        for name in ("lx", "ly"):
            positive(f"box {name}", getattr(self, name))
        for name in ("nx", "ny"):
            object.__setattr__(self, name, positive_int(f"box {name}", getattr(self, name)))

    @property
    def wall_gap(self):
        """Smallest gap allowed between a disk and the box wall: `WALL_GAP_ELEMENTS` h.

        A thinner gap holds no element of the fdm grid, so fdm cannot represent the flow in it (a
        fixed disk touching the wall came out 50 times off the boundary-fitted reference); both
        solvers refuse it (`Scene`), random placement and relocation keep it. Above it fdm still
        under-resolves the gap: particle stress xx of a fixed disk R = 0.05 against
        `bfm_reference` (measured): -28% / -7% / -0.6% at gaps h / 2h / 4h on 50x50, -51% / -21%
        / -6% on 100x100."""
        return WALL_GAP_ELEMENTS * self.h_max

    @property
    def particle_half(self):
        """Half-widths of the rectangle particles may occupy (the box less `wall_gap`)."""
        return (0.5 * self.lx - self.wall_gap, 0.5 * self.ly - self.wall_gap)


@dataclass(frozen=True)
class ThreeLayer:
    """The three-layer domain of Table 1 / Fig. 11: sample A (lxA x lyA, nxA x nyA elements),
    relocation band B (width lxB, lyB; nxB, nyB elements) and particle-free band C (width lxC,
    lyC; nC elements across, trapezoidal, conforming with the B grid; Fig. 14).

    All lengths are centred at the origin: A = [-lxA/2, lxA/2] x [-lyA/2, lyA/2].

    >>> table1 = fdm.ThreeLayer()
    >>> table1.half_A, table1.particle_half, table1.half
    ((0.5, 0.5), (0.75, 0.75), (1.0, 1.0))
    """

    lxA: float = 1.0
    lyA: float = 1.0
    nxA: int = 100
    nyA: int = 100
    lxB: float = 0.25
    lyB: float = 0.25
    nxB: int = 25
    nyB: int = 25
    lxC: float = 0.25
    lyC: float = 0.25
    nxC: int = 7
    nyC: int = 7

    def __post_init__(self):
        for name in ("lxA", "lyA", "lxB", "lyB", "lxC", "lyC"):
            positive(f"three_layer {name}", getattr(self, name))
        for name in ("nxA", "nyA", "nxB", "nyB", "nxC", "nyC"):
            object.__setattr__(self, name, positive_int(f"three_layer {name}", getattr(self, name)))
        if self.nxC != self.nyC:
            # The C band is built from concentric rings of trapezoids (Fig. 14), which needs the
            # same number of layers on all four sides.
            raise SceneError(f"three_layer needs nxC == nyC (rings of trapezoids), got nxC={self.nxC}, nyC={self.nyC}")

    @property
    def half_A(self):
        return (0.5 * self.lxA, 0.5 * self.lyA)

    @property
    def particle_half(self):
        """Half-widths of the A+B square that particles may occupy."""
        return (0.5 * self.lxA + self.lxB, 0.5 * self.lyA + self.lyB)

    @property
    def half(self):
        """Half-widths of the outer boundary (where Eq. 5 is imposed)."""
        bx, by = self.particle_half
        return (bx + self.lxC, by + self.lyC)

    def h_at(self, x, y):
        ax, ay = self.half_A
        if abs(x) <= ax and abs(y) <= ay:
            return max(self.lxA / self.nxA, self.lyA / self.nyA)
        return max(self.lxB / self.nxB, self.lyB / self.nyB)

    @property
    def h_max(self):
        """Largest `h_at` over the particle region (A or B)."""
        return max(self.lxA / self.nxA, self.lyA / self.nyA, self.lxB / self.nxB, self.lyB / self.nyB)

    def region(self, x, y):
        """Region tag ('A', 'B' or 'C') of points (x, y) (arrays)."""
        x, y = np.abs(np.asarray(x, float)), np.abs(np.asarray(y, float))
        ax, ay = self.half_A
        bx, by = self.particle_half
        out = np.full(x.shape, "C", dtype="<U1")
        out[(x <= bx) & (y <= by)] = "B"
        out[(x <= ax) & (y <= ay)] = "A"
        return out


@dataclass(frozen=True)
class Periodic(_UniformGrid):
    """A doubly periodic cell [-lx/2, lx/2] x [-ly/2, ly/2] on a uniform nx x ny grid (not in
    the paper), driven by the imposed mean (superficial) velocity
    `mean_velocity` = (1/A) int_cell u dA, whose Lagrange multiplier is the mean pressure
    gradient (`fdm.periodic`). Disks may cross the sides (their rings wrap around); the
    pressure level is p~ = 0 at the scene's `pressure_corner` (all corners are one point).
    The bulk stress of a periodic solve holds the periodic pressure p~ only (not G . x).

    >>> cell = fdm.Periodic(nx=40, ny=40, mean_velocity=(1.0, 0.0))
    >>> cell.particle_half == cell.half
    True
    """

    lx: float = 1.0
    ly: float = 1.0
    nx: int = 100
    ny: int = 100
    mean_velocity: Tuple[float, float] = (1.0, 0.0)

    def __post_init__(self):
        from .periodic import MIN_CELLS

        for name in ("lx", "ly"):
            positive(f"periodic {name}", getattr(self, name))
        for name in ("nx", "ny"):
            n = positive_int(f"periodic {name}", getattr(self, name))
            if n < MIN_CELLS:
                raise SceneError(f"periodic {name} = {n}: the grid needs at least {MIN_CELLS} elements per side "
                                 "(with one, opposite sides of an element are the same dofs)")
            object.__setattr__(self, name, n)
        object.__setattr__(self, "mean_velocity", pair("periodic mean_velocity", self.mean_velocity))

    @property
    def particle_half(self):
        """Disks may sit anywhere in the cell (they wrap)."""
        return self.half


Domain = Union[Box, ThreeLayer, Periodic]


def default_nc(radius, h, density=1.0):
    """Default N_c: the smallest EVEN number of at least one point per element along the
    circumference, 2 ceil(pi R / h) (at least 8).

    Section 5.2 puts N_c,opt at about one point per element. Even, because odd N_c break the
    up-down mirror symmetry of the flow and scatter the bulk stress (reports/nc_convergence.md);
    the rule's error against N_c,opt at the Fig. 23 radii: reports/nc_opt_fig23.md."""
    return max(8, 2 * int(math.ceil(density * math.pi * radius / h - 1e-9)))


def dense_nc(radius, h):
    """N_c above which the rows approach linear dependence: 2 points per element along the
    circumference (`fdm.solve` logs a warning; the paper's growing overestimation, Fig. 4)."""
    return int(math.floor(2.0 * 2.0 * math.pi * radius / h))


def max_nc(radius, h):
    """Largest N_c accepted: collocation spacing no finer than h/4, i.e. half the Q2 velocity
    node spacing; beyond it the rows are (nearly) linearly dependent and the multipliers
    meaningless."""
    return int(math.floor(4.0 * 2.0 * math.pi * radius / h))


MIN_NC = 8


def boundary_data(fun, eps, x, y):
    """Outer-boundary Dirichlet velocity at points (x, y): the imposed planar elongation
    u = eps x, v = -eps y of Eq. (5), or ``fun(x, y)`` where a scene gives its own."""
    if fun is None:
        return eps * np.asarray(x, float), -eps * np.asarray(y, float)
    u, v = fun(x, y)
    return np.asarray(u, float), np.asarray(v, float)


@dataclass(frozen=True)
class Scene:
    """One configuration to solve.

    Parameters
    ----------
    domain : Box, ThreeLayer or Periodic
        Geometry and fdm grid resolution (Periodic: also the imposed mean velocity; `eps`,
        `boundary_velocity` are then unused).
    particles : tuple of Particle
    eta : float
        Viscosity (Pa s, > 0).
    eps : float
        Elongation rate of the imposed flow u = eps x, v = -eps y on the outer boundary (Eq. 5).
    boundary_velocity : callable or None
        Arbitrary Dirichlet data g(x, y) -> (u, v) on the outer boundary (vectorised); None
        means Eq. (5). Must be hashable (`fdm.Solver` and the one-shot `fdm.solve` key the fixed blocks by it).
    pressure_corner : str
        Outer corner where p = 0 ('bottom-left' as the paper, 'bottom-right', 'top-left',
        'top-right').
    compute : tuple of str
        'bulk' (total bulk stress, Eq. 25) and optionally 'split' (fluid/particle parts,
        Eqs. 23, 24, 26, which needs the interior integrals of p and D).
    allow_overlap : bool
        Accept overlapping particles (needed by dynamics; off by default).

    fdm-only options (the boundary-fitted reference ignores both: it has its own direct
    solver and resolves the gap flow with its mesh):

    backend : str or None
        fdm linear solver backend name (see `fdm.backends.available`); None = best available.
    lubrication : fdm.lubrication.Lubrication, bool or None
        fdm short-range lubrication correction for close pairs (not in the paper);
        True = default settings, None/False = off (the paper's method).
    description : fdm.description.Description, str or None
        Which points hold each disk (`fdm.description`): the paper's ring (Eq. 18) or the ring
        with a held interior; a name of `fdm.description.DESCRIPTIONS` or None (the default).

    Examples
    --------
    A scene is validated when it is built and is immutable; `replace` and `with_particles`
    return new ones:

    >>> scene = fdm.Scene(domain=fdm.Box(nx=50, ny=50), particles=(fdm.Particle((0.0, 0.0), 0.05),),
    ...                   compute=("bulk", "split"))
    >>> scene.nc_of(0), scene.description.name, round(scene.area, 3)
    (20, 'ring1.25_i0.025_b2_c1.5', 1.0)
    >>> fdm.Scene(particles=(fdm.Particle((0.0, 0.0), 0.6),))
    Traceback (most recent call last):
    ...
    fdm.errors.SceneError: particle 0 (centre (0.0, 0.0), radius 0.6) is not inside the box [-0.5, 0.5] x [-0.5, 0.5]
    """

    domain: Domain = field(default_factory=Box)
    particles: Tuple[Particle, ...] = ()
    eta: float = 1.0
    eps: float = 0.5
    boundary_velocity: Optional[Callable] = None
    pressure_corner: str = "bottom-left"
    compute: Tuple[str, ...] = ("bulk",)
    allow_overlap: bool = False
    backend: Optional[str] = None
    lubrication: Optional[object] = None
    description: Optional[object] = None

    def __post_init__(self):
        if not isinstance(self.domain, (Box, ThreeLayer, Periodic)):
            raise SceneError(f"domain must be a Box, ThreeLayer or Periodic, got {type(self.domain).__name__}")
        parts = tuple(self.particles)
        for p in parts:
            if not isinstance(p, Particle):
                raise SceneError(f"particles must be Particle objects, got {type(p).__name__}")
        object.__setattr__(self, "particles", parts)
        if isinstance(self.compute, str):
            raise SceneError(f"compute must be a tuple of names from {sorted(COMPUTE)}, got the string {show(self.compute)}")
        object.__setattr__(self, "compute", tuple(self.compute))
        object.__setattr__(self, "allow_overlap", boolean("allow_overlap", self.allow_overlap))
        positive("viscosity eta", self.eta)
        finite("elongation rate eps", self.eps)
        if self.pressure_corner not in CORNERS:
            raise SceneError(f"pressure_corner must be one of {sorted(CORNERS)}, got {show(self.pressure_corner)}")
        bad = set(self.compute) - COMPUTE
        if bad:
            raise SceneError(f"unknown compute entries {show(sorted(bad))}; allowed: {sorted(COMPUTE)}")
        if self.boundary_velocity is not None and not callable(self.boundary_velocity):
            raise SceneError(f"boundary_velocity must be callable g(x, y) -> (u, v), got {show(self.boundary_velocity)}")
        if self.backend is not None:
            from .backends import check_backend, names

            if not isinstance(self.backend, str) or len(self.backend) > 40:
                raise SceneError(f"backend must be one of {names()} or None, got {show(self.backend)}")
            check_backend(self.backend)
        from .lubrication import Lubrication

        lub = self.lubrication
        if lub is True:
            lub = Lubrication()
        elif lub is False:
            lub = None
        if lub is not None and not isinstance(lub, Lubrication):
            raise SceneError(f"lubrication must be an fdm.lubrication.Lubrication, True, False or None, got {show(lub)}")
        object.__setattr__(self, "lubrication", lub)
        from .description import description_of

        object.__setattr__(self, "description", description_of(self.description))
        if lub is not None and isinstance(self.domain, Periodic):
            # its pairs, retraction bands and drive (Eq. 5) do not see periodic images
            raise SceneError("the near-contact model (lubrication) is not implemented for a Periodic domain: "
                             "it does not see pairs across the cell sides; set lubrication=None")
        check_size(self.domain)
        self._check_particles()
        from .lubrication import check_scene

        check_scene(self)

    # ------------------------------------------------------------------ validation
    def _check_particles(self):
        if not self.particles:
            return
        if isinstance(self.domain, Periodic):
            from .periodic import check_particles

            check_particles(self)
            return self._check_nc()
        c = self.centres.tolist()
        c = np.asarray(c)
        r = self.radii
        box = isinstance(self.domain, Box)
        hx, hy = self.domain.half if box else self.domain.particle_half
        where = "the box" if box else "the A+B region"
        out = (np.abs(c[:, 0]) + r > hx) | (np.abs(c[:, 1]) + r > hy)
        if out.any():
            i = int(np.argmax(out))
            raise SceneError(
                f"particle {i} (centre {tuple(map(float, c[i]))}, radius {float(r[i])}) is not inside {where} "
                f"[-{hx}, {hx}] x [-{hy}, {hy}]" + ("" if box else " (region C must stay particle-free)")
            )
        if box:  # the same test as the relocation's `tangent`, so relocated disks pass it
            bx, by = self.domain.particle_half
            near = (np.abs(c[:, 0]) + r > bx) | (np.abs(c[:, 1]) + r > by)
            if near.any():
                i = int(np.argmax(near))
                gap = max(min(hx - abs(c[i, 0]), hy - abs(c[i, 1])) - r[i], 0.0)
                raise SceneError(
                    f"particle {i} (centre {tuple(map(float, c[i]))}, radius {float(r[i])}) is {gap:.3g} from the box "
                    f"wall; both solvers need a wall gap of at least {self.domain.wall_gap:.3g} = {WALL_GAP_ELEMENTS:g} h "
                    f"(the fdm grid cannot represent a thinner gap)"
                )
        if not self.allow_overlap and len(r) > 1:
            gap = pair_gaps(c, r)
            if (gap < 0).any():
                i, j = np.unravel_index(np.argmin(gap), gap.shape)
                raise SceneError(
                    f"particles {min(i, j)} and {max(i, j)} overlap (centres {tuple(map(float, c[i]))}, "
                    f"{tuple(map(float, c[j]))}, "
                    f"gap {gap[i, j]:.3g}); pass allow_overlap=True to accept it"
                )
        self._check_nc()

    def _check_nc(self):
        for i, p in enumerate(self.particles):
            h = self.domain.h_at(*p.centre)
            lo, hi = MIN_NC, max_nc(p.radius, h)
            if p.nc is not None and not lo <= p.nc <= hi:
                raise SceneError(
                    f"particle {i}: N_c = {p.nc} outside the allowed range [{lo}, {hi}] for radius {p.radius} "
                    f"on elements of size {h:g} (at most 4 points per element along the circumference)"
                )
            if p.nc is None and default_nc(p.radius, h, self.description.ring_density) > hi:
                raise SceneError(f"particle {i}: radius {p.radius} is too small for elements of size {h:g}")

    # ------------------------------------------------------------------ accessors
    @property
    def centres(self):
        """(n, 2) array of particle centres."""
        return np.array([p.centre for p in self.particles], dtype=float).reshape(-1, 2)

    @property
    def radii(self):
        return np.array([p.radius for p in self.particles], dtype=float)

    @property
    def free(self):
        """Boolean mask of free particles."""
        return np.array([p.free for p in self.particles], dtype=bool)

    def nc_of(self, i):
        """N_c of particle i (its own or the default for the local element size)."""
        p = self.particles[i]
        return p.nc if p.nc is not None else default_nc(p.radius, self.domain.h_at(*p.centre),
                                                        self.description.ring_density)

    def g(self, x, y):
        """Outer-boundary Dirichlet data at points (x, y) (`boundary_data`)."""
        return boundary_data(self.boundary_velocity, self.eps, x, y)

    @property
    def pressure_point(self):
        sx, sy = CORNERS[self.pressure_corner]
        hx, hy = self.domain.half
        return (sx * hx, sy * hy)

    @property
    def area(self):
        """Area of the outer domain (fluid + particles)."""
        hx, hy = self.domain.half
        return 4.0 * hx * hy

    def with_particles(self, particles):
        """Copy of the scene with other particles (the time loop's only change)."""
        return replace(self, particles=tuple(particles))

    def replace(self, **kw):
        return replace(self, **kw)
