"""Ready-made scenes of the paper.

- `paper_single`: Section 5 test, one fixed disk R = 0.05 at the centre of the unit box,
  eps = 0.5, eta = 1, p = 0 at the bottom-left corner (Figs. 3-8).
- `box`: the same box with given particles (fixed or free).
- `three_layer`: the Table 1 domain with seeded random non-overlapping particles in A+B
  (Fig. 15).
- `periodic_array`: one fixed disk per periodic unit cell, mean flow (1, 0) (not in the
  paper; the square array of Sangani & Acrivos 1982).
"""
from __future__ import annotations

import math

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


def paper_single(grid=PAPER_GRID, nc=PAPER_NC, radius=0.05, theta=0.0, free=False, L=1.0, eps=0.5, eta=1.0,
                 compute=("bulk", "split"), backend=None, boundary_velocity=None):
    """The Section 5 validation test: one disk at the centre of an L x L box on a grid x grid mesh."""
    compute = _compute("paper_single", compute)
    return Scene(
        domain=Box(lx=L, ly=L, nx=grid, ny=grid),
        particles=(Particle(centre=(0.0, 0.0), radius=radius, nc=nc, theta=theta, free=free),),
        eta=eta, eps=eps, compute=compute, backend=backend, boundary_velocity=boundary_velocity,
    )


def box(centres, radius=0.05, grid=100, free=True, nc=None, theta=0.0, L=1.0, eps=0.5, eta=1.0,
        compute=("bulk", "split"), backend=None, allow_overlap=False, lubrication=False):
    """The paper's box with particles at `centres` (all the same radius, all free or all fixed).

    `lubrication`: False (the paper's method), True (`fdm.lubrication.Lubrication()` defaults: the table model) or
    a `Lubrication` with other settings."""
    centres = _centres("box", centres)
    radii = _radii("box", radius, len(centres))
    compute = _compute("box", compute)
    parts = tuple(Particle(centre=tuple(c), radius=float(r), nc=nc, theta=theta, free=free)
                  for c, r in zip(centres, radii))
    return Scene(domain=Box(lx=L, ly=L, nx=grid, ny=grid), particles=parts, eta=eta, eps=eps,
                 compute=compute, backend=backend, allow_overlap=allow_overlap, lubrication=lubrication)


def random_centres(n, radius, half, seed=0, min_gap=0.0, max_tries=200_000):
    """`n` seeded random non-overlapping disk centres inside [-hx+R, hx-R] x [-hy+R, hy-R]
    (random sequential addition). Raises SceneError if the packing cannot be reached."""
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


def three_layer(n_particles=150, radius=0.03, seed=0, nc=None, free=True, eps=0.5, eta=1.0,
                compute=("bulk",), backend=None, **table1):
    """The Table 1 three-layer domain with seeded random non-overlapping particles in A+B.

    Keyword arguments in `table1` override the Table 1 mesh parameters (lxA, nxA, ...)."""
    n_particles = check_value("three_layer: n_particles", n_particles, "int>=0")
    radius = check_value("three_layer: radius", radius, "float>0")
    seed = check_value("three_layer: seed", seed, "int>=0")
    compute = _compute("three_layer", compute)
    dom = ThreeLayer(**table1)
    centres = random_centres(n_particles, radius, dom.particle_half, seed=seed)
    parts = tuple(Particle(centre=tuple(c), radius=radius, nc=nc, free=free) for c in centres)
    return Scene(domain=dom, particles=parts, eta=eta, eps=eps, compute=compute, backend=backend)


def periodic_array(phi, grid=100, nc=None, lubrication=False, centre=(0.0, 0.0), L=1.0, eta=1.0, backend=None):
    """One fixed disk in an L x L periodic cell at area fraction `phi` (R = L sqrt(phi / pi)),
    imposed mean velocity (1, 0), on a grid x grid mesh: the square array of cylinders.

    ``fdm.solve(scene).force[0, 0] / (eta U)`` is the dimensionless drag per unit length, the
    quantity of Sangani & Acrivos (1982, Table 1) with U the superficial velocity; ``result.
    mean_pressure_gradient`` is <grad p> (= -force / L^2). `lubrication` must stay False: the
    near-contact model does not see the disk's periodic images (a SceneError says so)."""
    if isinstance(phi, bool) or not isinstance(phi, (int, float)) or not 0 < phi < math.pi / 4:
        raise SceneError(f"periodic_array: phi must be a number in (0, pi/4) (square packing), got {phi!r}")
    lub = None
    if lubrication:
        from .lubrication import Lubrication

        lub = lubrication if isinstance(lubrication, Lubrication) else Lubrication(model="table")
    radius = L * math.sqrt(phi / math.pi)
    return Scene(domain=Periodic(lx=L, ly=L, nx=grid, ny=grid, mean_velocity=(1.0, 0.0)),
                 particles=(Particle(centre=tuple(centre), radius=radius, nc=nc, free=False),),
                 eta=eta, compute=("bulk",), backend=backend, lubrication=lub)
