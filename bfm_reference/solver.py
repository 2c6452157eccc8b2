"""Boundary-fitted Taylor-Hood Stokes solver of the paper's fluid problem, Eqs. (1)-(5), with
rigid particles fixed (Eq. 4 with prescribed U, omega) or force- and torque-free (Eqs. 13-14),
and the Batchelor bulk stress, Eqs. (21)-(22).

Discretisation
--------------
Velocity ``u`` in continuous P_k (vector), pressure ``p`` in continuous P_{k-1}, k = `order`
>= 2, on the isoparametric (order-k) mesh of `bfm_reference.mesh`. The symmetric saddle-point
form is::

    a(u, v) + b(v, p) + b(u, q),   a(u, v) = int 2 eta D(u):D(v),   b(v, p) = -int p div v

(momentum rows = int sigma(u, p) : grad v). All Dirichlet data are imposed by elimination:
``x = x_D + P y`` where ``x_D`` carries the outer data ``scene.g`` (Eq. 5 or any callable) and
the rigid velocity of fixed particles, and ``P`` maps the unknowns ``y`` = (interior dofs, U, V,
omega of free particles) to dofs. On a particle's boundary dofs ``P`` holds the interpolated
rigid modes e_x, e_y, e_z x (x - X_i) (exact: rigid motions are linear, hence in the
isoparametric space), so the reduced equations for U, V, omega are precisely the discrete
force- and torque-free conditions. One pressure vertex dof at ``scene.pressure_point`` is
pinned to 0, so p(corner) = 0 and every isotropic stress part refers to that level.

Particle stress (variational traction)
--------------------------------------
With the discrete residual ``r = K x`` (velocity rows), and ``w`` the velocity field that equals
``e_a x_b`` on particle i's boundary dofs and is 0 at every other dof,
``int_{dP_i} t_a x_b ds = -w . r`` exactly at the continuous level (Green's formula with
div sigma = 0 and n out of the particle), and superconvergently at the discrete level. The
direct quadrature of ``sigma(u_h, p_h).n`` on the circle is kept as a cross-check.
"""
from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass
from typing import Optional

import numpy as np
import scipy.sparse as sp

from fdm.errors import SceneError, SolveError
from fdm.result import Result
from fdm.scene import Scene

from .mesh import BfmMesh, build_mesh

log = logging.getLogger(__name__)

#: direct solvers tried in this order when ``inverse`` is None
INVERSES = ("pardiso", "umfpack")
#: refused: NGSolve's sparsecholesky returns NaN on the indefinite saddle-point system
REFUSED = {"sparsecholesky": "sparsecholesky is for SPD matrices and returns NaN on the Stokes saddle-point system"}
#: relative residual above which the solve is reported as failed
RESIDUAL_TOL = 1e-8
#: largest relative net flux of the outer Dirichlet data accepted
FLUX_TOL = 1e-9


@dataclass
class Solution:
    """A solved scene with its fields (for error studies).

    Attributes
    ----------
    result : fdm.result.Result
    bmesh : bfm_reference.mesh.BfmMesh
    u, p : ngsolve.GridFunction components of the velocity and pressure
    gfx : ngsolve.GridFunction on the compound space (keeps u, p alive)
    """

    result: Result
    bmesh: BfmMesh
    u: object
    p: object
    gfx: object


def check_scene(scene, where="bfm_reference.solve"):
    """SceneError unless `scene` is an `fdm.Scene` of a walled domain (Box or ThreeLayer): a
    periodic cell has its own reference, `bfm_reference.periodic.solve`, and solving its outer
    rectangle as a walled box would be another problem."""
    from fdm.scene import Periodic, Scene

    if not isinstance(scene, Scene):
        raise SceneError(f"{where} needs an fdm.Scene, got {type(scene).__name__}"
                         + (" (read a scene file with fdm.io.read_scene)" if isinstance(scene, str) else ""))
    if isinstance(scene.domain, Periodic):
        raise SceneError(f"{where} solves walled domains (Box, ThreeLayer), got a Periodic cell: its reference is "
                         "bfm_reference.periodic.solve (a walled box would be a different problem)")


def _check_order(order):
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 2:
        raise SceneError(f"order must be an integer >= 2 (Taylor-Hood P_k-P_(k-1)), got {order!r}")
    return int(order)


