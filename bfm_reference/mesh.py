"""Boundary-fitted meshes for the reference solver: the outer rectangle of the scene minus the
particle disks (the fluid domain Omega \\ P of Eqs. 1-3), meshed with gmsh and handed to NGSolve.

Pipeline
--------
1. gmsh (OCC kernel): rectangle ``[-hx, hx] x [-hy, hy]`` (``scene.domain.half``) cut by the
   disks; a Distance/Threshold size field grades the element size from ``h_surface`` on every
   particle surface to ``h_far`` at the distance 3 R from it (``Mesh.MeshSizeMax = h_far``), and
   from ``0.1 h_far`` at the pressure-pin corner (the corner value p = 0 sets the level of every
   isotropic stress part, and p is least accurate at a corner of the box).
2. The straight-sided (first-order) triangles and boundary segments are copied into a netgen
   mesh through ``AddPoints``/``AddElements`` (boundary names ``'outer'`` and ``'p0'``,
   ``'p1'``, ...; material ``'fluid'``).
3. High-order geometry: the circles are represented isoparametrically by an NGSolve
   deformation field (``Mesh.SetDeformation``) of polynomial order ``geom_order`` whose trace
   on particle ``i``'s boundary interpolates the exact projection onto the circle
   ``X_i + R_i (x - X_i)/|x - X_i|`` and which vanishes on all other dofs.

Why not ``netgen.read_gmsh.ReadGmsh`` + ``Mesh.Curve``: (i) ReadGmsh (netgen 6.2.2608) mangles
physical groups (it reads the region names one line off; our test mesh came back with zero
volume elements and the boundary called 'fluid'), and (ii) a mesh imported without a netgen
geometry has nothing to project onto, so ``Mesh.Curve(k)`` is a silent no-op: measured, the
area of the curved mesh still carries the polygon error 1.3e-5 for R = 0.05, h = R/10. The exact
circle deformation gives an RMS radius deviation of 4e-8 (k = 2), 9e-9 (k = 3) and 3e-11 (k = 4)
on that mesh, and the fluid area to 1e-8 (k = 2) / 1e-14 (k = 3).
"""
from __future__ import annotations

import contextlib

import logging
import math
import time
from dataclasses import dataclass, field
from typing import List, Optional

import numpy as np

from fdm.errors import SceneError
from fdm.scene import pair_gaps

log = logging.getLogger(__name__)

#: default h_surface = R / SURFACE_DIVISOR (the paper's BFM mesh: 0.005 for R = 0.05)
SURFACE_DIVISOR = 10.0
#: default h_far = min(box side) / FAR_DIVISOR
FAR_DIVISOR = 20.0
#: the size grows linearly from h_surface at a particle surface to h_far at the distance
#: GRADING_RADII * R (a fixed geometric distance, so that scaling h_surface and h_far together
#: refines the whole mesh uniformly, as a convergence study needs) ...
GRADING_RADII = 3.0
#: ... unless that makes the size grow faster than MAX_SLOPE (dh / dd)
MAX_SLOPE = 0.5
#: element size at the pressure-pin corner relative to h_far (1 = no corner refinement)
CORNER_RATIO = 0.1
#: a pair whose surface gap is below GAP_RESOLVE * h_surface gets a refined gap: the size at the
#: gap midpoint is GAP_CELLS_ACROSS elements across the gap, growing with slope GAP_SLOPE
#: (the lubrication pressure lives on the width sqrt(R gap) around the line of centres)
GAP_RESOLVE = 2.0
GAP_CELLS_ACROSS = 2.0
GAP_SLOPE = 0.25
#: refuse meshes estimated to have more triangles than this (memory/time guard)
MAX_ELEMENTS = 3_000_000


def _dist_max(radius, h, h_far):
    return max(GRADING_RADII * radius, (h_far - h) / MAX_SLOPE, 1e-12)


