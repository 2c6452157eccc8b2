"""The fdm solver: one configuration through the pipeline

    Solver(scene):  fixed_system (fluid blocks K, B on the fixed mesh, once)
                    [fluid ordering: METIS of the fixed block, once, on first use]
    solver.solve(scene_k):
        1. ring          collocation points (Eq. 18)
        2. system        collocation rows + rigid map + fixed blocks (Eqs. 15-18)
        3. ordering      multipliers inserted into the fixed fluid ordering (`fdm.ordering`)
        4. factor/solve  sparse direct solve, residual checked (`fdm.backends`)
        5. bulk stress   Eq. (25) [6. split, Eqs. 23, 26]

A `Solver` holds everything that depends only on the domain, the fluid and the flow, and
refuses scenes with other ones; `fdm.solve(scene)` is the one-shot form (it keeps the solvers
of the last few meshes and solver paths, `clear_cache` drops them).
"""
from __future__ import annotations

import logging
import time
from collections import OrderedDict
from typing import Optional

import numpy as np

from . import backends, lubrication
from .assemble import build_system, fixed_key, fixed_system, mean_gradient, unpack
from .backends import RTOL
from .errors import SceneError
from .ordering import ORDERINGS, fluid_positions, insert_multipliers
from .result import Result
from .scene import Scene
from .description import held_points, n_points
from .stress import domain_average, interior_integrals, multiplier_moment

log = logging.getLogger(__name__)


def _scene_type(scene):
    from .scene import Scene

    if not isinstance(scene, Scene):
        raise SceneError(f"the solver needs an fdm.Scene, got {type(scene).__name__}")