def _check_inverse(inverse):
    if inverse is None:
        return None
    if not isinstance(inverse, str):
        raise SceneError(f"inverse must be a solver name or None, got {inverse!r}")
    if inverse in REFUSED:
        raise SceneError(f"inverse={inverse!r} refused: {REFUSED[inverse]}")
    import ngsolve as ng

    known = list(ng.la.GetAvailableSolvers())
    if inverse not in known:
        raise SceneError(f"inverse={inverse!r} is not an NGSolve direct solver here; known: {known}")
    return inverse


def _cheb_side(f, deg_max=128, tol=1e-14):
    """Chebyshev interpolant on [-1, 1] of f(t) (2-vector valued), refined until it reproduces
    f to `tol` (relative) at 2001 points. Returns (coefficients (2, n), achieved max error)."""
    from numpy.polynomial import chebyshev as C

    t = np.cos(np.linspace(0.0, math.pi, 2001))
    ref = np.array(f(t))
    scale = max(1.0, float(np.max(np.abs(ref))))
    err = np.inf
    for deg in (4, 8, 16, 32, 64, deg_max):
        coef = np.array([C.chebinterpolate(lambda s, c=c: np.asarray(f(s)[c], float), deg) for c in range(2)])
        err = float(np.max(np.abs(np.array([C.chebval(t, coef[c]) for c in range(2)]) - ref)))
        if err <= tol * scale:
            break
    return coef, err


def _cheb_cf(coef, t):
    import ngsolve as ng

    tc = ng.IfPos(t - 1.0, 1.0, ng.IfPos(-1.0 - t, -1.0, t))
    th = ng.acos(tc)
    comps = []
    for c in coef:
        keep = np.nonzero(np.abs(c) > 1e-300)[0]
        expr = ng.CF(0.0)
        for k in keep:
            expr = expr + float(c[k]) * (ng.cos(float(k) * th) if k else ng.CF(1.0))
        comps.append(expr)
    return ng.CF(tuple(comps))


def outer_data_cf(scene):
    """NGSolve coefficient function for the outer Dirichlet data ``scene.g``.

    Eq. (5) is exact; any other callable is interpolated side by side by a Chebyshev series
    (rectangular outer boundary), refined until it matches g to ~1e-14.

    Returns
    -------
    (ngsolve.CoefficientFunction, float)
        The data and the largest interpolation error found (0 for Eq. 5).
    """
    import ngsolve as ng

    if scene.boundary_velocity is None:
        return ng.CF((scene.eps * ng.x, -scene.eps * ng.y)), 0.0
    hx, hy = scene.domain.half
    sides = {
        "right": lambda t: scene.g(np.full_like(t, hx), t * hy),
        "left": lambda t: scene.g(np.full_like(t, -hx), t * hy),
        "top": lambda t: scene.g(t * hx, np.full_like(t, hy)),
        "bottom": lambda t: scene.g(t * hx, np.full_like(t, -hy)),
    }
    cfs, errs = {}, []
    for name, f in sides.items():
        coef, err = _cheb_side(f)
        errs.append(err)
        cfs[name] = _cheb_cf(coef, ng.y / hy if name in ("right", "left") else ng.x / hx)
    xside = ng.IfPos(ng.x, cfs["right"], cfs["left"])
    yside = ng.IfPos(ng.y, cfs["top"], cfs["bottom"])
    cf = ng.IfPos(ng.sqrt(ng.x * ng.x) / hx - ng.sqrt(ng.y * ng.y) / hy, xside, yside)
    err = max(errs)
    if err > 1e-10:
        log.warning("outer boundary data interpolated with max error %.2e", err)
    return cf, err


def _factor(mat, inverse):
    """Factorise an ngsolve sparse matrix with the named or the first working direct solver."""
    names = [inverse] if inverse else list(INVERSES)
    errors = []
    for name in names:
        try:
            return mat.Inverse(inverse=name), name
        except Exception as exc:  # missing MKL, unknown name, ...
            errors.append(f"{name}: {exc}")
            log.info("direct solver %s unavailable: %s", name, exc)
    msg = "; ".join(errors)
    if inverse:
        raise SceneError(f"direct solver {inverse!r} is not usable here ({msg})")
    raise SolveError(f"no direct solver available (tried {', '.join(names)}): {msg}")


