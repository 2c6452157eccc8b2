"""`solve(scene)`: one configuration through the pipeline

    Scene -> fixed_system (cached per mesh) -> ring -> build_system -> backends.solve
          -> unpack -> bulk stress (Eq. 25) [-> split, Eqs. 23, 26]
"""
from __future__ import annotations

import logging
import time

import numpy as np

from . import backends, lubrication
from .assemble import build_system, fixed_system, unpack
from .errors import SceneError
from .result import Result
from .rigid_ring import ring
from .stress import domain_average, interior_integrals, multiplier_moment

log = logging.getLogger(__name__)


def solve(scene, backend=None, rtol=1e-8, split=None, keep_fields=True, drop_covered=None,
          external_force=None):
    """Solve the combined weak form (Eqs. 15-18) for one particle configuration.

    Parameters
    ----------
    scene : fdm.Scene
    backend : str or None
        Overrides ``scene.backend``; None = best available (`fdm.backends.available`).
    rtol : float
        Largest accepted relative residual of the linear solve (else `SolveError`).
    split : bool or None
        Compute the fluid/particle split (interior integrals); None = ``'split' in scene.compute``.
    keep_fields : bool
        Keep u, p, lambda and the bases in ``result.fields``.
    drop_covered : bool or None
        Drop the collocation points of a particle that fall inside another one (contact
        treatment of overlapping particles, see `fdm.rigid_ring.ring`); None = drop them when
        ``scene.allow_overlap`` (a scene without overlaps is unaffected either way). The number
        dropped is ``result.info['n_dropped']``.
    external_force : (n_particles, 3) array or None
        Non-hydrodynamic force and torque (F_x, F_y, T) on each particle (e.g. the short-range
        repulsion of `fdm.dynamics.repulsion`); it enters the force/torque balance of the free
        particles (Eqs. 13-14 become hydrodynamic + external = 0). Ignored for fixed particles.

    Returns
    -------
    fdm.result.Result
    """
    from .scene import Scene

    if not isinstance(scene, Scene):
        raise SceneError(f"solve() needs an fdm.Scene, got {type(scene).__name__}")
    name = backend if backend is not None else scene.backend
    if name is not None:
        backends.check_backend(name)
    split = ("split" in scene.compute) if split is None else bool(split)
    t = {}
    t0 = time.perf_counter()
    fs = fixed_system(scene)
    t["fixed_blocks"] = time.perf_counter() - t0

    from .scene import dense_nc

    for i, prt in enumerate(scene.particles):
        h = scene.domain.h_at(*prt.centre)
        if scene.nc_of(i) > dense_nc(prt.radius, h):
            log.warning("particle %d: N_c = %d is above 2 points per element (%d): the constraints are close to "
                        "linearly dependent and the bulk stress is overestimated (Fig. 4)", i, scene.nc_of(i),
                        dense_nc(prt.radius, h))
            break
    t0 = time.perf_counter()
    drop = scene.allow_overlap if drop_covered is None else bool(drop_covered)
    rg = ring(scene, drop_covered=drop)
    t["ring"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    pc = lubrication.pairs(scene)
    sysm = build_system(fs, scene, rg, lubrication.rigid_block(scene, pc))
    if external_force is not None and sysm.n_rigid:
        f = np.asarray(external_force, float).reshape(len(scene.particles), 3)[scene.free]
        sysm.b[sysm.n_lam:sysm.n_lam + sysm.n_rigid] += f.ravel()
    t["system"] = time.perf_counter() - t0

    x, sinfo = backends.solve(sysm.U, sysm.b, backend=name, rtol=rtol)
    t["factor"], t["solve"] = sinfo["factor"], sinfo["solve"]

    t0 = time.perf_counter()
    lam, rig, u, p = unpack(fs, sysm, x)
    A = fs.area
    mom = multiplier_moment(lam, rg.points)
    bulk = domain_average(fs, u, p) + mom / A
    rigid = np.zeros((len(scene.particles), 3))
    free = scene.free
    rigid[free] = rig
    for i in np.flatnonzero(~free):
        prt = scene.particles[i]
        rigid[i] = (*prt.velocity, prt.omega)
    lub_stress = lubrication.pair_stresslet(scene, pc, rigid, A) if scene.lubrication is not None else None
    t["bulk_stress"] = time.perf_counter() - t0

    fluid = particle = None
    info = {"n_unknowns": int(sysm.U.shape[0]), "nnz_upper": int(sysm.U.nnz), "n_lambda": sysm.n_lam,
            "n_rigid": sysm.n_rigid, "n_velocity": int(fs.basis_u.N), "n_pressure": int(fs.basis_p.N),
            "n_elements": int(fs.grid.mesh.t.shape[1]), "refinements": sinfo["refinements"],
            "nc": [int(n) for n in np.diff(rg.offsets)],
            "n_lubrication_pairs": pc.n_pairs,
            "n_dropped": int(sum(scene.nc_of(i) for i in range(len(scene.particles))) - rg.points.shape[0])}
    forces = np.stack([np.bincount(rg.owner, weights=lam[:, c], minlength=len(scene.particles))
                       for c in range(2)], axis=1) if len(scene.particles) else np.zeros((0, 2))
    if split and len(scene.particles):
        t0 = time.perf_counter()
        ip, iD = interior_integrals(fs, scene, u, p)
        inside = -ip.sum() * np.eye(2) + 2.0 * fs.eta * iD.sum(axis=0)
        particle = (mom + inside) / A
        fluid = bulk - particle
        info["interior_pressure"] = (ip.sum() / A)
        info["interior_D"] = (iD.sum(axis=0) / A).tolist()
        t["split"] = time.perf_counter() - t0
    elif split:
        particle = np.zeros((2, 2))
        fluid = bulk.copy()
    t["total"] = sum(t.values())
    fields = {}
    if keep_fields:
        fields = {"u": u, "p": p, "lam": lam, "points": rg.points, "owner": rg.owner, "forces": forces,
                  "fixed": fs}
    log.info("solved %d unknowns with %s (residual %.1e) in %.2f s", info["n_unknowns"], sinfo["backend"],
             sinfo["residual"], t["total"])
    if pc.n_pairs:
        fields["lubrication_force"] = lubrication.pair_forces(scene, pc, rigid)
    return Result(scene=scene, bulk_stress=bulk, fluid_stress=fluid, particle_stress=particle, rigid=rigid,
                  backend=sinfo["backend"], residual=sinfo["residual"], timings=t, info=info, fields=fields,
                  lubrication_stress=lub_stress)