class Solver:
    """Solves any configuration of one domain / fluid / flow (the fixed part of the system).

    Parameters
    ----------
    scene : fdm.Scene
        Its domain, viscosity, outer boundary data and pressure pin define the solver; its
        particles are not used.
    backend : str or None
        Linear solver (`fdm.backends.available`); None = the scene's, else the best available.
    ordering : str
        PARDISO fill-reducing ordering: 'fixed-fluid' (default: METIS of the fixed fluid block
        once, multipliers inserted per configuration, `fdm.ordering`), 'metis-each-step'
        (METIS of the whole matrix every solve, for benchmarks) or 'amd-each-step'.
        Other backends order the matrix themselves.
    rtol : float
        Largest accepted relative residual of the linear solve (`fdm.backends.RTOL`, 1e-12;
        above it the next pivoting variant, then `SolveError`).

    Examples
    --------
    One solver, two configurations of the same box (the fluid blocks are assembled once):

    >>> centred = fdm.scenes.box([(0.0, 0.0)], grid=30, free=False)
    >>> solver = fdm.Solver(centred)
    >>> moved = centred.with_particles([fdm.Particle(centre=(0.1, 0.05), radius=0.05)])
    >>> a, b = solver.solve(centred), solver.solve(moved)
    >>> bool(abs(a.particle_stress[0, 0] - b.particle_stress[0, 0]) > 0)
    True
    """

    def __init__(self, scene: Scene, backend: Optional[str] = None, ordering: str = "fixed-fluid",
                 rtol: float = RTOL):
        _scene_type(scene)
        if ordering not in ORDERINGS:
            raise SceneError(f"ordering must be one of {list(ORDERINGS)}, got {ordering!r}")
        name = backend if backend is not None else scene.backend
        if name is not None:
            backends.check_backend(name)
        self.backend, self.ordering, self.rtol = name, ordering, float(rtol)
        self.key = fixed_key(scene)
        t0 = time.perf_counter()
        self.fixed = fixed_system(scene)
        self.t_fixed = time.perf_counter() - t0

    # ------------------------------------------------------------------ what it accepts
    def check(self, scene):
        """Raise SceneError unless `scene` has this solver's domain, fluid and flow."""
        _scene_type(scene)
        key = fixed_key(scene)
        if key == self.key:
            return
        names = ("domain", "viscosity eta", "outer boundary data (eps / boundary_velocity)", "pressure corner")
        diff = [n for n, a, b in zip(names, key, self.key) if a != b]
        raise SceneError(f"this Solver was built for another {', '.join(diff)}; build a Solver for the new scene "
                         f"(solver: {self.key[0]}, eta {self.key[1]}; scene: {key[0]}, eta {key[1]})")

    @property
    def fluid_positions(self):
        """Elimination position of every fluid unknown (METIS, computed on first use)."""
        d = self.fixed.derived
        if "fluid_positions" not in d:
            t0 = time.perf_counter()
            d["fluid_positions"] = fluid_positions(self.fixed.F)
            log.info("fluid ordering (METIS of %d unknowns) in %.2f s", self.fixed.n_fixed, time.perf_counter() - t0)
        return d["fluid_positions"]

    # ------------------------------------------------------------------ the stages
    def system(self, scene, drop_covered=None, external_force=None, timings=None):
        """Stages 1-2: (System, Ring, lubrication pairs) of one configuration (seconds of
        'ring' and 'system' into the dict `timings` if given)."""
        self.check(scene)
        t0 = time.perf_counter()
        drop = scene.allow_overlap if drop_covered is None else bool(drop_covered)
        rg = held_points(scene, drop_covered=drop, retract=lubrication.retraction_band(scene))
        t1 = time.perf_counter()
        pc = lubrication.pairs(scene)
        sysm = build_system(self.fixed, scene, rg, lubrication.rigid_block(scene, pc))
        if external_force is not None and sysm.n_rigid:
            f = np.asarray(external_force, float).reshape(len(scene.particles), 3)[scene.free]
            sysm.b[sysm.n_lam:sysm.n_lam + sysm.n_rigid] += f.ravel()
        if timings is not None:
            timings["ring"], timings["system"] = t1 - t0, time.perf_counter() - t1
        return sysm, rg, pc

    def _backend_name(self, scene, backend):
        name = backend if backend is not None else (self.backend if self.backend is not None else scene.backend)
        if name is not None:
            backends.check_backend(name)
        return name

    def solve(self, scene: Scene, backend: Optional[str] = None, split: Optional[bool] = None,
              keep_fields: bool = True, drop_covered: Optional[bool] = None, external_force=None) -> Result:
        """Solve the combined weak form (Eqs. 15-18) for one particle configuration.

        Parameters
        ----------
        scene : fdm.Scene with this solver's domain, fluid and flow
        backend : str or None
            Overrides the solver's backend for this solve.
        split : bool or None
            Compute the fluid/particle split (interior integrals); None = ``'split' in
            scene.compute``.
        keep_fields : bool
            Keep u, p, lambda and the fixed system in ``result.fields``.
        drop_covered : bool or None
            Drop the collocation points of a particle that fall inside another one (contact
            treatment of overlapping particles, `fdm.description.held_points`); None = drop them when
            ``scene.allow_overlap``. The number dropped is ``result.info['n_dropped']``.
        external_force : (n_particles, 3) array or None
            Non-hydrodynamic force and torque (F_x, F_y, T) on each particle (e.g.
            `fdm.production.dynamics.repulsion`); it enters the force/torque balance of the free particles.

        Returns
        -------
        fdm.result.Result
        """
        _scene_type(scene)
        name = self._backend_name(scene, backend)
        split = ("split" in scene.compute) if split is None else bool(split)
        _warn_dense_nc(scene)
        fs, t = self.fixed, {}
        fs.forget_point_caches()                                   # bounded memory over a run

        sysm, rg, pc = self.system(scene, drop_covered, external_force, timings=t)   # 1-2. ring, system

        t0 = time.perf_counter()                                   # 3. ordering
        cls = backends.choose(name)
        perm, how = None, "metis"
        if cls.name == "pardiso":
            if self.ordering == "fixed-fluid":
                perm = insert_multipliers(self.fluid_positions, sysm.U, sysm.n_lam, sysm.n_rigid)
            elif self.ordering == "amd-each-step":
                how = "amd"
        t["ordering"] = time.perf_counter() - t0

        x, sinfo = backends.solve(sysm.U, sysm.b, backend=cls.name, rtol=self.rtol, perm=perm, ordering=how)
        t["analysis"] = sinfo["analysis"]                           # 4. factor and solve
        t["numeric"] = sinfo["factor"] - sinfo["analysis"]
        t["solve"] = sinfo["solve"]

        t0 = time.perf_counter()                                   # 5. bulk stress (Eq. 25)
        lam, rig, u, p = unpack(fs, sysm, x)
        A = fs.area
        mom = multiplier_moment(lam, rg.points)
        bulk = domain_average(fs, u, p) + mom / A
        rigid = _rigid_velocities(scene, rig)
        lub_stress = lubrication.pair_stresslet(scene, pc, rigid, A) if scene.lubrication is not None else None
        n = len(scene.particles)
        forces = (np.stack([np.bincount(rg.owner, weights=lam[:, c], minlength=n) for c in range(2)], axis=1)
                  if n else np.zeros((0, 2)))
        t["bulk_stress"] = time.perf_counter() - t0

        info = {"n_unknowns": int(sysm.U.shape[0]), "nnz_upper": int(sysm.U.nnz), "n_lambda": sysm.n_lam,
                "n_rigid": sysm.n_rigid, "n_velocity": int(fs.basis_u.N), "n_pressure": int(fs.basis_p.N),
                "n_elements": int(fs.grid.mesh.t.shape[1]), "refinements": sinfo["refinements"],
                "ordering": self.ordering if cls.name == "pardiso" else cls.name, "variant": sinfo["variant"],
                "perturbed_pivots": sinfo["perturbed_pivots"], "nc": _ring_counts(rg, n),
                "n_lubrication_pairs": pc.n_pairs,
                "n_dropped": int(n_points(scene).sum() - rg.points.shape[0]),
                "description": scene.description.name,
                "n_interior": int(0 if rg.inner is None else rg.inner.sum())}
        fluid = particle = None
        if split:                                                  # 6. fluid / particle split
            t0 = time.perf_counter()
            fluid, particle = _split(fs, scene, u, p, bulk, mom, info)
            t["split"] = time.perf_counter() - t0
        t["total"] = sum(t.values())
        fields = {}
        if keep_fields:
            fields = {"u": u, "p": p, "lam": lam, "points": rg.points, "owner": rg.owner, "forces": forces,
                      "fixed": fs}
        if pc.n_pairs:
            fields["lubrication_force"] = lubrication.pair_forces(scene, pc, rigid)
            if keep_fields:
                fields["lubrication_tractions"] = lubrication.pair_tractions(scene, pc, rigid)
        log.info("solved %d unknowns with %s (residual %.1e) in %.2f s", info["n_unknowns"], sinfo["backend"],
                 sinfo["residual"], t["total"])
        return Result(scene=scene, bulk_stress=bulk, fluid_stress=fluid, particle_stress=particle, rigid=rigid,
                      backend=sinfo["backend"], residual=sinfo["residual"], timings=t, info=info, fields=fields,
                      lubrication_stress=lub_stress, force=forces, mean_pressure_gradient=mean_gradient(fs, x))


