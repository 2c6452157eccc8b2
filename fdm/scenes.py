"""Ready-made scenes of the paper.

- `paper_single`: Section 5 test, one fixed disk R = 0.05 at the centre of the unit box,
  eps = 0.5, eta = 1, p = 0 at the bottom-left corner (Figs. 3-8).
- `box`: the same box with given particles (fixed or free).
- `three_layer`: the Table 1 domain with seeded random non-overlapping particles in A+B
  (Fig. 15).
- `periodic_array`: one fixed disk per periodic unit cell, mean flow (1, 0) (not in the
  paper; the square array of Sangani & Acrivos 1982).

Each takes `description` (`fdm.description`): None is the library's default description;
`paper_single` holds its disk by the paper's ring (Eq. 18) unless told otherwise, as the
Section 5 test it reproduces.
"""
from __future__ import annotations

import math
from typing import Callable, Optional, Sequence, Tuple, Union

import numpy as np

from .errors import SceneError
from .scene import Box, Particle, Periodic, Scene, ThreeLayer
from .validate import check_value, show

#: the Section 5 test's grid (elements per side of the unit box) and its N_c on that grid
PAPER_GRID = 100
PAPER_NC = 28


def _centres(where, centres):
    """`centres` as an (n, 2) float array; SceneError naming the type or shape otherwise (a
    file name or a flat list of numbers is not a list of centres)."""
    if isinstance(centres, (str, bytes, dict)) or np.ndim(centres) == 0:
        raise SceneError(f"{where}: centres must be a list of (x, y) pairs, got {type(centres).__name__} "
                         f"{show(centres)}")
    try:
        arr = np.asarray(centres, dtype=float)
    except (TypeError, ValueError):
        raise SceneError(f"{where}: centres must be a list of (x, y) pairs of numbers, got {show(centres)}") from None
    if arr.size == 0:
        return arr.reshape(0, 2)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise SceneError(f"{where}: centres must be a list of (x, y) pairs, got an array of shape {arr.shape}")
    return arr


def _radii(where, radius, n):
    """`radius` (one number or one per particle) as n floats; SceneError naming the type otherwise."""
    if isinstance(radius, (str, bytes, bool, dict)):
        raise SceneError(f"{where}: radius must be a number or one number per particle, got "
                         f"{type(radius).__name__} {show(radius)}")
    try:
        return np.broadcast_to(np.asarray(radius, float), (n,))
    except (TypeError, ValueError):
        raise SceneError(f"{where}: radius must be a number or {n} numbers (one per particle), "
                         f"got {show(radius)}") from None


def _compute(where, compute):
    """A str given as `compute` would be read letter by letter: refuse it by type."""
    if isinstance(compute, str):
        raise SceneError(f"{where}: compute must be a tuple of names such as ('bulk', 'split'), got the str "
                         f"{show(compute)}")
    return compute


def paper_single(grid: int = PAPER_GRID, nc: Optional[int] = PAPER_NC, radius: float = 0.05, theta: float = 0.0,
                 free: bool = False, L: float = 1.0, eps: float = 0.5, eta: float = 1.0,
                 compute: Tuple[str, ...] = ("bulk", "split"), backend: Optional[str] = None,
                 boundary_velocity: Optional[Callable] = None, description="ring") -> Scene:
    """The Section 5 validation test: one disk at the centre of an L x L box on a grid x grid mesh
    (``nc=None``: the default rule of `fdm.default_nc`).

    >>> scene = fdm.scenes.paper_single(grid=50, nc=None)
    >>> scene.domain.nx, scene.particles[0].radius, scene.nc_of(0)
    (50, 0.05, 16)
    """
    compute = _compute("paper_single", compute)
    return Scene(
        domain=Box(lx=L, ly=L, nx=grid, ny=grid),
        particles=(Particle(centre=(0.0, 0.0), radius=radius, nc=nc, theta=theta, free=free),),
        eta=eta, eps=eps, compute=compute, backend=backend, boundary_velocity=boundary_velocity,
        description=description,
    )


def box(centres, radius: Union[float, Sequence[float]] = 0.05, grid: int = 100, free: bool = True,
        nc: Optional[int] = None, theta: float = 0.0, L: float = 1.0, eps: float = 0.5, eta: float = 1.0,
        compute: Tuple[str, ...] = ("bulk", "split"), backend: Optional[str] = None, allow_overlap: bool = False,
        lubrication=False, description=None) -> Scene:
    """The paper's box with particles at `centres` (all the same radius, all free or all fixed).

    `lubrication`: False (the paper's method), True (`fdm.lubrication.Lubrication()` defaults: the table model) or
    a `Lubrication` with other settings.

    >>> pair = fdm.scenes.box([(-0.06, 0.0), (0.06, 0.0)], radius=0.05, grid=40, lubrication=True)
    >>> len(pair.particles), pair.lubrication.model, pair.particles[0].free
    (2, 'table', True)
    """
    centres = _centres("box", centres)
    radii = _radii("box", radius, len(centres))
    compute = _compute("box", compute)
    parts = tuple(Particle(centre=tuple(c), radius=float(r), nc=nc, theta=theta, free=free)
                  for c, r in zip(centres, radii))
    return Scene(domain=Box(lx=L, ly=L, nx=grid, ny=grid), particles=parts, eta=eta, eps=eps,
                 compute=compute, backend=backend, allow_overlap=allow_overlap, lubrication=lubrication,
                 description=description)


