"""Assembly of the symmetric saddle-point system of Eqs. (15)-(18).

Unknowns, in this order: multipliers lambda (2 per collocation point), rigid-body velocities
(U, V, omega) of free particles, free velocity dofs, free pressure dofs. The matrix is stored
as its upper triangle (CSR, every diagonal entry stored)::

    [ 0    -G    C    0  ]   lambda rows: C u - G q = rigid velocity of fixed particles - C_D g
    [ .     R    0    0  ]   rigid rows: -G^T lambda + R q = 0 (force- and torque-free, Eqs. 13-14;
                                 R = 0 unless the scene asks for `fdm.lubrication`)
    [ .     .    K    B^T]   momentum: 2 eta D(u):D(v) - p div v + <v, lambda> (Eq. 15)
    [ .     .    .    0  ]   continuity (Eq. 16)

The fluid blocks K, B never change on the fixed mesh: `fixed_system` assembles them (once per
(mesh, eta, boundary data); `fdm.solver.Solver` holds the result). Per configuration only the small top block rows
(collocation + rigid map) are built, and the fixed blocks are appended by concatenating CSR
arrays (no bmat, no COO round trip of the 8M fixed nonzeros).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np
import scipy.sparse as sp
from skfem import Basis, BilinearForm, ElementQuad1, ElementQuad2, ElementVector, LinearForm, asm
from skfem.helpers import ddot, div, sym_grad

from . import mesh as fmesh
from .mesh import eval_rows
from .rigid_ring import rigid_map


@dataclass(eq=False)
class FixedSystem:
    """Everything that depends only on the mesh, the viscosity and the outer boundary data."""

    grid: fmesh.GridMesh
    basis_u: Basis      # vector Q2
    basis_s: Basis      # scalar Q2 (point evaluation)
    basis_p: Basis      # Q1
    vec_of_scalar: np.ndarray   # (2, Ns): vector dof of component c of scalar dof
    u_free: np.ndarray
    u_bc: np.ndarray
    g: np.ndarray               # (Nu,) Dirichlet values (zero off the boundary)
    free_index: np.ndarray      # (Nu,) index among free velocity dofs, -1 on the boundary
    p_free: np.ndarray
    p_pin: int
    F: sp.csr_matrix            # upper triangle of [[K_ff, B_f^T], [B_f, 0]]
    rhs: np.ndarray             # -[K_fD g; B_fD g]
    int_p: np.ndarray           # (Np,) int phi_p dA over the whole domain
    int_grad: np.ndarray        # (2, 2, Nu) int d(phi_u)_i / dx_j dA
    area: float
    eta: float
    _shifted: dict = field(default_factory=dict)
    #: keys of the mesh mapping's Jacobian cache made by the fixed assembly (`forget_point_caches`)
    _jacobians_kept: frozenset = frozenset()
    #: derived data computed on first use and kept with the blocks (fluid ordering, region-A
    #: functionals): whoever holds the FixedSystem holds them
    derived: dict = field(default_factory=dict)
    #: periodic cell (`fdm.periodic`): full dof = prolong_u @ periodic dof (None otherwise);
    #: the last n_mean fluid unknowns are the mean pressure gradient G
    prolong_u: Optional[sp.csr_matrix] = None
    prolong_p: Optional[sp.csr_matrix] = None
    n_mean: int = 0

    @property
    def n_fixed(self):
        return self.F.shape[0]

    def shifted(self, m):
        """Column indices of F shifted by m (the last m only: each copy is 8 bytes per fixed
        nonzero, ~23 MB on the Table 1 mesh, and m changes whenever the number of multipliers
        does: a copy kept per m would add one such block to a run's peak memory for every
        multiplier count the run passes through)."""
        if m not in self._shifted:
            self._shifted.clear()
            self._shifted[m] = self.F.indices.astype(np.int64) + m
        return self._shifted[m]

    def forget_point_caches(self):
        """Drop the Jacobians that scikit-fem cached at points of earlier configurations.

        skfem's `MappingIsoparametric.J` keeps every Jacobian it evaluates in an unbounded dict
        keyed on the points (skfem 12.0.2, `mapping_isoparametric.py`); the collocation points
        move every step, so without this the dict grows by ~4 MB per step of a 225-disk run
        (`reports/performance.md`, memory along a run). The entries made while assembling the fixed blocks are kept; `Solver.solve`
        calls this first, so at most one configuration's entries live at a time."""
        cache = getattr(getattr(self.grid.mesh, "_cached_mapping", None), "_cache", None)
        if cache is not None and len(cache) > len(self._jacobians_kept):
            for k in [k for k in cache if k not in self._jacobians_kept]:
                del cache[k]


