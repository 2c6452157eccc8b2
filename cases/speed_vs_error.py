"""Speed against error: the error of the particle contribution to sigma_xx against
the converged reference versus wall time, measured in one run, for fdm (grids 50..200, N_c the
default and the a-posteriori optimum of the `nc_convergence` scan, backends pardiso and superlu
on the smaller grids) and for the boundary-fitted reference (mesh levels and orders, meshing
included); a log-log Pareto plot; then the same for 10 fixed particles R = 0.05 at seeded random
positions (fdm.scenes.box(centres, free=False)): the reference remeshes, fdm reuses its cached
fixed blocks, so fdm's first (cold: assembly + factorisation) and subsequent (warm: cached fixed
blocks) solves are timed separately.

Writes reports/speed_vs_error.md/.png. Times are wall seconds on the machine of the run.
"""
from __future__ import annotations

import time

import numpy as np

from . import _common as C

R = C.PAPER["radius"]
FDM_GRIDS = (50, 100, 200)
SUPERLU_GRIDS = (50, 100)
BFM_LEVELS = ((2, 4), (2, 8), (2, 16), (2, 32), (3, 4), (3, 8), (3, 16), (4, 4), (4, 8))
QUICK = {"grids": (50, 100), "superlu": (50,), "bfm": ((2, 4), (3, 4)), "multi": False}
MULTI_N, MULTI_SEED, MULTI_GAP, MULTI_WALL = 10, 0, 0.02, 0.15
MULTI_GRIDS = (50, 100, 200)
MULTI_BFM = ((2, 4), (2, 8), (3, 4), (3, 8), (4, 4))
MULTI_REF = (4, 8)           # the 10-particle reference level; checked against P3 R/8 and P4 R/4
TARGETS = (0.01, 0.001)
#: what the page quotes (`reporting.registry`)
QUOTED = {"radius": R, "multi_n": MULTI_N, "multi_seed": MULTI_SEED, "multi_gap": MULTI_GAP, "multi_wall": MULTI_WALL,
          "targets": TARGETS}


def fdm_cold(scene, backend=None):
    """Wall time of a new `fdm.Solver` and its first solve (fixed blocks assembled), then of
    a second (warm) solve."""
    import fdm

    t0 = time.perf_counter()
    solver = fdm.Solver(scene, backend=backend)
    res = solver.solve(scene, split=False, keep_fields=False)
    cold = time.perf_counter() - t0
    t0 = time.perf_counter()
    solver.solve(scene, split=False, keep_fields=False)
    return res, cold, time.perf_counter() - t0


def bfm_timed(scene, order, div):
    import bfm_reference

    t0 = time.perf_counter()
    res = bfm_reference.solve(scene, h_surface=R / div, h_far=10 * R / div, order=order, estimate=False)
    return res, time.perf_counter() - t0


def opt_nc(grid):
    """The a-posteriori N_c,opt of the nc_convergence scan (min |err| near one point per element)."""
    from .nc_convergence import GRIDS, n_one

    n1 = n_one(R, grid)
    cands = [n for n in GRIDS.get(grid, range(int(n1), int(1.3 * n1) + 1)) if 0.9 * n1 <= n <= 1.3 * n1]
    errs = [abs(C.row_of(C.fdm_paper(grid, n, split=False)[0])["err"]) for n in cands]
    return int(cands[int(np.argmin(errs))])


