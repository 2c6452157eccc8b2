"""fdm: fictitious-domain / Lagrange-multiplier solver for rigid disks in planar elongational
Stokes flow on a fixed Q2-Q1 grid (D'Avino et al.; equation numbers refer to shared/paper.md)."""
from . import exact, scenes
from .errors import SceneError, SolveError
from .scene import Box, Particle, Scene, ThreeLayer, default_nc

__all__ = ["Box", "Particle", "Scene", "ThreeLayer", "SceneError", "SolveError", "scenes", "exact", "default_nc", "solve"]


def solve(scene, backend=None, **kw):
    """Solve one configuration (see `fdm.solver.solve`)."""
    from .solver import solve as _solve

    return _solve(scene, backend=backend, **kw)