@dataclass
class _Stage:
    """Data passed from one stage of `solve_fields` to the next (names as in the stages)."""

    values: dict

    def __getattr__(self, k):
        try:
            return self.values[k]
        except KeyError:
            raise AttributeError(k) from None


def solve_fields(scene, h_surface=None, h_far=None, order=2, inverse=None, region=None):
    """Solve `scene` on a boundary-fitted mesh and keep the fields.

    Parameters are those of `solve`. Returns a `Solution`. Stages::

        1. mesh      gmsh, isoparametric of `order` (`bfm_reference.mesh`)
        2. assemble  Taylor-Hood blocks, outer data, rigid modes and traction test fields
        3. reduce    Dirichlet elimination x = x_D + P y (rigid unknowns of free particles)
        4. solve     sparse direct solve of the reduced system, residual checked
        5. post      bulk stress (Eqs. 21-22), variational traction moments, cross-checks
    """
    check_scene(scene, "bfm_reference.solve_fields")
    order = _check_order(order)
    inverse = _check_inverse(inverse)
    t0 = time.perf_counter()
    bm = build_mesh(scene, h_surface, h_far, geom_order=order, region=region)   # 1. mesh
    timings = {"mesh": time.perf_counter() - t0}
    t = time.perf_counter()
    st = _assemble(scene, bm, order)                                            # 2. assemble
    st.values.update(_reduce(scene, st))                                        # 3. reduce
    timings["assemble"] = time.perf_counter() - t
    t = time.perf_counter()
    y, res, used = _solve_reduced(st.Kr, st.rhs, inverse)                        # 4. solve
    timings["solve"] = time.perf_counter() - t
    t = time.perf_counter()
    out = _post(scene, bm, order, st, y, res, used)                             # 5. post
    timings["post"] = time.perf_counter() - t
    timings["total"] = time.perf_counter() - t0
    out.result.timings = timings
    log.info("bfm solve: order %d, %d dofs, %s, residual %.1e, %.2fs", order, st.n, used, res, timings["total"])
    return out


def _assemble(scene, bm, order):
    """Stage 2: blocks, outer data x_D, rigid modes and traction test fields of every particle."""
    import ngsolve as ng

    mesh = bm.mesh
    eta = float(scene.eta)
    V = ng.VectorH1(mesh, order=order)
    Q = ng.H1(mesh, order=order - 1)
    X = V * Q
    (u, p), (v, q) = X.TnT()
    a = ng.BilinearForm(X)
    a += (2.0 * eta * ng.InnerProduct(ng.Sym(ng.Grad(u)), ng.Sym(ng.Grad(v))) - ng.div(v) * p - ng.div(u) * q) * ng.dx
    with ng.TaskManager():
        a.Assemble()
    rows, cols, vals = a.mat.COO()
    n, nu = X.ndof, V.ndof
    K = sp.csr_matrix((np.asarray(vals), (np.asarray(rows), np.asarray(cols))), shape=(n, n))

    nparts = len(scene.particles)
    names = [f"p{i}" for i in range(nparts)]
    outer = np.array(V.GetDofs(mesh.Boundaries("outer")), dtype=bool)
    gam = [np.array(V.GetDofs(mesh.Boundaries(nm)), dtype=bool) for nm in names]

    gv = ng.GridFunction(V)

    def trace(cf, region):
        gv.vec[:] = 0.0
        gv.Set(cf, definedon=mesh.Boundaries(region))
        return gv.vec.FV().NumPy().copy()

    xD = np.zeros(n)
    gcf, bc_err = outer_data_cf(scene)
    xD[:nu][outer] = trace(gcf, "outer")[outer]

    # incompressibility needs zero net flux of the outer data (rigid motions have none)
    gv.vec.FV().NumPy()[:] = xD[:nu]
    nrm = ng.specialcf.normal(2)
    flux = ng.Integrate(gv * nrm, mesh, ng.BND, definedon=mesh.Boundaries("outer"), order=2 * order + 2)
    flux_scale = ng.Integrate(ng.sqrt((gv * nrm) ** 2), mesh, ng.BND, definedon=mesh.Boundaries("outer"),
                              order=2 * order + 2)
    if abs(flux) > FLUX_TOL * max(flux_scale, 1e-300) and abs(flux) > 0:
        raise SceneError(f"outer boundary data has net flux {flux:.3e} (|g.n| integral {flux_scale:.3e}); "
                         "an incompressible fluid with rigid particles needs zero net flux")

    # rigid modes and traction test functions from 6 boundary interpolations
    basis = {}
    if nparts:
        allp = "|".join(names)
        for key, cf in (("1x", (1.0, 0.0)), ("xx", (ng.x, 0.0)), ("yx", (ng.y, 0.0)),
                        ("1y", (0.0, 1.0)), ("xy", (0.0, ng.x)), ("yy", (0.0, ng.y))):
            basis[key] = trace(ng.CF(cf), allp)
    modes, tests = [], []
    for i, prt in enumerate(scene.particles):
        m = gam[i]
        B = {k: np.where(m, vec, 0.0) for k, vec in basis.items()}
        X0, Y0 = prt.centre
        rot = -(B["yx"] - Y0 * B["1x"]) + (B["xy"] - X0 * B["1y"])
        modes.append(np.array([B["1x"], B["1y"], rot]))
        # w_ab = e_a x_b: rows (a, b) = (x, x), (x, y), (y, x), (y, y)
        tests.append(np.array([B["xx"], B["yx"], B["xy"], B["yy"]]))
        if not prt.free:
            U, Vv = prt.velocity
            xD[:nu] += U * modes[i][0] + Vv * modes[i][1] + prt.omega * modes[i][2]

    # pressure pin at the corner vertex
    pin = nu + int(Q.GetDofNrs(ng.NodeId(ng.VERTEX, bm.corner_vertex))[0])
    fixed = np.zeros(n, dtype=bool)
    fixed[:nu] = outer
    for m in gam:
        fixed[:nu] |= m
    fixed[pin] = True
    return _Stage(dict(eta=eta, X=X, V=V, Q=Q, K=K, n=n, nu=nu, names=names, gam=gam, xD=xD, flux=flux,
                       bc_err=bc_err, nrm=nrm, modes=modes, tests=tests, fixed=fixed, nparts=nparts))