def estimate_elements(scene, hs, h_far):
    """Rough number of triangles of the graded mesh (area / (sqrt(3)/4 h^2), integrated over
    the graded annuli plus the far field)."""
    k = math.sqrt(3.0) / 4.0
    far = scene.area / (k * h_far ** 2)
    n = far
    for p, h in zip(scene.particles, hs):
        dmax = _dist_max(p.radius, h, h_far)
        d = np.linspace(0.0, dmax, 401)
        hd = h + (h_far - h) * d / dmax
        ring = 2 * math.pi * (p.radius + d)
        n += np.trapezoid(ring * (1.0 / (k * hd ** 2) - 1.0 / (k * h_far ** 2)), d)
    return float(n)


@dataclass
class BfmMesh:
    """A curved NGSolve mesh of the fluid domain and its bookkeeping.

    Attributes
    ----------
    mesh : ngsolve.Mesh
        With the isoparametric circle deformation already set.
    deformation : ngsolve.GridFunction
        The deformation field (kept alive here; NGSolve holds only a reference).
    h_surface, h_far : list of float / float
        Element size at each particle surface and far away.
    geom_order : int
    corner_vertex : int
        Vertex number of the pressure-pin corner ``scene.pressure_point``.
    n_vertices, n_elements : int
    time : float
        Wall seconds for gmsh + netgen import + curving.
    """

    mesh: object
    deformation: object
    h_surface: List[float]
    h_far: float
    geom_order: int
    corner_vertex: int
    n_vertices: int
    n_elements: int
    time: float
    info: dict = field(default_factory=dict)
    region: Optional[tuple] = None
    region_material: Optional[str] = None


def resolve_sizes(scene, h_surface=None, h_far=None):
    """Mesh sizes per particle surface and far away, validated.

    Parameters
    ----------
    scene : fdm.scene.Scene
    h_surface : float, sequence of float or None
        Element size on the particle surfaces; None gives ``R_i / 10`` for each particle.
    h_far : float or None
        Element size away from the particles; None gives ``min(Lx, Ly) / 20``.

    Returns
    -------
    (list of float, float)

    Raises
    ------
    SceneError
        A size is not a finite positive number, or there are fewer sizes than particles.
    """
    hx, hy = scene.domain.half
    if h_far is None:
        h_far = 2.0 * min(hx, hy) / FAR_DIVISOR
    if isinstance(h_far, bool) or not isinstance(h_far, (int, float, np.floating, np.integer)) \
            or not math.isfinite(h_far) or h_far <= 0:
        raise SceneError(f"h_far must be a finite positive number, got {h_far!r}")
    radii = [p.radius for p in scene.particles]
    if h_surface is None:
        hs = [r / SURFACE_DIVISOR for r in radii]
    elif np.ndim(h_surface) == 0:
        hs = [h_surface] * len(radii)
    else:
        hs = list(h_surface)
        if len(hs) != len(radii):
            raise SceneError(f"h_surface has {len(hs)} entries for {len(radii)} particles")
    for v in hs:
        if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) \
                or not math.isfinite(v) or v <= 0:
            raise SceneError(f"h_surface must be finite positive number(s), got {h_surface!r}")
    hs = [float(min(v, h_far)) for v in hs]
    n_est = estimate_elements(scene, hs, float(h_far))
    if n_est > MAX_ELEMENTS:
        raise SceneError(f"h_surface={h_surface!r}, h_far={h_far!r} would give about {n_est:.3g} triangles, "
                         f"too many (limit {MAX_ELEMENTS})")
    return hs, float(h_far)


def _fluid_surfaces(occ, scene, region):
    """The OCC surfaces of the fluid: the box minus the disks (one surface), or with `region`
    = (ax, ay) A minus the disks and the box minus A minus the disks, glued by `fragment` into
    one conforming model (the two sets do not overlap, so the fragment only shares edges).
    Returns (surfaces, tags of those inside A)."""
    hx, hy = scene.domain.half
    rect = occ.addRectangle(-hx, -hy, 0.0, 2 * hx, 2 * hy)
    disks = [(2, occ.addDisk(p.centre[0], p.centre[1], 0.0, p.radius, p.radius)) for p in scene.particles]
    if region is None:
        return (occ.cut([(2, rect)], disks)[0] if disks else [(2, rect)]), set()
    ax, ay = region
    a_in = occ.cut([(2, occ.addRectangle(-ax, -ay, 0.0, 2 * ax, 2 * ay))], disks,
                   removeTool=False)[0] if disks else [(2, occ.addRectangle(-ax, -ay, 0.0, 2 * ax, 2 * ay))]
    a_out = occ.cut([(2, rect)], [(2, occ.addRectangle(-ax, -ay, 0.0, 2 * ax, 2 * ay))] + disks)[0]
    out, pieces = occ.fragment(a_in, a_out)
    return out, {t for parts in pieces[:len(a_in)] for _, t in parts}


