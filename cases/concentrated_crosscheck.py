"""Concentrated dynamic cross-check: 30 free disks R = 0.03 released in a
narrow strip of the unit box on 100x100, stepped with the same integrator (Euler then AB2,
Eqs. 19-20) by fdm with the paper's method, with the cutoff lubrication correction and with the
measured-grid-resistance model 'table', and by the boundary-fitted reference remeshed every
step (it resolves the gaps, so its disks never overlap). It asks whether fdm's frequent overlaps
(most steps of suspension_150 have one: reports/suspension_150.md) are a discretisation
artefact, and which fdm setting follows the reference.

Parameters (a figure caption): unit box, eps = 0.5, eta = 1, 30 disks R = 0.03 at seeded random
non-overlapping positions in |x| <= 0.12, |y| <= 0.45 (area fraction 0.39 there, 0.085 in the
box; the compression along y squeezes the strip to |y| <= 0.17 and brings the disks into
near contact), dt = 0.01 for 200 steps (strain 1.0; the strip widens to |x| <= 0.33, so no disk
reaches a wall); fdm 100x100 (R/h = 3, the production resolution) with default N_c; reference
P2-P1, h_surface = R/10. eta_r = (B_xx - B_yy) / (4 eta eps) of the whole box (bulk stress,
Eq. 25 / Eq. 21).

    .venv/bin/python -m reporting.scripts concentrated_crosscheck [--steps N]    (200 steps: ~35 min here)
Each finished trajectory is kept in runs/concentrated_crosscheck/<solver>_<steps>.npz (a rerun
reads it back); writes reports/concentrated_crosscheck.md, .png and .npz (all trajectories).
"""
from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

import bfm_reference
import fdm
from fdm.errors import SceneError
from fdm.production.dynamics import State, advance, overlaps
from fdm.rheology import relative_viscosity
from fdm.lubrication import Lubrication
from fdm.scene import Box, Particle, Scene

from . import _common as C

EPS, ETA, DT, R, N, SEED = 0.5, 1.0, 0.01, 0.03, 30, 2
HALF0 = (0.12, 0.45)
GRID, REF_DIV, REF_ORDER = 100, 10, 2
CMD = ".venv/bin/python -m reporting.scripts concentrated_crosscheck"
STORE = os.path.join("runs", "concentrated_crosscheck")
#: fdm settings compared with the reference: key -> (label, lubrication, line style)
SETTINGS = {"fdm": ("fdm (the paper's method)", False, "-"),
            "fdm_lub": ("fdm + cutoff lubrication", Lubrication(model="cutoff"), "--"),
            "fdm_table": ("fdm + table model", Lubrication(model="table"), ":")}


def centres():
    return fdm.scenes.random_centres(N, R, HALF0, seed=SEED)


def scene_of(state, lubrication=False):
    parts = tuple(Particle(centre=tuple(c), radius=R, theta=float(th), free=True)
                  for c, th in zip(state.centres, state.theta))
    return Scene(domain=Box(nx=GRID, ny=GRID), particles=parts, eta=ETA, eps=EPS, allow_overlap=True,
                 lubrication=lubrication, description=C.RING)


def run(name, solve, n_steps, lubrication=False):
    """Trajectory of one solver: dict of positions (k+1, N, 2), eta_r (k,), overlaps, seconds."""
    state = State.initial(centres())
    pos, eta, nov, gap, sec = [state.centres.copy()], [], [], [], []
    for k in range(n_steps):
        n_o, g = overlaps(state.centres, np.full(N, R))
        nov.append(n_o)
        gap.append(g)
        t0 = time.perf_counter()
        try:
            res = solve(scene_of(state, lubrication))
        except SceneError as exc:   # e.g. a gap the reference cannot mesh: stop this trajectory, say so
            print(f"{name}: stopped at step {k}: {exc}", file=sys.stderr, flush=True)
            break
        sec.append(time.perf_counter() - t0)
        b = res.bulk_stress
        eta.append(relative_viscosity(b, ETA, EPS))
        state = advance(state, res.rigid, DT)
        pos.append(state.centres.copy())
        print(f"{name}: step {k + 1}/{n_steps} eta_r {eta[-1]:.4f} overlaps {n_o} min gap {g:+.4f} "
              f"{sec[-1]:.2f} s", file=sys.stderr, flush=True)
    return {"pos": np.array(pos), "eta": np.array(eta), "n_overlap": np.array(nov[:len(eta)]),
            "min_gap": np.array(gap[:len(eta)]), "sec": np.array(sec)}


def _stored(key, n_steps, fn):
    """The trajectory `key` of `n_steps` steps from runs/concentrated_crosscheck, or `fn()` (kept;
    ``fn`` None: a SceneError saying how to compute it)."""
    path = os.path.join(STORE, f"{key}_{n_steps}.npz")
    if os.path.exists(path):
        with np.load(path) as z:
            return {q: z[q] for q in z.files}
    if fn is None:
        raise SceneError(f"{path} is not stored; compute it with: .venv/bin/fdm report concentrated_crosscheck --solve")
    out = fn()
    os.makedirs(STORE, exist_ok=True)
    np.savez_compressed(path, **out)
    return out


def compare(n_steps):
    out = {"ref": _stored("ref", n_steps, lambda: run(
        "reference", lambda s: bfm_reference.solve(s, h_surface=R / REF_DIV, order=REF_ORDER, estimate=False),
        n_steps))}
    for key, (label, lub, _) in SETTINGS.items():
        solver = fdm.Solver(scene_of(State.initial(centres()), lubrication=lub))
        out[key] = _stored(key, n_steps, lambda: run(label, lambda s: solver.solve(s, keep_fields=False),
                                                     n_steps, lubrication=lub))
    return out


#: what the page quotes (`reporting.registry`): the settings, the command, each fdm setting's
#: (label, line style) and the caption (the second paragraph of this docstring)
QUOTED = {"eps": EPS, "dt": DT, "radius": R, "grid": GRID, "command": CMD,
          "settings": {k: (label, style) for k, (label, _, style) in SETTINGS.items()},
          "caption": __doc__.split("\n\n")[1]}


def load(n_steps=200):
    """{"n_steps", "trajectories": {key: arrays}} of the finished trajectories (no solve)."""
    return {"n_steps": n_steps, "trajectories": {k: _stored(k, n_steps, None) for k in ("ref", *SETTINGS)}}


def analyse(n_steps=200):
    """Step what is not stored yet (`compare`; kept in runs/concentrated_crosscheck/), as `load`'s data."""
    return {"n_steps": n_steps, "trajectories": compare(n_steps)}


def script(argv):
    """``python -m reporting.scripts concentrated_crosscheck --steps N``: another length than the
    registry's 200 steps (``fdm report concentrated_crosscheck [--solve]``); returns (data, command)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=200)
    steps = ap.parse_args(argv).steps
    return analyse(steps), f"{CMD} --steps {steps}"
