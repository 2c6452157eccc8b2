"""The result of one solve, shared by `fdm.solve` and `bfm_reference.solve`.

Bulk-stress conventions (Eqs. 21-26), identical for both solvers:

- ``bulk_stress``     <sigma> = (1/A) int_A sigma dA over the outer domain of area A
  (fluid + particles), Eq. (21)/(25).
- ``fluid_stress``    <sigma>_f = (1/A) int_{A_f} sigma dA (fluid part only), Eq. (22)/(26).
- ``particle_stress`` (1/A) sum_i int_{dP_i} (sigma.n) x ds with x the absolute position and n
  the normal pointing out of the particle, Eq. (21)/(23). For force-free particles
  x and x - X_i give the same value.
- ``lubrication_stress`` (fdm with `fdm.lubrication` on) the pair stresslet (1/A) sum r_ij F_ij of
  the lubrication correction; a part of ``bulk_stress`` (of its particle part), not extra.
- bulk = fluid + particle. All are 2x2 numpy arrays (row i, column j = t_i x_j).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Optional

import numpy as np


@dataclass
class Result:
    """Outcome of one solve.

    Attributes
    ----------
    scene : the `fdm.scene.Scene` that was solved
    bulk_stress, fluid_stress, particle_stress : (2, 2) arrays or None
        See the module docstring; fluid/particle parts are None when not requested
        (fdm computes them only with ``'split'`` in ``scene.compute``).
    rigid : (n, 3) array
        U, V, omega of every particle (the prescribed values for fixed ones).
    backend : str
        Name of the linear solver that ran.
    residual : float
        Relative residual ||A x - b|| / ||b|| of the linear solve.
    timings : dict
        Seconds per stage.
    info : dict
        Solver-specific scalars (numbers of unknowns, mesh sizes, ...), JSON-serialisable.
    fields : dict
        Solver-specific arrays (fdm: 'u', 'p', 'lam', 'points', the bases), left out of
        `summary`.
    lubrication_stress : (2, 2) array or None
        See the module docstring; None when the correction is off.
    force : (n, 2) array or None
        Hydrodynamic force on each particle (fdm: the sum of its multipliers, the sign of Eq. 15;
        bfm_reference: the traction integral); None where the solver does not give it.
    mean_pressure_gradient : (2,) array or None
        <grad p> of a periodic cell (the multiplier of its imposed mean velocity, `fdm.periodic`);
        None for a bounded domain.

    Examples
    --------
    >>> result = fdm.solve(fdm.scenes.paper_single(grid=30, nc=None))
    >>> import numpy as np
    >>> bool(np.allclose(result.bulk_stress, result.fluid_stress + result.particle_stress))
    True
    >>> sorted(result.summary())[:4]
    ['backend', 'bulk_stress', 'fluid_stress', 'force']
    """

    scene: object
    bulk_stress: np.ndarray
    fluid_stress: Optional[np.ndarray]
    particle_stress: Optional[np.ndarray]
    rigid: np.ndarray
    backend: str
    residual: float
    timings: Dict[str, float] = field(default_factory=dict)
    info: Dict[str, object] = field(default_factory=dict)
    fields: Dict[str, object] = field(default_factory=dict, repr=False)
    lubrication_stress: Optional[np.ndarray] = None
    force: Optional[np.ndarray] = None
    mean_pressure_gradient: Optional[np.ndarray] = None

    def summary(self):
        """A JSON-serialisable dict of the scalar results."""
        def arr(a):
            return None if a is None else np.asarray(a).tolist()

        return {
            "bulk_stress": arr(self.bulk_stress),
            "fluid_stress": arr(self.fluid_stress),
            "particle_stress": arr(self.particle_stress),
            "lubrication_stress": arr(self.lubrication_stress),
            "force": arr(self.force),
            "mean_pressure_gradient": arr(self.mean_pressure_gradient),
            "rigid": arr(self.rigid),
            "backend": self.backend,
            "residual": float(self.residual),
            "timings": {k: float(v) for k, v in self.timings.items()},
            "info": {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in self.info.items()},
        }