def _ring_counts(rg, n):
    """Ring points (N_c after retraction and covering) of each particle; interior points apart."""
    own = rg.owner if rg.inner is None else rg.owner[~rg.inner]
    return [int(k) for k in np.bincount(own, minlength=n)]


def _warn_dense_nc(scene):
    from .scene import dense_nc

    for i, prt in enumerate(scene.particles):
        h = scene.domain.h_at(*prt.centre)
        if scene.nc_of(i) > dense_nc(prt.radius, h):
            log.warning("particle %d: N_c = %d is above 2 points per element (%d): the constraints are close to "
                        "linearly dependent and the bulk stress is overestimated (Fig. 4)", i, scene.nc_of(i),
                        dense_nc(prt.radius, h))
            return


def _rigid_velocities(scene, rig):
    """(n, 3) U, V, omega of every particle: solved for free ones, prescribed for fixed ones."""
    rigid = np.array([(*p.velocity, p.omega) for p in scene.particles], float).reshape(-1, 3)
    rigid[scene.free] = rig
    return rigid


def _split(fs, scene, u, p, bulk, mom, info):
    """Fluid and particle parts of the bulk stress (Eqs. 23, 26): the particle part adds the
    interior integrals of p and D to the multiplier moment."""
    if not scene.particles:
        return bulk.copy(), np.zeros((2, 2))
    A = fs.area
    ip, iD = interior_integrals(fs, scene, u, p, retract=lubrication.retraction_band(scene))
    particle = (mom - ip.sum() * np.eye(2) + 2.0 * fs.eta * iD.sum(axis=0)) / A
    info["interior_pressure"] = ip.sum() / A
    info["interior_D"] = (iD.sum(axis=0) / A).tolist()
    return bulk - particle, particle