def _classify_curves(gmsh, occ, scene, out):
    """({curve: particle} for the particles' circles (or, with a region, their arcs: three sample
    points at the distance R_i from X_i), [the outer curves]); checks each surface is 2 pi R."""
    curves = [c[1] for c in gmsh.model.getBoundary(out, combined=True, oriented=False)]
    X = scene.centres.reshape(-1, 2)
    Rr = scene.radii.reshape(-1)
    owner, arc_length = {}, np.zeros(len(Rr))
    for c in curves:
        lo, hi = gmsh.model.getParametrizationBounds(1, c)
        pts = np.asarray(gmsh.model.getValue(1, c, [lo[0] + f * (hi[0] - lo[0]) for f in (0.2, 0.5, 0.8)]))
        d = np.hypot(pts.reshape(3, 3)[None, :, 0] - X[:, None, 0], pts.reshape(3, 3)[None, :, 1] - X[:, None, 1])
        hit = np.flatnonzero(np.all(np.abs(d - Rr[:, None]) < 1e-7 * np.maximum(1.0, Rr[:, None]), axis=1))
        if hit.size:
            owner[c] = int(hit[0])
            arc_length[hit[0]] += occ.getMass(1, c)
    if len(Rr) and np.any(np.abs(arc_length - 2 * math.pi * Rr) > 1e-7 * np.maximum(1.0, Rr)):
        bad = int(np.argmax(np.abs(arc_length - 2 * math.pi * Rr)))
        raise SceneError(f"gmsh: particle {bad}'s surface came out {arc_length[bad]:.6g} long, "
                         f"not 2 pi R = {2 * math.pi * Rr[bad]:.6g}")
    return owner, [c for c in curves if c not in owner]


def _gap_fields(fm, scene, hs, h_far, threshold):
    """Refine the thin gaps between close pairs (near-contact cases); returns the
    smallest size asked for."""
    size_min = min(hs) if hs else h_far
    if len(scene.particles) < 2:
        return size_min
    gaps = pair_gaps(scene.centres, scene.radii)
    for i, j in zip(*np.nonzero(np.triu(gaps < GAP_RESOLVE * np.minimum.outer(hs, hs), 1))):
        ci, cj = np.asarray(scene.particles[i].centre), np.asarray(scene.particles[j].centre)
        ri = scene.particles[i].radius
        nv = (cj - ci) / np.hypot(*(cj - ci))
        mid = ci + (ri + 0.5 * gaps[i, j]) * nv
        hg = gaps[i, j] / GAP_CELLS_ACROSS
        if hg >= 0.99 * min(hs[i], hs[j]):   # the surface size already resolves this gap
            continue
        dist = fm.add("MathEval")   # distance to the midpoint (no extra model point)
        fm.setString(dist, "F", f"Sqrt((x - ({mid[0]:.17f}))^2 + (y - ({mid[1]:.17f}))^2)")
        size_min = min(size_min, hg)
        threshold(dist, hg, (h_far - hg) / GAP_SLOPE)
    return size_min