class _BC:
    """Hashable wrapper of the outer-boundary Dirichlet data of a scene (the data itself is
    `fdm.scene.boundary_data`, Eq. 5, its one home)."""

    def __init__(self, scene):
        self.fun, self.eps = scene.boundary_velocity, float(scene.eps)

    def key(self):
        return (self.fun, None if self.fun is not None else self.eps)

    def __call__(self, x, y):
        from .scene import boundary_data

        return boundary_data(self.fun, self.eps, x, y)

    def __eq__(self, other):
        return self.key() == other.key()

    def __hash__(self):
        return hash(self.key())


def fixed_key(scene):
    """What the fixed blocks depend on: domain (mesh), viscosity, outer boundary data and the
    pressure pin. Two scenes with equal keys share a `FixedSystem`."""
    return (scene.domain, float(scene.eta), _BC(scene), scene.pressure_point)


def fixed_system(scene):
    """Assemble the `FixedSystem` of a scene (scikit-fem; 5 s on the Table 1 mesh: hold it,
    e.g. in a `fdm.solver.Solver`, rather than calling this per configuration)."""
    return _fixed(*fixed_key(scene))


def _fixed(domain, eta, bc, pressure_point):
    grid = fmesh.build(domain)
    m = grid.mesh
    bu = Basis(m, ElementVector(ElementQuad2()), intorder=4)
    bs = bu.with_element(ElementQuad2())
    bp = bu.with_element(ElementQuad1())

    vos = np.empty((2, bs.N), dtype=np.int64)
    for kind in ("nodal_dofs", "facet_dofs", "interior_dofs"):
        sd, vd = getattr(bs, kind), getattr(bu, kind)
        if sd.size:
            vos[:, sd[0]] = vd
    comp = np.empty(bu.N, dtype=np.int64)
    comp[vos[0]], comp[vos[1]] = 0, 1

    K = asm(BilinearForm(lambda u, v, w: 2.0 * eta * ddot(sym_grad(u), sym_grad(v))), bu)
    B = asm(BilinearForm(lambda u, q, w: -q * div(u)), bu, bp)

    int_p = asm(LinearForm(lambda q, w: q), bp)
    int_grad = np.array([[asm(LinearForm(lambda v, w, i=i, j=j: v.grad[i][j]), bu) for j in range(2)]
                         for i in range(2)])
    hx, hy = domain.half
    common = dict(grid=grid, basis_u=bu, basis_s=bs, basis_p=bp, vec_of_scalar=vos, int_p=int_p,
                  int_grad=int_grad, area=4.0 * hx * hy, eta=eta)
    if grid.period is not None:                 # periodic cell: no outer boundary (fdm.periodic)
        from .periodic import fixed_blocks

        per = fixed_blocks(domain, eta, bu, bp, comp, K, B, pressure_point, m.p)
        return FixedSystem(u_bc=np.zeros(0, np.int64), g=np.zeros(bu.N), _jacobians_kept=_jacobian_keys(m), **per,
                           **common)

    u_bc = bu.get_dofs().all()
    u_free = np.setdiff1d(np.arange(bu.N), u_bc)
    x, y = bu.doflocs[:, u_bc]
    gu, gv = bc(x, y)
    g = np.zeros(bu.N)
    g[u_bc] = np.where(comp[u_bc] == 0, gu, gv)
    free_index = np.full(bu.N, -1, dtype=np.int64)
    free_index[u_free] = np.arange(u_free.size)

    p_pin = int(np.argmin(np.hypot(m.p[0] - pressure_point[0], m.p[1] - pressure_point[1])))
    p_free = np.setdiff1d(np.arange(bp.N), [p_pin])

    Kc, Bc = K.tocsr(), B.tocsr()
    Kff = Kc[u_free][:, u_free]
    Bf = Bc[p_free][:, u_free]
    Z = sp.csr_matrix((np.zeros(p_free.size), (np.arange(p_free.size), np.arange(p_free.size))),
                      shape=(p_free.size, p_free.size))
    F = sp.bmat([[sp.triu(Kff), Bf.T], [None, Z]], format="csr")
    F.sort_indices()
    rhs = -np.concatenate([Kc[u_free] @ g, Bc[p_free] @ g])
    return FixedSystem(u_free=u_free, u_bc=u_bc, g=g, free_index=free_index, p_free=p_free, p_pin=p_pin, F=F,
                       rhs=rhs, _jacobians_kept=_jacobian_keys(m), **common)


