"""The doubly periodic cell (not in the paper): geometry checks of its particles and the fixed Q2-Q1
blocks on the periodic grid.

Flow: u is periodic, p = p~ + G . x with p~ periodic and G the mean pressure gradient; the
cell is driven by an imposed mean (superficial) velocity U = (1/A) int_cell u dA, whose Lagrange
multiplier is G. Eq. (15) gains the term G . int v dA and one constraint row per component:

    int 2 eta D(u):D(v) - p~ div v + G . v dA + <v, lambda> = 0,   int u dA = A U,   (15'), (16')

Testing (15') with v = e_x (a constant is in the periodic space) gives sum_k lambda_k = -A G
exactly: the force on the particles (the multipliers) balances the mean pressure gradient over
the cell (Sangani & Acrivos 1982 define the drag per cylinder the same way, F = -A <dp/dx>).

Periodic DOFs. The Q2 and Q1 dofs of the full tensor grid are identified across opposite
sides by a 0/1 prolongation matrix P (full dof = P periodic dof) and the fluid blocks become
K_p = P^T K P, B_p = P_p^T B P. Why not scikit-fem's own periodic meshes (`MeshQuad1DG.periodic`,
docs ex42): they exist for the low-order DG-geometry meshes and would need every Q2 facet /
interior dof, the tensor-grid point location (`fdm.mesh.GridMesh.locate`) and the collocation
rows re-derived on a mesh whose coordinates jump across the seam; P keeps the ordinary Box mesh
and basis unchanged (collocation rows, quadrature, point evaluation), and a point of a ring
outside the cell is simply wrapped into it (`fdm.mesh.reference_coords`).

Imports only numpy, scipy, scikit-fem and fdm's own modules.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .errors import SceneError

#: smallest number of elements along a side of a periodic cell: with one element the two
#: opposite sides of that element are the same dofs
MIN_CELLS = 2


# ------------------------------------------------------------------ geometry of the images
def image_offsets(centres, domain):
    """Minimum-image separations d_ij = X_j - X_i - L round((X_j - X_i) / L), (n, n, 2)."""
    c = np.asarray(centres, float).reshape(-1, 2)
    L = np.array([domain.lx, domain.ly])
    d = c[None, :, :] - c[:, None, :]
    return d - L * np.round(d / L)


def periodic_gaps(centres, radii, domain):
    """Surface gaps to the nearest periodic image, (n, n): |d_ij| - R_i - R_j off the diagonal
    and min(lx, ly) - 2 R_i (a disk and its own nearest image) on it."""
    r = np.asarray(radii, float)
    d = image_offsets(centres, domain)
    gap = np.hypot(d[..., 0], d[..., 1]) - (r[:, None] + r[None, :])
    np.fill_diagonal(gap, min(domain.lx, domain.ly) - 2.0 * r)
    return gap


def check_particles(scene):
    """SceneError for particles a periodic cell cannot hold: a disk that reaches its own periodic
    image (diameter >= the shorter side) or (unless `allow_overlap`) two disks or images that
    overlap. A centre outside the cell is accepted: it stands for its image inside."""
    dom, c, r = scene.domain, scene.centres, scene.radii
    big = 2.0 * r >= min(dom.lx, dom.ly)
    if big.any():
        i = int(np.argmax(big))
        raise SceneError(f"particle {i}: diameter {2 * float(r[i]):.6g} is not smaller than the periodic cell "
                         f"{dom.lx:g} x {dom.ly:g}; the disk would overlap its own periodic image")
    if not scene.allow_overlap and len(r) > 1:
        gap = periodic_gaps(c, r, dom)
        np.fill_diagonal(gap, np.inf)
        if (gap < 0).any():
            i, j = np.unravel_index(np.argmin(gap), gap.shape)
            raise SceneError(f"particles {min(i, j)} and {max(i, j)} overlap across the periodic cell (nearest "
                             f"images, gap {gap[i, j]:.3g}); pass allow_overlap=True to accept it")


# ------------------------------------------------------------------ periodic dofs
def identify(doflocs, comp, domain, per_side):
    """Periodic index of every full dof: dofs whose positions differ by a multiple of (lx, ly)
    and that belong to the same component share an index.

    doflocs : (2, N) positions; comp : (N,) component (0 for a scalar basis);
    per_side : (mx, my) dof spacings per period (2 nx for Q2, nx for Q1; the dofs lie on that
    lattice). Returns (index (N,), number of periodic dofs)."""
    hx, hy = domain.half
    mx, my = per_side
    ix = np.rint((doflocs[0] + hx) / domain.lx * mx).astype(np.int64) % mx
    iy = np.rint((doflocs[1] + hy) / domain.ly * my).astype(np.int64) % my
    _, index = np.unique((comp * my + iy) * mx + ix, return_inverse=True)
    return index.ravel(), int(index.max()) + 1


def prolongation(index, n):
    """0/1 matrix P (N x n): P[k, index[k]] = 1 (full dof k copies periodic dof index[k])."""
    return sp.csr_matrix((np.ones(index.size), (np.arange(index.size), index)), shape=(index.size, n))


def fixed_blocks(domain, eta, bu, bp, comp, K, B, pressure_point, mesh_p):
    """The periodic fixed system's arrays (see the module docstring).

    Returns a dict for `fdm.assemble.FixedSystem`: F (upper triangle of
    [[K_p, B_p^T, M], [B_p, 0, 0], [M^T, 0, 0]] without the pinned pressure row), rhs
    (0, 0, A U), the prolongations, the velocity index map and the pressure pin. M (n_u x 2)
    holds int phi_c dA of every periodic velocity dof, Eq. (16')."""
    from skfem import LinearForm, asm

    iu, nu = identify(bu.doflocs, comp, domain, (2 * domain.nx, 2 * domain.ny))
    ip, npr = identify(bp.doflocs, np.zeros(bp.N, np.int64), domain, (domain.nx, domain.ny))
    Pu, Pp = prolongation(iu, nu), prolongation(ip, npr)
    Kp = (Pu.T @ K @ Pu).tocsr()
    Bp = (Pp.T @ B @ Pu).tocsr()
    vert = int(np.argmin(np.hypot(mesh_p[0] - pressure_point[0], mesh_p[1] - pressure_point[1])))
    p_pin = int(ip[vert])                      # the pressure level: p~ = 0 at that vertex
    p_free = np.setdiff1d(np.arange(npr), [p_pin])
    M = np.stack([Pu.T @ asm(LinearForm(lambda v, w, c=c: v[c]), bu) for c in range(2)], axis=1)
    Bf = Bp[p_free]
    nf = p_free.size
    Z = sp.csr_matrix((np.zeros(nf + 2), (np.arange(nf + 2), np.arange(nf + 2))), shape=(nf + 2, nf + 2))
    F = sp.bmat([[sp.triu(Kp), sp.hstack([Bf.T, sp.csr_matrix(M)])], [None, Z]], format="csr")
    F.sort_indices()
    area = domain.lx * domain.ly
    rhs = np.concatenate([np.zeros(nu + nf), area * np.asarray(domain.mean_velocity, float)])
    return dict(F=F, rhs=rhs, prolong_u=Pu, prolong_p=Pp, free_index=iu, u_free=np.arange(nu),
                p_free=p_free, p_pin=p_pin, n_mean=2)


def unpack(fs, rest):
    """Full-grid velocity (Nu,), pressure p~ (Np,) and mean pressure gradient G (2,) from the
    fluid part `rest` of a periodic solution vector."""
    nu = fs.u_free.size
    pp = np.zeros(fs.prolong_p.shape[1])
    pp[fs.p_free] = rest[nu:nu + fs.p_free.size]
    return fs.prolong_u @ rest[:nu], fs.prolong_p @ pp, rest[-fs.n_mean:].copy()
