"""Mesh-convergence study of the boundary-fitted reference (`bfm_reference`) for the paper's
Section 5 test: one fixed disk R = 0.05 at the centre of the unit box, eps = 0.5, eta = 1,
Eq. (5) on the box, p = 0 at the bottom-left corner. Bulk stress per Eqs. (21)-(22).

Writes ``reports/bfm_reference.md`` (tables; the producing command at the top) and
``reports/bfm_convergence.png``. ``analyse(quick) -> data`` solves (numbers only: one dict per
level), its page (`reporting.pages.bfm_convergence`)
writes; the registry (`reporting.registry`) keeps
the data in ``runs/reports/bfm_convergence.json`` and renders it again without solving.

Usage::

    .venv/bin/fdm report bfm_convergence [--solve]
"""
from __future__ import annotations


import numpy as np


import bfm_reference  # noqa: E402
import fdm.exact as exact  # noqa: E402
from fdm.scene import Box, Particle, Scene  # noqa: E402
from fdm.scenes import paper_single  # noqa: E402

from . import _common as C  # noqa: E402

NAME = "bfm_convergence"
R = 0.05
FAR_OVER_SURFACE = 10.0  # h_far = 10 h_surface (the default pair R/10, L/20 is level d = 10)
STUDY = {2: (4, 8, 16, 32, 64), 3: (4, 8, 16, 32), 4: (4, 8, 16, 32)}
QUICK = {2: (4, 8, 16, 32), 3: (4, 8, 16, 32), 4: (4, 8, 16)}
EXACT = {2: (4, 8, 16), 3: (4, 8, 16)}
TIMINGS = ("mesh", "assemble", "solve", "post", "total")
#: what the page quotes (`reporting.registry`)
QUOTED = {"radius": R, "far_over_surface": FAR_OVER_SURFACE}


def _level(order, d, hs, res):
    """The numbers of one level that the report reads (no Result kept)."""
    return {"order": order, "d": d, "hs": hs, "ndof": int(res.info["ndof"]),
            "bulk": np.array(res.bulk_stress, float), "fluid": np.array(res.fluid_stress, float),
            "particle": np.array(res.particle_stress, float),
            "direct": np.array(res.info["particle_stress_direct"], float),
            "two_eta_D_minus_two_eta_E": float(res.info["two_eta_D_minus_two_eta_E"]),
            "inverse": str(res.info["inverse"]), "timings": {k: float(res.timings[k]) for k in TIMINGS}}


def run_paper(levels):
    scene = paper_single()
    rows = []
    for order, divs in levels.items():
        for d in divs:
            hs = R / d
            res = bfm_reference.solve(scene, h_surface=hs, h_far=FAR_OVER_SURFACE * hs, order=order, estimate=False)
            rows.append(_level(order, d, hs, res))
            print(f"P{order} R/{d}: ndof {res.info['ndof']}, particle_xx {res.particle_stress[0, 0]:.10f}, "
                  f"total {res.timings['total']:.2f}s", flush=True)
    return rows


def run_exact(levels):
    scene = Scene(domain=Box(), particles=(Particle(centre=(0.0, 0.0), radius=R),), eps=0.5,
                  boundary_velocity=exact.ExactStrainBC(eps=0.5, a=R), description=C.RING)
    S = exact.stresslet(0.5, R, 1.0)
    rows = []
    for order, divs in levels.items():
        for d in divs:
            hs = R / d
            sol = bfm_reference.solve_fields(scene, h_surface=hs, h_far=4 * hs, order=order)
            err = bfm_reference.exact_errors(sol, 0.5, R, 1.0)
            res = sol.result

            def dev(s):
                return s - 0.5 * np.trace(s) * np.eye(2)

            ev = np.max(np.abs(dev(res.particle_stress) - S)) / np.max(np.abs(S))
            ed = np.max(np.abs(dev(res.info["particle_stress_direct"]) - S)) / np.max(np.abs(S))
            rows.append([order, d, hs, int(res.info["ndof"]), float(err["u_l2"]), float(err["p_l2"]), float(ev),
                         float(ed), float(res.timings["total"])])
            print(f"exact P{order} a/{d}: u {err['u_l2']:.3e} p {err['p_l2']:.3e} S var {ev:.2e} dir {ed:.2e}", flush=True)
    return rows


def analyse(quick=False):
    """Solve every level (``quick``: the smaller study): {"paper": [level dicts], "exact":
    [[order, d, h, ndof, u_l2, p_l2, S err variational, S err direct, seconds], ...]}."""
    return {"paper": run_paper(QUICK if quick else STUDY), "exact": run_exact(EXACT)}
