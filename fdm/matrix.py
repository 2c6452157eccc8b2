"""The linear system of one configuration as data: the symmetric upper triangle,
the right-hand side and the unknown layout, for benchmarking other solvers on the real system
(``fdm matrix SCENE.toml OUT.mtx`` writes it as Matrix Market)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp


@dataclass
class SystemData:
    """Upper triangle `U` (CSR, every diagonal entry stored), right-hand side `b` and the
    layout: unknowns [0, n_lambda) multipliers (2 per collocation point, x then y), then
    n_rigid rigid unknowns (U, V, omega per free particle), then n_velocity_free free Q2
    velocity dofs and n_pressure_free free Q1 pressure dofs (`fdm.assemble`), then (periodic
    cell only) n_mean_gradient = 2 components of the mean pressure gradient (`fdm.periodic`);
    n_unknowns in all. The names are those of `fdm.result.Result.info` where the count is the same
    (n_lambda, n_rigid, n_unknowns); its n_velocity / n_pressure count every dof of the space,
    the constrained ones included, hence the ``_free`` here."""

    U: sp.csr_matrix
    b: np.ndarray
    layout: dict


def system(scene, solver=None, drop_covered=None):
    """`SystemData` of `scene` (built with `solver`, a `fdm.Solver`, if given)."""
    from .errors import SceneError
    from .scene import Scene
    from .solver import Solver

    if not isinstance(scene, Scene):
        raise SceneError(f"fdm.system needs an fdm.Scene, got {type(scene).__name__}")
    if solver is not None and not isinstance(solver, Solver):
        raise SceneError(f"fdm.system: solver must be an fdm.Solver or None, got {type(solver).__name__}")
    s = solver or Solver(scene)
    sysm, _, _ = s.system(scene, drop_covered=drop_covered)
    fs = s.fixed
    layout = {"n_lambda": sysm.n_lam, "n_rigid": sysm.n_rigid, "n_velocity_free": int(fs.u_free.size),
              "n_pressure_free": int(fs.p_free.size), "n_mean_gradient": int(fs.n_mean),
              "n_unknowns": int(sysm.U.shape[0]),
              "symmetry": "upper triangle stored"}
    return SystemData(U=sysm.U, b=sysm.b, layout=layout)


def rhs_path(path):
    """The right-hand side file written beside the matrix file `path` (OUT.mtx -> OUT.rhs.mtx)."""
    return path[:-4] + ".rhs.mtx" if path.endswith(".mtx") else path + ".rhs.mtx"


def write_mtx(data, path):
    """Matrix Market files: `path` (symmetric, upper triangle as given) and `path`.rhs.mtx (b).
    The layout goes in the header comment. Both are written whole before either replaces an
    old file (`fdm.outputs.write_many`: a full disk is a one-line SceneError, old files kept)."""
    import scipy.io

    from .outputs import write_many

    comment = "fdm saddle-point system (Eqs. 15-18); layout " + ", ".join(f"{k}={v}" for k, v in data.layout.items())
    rhs = rhs_path(path)
    # Matrix Market's symmetric format stores the lower triangle: write U^T (same matrix)
    write_many([(path, lambda f: scipy.io.mmwrite(f, data.U.T.tocoo(), comment=comment, symmetry="symmetric")),
                (rhs, lambda f: scipy.io.mmwrite(f, data.b.reshape(-1, 1), comment="right-hand side of " + path))],
               binary=True)
    return path, rhs
