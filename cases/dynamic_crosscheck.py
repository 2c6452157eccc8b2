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
(numbers and arrays only), ``render(data, out_dir, made)`` writes the page; the registry keeps
the data in runs/reports/dynamic_crosscheck.json and renders it again without solving.
"""
from __future__ import annotations

import os
import time

import numpy as np

import bfm_reference
import fdm
from fdm.production.dynamics import State, advance
from fdm.scene import Box, Particle, Scene
from fdm.outputs import write_whole

NAME = "dynamic_crosscheck"

# Parameters
EPS, ETA, DT, R, L = 0.5, 1.0, 0.05, 0.05, 1.0
PAIR = [(0.012, 0.12), (-0.012, -0.12)]   # affine closest approach: gap 0.007 (near contact)


def five_centres(seed=4):
    return fdm.scenes.random_centres(5, R, (0.15 + R, 0.15 + R), seed=seed, min_gap=0.03)


def scene_of(state, grid):
    parts = tuple(Particle(centre=tuple(c), radius=R, theta=float(th), free=True)
                  for c, th in zip(state.centres, state.theta))
    return Scene(domain=Box(lx=L, ly=L, nx=grid, ny=grid), particles=parts, eta=ETA, eps=EPS, allow_overlap=True)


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
        sc = fdm.scenes.three_layer(n_particles=150, radius=0.03, seed=0)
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


def _plot(pair, five, png):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 3, figsize=(14, 4.2))
    for name, c, a in (("pair", pair, ax[0]), ("five", five, ax[1])):
        for i in range(c["pf"].shape[1]):
            a.plot(*c["pr"][:, i].T, "k-", lw=1, label="reference" if i == 0 else None)
            a.plot(*c["pf"][:, i].T, "o", ms=2.5, label="fdm" if i == 0 else None)
            a.add_patch(plt.Circle(c["pr"][-1, i], R, fill=False, color="k", lw=0.5))
        a.set_aspect("equal")
        a.set_title(f"{name}: trajectories (strain {EPS * DT * (c['pf'].shape[0] - 1):.2f})")
        a.legend()
    strain = EPS * DT * np.arange(pair["pf"].shape[0])
    ax[2].plot(strain, pair["sep_r"] - 2 * R, "k-", label="reference")
    ax[2].plot(strain, pair["sep_f"] - 2 * R, "o", ms=3, label="fdm")
    ax[2].set(xlabel="strain", ylabel="gap", title="pair: surface gap vs strain")
    ax[2].legend()
    fig.tight_layout()
    write_whole(png, lambda f: fig.savefig(f, format="png", dpi=110), binary=True)
    plt.close(fig)


def _lines(pair, five, costs, png, cmd):
    lines = ["# Dynamic cross-check: fdm against the boundary-fitted reference\n",
             f"Command: `{cmd}`\n",
             "Free disks R = 0.05 in the unit box, eps = 0.5, dt = 0.05, Euler then AB2 for both solvers; "
             "fdm 100x100 default N_c, reference P2-P1 with h_surface = R/10 remeshed every step.\n",
             "| case | steps | max trajectory difference | largest displacement | relative | max velocity difference / max velocity | min gap fdm | min gap ref | fdm s/step | ref s/step |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for name, c in (("pair", pair), ("five", five)):
        gapf = c["sep_f"].min() - 2 * R
        gapr = c["sep_r"].min() - 2 * R
        lines.append(f"| {name} | {c['vf'].shape[0]} | {c['max_diff']:.2e} | {c['displacement']:.3f} | {c['rel_diff']:.2%} | "
                     f"{c['vel_rel']:.2%} | {gapf:.4f} | {gapr:.4f} | {c['sf'].mean():.2f} | {c['sr'].mean():.2f} |")
    lines += ["", "Per-step cost (one configuration, meshing included for the reference; fdm's fixed blocks "
              "assembled once before). 150 particles: Table 1 domain, R = 0.03, reference h_surface = R/10.", "",
              "| particles | fdm [s] | reference [s] | of which meshing [s] | fdm / reference |", "|---|---|---|---|---|"]
    for n, (tf, tr, tm) in costs.items():
        lines.append(f"| {n} | {tf:.2f} | {tr:.2f} | {tm:.2f} | {tf / tr:.2f} |")
    lines += ["", f"![trajectories]({os.path.basename(png)})", "",
              "Timings were taken on a shared 2-core machine; the ratio is the meaningful figure."]
    return lines


def report(pair, five, costs, path, cmd):
    """Write the report at ``path`` and its PNG beside it from the data of `analyse`; returns the path."""
    png = os.path.splitext(path)[0] + ".png"
    _plot(pair, five, png)
    write_whole(path, "\n".join(_lines(pair, five, costs, png, cmd)) + "\n")
    return path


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


def headline(data):
    """The largest trajectory difference to the reference, of the pair and of the five disks."""
    return ", ".join(f"{name}: max trajectory difference {d['max_diff']:.1e} ({d['rel_diff']:.2%} of the displacement)"
                     for name, d in (("pair", data["pair"]), ("five disks", data["five"])))


def render(data, out_dir, made):
    """<out_dir>/dynamic_crosscheck.md and .png (the wall time is not printed in them); returns the paths."""
    path = report(data["pair"], data["five"], data["costs"], os.path.join(out_dir, "dynamic_crosscheck.md"),
                  cmd=made.command)
    return [path, os.path.splitext(path)[0] + ".png"]