def _reduce(scene, st):
    """Stage 3: the map P of the free unknowns (interior dofs, U, V, omega of free particles)."""
    n, K, xD, gam, modes, fixed = st.n, st.K, st.xD, st.gam, st.modes, st.fixed
    free_idx = np.nonzero(~fixed)[0]
    free_parts = [i for i, prt in enumerate(scene.particles) if prt.free]
    nf = len(free_idx)
    prow, pcol, pval = [free_idx], [np.arange(nf)], [np.ones(nf)]
    for j, i in enumerate(free_parts):
        for c in range(3):
            idx = np.nonzero(gam[i] & (modes[i][c] != 0.0))[0]
            prow.append(idx)
            pcol.append(np.full(len(idx), nf + 3 * j + c))
            pval.append(modes[i][c][idx])
    m_red = nf + 3 * len(free_parts)
    P = sp.csr_matrix((np.concatenate(pval), (np.concatenate(prow), np.concatenate(pcol))), shape=(n, m_red))
    Kr = (P.T @ K @ P).tocoo()
    rhs = -(P.T @ (K @ xD))
    return dict(P=P, Kr=Kr, rhs=rhs, free_parts=free_parts, nf=nf, m_red=m_red)


def _solve_reduced(Kr, rhs, inverse):
    """Stage 4: direct solve of the reduced system; SolveError above `RESIDUAL_TOL`."""
    import ngsolve as ng

    m_red = Kr.shape[0]
    M = ng.la.SparseMatrixd.CreateFromCOO(Kr.row.astype(np.int64), Kr.col.astype(np.int64), Kr.data, m_red, m_red)
    Minv, used = _factor(M, inverse)
    bvec = M.CreateColVector()
    bvec.FV().NumPy()[:] = rhs
    yvec = bvec.CreateVector()
    yvec.data = Minv * bvec
    y = yvec.FV().NumPy().copy()
    Krc = Kr.tocsr()
    bn = np.linalg.norm(rhs)
    res = float(np.linalg.norm(Krc @ y - rhs) / (bn if bn > 0 else 1.0))
    if not np.all(np.isfinite(y)) or res > RESIDUAL_TOL:
        raise SolveError(f"direct solve with {used!r} failed: relative residual {res:.3e} (tolerance {RESIDUAL_TOL:g})")

    return y, res, used


