"""Dynamic cross-check: free disks released near each other in planar elongation,
stepped with the same integrator (Euler then Adams-Bashforth 2, Eqs. 19-20,
`fdm.production.dynamics.advance`) by fdm (fixed grid, fixed blocks reused) and by the boundary-fitted
reference (a new gmsh mesh every step). The paper validated only a static particle.

Parameters (unit box, eps = 0.5, eta = 1, dt = 0.05, R = 0.05, far from the walls):
  pair:  centres (+-0.012, +-0.12), approaching along y, then separating along x (the affine
         paths come within a gap of 0.007 = 0.7 h: a near-contact encounter), 70 steps (strain 1.75)
  five:  seeded random centres in |x|, |y| < 0.15 (min gap 0.03), 30 steps (strain 0.75)
fdm: 100x100 Q2-Q1, default N_c; reference: P2-P1, h_surface = R/10.

Run: .venv/bin/python -m cases.dynamic_crosscheck [--quick]   (full: about 10 minutes)
Writes reports/dynamic_crosscheck.md and .png. ``analyse(quick) -> data`` steps both solvers
(numbers and arrays only), its page (`reporting.pages.dynamic_crosscheck`) writes it; the registry keeps
the data in runs/reports/dynamic_crosscheck.json and renders it again without solving.
"""
from __future__ import annotations

import time

import numpy as np

import bfm_reference
import fdm
from fdm.production.dynamics import State, advance
from fdm.scene import Box, Particle, Scene

from . import _common as C

NAME = "dynamic_crosscheck"

# Parameters
EPS, ETA, DT, R, L = 0.5, 1.0, 0.05, 0.05, 1.0
#: what the page quotes (`reporting.registry`)
QUOTED = {"eps": EPS, "dt": DT, "radius": R}
PAIR = [(0.012, 0.12), (-0.012, -0.12)]   # affine closest approach: gap 0.007 (near contact)


def five_centres(seed=4):
    return fdm.scenes.random_centres(5, R, (0.15 + R, 0.15 + R), seed=seed, min_gap=0.03)


def scene_of(state, grid):
    parts = tuple(Particle(centre=tuple(c), radius=R, theta=float(th), free=True)
                  for c, th in zip(state.centres, state.theta))
    return Scene(domain=Box(lx=L, ly=L, nx=grid, ny=grid), particles=parts, eta=ETA, eps=EPS, allow_overlap=True,
                 description=C.RING)


def trajectory(solver, centres, n_steps, grid=100, **kw):
    """Positions (n_steps+1, n, 2), rigid velocities (n_steps, n, 3) and seconds per step."""
    state = State.initial(centres)
    pos, vel, sec = [state.centres.copy()], [], []
    for _ in range(n_steps):
        t0 = time.perf_counter()
        res = solver(scene_of(state, grid), **kw)
        sec.append(time.perf_counter() - t0)
        vel.append(res.rigid.copy())
        state = advance(state, res.rigid, DT)
        pos.append(state.centres.copy())
    return np.array(pos), np.array(vel), np.array(sec)


def compare(centres, n_steps, grid=100, h_surface=R / 10, order=2):
    """Run both solvers; return a dict of trajectories, velocities, differences and costs."""
    solver = fdm.Solver(scene_of(State.initial(centres), grid))
    pf, vf, sf = trajectory(lambda s: solver.solve(s, keep_fields=False), centres, n_steps, grid)
    pr, vr, sr = trajectory(lambda s: bfm_reference.solve(s, h_surface=h_surface, order=order, estimate=False), centres, n_steps, grid)
    disp = np.linalg.norm(pr[-1] - pr[0], axis=1).max()
    dmax = np.linalg.norm(pf - pr, axis=2).max()
    sep_f = np.linalg.norm(pf[:, 0] - pf[:, 1], axis=1)
    sep_r = np.linalg.norm(pr[:, 0] - pr[:, 1], axis=1)
    return {"pf": pf, "pr": pr, "vf": vf, "vr": vr, "sf": sf, "sr": sr, "max_diff": float(dmax),
            "displacement": float(disp), "rel_diff": float(dmax / disp), "sep_f": sep_f, "sep_r": sep_r,
            "vel_rel": float(np.abs(vf[..., :2] - vr[..., :2]).max() / np.abs(vr[..., :2]).max())}


def step_cost(n, grid=100):
    """Seconds for one step of each solver with n particles (n = 150: Table 1 domain, R = 0.03)."""
    if n == 150:
        sc = fdm.scenes.three_layer(n_particles=150, radius=0.03, seed=0, description=C.RING)
        hs = 0.003
    else:
        c = fdm.scenes.random_centres(n, R, Box(nx=grid, ny=grid).particle_half, seed=n, min_gap=0.02)
        sc = scene_of(State.initial(c), grid)
        hs = R / 10
    solver = fdm.Solver(sc)  # fixed blocks assembled once, outside the timing
    solver.solve(sc, keep_fields=False)  # and the fluid ordering
    t0 = time.perf_counter()
    solver.solve(sc, keep_fields=False)
    tf = time.perf_counter() - t0
    t0 = time.perf_counter()
    ref = bfm_reference.solve(sc, h_surface=hs, order=2, estimate=False)
    tr = time.perf_counter() - t0
    return tf, tr, float(ref.timings.get("mesh", float("nan")))


def analyse(quick=False):
    """{"pair": `compare` of the pair, "five": of the five disks, "costs": {n: (fdm s, reference s,
    meshing s)}}: arrays and numbers only (``quick``: 10 steps, no 150-particle cost)."""
    n = 10 if quick else 30
    pair = compare(PAIR, 10 if quick else 70)
    print(f"pair: max trajectory difference {pair['max_diff']:.2e} ({pair['rel_diff']:.2%} of the displacement)")
    five = compare(five_centres(), n)
    print(f"five: max trajectory difference {five['max_diff']:.2e} ({five['rel_diff']:.2%} of the displacement)")
    costs = {k: step_cost(k) for k in ((2, 5, 10) if quick else (2, 5, 10, 150))}
    print({k: tuple(round(x, 2) for x in v) for k, v in costs.items()})
    return {"pair": pair, "five": five, "costs": costs}
