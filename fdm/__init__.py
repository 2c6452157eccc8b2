"""fdm: fictitious-domain / Lagrange-multiplier solver for rigid disks in planar elongational
Stokes flow on a fixed Q2-Q1 grid (D'Avino et al.; equation numbers refer to shared/paper.md)."""
from typing import TYPE_CHECKING, Optional

from . import exact, scenes
from .errors import SceneError, SolveError
from .scene import Box, Particle, Periodic, Scene, ThreeLayer, default_nc

if TYPE_CHECKING:
    from .result import Result

__all__ = ["Box", "Particle", "Periodic", "Scene", "ThreeLayer", "SceneError", "SolveError", "Solver", "scenes", "exact",
           "default_nc", "solve", "system"]


def solve(scene: Scene, backend: Optional[str] = None, **kw) -> "Result":
    """Solve one configuration: the bulk stress (Eq. 25), its split (Eqs. 23, 26) and the rigid
    motion of the particles, as a `fdm.result.Result`. The one-shot form of `fdm.Solver`
    (`fdm.solver.solve`; keyword arguments as `Solver.solve`): the fixed fluid blocks of a mesh
    are kept for the next solve on it.

    >>> result = fdm.solve(fdm.scenes.paper_single(grid=30, nc=None))
    >>> result.bulk_stress.shape, result.backend, result.residual < 1e-10
    ((2, 2), 'pardiso', True)
    """
    from .solver import solve as _solve

    return _solve(scene, backend=backend, **kw)


def __getattr__(name):
    # `fdm.Solver` (fdm.solver.Solver) is imported on first use: scikit-fem loads only then
    if name == "Solver":
        from .solver import Solver

        return Solver
    raise AttributeError(f"module 'fdm' has no attribute {name!r}")


def system(scene: Scene, **kw):
    """The linear system of one configuration as data (`fdm.matrix.system`): the upper triangle
    ``U`` of the symmetric matrix, the right-hand side ``b`` and the ``layout`` of the unknowns.

    >>> data = fdm.system(fdm.scenes.paper_single(grid=10, nc=8))
    >>> data.U.shape[0] == data.b.size == data.layout["n_unknowns"]
    True
    """
    from .matrix import system as _system

    return _system(scene, **kw)