def _jacobian_keys(mesh):
    """Keys of the mesh mapping's Jacobian cache now (`FixedSystem.forget_point_caches`)."""
    return frozenset(getattr(getattr(mesh, "_cached_mapping", None), "_cache", {}))


def collocation_rows(fs, points):
    """COO triplets of the collocation matrix C (2 n_points x Nu, all velocity dofs):
    row 2k + c evaluates velocity component c at point k (Eq. 18)."""
    sdofs, phi = eval_rows(fs.grid, fs.basis_s, points)   # (9, n)
    n = points.shape[0]
    rows = np.concatenate([np.broadcast_to(2 * np.arange(n), phi.shape).ravel(),
                           np.broadcast_to(2 * np.arange(n) + 1, phi.shape).ravel()])
    cols = np.concatenate([fs.vec_of_scalar[0][sdofs].ravel(), fs.vec_of_scalar[1][sdofs].ravel()])
    vals = np.concatenate([phi.ravel(), phi.ravel()])
    return rows, cols, vals


@dataclass
class System:
    """One configuration's linear system (upper triangle) and how to unpack its solution."""

    U: sp.csr_matrix
    b: np.ndarray
    n_lam: int
    n_rigid: int

    @property
    def offsets(self):
        """Block offsets (lambda, rigid, u, p) for np.split."""
        return np.cumsum([self.n_lam, self.n_rigid])


def build_system(fs, scene, rg, lub=None):
    """Assemble the system of one configuration (only the collocation rows are new).

    `lub`: optional ((rows, cols, vals), rhs) of the lubrication resistance in the rigid block
    (`fdm.lubrication.rigid_block`, upper triangle)."""
    n_lam = 2 * rg.points.shape[0]
    (gr, gc, gv), prescribed, n_rigid = rigid_map(scene, rg)
    if lub is None:
        e = np.zeros(0, dtype=np.int64)
        lub = ((e, e, np.zeros(0)), np.zeros(n_rigid))
    (lr, lc, lv), lrhs = lub
    m = n_lam + n_rigid
    r, c, v = collocation_rows(fs, rg.points)
    fi = fs.free_index[c]
    inner = fi >= 0
    rhs_lam = prescribed - np.bincount(r[~inner], weights=v[~inner] * fs.g[c[~inner]], minlength=n_lam)
    diag = np.arange(m)
    rows = np.concatenate([diag, r[inner], gr, n_lam + lr])
    cols = np.concatenate([diag, m + fi[inner], n_lam + gc, n_lam + lc])
    vals = np.concatenate([np.zeros(m), v[inner], -gv, lv])
    top = sp.csr_matrix((vals, (rows, cols)), shape=(m, m + fs.n_fixed))
    top.sort_indices()
    F = fs.F
    U = sp.csr_matrix((np.concatenate([top.data, F.data]),
                       np.concatenate([top.indices.astype(np.int64), fs.shifted(m)]),
                       np.concatenate([top.indptr.astype(np.int64), F.indptr[1:].astype(np.int64) + top.nnz])),
                      shape=(m + fs.n_fixed, m + fs.n_fixed))
    U.has_sorted_indices = True
    b = np.concatenate([rhs_lam, lrhs, fs.rhs])
    return System(U=U, b=b, n_lam=n_lam, n_rigid=n_rigid)


def unpack(fs, system, x):
    """Split a solution vector into (lam (n_points, 2), rigid (n_free, 3), u (Nu,), p (Np,));
    for a periodic cell p is its periodic part p~ (`mean_gradient` gives G)."""
    lam, rig, rest = np.split(x, system.offsets)
    if fs.prolong_u is not None:
        from .periodic import unpack as unpack_periodic

        u, p, _ = unpack_periodic(fs, rest)
        return lam.reshape(-1, 2), rig.reshape(-1, 3), u, p
    nuf = fs.u_free.size
    u = fs.g.copy()
    u[fs.u_free] = rest[:nuf]
    p = np.zeros(fs.basis_p.N)
    p[fs.p_free] = rest[nuf:]
    return lam.reshape(-1, 2), rig.reshape(-1, 3), u, p


def mean_gradient(fs, x):
    """Mean pressure gradient G (2,) of a periodic solution (its last unknowns); None otherwise."""
    return x[-fs.n_mean:].copy() if fs.n_mean else None