def _size_fields(gmsh, scene, hs, h_far, owner):
    """The background size field: h_surface on each circle, the close-pair gaps, the
    pressure-pin corner, growing linearly to h_far; sets gmsh's size options."""
    fm = gmsh.model.mesh.field
    thresholds = []

    def threshold(dist, size_min, dist_max):
        """Size size_min at distance 0 growing linearly to h_far at dist_max."""
        th = fm.add("Threshold")
        fm.setNumber(th, "InField", dist)
        fm.setNumber(th, "SizeMin", size_min)
        fm.setNumber(th, "SizeMax", h_far)
        fm.setNumber(th, "DistMin", 0.0)
        fm.setNumber(th, "DistMax", dist_max)
        thresholds.append(th)

    for h in sorted(set(hs)):
        cl = [c for c, i in owner.items() if hs[i] == h]
        dist = fm.add("Distance")
        fm.setNumbers(dist, "CurvesList", cl)
        r_min = min(scene.particles[owner[c]].radius for c in cl)
        fm.setNumber(dist, "Sampling", max(100, int(math.ceil(4 * 2 * math.pi * r_min / h))))
        threshold(dist, h, _dist_max(r_min, h, h_far))
    size_min = _gap_fields(fm, scene, hs, h_far, threshold)
    # refine towards the pressure-pin corner: p(corner) = 0 sets the level of every isotropic
    # stress part, and the corner value of p is the least accurate one (Stokes corner flow)
    corner_pts = [tag for dim, tag in gmsh.model.getEntities(0)
                  if np.hypot(*(np.array(gmsh.model.getValue(0, tag, [])[:2]) - scene.pressure_point)) < 1e-9]
    if corner_pts and CORNER_RATIO < 1.0:
        hc = CORNER_RATIO * h_far
        dist = fm.add("Distance")
        fm.setNumbers(dist, "PointsList", corner_pts)
        threshold(dist, hc, (h_far - hc) / MAX_SLOPE)
    if thresholds:
        mn = fm.add("Min")
        fm.setNumbers(mn, "FieldsList", thresholds)
        fm.setAsBackgroundMesh(mn)
    gmsh.option.setNumber("Mesh.MeshSizeMax", h_far)
    gmsh.option.setNumber("Mesh.MeshSizeMin", size_min)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0 if thresholds else 1)
    gmsh.option.setNumber("Mesh.Algorithm", 6)


def _extract(gmsh, out, in_region, owner, outer, n_particles):
    """Node coordinates (n, 2), triangles (m, 3), their inside-A flags and the boundary segments
    of the generated mesh."""
    tags, coords, _ = gmsh.model.mesh.getNodes()
    coords = np.asarray(coords).reshape(-1, 3)[:, :2]
    tags = np.asarray(tags, dtype=np.int64)
    index = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
    index[tags] = np.arange(len(tags))
    tri, tri_in = [], []
    for _, surf in out:
        etypes, _, enodes = gmsh.model.mesh.getElements(2, surf)
        for et, en in zip(etypes, enodes):
            if et != 2:
                raise SceneError(f"gmsh produced 2D elements of type {et}; expected 3-node triangles")
            tri.append(index[np.asarray(en, dtype=np.int64)].reshape(-1, 3))
            tri_in.append(np.full(len(tri[-1]), surf in in_region))
    if not tri or sum(len(t) for t in tri) == 0:
        raise SceneError("gmsh produced no triangles")

    def segments(curve_list):
        s = []
        for c in curve_list:
            et, _, en = gmsh.model.mesh.getElements(1, c)
            s.append(index[np.asarray(en[0], dtype=np.int64)].reshape(-1, 2))
        return np.vstack(s)

    segs = {"outer": segments(outer)}
    for i in range(n_particles):
        segs[f"p{i}"] = segments([c for c, j in owner.items() if j == i])
    return coords, np.vstack(tri), segs, np.concatenate(tri_in)


@contextlib.contextmanager
def gmsh_session(model):
    """gmsh with one model named `model`, quiet: initialised here unless the caller already did
    (then left initialised), the model removed afterwards (`_gmsh_mesh`, `bfm_reference.periodic`)."""
    import gmsh

    own = not gmsh.isInitialized()
    if own:
        gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add(model)
        yield gmsh
    finally:
        try:
            gmsh.model.remove()
        except Exception:            # gmsh raises plain Exception when there is no model left
            pass
        if own:
            gmsh.finalize()


