"""Boundary-fitted (BFM) Stokes reference solver on NGSolve with gmsh meshes.

It solves the fluid problem of the paper, Eqs. (1)-(5), on the outer rectangle of a
`fdm.scene.Scene` minus its particle disks, with Taylor-Hood P_k-P_(k-1) elements on an
isoparametric mesh, and returns the Batchelor bulk stress, Eqs. (21)-(22), in a
`fdm.result.Result` with the same conventions as `fdm.solve`.

Public API
----------
solve(scene, h_surface=None, h_far=None, order=None, inverse=None, tol=None, estimate=True) -> Result
    (info['error_estimate']: relative difference of the particle stress to one order higher;
    order=None raises the order until it is below tol, default 1e-5)
solve_fields(...) -> Solution (Result plus the mesh and the u, p fields)
exact_errors(solution, eps, a, eta) -> dict of L2 errors against `fdm.exact`
converged_paper_reference(...) -> Result of the Section 5 test on the converged mesh
"""
from .mesh import build_mesh, resolve_sizes
from .reference import converged_paper_reference, exact_errors
from .solver import Solution, solve, solve_fields

__all__ = ["solve", "solve_fields", "Solution", "build_mesh", "resolve_sizes", "exact_errors",
           "converged_paper_reference"]
