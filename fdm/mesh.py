"""The fixed fdm meshes (built once per domain, never moved).

- `Box`: a uniform nx x ny grid of squares (Section 5 test).
- `Periodic`: the same grid as a `Box` (its dofs are identified across the sides in
  `fdm.periodic`; points outside the cell are wrapped into it, `GridMesh.wrap`).
- `ThreeLayer`: the Table 1 / Fig. 11 / Fig. 14 domain. A and B form one tensor grid (spacing
  lxA/nxA inside A, lxB/nxB in B); C is a conforming band of nC rings of trapezoids whose
  inner ring is the perimeter of the B square and whose outer ring is the outer boundary
  (each ring is the B perimeter scaled about the origin, so corners go to corners).

Both expose the tensor grid of the particle region (`xlines`, `ylines`, `cell_index`), so that
points on and inside particles are located by a binary search instead of a general element
search (which costs ~0.5 ms a point in scikit-fem).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np
from skfem import MeshQuad

from .scene import Box, Periodic, ThreeLayer


@dataclass(frozen=True, eq=False)
class GridMesh:
    """A fixed quadrilateral mesh with its particle-region tensor grid.

    Attributes
    ----------
    mesh : skfem.MeshQuad with subdomains 'A', 'B', 'C' (empty ones omitted)
    xlines, ylines : grid lines of the tensor part (the particle region)
    cell_index : (len(ylines)-1, len(xlines)-1) int array, element of tensor cell (j, i)
    region : (n_elements,) array of 'A' / 'B' / 'C' tags
    period : (lx, ly) of a `Periodic` cell (points are wrapped into it before they are
        located), None otherwise
    """

    mesh: MeshQuad
    xlines: np.ndarray
    ylines: np.ndarray
    cell_index: np.ndarray
    region: np.ndarray
    period: Optional[Tuple[float, float]] = None

    def wrap(self, x, y):
        """Points moved into the cell by whole periods (unchanged without a period)."""
        if self.period is None:
            return x, y
        (lx, ly), x0, y0 = self.period, self.xlines[0], self.ylines[0]
        return x0 + np.mod(x - x0, lx), y0 + np.mod(y - y0, ly)

    def locate(self, x, y):
        """Element index of points in the tensor part (points on a line go to either side)."""
        i = np.clip(np.searchsorted(self.xlines, x) - 1, 0, len(self.xlines) - 2)
        j = np.clip(np.searchsorted(self.ylines, y) - 1, 0, len(self.ylines) - 2)
        return self.cell_index[j, i]

    def region_of(self, x, y):
        """Region tag of the element that holds each point (tensor part only)."""
        return self.region[self.locate(x, y)]


def _tensor_lines(domain):
    if isinstance(domain, (Box, Periodic)):
        hx, hy = domain.half
        return np.linspace(-hx, hx, domain.nx + 1), np.linspace(-hy, hy, domain.ny + 1)
    ax, ay = domain.half_A
    bx, by = domain.particle_half
    xs = np.concatenate([np.linspace(-bx, -ax, domain.nxB + 1), np.linspace(-ax, ax, domain.nxA + 1)[1:],
                         np.linspace(ax, bx, domain.nxB + 1)[1:]])
    ys = np.concatenate([np.linspace(-by, -ay, domain.nyB + 1), np.linspace(-ay, ay, domain.nyA + 1)[1:],
                         np.linspace(ay, by, domain.nyB + 1)[1:]])
    return xs, ys


def _rings(p, t, domain):
    """Append the C band: nC rings of trapezoids around the tensor grid (vectorised)."""
    bx, by = domain.particle_half
    onb = (np.isclose(np.abs(p[0]), bx)) | (np.isclose(np.abs(p[1]), by))
    per = np.flatnonzero(onb)
    per = per[np.argsort(np.arctan2(p[1, per], p[0, per]))]  # counter-clockwise perimeter
    n_per = per.size
    nc = domain.nxC
    k = np.arange(1, nc + 1)[:, None]
    sx = 1.0 + k / nc * domain.lxC / bx
    sy = 1.0 + k / nc * domain.lyC / by
    newp = np.stack([(p[0, per][None, :] * sx).ravel(), (p[1, per][None, :] * sy).ravel()])
    ring_ids = np.vstack([per[None, :], p.shape[1] + np.arange(nc * n_per).reshape(nc, n_per)])
    inner, outer = ring_ids[:-1], ring_ids[1:]
    nxt = np.roll(np.arange(n_per), -1)
    # same (clockwise) node order as MeshQuad.init_tensor, so every Jacobian has one sign
    quads = np.stack([inner, inner[:, nxt], outer[:, nxt], outer]).reshape(4, -1)
    return np.hstack([p, newp]), np.hstack([t, quads])


def build(domain):
    """Build the fixed mesh of a `Box` or `ThreeLayer` (once per `fdm.assemble.FixedSystem`)."""
    xs, ys = _tensor_lines(domain)
    base = MeshQuad.init_tensor(xs, ys)
    p, t = base.p, base.t
    mid = p[:, t].mean(axis=1)
    ci = np.searchsorted(xs, mid[0]) - 1
    cj = np.searchsorted(ys, mid[1]) - 1
    cell_index = np.empty((len(ys) - 1, len(xs) - 1), dtype=np.int64)
    cell_index[cj, ci] = np.arange(t.shape[1])
    if isinstance(domain, ThreeLayer):
        p, t = _rings(p, t, domain)
    mesh = MeshQuad(p, t)
    mid = mesh.p[:, mesh.t].mean(axis=1)
    region = domain.region(mid[0], mid[1])
    mesh = mesh.with_subdomains({r: np.flatnonzero(region == r) for r in "ABC" if (region == r).any()})
    period = (domain.lx, domain.ly) if isinstance(domain, Periodic) else None
    return GridMesh(mesh=mesh, xlines=xs, ylines=ys, cell_index=cell_index, region=region, period=period)


# ------------------------------------------------------------------ points on the grid
def reference_coords(grid, basis, points):
    """Element (found on the tensor grid by binary search) and reference coordinates
    (scikit-fem's inverse mapping) of each of `points` (n, 2): (cells (n,), loc (2, n, 1))."""
    x = np.ascontiguousarray(np.stack(grid.wrap(points[:, 0], points[:, 1])))   # periodic cell: wrap
    cells = grid.locate(x[0], x[1])
    return cells, basis.mapping.invF(x[:, :, None], tind=cells)


def eval_rows(grid, basis, points):
    """Values of the scalar basis functions of `basis` at `points` (n, 2).

    Returns (dofs, phi), both (n_local, n): the global scalar dof and the basis value of each
    local function at each point. Elements are found on the tensor grid by binary search;
    the reference coordinates come from scikit-fem's inverse mapping.
    """
    cells, loc = reference_coords(grid, basis, points)
    phi = np.array([basis.elem.gbasis(basis.mapping, loc, k, tind=cells)[0].value[:, 0]
                    for k in range(basis.Nbfun)])
    return basis.element_dofs[:, cells], phi