def _gmsh_mesh(scene, hs, h_far, region=None):
    """Run gmsh; return node coordinates (n, 2), triangles (m, 3), segments per boundary and,
    with `region` = (ax, ay), a boolean per triangle: inside the rectangle |x| < ax, |y| < ay
    (whose sides are then mesh edges, so region integrals are exact; None without `region`)."""
    try:
        with gmsh_session("bfm_reference") as gmsh:
            occ = gmsh.model.occ
            out, in_region = _fluid_surfaces(occ, scene, region)
            occ.synchronize()
            if region is None and len(out) != 1:
                raise SceneError(f"gmsh: the fluid domain is not one connected surface ({len(out)} pieces)")
            owner, outer = _classify_curves(gmsh, occ, scene, out)
            _size_fields(gmsh, scene, hs, h_far, owner)
            gmsh.model.mesh.generate(2)
            coords, tri, segs, tri_in = _extract(gmsh, out, in_region, owner, outer, len(scene.particles))
            return coords, tri, segs, (tri_in if region is not None else None)
    except SceneError:
        raise
    except Exception as exc:  # gmsh raises plain Exception with its log message
        raise SceneError(f"gmsh failed to mesh the scene: {exc}") from exc


def resolve_region(scene, region):
    """Half-widths (ax, ay) of the region of the Eq. (28) integrals, or None.

    None/False: no region. True: region A of a `ThreeLayer` domain (``domain.half_A``), the
    whole box of a `Box` (as in `fdm.production.region`). A pair (ax, ay): a centred rectangle
    inside the box (0 < ax <= hx, 0 < ay <= hy). Raises SceneError otherwise."""
    if region is None or region is False:
        return None
    hx, hy = scene.domain.half
    if region is True:
        return tuple(float(v) for v in getattr(scene.domain, "half_A", (hx, hy)))
    try:
        ax, ay = (float(v) for v in region)
    except (TypeError, ValueError):
        raise SceneError(f"region must be None, True or half-widths (ax, ay), got {region!r}") from None
    if not (0 < ax <= hx and 0 < ay <= hy):
        raise SceneError(f"region half-widths {region!r} must be positive and inside the box half-widths "
                         f"({hx}, {hy})")
    return (ax, ay)


def _check_disjoint(scene):
    """A boundary-fitted mesh needs disjoint disks (the fluid between touching disks vanishes)."""
    c, r = scene.centres, scene.radii
    if len(r) < 2:
        return
    gap = pair_gaps(c, r)
    if (gap <= 0).any():
        i, j = np.unravel_index(np.argmin(gap), gap.shape)
        raise SceneError(f"bfm_reference needs disjoint disks: particles {min(i, j)} and {max(i, j)} touch or "
                         f"overlap (gap {gap[i, j]:.3g}); the fictitious-domain solver accepts overlaps")


def netgen_mesh(coords, tri, segs, tri_in=None):
    """The netgen mesh of gmsh's straight triangles: counter-clockwise elements of material
    ``'fluid'`` (those flagged in `tri_in`: ``'sample'``) and the named boundary segments
    ``segs`` {name: (m, 2) vertex pairs}, in order (bc numbers 1, 2, ...). Returned before
    ``ngsolve.Mesh`` so that a caller can still add point identifications (periodic cells)."""
    import netgen.meshing as nm

    v = coords[tri]
    det = (v[:, 1, 0] - v[:, 0, 0]) * (v[:, 2, 1] - v[:, 0, 1]) - (v[:, 1, 1] - v[:, 0, 1]) * (v[:, 2, 0] - v[:, 0, 0])
    if np.any(det == 0):
        raise SceneError("gmsh produced degenerate triangles")
    tri = np.where((det < 0)[:, None], tri[:, [0, 2, 1]], tri)
    if tri_in is None:
        tri_in = np.zeros(len(tri), dtype=bool)
    ngm = nm.Mesh(dim=2)
    pts = np.zeros((len(coords), 3))
    pts[:, :2] = coords
    ngm.AddPoints(pts)
    for index, (name, keep) in enumerate((("fluid", ~tri_in), ("sample", tri_in)), start=1):
        if index == 1 or keep.any():
            ngm.Add(nm.FaceDescriptor(surfnr=index, domin=index, bc=1))
            ngm.SetMaterial(index, name)
            ngm.AddElements(dim=2, index=index, data=np.ascontiguousarray(tri[keep], dtype=np.int32), base=0)
    for k, (name, s) in enumerate(segs.items(), start=1):
        ngm.AddElements(dim=1, index=k, data=np.ascontiguousarray(s, dtype=np.int32), base=0)
        ngm.SetBCName(k - 1, name)
    return ngm


