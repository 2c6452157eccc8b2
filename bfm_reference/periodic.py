"""Boundary-fitted reference for a doubly periodic cell: fixed disks in the
`fdm.scene.Periodic` cell, Stokes flow driven by an imposed mean velocity.

Problem (as `fdm.periodic`): u periodic, p = p~ + G . x with p~ periodic, u = the prescribed
rigid motion on every disk (fixed particles only), and

    int 2 eta D(u):D(v) - p~ div v - q div u + G . v dA = 0,   int_fluid u dA = A U,
    int p~ dA = 0 (the pressure level),

on the fluid part of the cell, Taylor-Hood P_k-P_(k-1) on an isoparametric mesh (the circle
deformation of `bfm_reference.mesh`); G and the pressure level are NGSolve NumberSpace
multipliers, the periodic identification is NGSolve's `Periodic` space on a mesh whose
opposite sides gmsh meshed as copies (`gmsh.model.mesh.setPeriodic`). u = 0 inside a fixed
disk, so int_fluid u = A U is the superficial velocity of Sangani & Acrivos (1982).

Force on particle i: F_i = F~_i - G |P_i|, where F~_i = int sigma~ n ds (periodic stress, n out
of the disk) is the variational traction -w . r of `bfm_reference.solver` (w = e_a on the
disk's boundary dofs, r the residual of the momentum rows) and -G |P_i| = -int (G . x) n ds is
the mean-gradient part. Summed over the disks it is -A G exactly (the cell's force balance).
"""
from __future__ import annotations

import logging
import math
import time

import numpy as np

from fdm.errors import SceneError
from fdm.result import Result
from fdm.scene import Periodic

log = logging.getLogger(__name__)

#: default h_surface = min(R / SURFACE_DIVISOR, smallest gap / GAP_DIVISOR)
SURFACE_DIVISOR = 10.0
GAP_DIVISOR = 3.0
#: default h_far = min(lx, ly) / FAR_DIVISOR; the size grows from h_surface to h_far over GRADING_RADII R
FAR_DIVISOR = 20.0
GRADING_RADII = 1.0
#: a circle closer than this (relative to the cell) to tangency with a side is refused
TANGENT_TOL = 1e-6
MAX_ELEMENTS = 3_000_000


def _images(scene):
    """(particle, centre) of every disk image that cuts the open cell."""
    dom = scene.domain
    hx, hy = dom.half
    out = []
    for i, p in enumerate(scene.particles):
        cx = (p.centre[0] + hx) % dom.lx - hx          # the image with its centre in the cell
        cy = (p.centre[1] + hy) % dom.ly - hy
        for sx in (-1, 0, 1):
            for sy in (-1, 0, 1):
                x, y = cx + sx * dom.lx, cy + sy * dom.ly
                for d, h in ((abs(x) - p.radius, hx), (abs(y) - p.radius, hy)):
                    if abs(d - h) < TANGENT_TOL * max(dom.lx, dom.ly):
                        raise SceneError(f"bfm periodic: particle {i} (centre {p.centre}, radius {p.radius}) is "
                                         "tangent to a side of the cell; move it slightly")
                if abs(x) < hx + p.radius and abs(y) < hy + p.radius:
                    out.append((i, (x, y)))
    return out