def single(quick):
    from fdm.scenes import paper_single
    from fdm.scene import default_nc

    grids = QUICK["grids"] if quick else FDM_GRIDS
    slu = QUICK["superlu"] if quick else SUPERLU_GRIDS
    ref = C.ref_values()
    rows = []
    for g in grids:
        ncs = {"default": default_nc(R, 1.0 / g), "optimal": opt_nc(g)}
        for kind, nc in ncs.items():
            for be in ("pardiso",) + (("superlu",) if g in slu else ()):
                if kind == "optimal" and nc == ncs["default"]:
                    continue
                res, cold, warm = fdm_cold(paper_single(grid=g, nc=nc, compute=("bulk",)), be)
                rows.append({"solver": "fdm", "level": f"{g}x{g}, N_c = {nc} ({kind})", "backend": be,
                             "err": (res.bulk_stress[0, 0] - ref["bulk_xx"]) / ref["particle_xx"],
                             "time": cold, "warm": warm, "kind": kind})
    for order, div in (QUICK["bfm"] if quick else BFM_LEVELS):
        res, wall = bfm_timed(paper_single(), order, div)
        rows.append({"solver": "bfm", "level": f"P{order}, h_surface = R/{div}", "backend": res.backend,
                     "err": (res.particle_stress[0, 0] - ref["particle_xx"]) / ref["particle_xx"],
                     "time": wall, "warm": None, "kind": f"P{order}", "ndof": res.info["ndof"]})
    return {"ref": ref, "rows": rows}


def multi_scenes():
    """The two 10-particle scenes: fixed at rest (fdm.scenes.box(centres, free=False)) and fixed
    but translating with the imposed flow at their centres (u = eps X, v = -eps Y), which is the
    stresslet-dominated situation of a suspension. Centres are kept MULTI_WALL away from the box
    wall: a particle at rest within a few h of a wall that moves at eps x squeezes a lubrication
    layer that no fixed grid resolves (with seed 0 and no clearance one disk sits 0.003 from the
    wall, the bulk stress is 170 and fdm is 60-90% off)."""
    from fdm.scene import Particle
    from fdm.scenes import box, random_centres

    half = 0.5 - MULTI_WALL + R
    centres = random_centres(MULTI_N, R, (half, half), seed=MULTI_SEED, min_gap=MULTI_GAP)
    rest = box(centres, radius=R, free=False, compute=("bulk",), description=C.RING)
    parts = tuple(Particle(centre=tuple(c), radius=R, free=False, velocity=(rest.eps * c[0], -rest.eps * c[1]))
                  for c in centres)
    return centres, {"at rest": rest, "moving with the imposed flow": rest.with_particles(parts)}


def multi_one(base):
    from fdm.scene import Box, default_nc

    refres, reft = bfm_timed(base, *MULTI_REF)
    rows, bref = [], refres.bulk_stress[0, 0]
    ref_part = float(refres.particle_stress[0, 0])
    for g in MULTI_GRIDS:
        sc = base.replace(domain=Box(nx=g, ny=g))
        res, cold, warm = fdm_cold(sc)
        rows.append({"solver": "fdm", "level": f"{g}x{g}, N_c = {default_nc(R, 1.0 / g)} (default)",
                     "backend": res.backend, "err": (res.bulk_stress[0, 0] - bref) / ref_part,
                     "time": cold, "warm": warm, "kind": "default"})
    for order, div in MULTI_BFM:
        res, wall = bfm_timed(base, order, div)
        rows.append({"solver": "bfm", "level": f"P{order}, h_surface = R/{div}", "backend": res.backend,
                     "err": (res.particle_stress[0, 0] - ref_part) / ref_part, "time": wall, "warm": None,
                     "kind": f"P{order}", "ndof": res.info["ndof"]})
    check = [r for r in rows if r["level"] in ("P3, h_surface = R/8", "P4, h_surface = R/4")]
    return {"ref_level": f"P{MULTI_REF[0]}, h_surface = R/{MULTI_REF[1]}", "ref_time": reft,
            "ref_bulk": float(bref), "ref_particle": ref_part, "ref_fluid": float(refres.fluid_stress[0, 0]),
            "ref_err_est": max(abs(r["err"]) for r in check) if check else None, "rows": rows}


def multi():
    centres, scenes = multi_scenes()
    return {"centres": centres.tolist(), "variants": {k: multi_one(sc) for k, sc in scenes.items()}}


def run(quick=False):
    data = {"single": single(quick)}
    data["multi"] = None if quick else multi()
    return data