def curve_circles(mesh, arcs, geom_order):
    """Isoparametric circles: the deformation (order `geom_order`) that moves the boundary named
    ``name`` onto the circle (centre, radius) of ``arcs[name]``, zero at every other dof; set on
    `mesh` and returned."""
    import ngsolve as ng

    Vd = ng.VectorH1(mesh, order=geom_order)
    defo = ng.GridFunction(Vd)
    if arcs:
        X = ng.CF((ng.x, ng.y))
        cfs = {}
        for name, (centre, radius) in arcs.items():
            c = ng.CF(tuple(centre))
            r = X - c
            cfs[name] = c + radius / ng.Norm(r) * r - X
        defo.Set(mesh.BoundaryCF(cfs, default=ng.CF((0.0, 0.0))), definedon=mesh.Boundaries("|".join(cfs)))
        mask = np.zeros(Vd.ndof, dtype=bool)
        for name in cfs:
            mask |= np.array(Vd.GetDofs(mesh.Boundaries(name)), dtype=bool)
        defo.vec.FV().NumPy()[~mask] = 0.0
    mesh.SetDeformation(defo)
    return defo


def build_mesh(scene, h_surface=None, h_far=None, geom_order=2, region=None):
    """Mesh the fluid domain of `scene` and curve its circles to order `geom_order`.

    Parameters
    ----------
    scene : fdm.scene.Scene
    h_surface, h_far : see `resolve_sizes`
    geom_order : int
        Polynomial order of the isoparametric geometry (>= 2; the solver uses the velocity order).
    region : (ax, ay), True or None
        Half-widths of a centred rectangle (region A of Eq. 28) whose sides become mesh edges;
        its fluid elements get the material ``'sample'``, the others ``'fluid'``
        (`resolve_region`).

    Returns
    -------
    BfmMesh

    Raises
    ------
    SceneError
        Invalid sizes or a gmsh failure.
    """
    import ngsolve as ng

    t0 = time.perf_counter()
    hs, hf = resolve_sizes(scene, h_surface, h_far)
    _check_disjoint(scene)
    region = resolve_region(scene, region)
    embed = region is not None and tuple(region) != tuple(scene.domain.half)
    coords, tri, segs, tri_in = _gmsh_mesh(scene, hs, hf, region if embed else None)
    t_gmsh = time.perf_counter() - t0

    ngm = netgen_mesh(coords, tri, segs, tri_in)
    mesh = ng.Mesh(ngm)
    defo = curve_circles(mesh, {f"p{i}": (p.centre, p.radius) for i, p in enumerate(scene.particles)},
                         geom_order)

    px, py = scene.pressure_point
    corner = int(np.argmin(np.hypot(coords[:, 0] - px, coords[:, 1] - py)))
    if np.hypot(coords[corner, 0] - px, coords[corner, 1] - py) > 1e-9 * max(scene.domain.half):
        raise SceneError(f"no mesh vertex at the pressure point {scene.pressure_point}")

    area_exact = scene.area - sum(math.pi * p.radius ** 2 for p in scene.particles)
    area = ng.Integrate(ng.CF(1.0), mesh, order=2 * geom_order + 2)
    elapsed = time.perf_counter() - t0
    log.info("bfm mesh: %d vertices, %d triangles, gmsh %.3fs, total %.3fs, area error %.2e",
             len(coords), len(tri), t_gmsh, elapsed, area - area_exact)
    return BfmMesh(mesh=mesh, deformation=defo, h_surface=hs, h_far=hf, geom_order=geom_order,
                   corner_vertex=corner, n_vertices=len(coords), n_elements=len(tri), time=elapsed,
                   info={"gmsh_time": t_gmsh, "area_error": float(area - area_exact)},
                   region=region, region_material=("sample" if embed else "fluid") if region else None)