def resolve_sizes(scene, h_surface=None, h_far=None):
    """(h_surface, h_far) of the periodic mesh (defaults in the module constants)."""
    from fdm.periodic import periodic_gaps

    r = scene.radii
    gap = float(np.min(periodic_gaps(scene.centres, r, scene.domain)))
    h_far = min(scene.domain.lx, scene.domain.ly) / FAR_DIVISOR if h_far is None else h_far
    hs = min(float(r.min()) / SURFACE_DIVISOR, gap / GAP_DIVISOR) if h_surface is None else h_surface
    for name, v in (("h_surface", hs), ("h_far", h_far)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
            raise SceneError(f"{name} must be a finite positive number, got {v!r}")
    hs = min(float(hs), float(h_far))
    n_est = scene.area / (math.sqrt(3) / 4 * hs ** 2)
    if n_est > MAX_ELEMENTS * 20:
        raise SceneError(f"h_surface={hs:.3g} would give too many triangles (about {n_est:.3g} at most)")
    return hs, float(h_far)


def _gmsh(scene, hs, hf):
    """gmsh mesh of the fluid part of the cell with periodic sides: (nodes (n, 2), triangles
    (m, 3), {boundary name: segments (k, 2)}, {arc name: (particle, image centre)})."""
    from .mesh import gmsh_session

    dom = scene.domain
    hx, hy = dom.half
    with gmsh_session("bfm_periodic") as gmsh:
        occ = gmsh.model.occ
        rect = occ.addRectangle(-hx, -hy, 0.0, dom.lx, dom.ly)
        images = _images(scene)
        disks = [(2, occ.addDisk(x, y, 0.0, scene.particles[i].radius, scene.particles[i].radius))
                 for i, (x, y) in images]
        out = occ.cut([(2, rect)], disks)[0] if disks else [(2, rect)]
        occ.synchronize()
        if len(out) != 1:
            raise SceneError(f"gmsh: the periodic fluid domain is not one connected surface ({len(out)} pieces)")
        curves = [c[1] for c in gmsh.model.getBoundary(out, combined=True, oriented=False)]
        arcs, sides = {}, {"left": [], "right": [], "bottom": [], "top": []}
        for c in curves:
            lo, hi = gmsh.model.getParametrizationBounds(1, c)
            pts = np.asarray(gmsh.model.getValue(1, c, [lo[0] + f * (hi[0] - lo[0]) for f in (0.2, 0.5, 0.8)]))
            pts = pts.reshape(3, 3)[:, :2]
            for k, (i, cen) in enumerate(images):
                if np.all(np.abs(np.hypot(*(pts - cen).T) - scene.particles[i].radius) < 1e-7):
                    arcs[c] = k
                    break
            else:
                for name, (ax, val) in {"left": (0, -hx), "right": (0, hx), "bottom": (1, -hy), "top": (1, hy)}.items():
                    if np.all(np.abs(pts[:, ax] - val) < 1e-9):
                        sides[name].append((float(pts[1, 1 - ax]), c))
        for a, b, shift in (("right", "left", (dom.lx, 0.0)), ("top", "bottom", (0.0, dom.ly))):
            sa, sb = sorted(sides[a]), sorted(sides[b])
            if len(sa) != len(sb) or not np.allclose([s[0] for s in sa], [s[0] for s in sb], atol=1e-9):
                raise SceneError(f"gmsh: the {a} and {b} sides of the periodic cell do not match")
            tr = [1, 0, 0, shift[0], 0, 1, 0, shift[1], 0, 0, 1, 0, 0, 0, 0, 1]
            gmsh.model.mesh.setPeriodic(1, [s[1] for s in sa], [s[1] for s in sb], tr)

        fm = gmsh.model.mesh.field
        dist = fm.add("Distance")
        fm.setNumbers(dist, "CurvesList", list(arcs))
        fm.setNumber(dist, "Sampling", max(100, int(4 * 2 * math.pi * float(scene.radii.max()) / hs)))
        th = fm.add("Threshold")
        fm.setNumber(th, "InField", dist)
        fm.setNumber(th, "SizeMin", hs)
        fm.setNumber(th, "SizeMax", hf)
        fm.setNumber(th, "DistMin", 0.0)
        fm.setNumber(th, "DistMax", max(GRADING_RADII * float(scene.radii.min()), 2.0 * (hf - hs)))
        fm.setAsBackgroundMesh(th)
        for k, v in (("MeshSizeMax", hf), ("MeshSizeMin", hs), ("MeshSizeFromPoints", 0),
                     ("MeshSizeFromCurvature", 0), ("MeshSizeExtendFromBoundary", 0), ("Algorithm", 6)):
            gmsh.option.setNumber(f"Mesh.{k}", v)
        gmsh.model.mesh.generate(2)

        tags, coords, _ = gmsh.model.mesh.getNodes()
        coords = np.asarray(coords).reshape(-1, 3)[:, :2]
        index = np.full(int(np.max(tags)) + 1, -1, dtype=np.int64)
        index[np.asarray(tags, dtype=np.int64)] = np.arange(len(tags))
        et, _, en = gmsh.model.mesh.getElements(2, out[0][1])
        if list(et) != [2]:
            raise SceneError(f"gmsh produced 2D elements of types {list(et)}; expected 3-node triangles")
        tri = index[np.asarray(en[0], dtype=np.int64)].reshape(-1, 3)

        def segs(c):
            _, _, n = gmsh.model.mesh.getElements(1, c)
            return index[np.asarray(n[0], dtype=np.int64)].reshape(-1, 2)

        bnd = {}
        for c, k in arcs.items():
            bnd.setdefault(f"p{images[k][0]}_{k}", []).append(segs(c))
        for name, lst in sides.items():
            if lst:
                bnd[name] = [segs(c) for _, c in lst]
        bnd = {k: np.vstack(v) for k, v in bnd.items()}
        arc_owner = {f"p{i}_{k}": (i, cen) for k, (i, cen) in enumerate(images)}
        return coords, tri, bnd, {k: v for k, v in arc_owner.items() if k in bnd}


def _pairs(coords, on_a, on_b, axis):
    """Vertex pairs (a, b) on opposite sides with the same coordinate along `axis`."""
    a, b = np.flatnonzero(on_a), np.flatnonzero(on_b)
    a, b = a[np.argsort(coords[a, axis])], b[np.argsort(coords[b, axis])]
    if a.size != b.size or not np.allclose(coords[a, axis], coords[b, axis], atol=1e-9):
        raise SceneError("bfm periodic: the vertices of opposite sides do not match")
    return a, b


def build_mesh(scene, h_surface=None, h_far=None, geom_order=2):
    """Curved NGSolve mesh of the periodic fluid domain with its vertex identifications.
    Returns (mesh, deformation, arc_owner {name: (particle, image centre)}, info dict)."""
    import netgen.meshing as nm
    import ngsolve as ng

    from .mesh import curve_circles, netgen_mesh

    t0 = time.perf_counter()
    hs, hf = resolve_sizes(scene, h_surface, h_far)
    coords, tri, bnd, arc_owner = _gmsh(scene, hs, hf)
    ngm = netgen_mesh(coords, tri, bnd)
    hx, hy = scene.domain.half
    tol = 1e-9 * max(hx, hy)
    for nr, axis, (lo, hi) in ((1, 1, (-hx, hx)), (2, 0, (-hy, hy))):
        other = 1 - axis
        a, b = _pairs(coords, np.abs(coords[:, other] - hi) < tol, np.abs(coords[:, other] - lo) < tol, axis)
        for i, j in zip(a, b):      # netgen point numbers are 1-based
            ngm.AddPointIdentification(nm.PointId(int(i) + 1), nm.PointId(int(j) + 1), identnr=nr,
                                       type=nm.IdentificationType.PERIODIC)
    mesh = ng.Mesh(ngm)

    defo = curve_circles(mesh, {name: (cen, scene.particles[i].radius) for name, (i, cen) in arc_owner.items()},
                         geom_order)
    area_exact = scene.area - float(np.sum(np.pi * scene.radii ** 2))
    area = ng.Integrate(ng.CF(1.0), mesh, order=2 * geom_order + 2)
    info = {"h_surface": hs, "h_far": hf, "n_vertices": len(coords), "n_elements": len(tri),
            "area_error": float(area - area_exact), "mesh_time": time.perf_counter() - t0}
    return mesh, defo, arc_owner, info


def solve(scene, h_surface=None, h_far=None, order=3, inverse="pardiso"):
    """Reference solution of a `Periodic` scene with fixed disks (module docstring).

    Returns an `fdm.result.Result` with ``force`` (n, 2), ``mean_pressure_gradient`` G (2,),
    ``rigid`` (the prescribed motions) and the mesh data in ``info``; the stresses are None."""
    import ngsolve as ng

    from fdm.scene import Scene

    if not isinstance(scene, Scene):
        raise SceneError(f"bfm_reference.periodic.solve needs an fdm.Scene, got {type(scene).__name__}")
    if not isinstance(scene.domain, Periodic):
        raise SceneError(f"bfm_reference.periodic needs a Periodic domain, got {type(scene.domain).__name__}")
    if isinstance(order, bool) or not isinstance(order, int) or order < 2:
        raise SceneError(f"order must be an integer >= 2 (Taylor-Hood P_k-P_(k-1)), got {order!r}")
    if scene.free.any():
        raise SceneError("bfm_reference.periodic solves fixed particles only (free ones: not implemented)")
    if not scene.particles:
        raise SceneError("bfm_reference.periodic needs at least one particle")
    t0 = time.perf_counter()
    mesh, defo, arc_owner, info = build_mesh(scene, h_surface, h_far, geom_order=order)
    names = "|".join(arc_owner)
    eta, A = float(scene.eta), float(scene.area)
    V = ng.Periodic(ng.VectorH1(mesh, order=order, dirichlet=names))
    Q = ng.Periodic(ng.H1(mesh, order=order - 1))
    N = ng.NumberSpace(mesh)
    X = V * Q * N * N * N
    (u, p, gx, gy, r), (v, q, mx, my, s) = X.TnT()
    a = ng.BilinearForm(X)
    a += (2.0 * eta * ng.InnerProduct(ng.Sym(ng.Grad(u)), ng.Sym(ng.Grad(v))) - ng.div(v) * p - ng.div(u) * q
          + gx * v[0] + gy * v[1] + u[0] * mx + u[1] * my + p * s + r * q) * ng.dx
    fluid_area = float(ng.Integrate(ng.CF(1.0), mesh, order=2 * order + 2))
    Ux, Uy = scene.domain.mean_velocity
    f = ng.LinearForm(X)
    f += (A / fluid_area) * (Ux * mx + Uy * my) * ng.dx
    with ng.TaskManager():
        a.Assemble()
        f.Assemble()
    gfx = ng.GridFunction(X)
    uh = gfx.components[0]
    rig = {}
    for name, (i, cen) in arc_owner.items():
        prt = scene.particles[i]
        rig[name] = ng.CF((prt.velocity[0] - prt.omega * (ng.y - cen[1]), prt.velocity[1] + prt.omega * (ng.x - cen[0])))
    uh.Set(mesh.BoundaryCF(rig, default=ng.CF((0.0, 0.0))), definedon=mesh.Boundaries(names))
    t1 = time.perf_counter()
    res_vec = f.vec.CreateVector()
    res_vec.data = f.vec - a.mat * gfx.vec
    inv = a.mat.Inverse(X.FreeDofs(), inverse=inverse)
    gfx.vec.data += inv * res_vec
    res_vec.data = f.vec - a.mat * gfx.vec
    fr = np.array(res_vec.FV().NumPy())
    free = np.array(X.FreeDofs(), dtype=bool)
    residual = float(np.linalg.norm(fr[free]) / max(np.linalg.norm(f.vec.FV().NumPy()), 1e-300))
    t_solve = time.perf_counter() - t1
    G = np.array([gfx.components[2].vec.FV().NumPy()[0], gfx.components[3].vec.FV().NumPy()[0]])

    # variational traction: F~_a = -w . r with r = K x - f the momentum residual (Green's formula)
    r_full = -fr
    gw = ng.GridFunction(X)
    n = len(scene.particles)
    force = np.zeros((n, 2))
    for i in range(n):
        mine = "|".join(k for k, (j, _) in arc_owner.items() if j == i)
        for c, e in enumerate(((1.0, 0.0), (0.0, 1.0))):
            gw.vec[:] = 0.0
            gw.components[0].Set(ng.CF(e), definedon=mesh.Boundaries(mine))
            force[i, c] = -float(np.dot(gw.vec.FV().NumPy(), r_full))
    force -= np.outer(np.pi * scene.radii ** 2, G)          # the mean-gradient part -G |P_i|
    info.update(order=order, ndof=int(X.ndof), residual=residual, fluid_area=fluid_area,
                balance_error=float(np.max(np.abs(force.sum(axis=0) + A * G)) / max(np.abs(A * G).max(), 1e-300)))
    rigid = np.array([(*p.velocity, p.omega) for p in scene.particles], float)
    timings = {"mesh": info["mesh_time"], "solve": t_solve, "total": time.perf_counter() - t0}
    log.info("bfm periodic: P%d, %d dofs, residual %.1e, %.2fs", order, X.ndof, residual, timings["total"])
    return Result(scene=scene, bulk_stress=None, fluid_stress=None, particle_stress=None, rigid=rigid,
                  backend=f"ngsolve-{inverse}", residual=residual, timings=timings, info=info, force=force,
                  mean_pressure_gradient=G)