def _post(scene, bm, order, st, y, res, used):
    """Stage 5: fields, bulk stress, variational and direct traction moments, info."""
    import ngsolve as ng

    mesh, eta, X, K, nu, nparts = bm.mesh, st.eta, st.X, st.K, st.nu, st.nparts
    xD, P, nf, free_parts, modes, tests, names, nrm = st.xD, st.P, st.nf, st.free_parts, st.modes, st.tests, st.names, st.nrm
    n, m_red, bc_err, flux = st.n, st.m_red, st.bc_err, st.flux
    x = xD + P @ y
    gfx = ng.GridFunction(X)
    gfx.vec.FV().NumPy()[:] = x
    uh, ph = gfx.components
    r = (K @ x)[:nu]
    A = scene.area
    rigid = np.zeros((nparts, 3))
    for i, prt in enumerate(scene.particles):
        rigid[i] = (prt.velocity[0], prt.velocity[1], prt.omega)
    for j, i in enumerate(free_parts):
        rigid[i] = y[nf + 3 * j: nf + 3 * j + 3]
    T = np.array([(-(tests[i] @ r)).reshape(2, 2) for i in range(nparts)]).reshape(nparts, 2, 2)
    forces = np.array([-(modes[i] @ r) for i in range(nparts)]).reshape(nparts, 3)

    qo = 2 * order + 2
    Id = ng.Id(2)
    sigma = -ph * Id + 2.0 * eta * ng.Sym(ng.Grad(uh))
    fluid = np.array(ng.Integrate(sigma, mesh, order=qo)).reshape(2, 2) / A
    meanD = np.array(ng.Integrate(ng.Sym(ng.Grad(uh)), mesh, order=qo)).reshape(2, 2) / A
    xv = ng.CF((ng.x, ng.y))
    n_out = ng.IfPos(ng.InnerProduct(nrm, xv), 1.0, -1.0) * nrm
    E_bc = np.array(ng.Integrate(ng.Sym(ng.OuterProduct(uh, n_out)), mesh, ng.BND,
                                 definedon=mesh.Boundaries("outer"), order=qo)).reshape(2, 2) / A
    sig_b = ng.BoundaryFromVolumeCF(sigma)
    T_direct = np.zeros((nparts, 2, 2))
    F_direct = np.zeros((nparts, 2))
    for i, prt in enumerate(scene.particles):
        rr = xv - ng.CF(prt.centre)
        n_p = ng.IfPos(ng.InnerProduct(nrm, rr), 1.0, -1.0) * nrm
        t = sig_b * n_p
        reg = mesh.Boundaries(names[i])
        T_direct[i] = np.array(ng.Integrate(ng.OuterProduct(t, xv), mesh, ng.BND, definedon=reg, order=qo)).reshape(2, 2)
        F_direct[i] = np.array(ng.Integrate(t, mesh, ng.BND, definedon=reg, order=qo))
    particle = T.sum(axis=0) / A if nparts else np.zeros((2, 2))
    particle_direct = T_direct.sum(axis=0) / A if nparts else np.zeros((2, 2))

    E_imp = np.diag([scene.eps, -scene.eps]) if scene.boundary_velocity is None else E_bc
    info = {
        "ndof": int(n), "ndof_reduced": int(m_red), "n_elements": int(bm.n_elements),
        "n_vertices": int(bm.n_vertices), "h_surface": list(bm.h_surface), "h_far": bm.h_far,
        "order": order, "geom_order": bm.geom_order, "inverse": used,
        "area_error": bm.info["area_error"], "gmsh_time": bm.info["gmsh_time"],
        "bc_fit_error": bc_err, "net_flux": float(flux),
        "particle_stress_direct": particle_direct,
        "direct_minus_variational": float(np.max(np.abs(particle_direct - particle))) if nparts else 0.0,
        "particle_traction_moments": T, "particle_forces": forces[:, :2], "particle_torques": forces[:, 2],
        "particle_forces_direct": F_direct,
        "mean_D": meanD, "E_boundary": E_bc, "E_imposed": E_imp,
        "two_eta_D": 2.0 * eta * meanD,
        "two_eta_D_minus_two_eta_E": float(np.max(np.abs(2.0 * eta * (meanD - E_imp)))),
    }
    if bm.region is not None:
        info["region"] = _region_stress(scene, bm, sigma, uh, T, qo)
    result = Result(scene=scene, bulk_stress=fluid + particle, fluid_stress=fluid, particle_stress=particle,
                    rigid=rigid, backend=f"ngsolve-{used}", residual=res, info=info)
    return Solution(result=result, bmesh=bm, u=uh, p=ph, gfx=gfx)