def random_centres(n: int, radius: float, half: Tuple[float, float], seed: int = 0, min_gap: float = 0.0,
                   max_tries: int = 200_000) -> np.ndarray:
    """`n` seeded random non-overlapping disk centres inside [-hx+R, hx-R] x [-hy+R, hy-R]
    (random sequential addition), as an (n, 2) array. Raises SceneError if the packing cannot
    be reached.

    >>> fdm.scenes.random_centres(3, 0.05, (0.5, 0.5), seed=1).shape
    (3, 2)
    """
    n = check_value("random_centres: n", n, "int>=0")
    radius = check_value("random_centres: radius", radius, "float>0")
    seed = check_value("random_centres: seed", seed, "int>=0")
    half = check_value("random_centres: half", half, "vec2")
    min_gap = check_value("random_centres: min_gap", min_gap, "float>=0")
    rng = np.random.default_rng(seed)
    hx, hy = half[0] - radius, half[1] - radius
    out = np.empty((n, 2))
    k = tries = 0
    while k < n:
        tries += 1
        if tries > max_tries:
            raise SceneError(f"could not place {n} non-overlapping disks of radius {radius} "
                             f"(placed {k} in {max_tries} draws)")
        c = rng.uniform([-hx, -hy], [hx, hy])
        if k and np.min(np.hypot(*(out[:k] - c).T)) < 2 * radius + min_gap:
            continue
        out[k] = c
        k += 1
    return out


def three_layer(n_particles: int = 150, radius: float = 0.03, seed: int = 0, nc: Optional[int] = None,
                free: bool = True, eps: float = 0.5, eta: float = 1.0, compute: Tuple[str, ...] = ("bulk",),
                backend: Optional[str] = None, description=None, **table1) -> Scene:
    """The Table 1 three-layer domain with seeded random non-overlapping particles in A+B.

    Keyword arguments in `table1` override the Table 1 mesh parameters (lxA, nxA, ...).

    >>> scene = fdm.scenes.three_layer(n_particles=150, radius=0.03)
    >>> len(scene.particles), scene.domain.nxA, scene.nc_of(0), fdm.scenes.three_layer(description="ring").nc_of(0)
    (150, 100, 24, 20)
    """
    n_particles = check_value("three_layer: n_particles", n_particles, "int>=0")
    radius = check_value("three_layer: radius", radius, "float>0")
    seed = check_value("three_layer: seed", seed, "int>=0")
    compute = _compute("three_layer", compute)
    dom = ThreeLayer(**table1)
    centres = random_centres(n_particles, radius, dom.particle_half, seed=seed)
    parts = tuple(Particle(centre=tuple(c), radius=radius, nc=nc, free=free) for c in centres)
    return Scene(domain=dom, particles=parts, eta=eta, eps=eps, compute=compute, backend=backend,
                 description=description)


def periodic_array(phi: float, grid: int = 100, nc: Optional[int] = None, lubrication: bool = False,
                   centre: Tuple[float, float] = (0.0, 0.0), L: float = 1.0, eta: float = 1.0,
                   backend: Optional[str] = None, description=None) -> Scene:
    """One fixed disk in an L x L periodic cell at area fraction `phi` (R = L sqrt(phi / pi)),
    imposed mean velocity (1, 0), on a grid x grid mesh: the square array of cylinders.

    ``fdm.solve(scene).force[0, 0] / (eta U)`` is the dimensionless drag per unit length, the
    quantity of Sangani & Acrivos (1982, Table 1) with U the superficial velocity; ``result.
    mean_pressure_gradient`` is <grad p> (= -force / L^2). `lubrication` must stay False: the
    near-contact model does not see the disk's periodic images (a SceneError says so).

    >>> cell = fdm.scenes.periodic_array(0.2, grid=40)
    >>> round(cell.particles[0].radius, 4), cell.domain.mean_velocity
    (0.2523, (1.0, 0.0))
    """
    if isinstance(phi, bool) or not isinstance(phi, (int, float)) or not 0 < phi < math.pi / 4:
        raise SceneError(f"periodic_array: phi must be a number in (0, pi/4) (square packing), got {phi!r}")
    lub = None
    if lubrication:
        from .lubrication import Lubrication

        lub = lubrication if isinstance(lubrication, Lubrication) else Lubrication(model="table")
    radius = L * math.sqrt(phi / math.pi)
    return Scene(domain=Periodic(lx=L, ly=L, nx=grid, ny=grid, mean_velocity=(1.0, 0.0)),
                 particles=(Particle(centre=tuple(centre), radius=radius, nc=nc, free=False),),
                 eta=eta, compute=("bulk",), backend=backend, lubrication=lub, description=description)