# ---------------------------------------------------------------------- one-shot form
_SOLVERS: "OrderedDict[tuple, Solver]" = OrderedDict()
_KEEP = 4


def _cache_key(scene, backend, ordering, rtol):
    """What selects a solver path: the fixed part (domain, fluid, flow), the backend asked for
    (the call's, else the scene's; None = the best available), the ordering, the residual
    tolerance and the reproducibility mode (`fdm.backends.REPRODUCIBLE`)."""
    name = backend if backend is not None else scene.backend
    return (fixed_key(scene), name, ordering, float(rtol), backends.REPRODUCIBLE)


def solver_for(scene, ordering="fixed-fluid", backend=None, rtol=RTOL):
    """A `Solver` for the scene's domain / fluid / flow and the solver path asked for (backend,
    ordering, rtol), kept for the next call (the last `_KEEP` of them). Long-running code should
    hold its own `Solver` instead."""
    key = _cache_key(scene, backend, ordering, rtol)
    if key in _SOLVERS:
        _SOLVERS.move_to_end(key)
        return _SOLVERS[key]
    kept = _shared_fixed(key[0])
    s = Solver(scene, backend=key[1], ordering=ordering, rtol=rtol) if kept is None else _sibling(kept, key[1], ordering, rtol)
    _SOLVERS[key] = s
    while len(_SOLVERS) > _KEEP:
        _SOLVERS.popitem(last=False)
    return s


def _shared_fixed(fixed):
    """A kept solver of the same fixed part (its assembled blocks can be shared), or None."""
    for k, s in reversed(_SOLVERS.items()):
        if k[0] == fixed:
            return s
    return None


def _sibling(s, backend, ordering, rtol):
    """A Solver on the fixed system of `s` with another path (no second assembly; the fluid
    ordering, kept in the fixed system, is shared too)."""
    import copy

    c = copy.copy(s)
    if backend is not None:
        backends.check_backend(backend)
    if ordering not in ORDERINGS:
        raise SceneError(f"ordering must be one of {list(ORDERINGS)}, got {ordering!r}")
    c.backend, c.ordering, c.rtol, c.t_fixed = backend, ordering, float(rtol), 0.0
    return c


def clear_cache():
    """Drop the solvers kept by `solve` (e.g. to time the fixed-block assembly again)."""
    _SOLVERS.clear()


def solve(scene, backend=None, rtol=RTOL, ordering="fixed-fluid", **kw):
    """One-shot form: ``Solver(scene).solve(scene)``, reusing the solver of the same mesh and
    solver path (`solver_for`: keyed on backend, ordering, rtol and reproducibility as well, so
    a solve that names SuperLU never leaves a later default solve on it). Keyword arguments as
    `Solver.solve`."""
    _scene_type(scene)
    new = _shared_fixed(fixed_key(scene)) is None
    s = solver_for(scene, ordering, backend=backend, rtol=rtol)
    res = s.solve(scene, backend=backend, **kw)
    res.timings["fixed_blocks"] = s.t_fixed if new else 0.0
    res.timings["total"] += res.timings["fixed_blocks"]
    return res