def _region_stress(scene, bm, sigma, uh, T, qo):
    """Eq. (28) on the boundary-fitted mesh, with the quantities of `fdm.production.region`.

    The extended A-domain is A plus the outer parts of the disks crossing A's sides with their
    centre inside, minus the inner parts of those with their centre outside. All added and
    removed pieces are solid, so its fluid is exactly A minus the disks (material ``'sample'``),
    and a rigid disk's stress integral is its traction moment (Eq. 23):

        sigma_A = [int_{A \\ P} sigma dA + sum_{centre in A} int_{dP_i} t x ds] / |A_ext|,
        |A_ext| = |A| + sum_{c-int} (pi R^2 - A_in) - sum_{c-ext} A_in.

    <D> over A (for eps_eff, Eq. 29) is int_{A \\ P} D dA / |A| (D = 0 in a rigid disk).
    Returns a dict: stress (2, 2), D, eps_eff, eta_r, p_mean (fluid <p> over A \\ P), area,
    n_int, n_cint, n_cext, fluid_area_error (A minus the disks, mesh against exact)."""
    import ngsolve as ng

    from fdm.production.region import extended_domain
    from fdm.rheology import eps_eff, relative_viscosity

    mesh = bm.mesh
    ax, ay = bm.region
    where = mesh.Materials(bm.region_material)
    num = np.array(ng.Integrate(sigma, mesh, definedon=where, order=qo)).reshape(2, 2)
    D = np.array(ng.Integrate(ng.Sym(ng.Grad(uh)), mesh, definedon=where, order=qo)).reshape(2, 2)
    fluid_area = float(ng.Integrate(ng.CF(1.0), mesh, definedon=where, order=qo))
    p_mean = -0.5 * float(np.trace(num)) / fluid_area          # tr sigma = -2 p (div u = 0)
    area_A = 4.0 * ax * ay
    cin, _, a_in, area, (n_int, n_cint, n_cext) = extended_domain(scene.centres, scene.radii, (ax, ay))
    if cin.any():
        num = num + T[cin].sum(axis=0)
    stress = num / area
    Dm = D / area_A
    e = eps_eff(Dm)
    return {"stress": stress, "D": Dm, "eps_eff": e, "eta_r": relative_viscosity(stress, scene.eta, e),
            "p_mean": p_mean, "area": float(area), "half": [float(ax), float(ay)],
            "n_int": n_int, "n_cint": n_cint, "n_cext": n_cext,
            "fluid_area_error": fluid_area - (area_A - float(a_in.sum()))}


#: default accuracy of `solve` without an explicit order: relative error estimate of the particle
#: stress (measured on the paper test at h_surface = R/10: P2 2.7e-4, P3 2.3e-6, P4 < 2e-7)
DEFAULT_TOL = 1e-5
#: highest velocity order `solve` raises to when a `tol` is not met
MAX_ORDER = 6


def error_estimate(coarse, fine):
    """Relative difference of two results (the particle stress if there are particles, else the
    bulk stress): max |entry difference| / max |entry| of the finer one."""
    a, b = ((coarse.particle_stress, fine.particle_stress) if len(fine.scene.particles)
            else (coarse.bulk_stress, fine.bulk_stress))
    scale = float(np.abs(b).max()) or 1.0
    return float(np.abs(a - b).max() / scale)


def solve(scene: Scene, h_surface=None, h_far: Optional[float] = None, order: Optional[int] = None,
          inverse: Optional[str] = None, tol: Optional[float] = None, estimate: bool = True, region=None) -> Result:
    """Boundary-fitted reference solution of `scene` (fluid = outer rectangle minus the disks),
    with an error estimate.

    Parameters
    ----------
    scene : fdm.scene.Scene
        Only the outer boundary of ``scene.domain`` matters (Box or ThreeLayer alike).
        ``scene.lubrication`` is ignored: the boundary-fitted mesh resolves the gap flow itself
        (pairs closer than 2 h_surface get the gap refined to gap / 2, `bfm_reference.mesh`).
    h_surface : float, sequence or None
        Element size on the particle surfaces (default R_i / 10).
    h_far : float or None
        Element size far from the particles (default min(Lx, Ly) / 20).
    order : int or None
        Velocity order k of the P_k-P_(k-1) Taylor-Hood pair (>= 2); also the geometry order.
        None: adaptive, starting at 2 and raised until the error estimate is below `tol`
        (default `DEFAULT_TOL`).
    inverse : str or None
        NGSolve direct solver ('pardiso', 'umfpack'); None tries pardiso then umfpack.
    tol : float or None
        Raise the order (from `order`, or 2) until the estimate is below `tol`, at most to
        `MAX_ORDER`; the result is the highest order solved and ``info['tol_met']`` says
        whether the estimate got below `tol`.
    estimate : bool
        With an explicit `order` and no `tol`: also solve order + 1 for the estimate (False:
        skip it, ``info['error_estimate']`` is None; for callers with their own level study).
    region : None, True or (ax, ay)
        Also compute the bulk stress of the extended A-domain, Eq. (28), in ``info['region']``
        (`_region_stress`); True takes region A of a `ThreeLayer` domain (the whole box of a
        `Box`). The sides of A become mesh edges, so the region integrals are exact.

    The error estimate (``info['error_estimate']``, `error_estimate`) is the relative difference
    of the particle stress to one order higher on the same mesh (cheaper than one level finer:
    ~2.2 times the unknowns instead of 4). In adaptive mode the returned result is the higher of
    the last two orders, so the estimate bounds its error conservatively.

    Returns
    -------
    fdm.result.Result
        Stresses per Eqs. (21)-(22) and the conventions of `fdm.result`; ``rigid`` holds U, V,
        omega; ``info`` the mesh data, the error estimate, the direct traction cross-check and
        <D> checks.

    Raises
    ------
    SceneError
        Not an `fdm.Scene`, a Periodic domain (`bfm_reference.periodic.solve` is its reference),
        bad sizes, order < 2, a bad tol, a refused/unavailable solver, or a gmsh failure.
    SolveError
        No direct solver works or the residual exceeds `RESIDUAL_TOL`.

    Examples
    --------
    >>> import bfm_reference
    >>> ref = bfm_reference.solve(fdm.scenes.paper_single(), order=2, estimate=False)
    >>> print(f"particle xx {ref.particle_stress[0, 0]:.5f}")
    particle xx 0.01622
    """
    check_scene(scene, "bfm_reference.solve")

    def one(k):
        return solve_fields(scene, h_surface=h_surface, h_far=h_far, order=k, inverse=inverse,
                            region=region).result

    if tol is not None and not (isinstance(tol, (int, float)) and not isinstance(tol, bool) and 0 < tol < 1):
        raise SceneError(f"tol must be a number in (0, 1), got {tol!r}")
    if order is not None and tol is None:
        res = one(_check_order(order))
        if estimate:
            res.info["error_estimate"] = error_estimate(res, one(res.info["order"] + 1))
            res.info["error_estimate_of"] = f"P{res.info['order']} against P{res.info['order'] + 1}, same mesh"
        else:
            res.info["error_estimate"] = None
        return res
    tol = DEFAULT_TOL if tol is None else float(tol)
    k = _check_order(order if order is not None else 2)
    coarse, fine = one(k), one(k + 1)
    est = error_estimate(coarse, fine)
    while est > tol and fine.info["order"] < MAX_ORDER:
        coarse, fine = fine, one(fine.info["order"] + 1)
        est = error_estimate(coarse, fine)
    fine.info.update({"error_estimate": est, "tol": tol, "tol_met": est <= tol,
                      "error_estimate_of": f"P{fine.info['order']} bounded by its difference to P{coarse.info['order']}"})
    if est > tol:
        log.warning("bfm solve: error estimate %.2e above tol %.1e at the highest order P%d", est, tol, MAX_ORDER)
    return fine
