"""Can PARDISO's symbolic phase leave the production step? A measurement, not a path.

PARDISO can skip its analysis (phase 11) only when the matrix pattern and the permutation are
those of the last analysis. The multiplier rows of the collocation points couple to the velocity
dofs of the element that holds each point, and the points move with the disks, so the pattern
changes every step. The remedy measured here: give each multiplier row the pattern of a
patch of k x k elements around the element that held its point at the last analysis (explicit
zeros), and analyse again only when a point leaves its patch.

This script measures both sides of that trade on a production run (the 150- or 225-disk Table 1
case with the table near-contact model, the setting of the Fig. 23 table campaign):

1. how often a re-analysis would be needed: a short run of the real dynamics (`steps` steps)
   records every collocation point's tensor-grid cell; replaying the patch rule over that
   trajectory gives the fraction of steps that need a new analysis for k = 1 (today's pattern:
   a new one whenever any point changes element), 3, 5, 7;
2. what a padded pattern costs: on the last configuration of that run, the analysis, numeric
   factorisation and solve of PARDISO (fixed-fluid ordering, same variant as production, one
   process) with the rows padded to each k, medians of `repeat` factorisations; and the
   solution of the padded system against the unpadded one (explicit zeros change nothing but
   round-off);
3. the expected step: everything else of the step (ring, system, bulk stress, measure: the run's
   own medians) + numeric_k + solve_k + f_k analysis_k, against today's step, as a ratio.

Writes reports/symbolic_reuse.json and reports/symbolic_reuse.md.

    .venv/bin/python benchmarks/symbolic_reuse.py [--particles 150] [--steps 30] [--repeat 3]
"""
import argparse
import json
import os
import platform
import sys
import tempfile
import time

import numpy as np
import scipy.sparse as sp

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from fdm.backends import Pardiso, sym_matvec  # noqa: E402
from fdm.ordering import insert_multipliers  # noqa: E402
from fdm.production.dynamics import Dynamics, State  # noqa: E402
from fdm.production.run import case_from_dict, measure  # noqa: E402

PATCHES = (1, 3, 5, 7)
OUT = os.path.join(ROOT, "reports", "symbolic_reuse")


def table_case(n_particles, radius=0.03):
    """The Fig. 23 table-campaign case (cases/viscosity_curve_table.toml) at n_particles, R."""
    from fdm.io import load_toml

    d = load_toml(os.path.join(ROOT, "cases", "viscosity_curve_table.toml"), "sweep")["case"]
    d["random"].update({"n_particles": n_particles, "radius": radius})
    d["run"].update({"name": "symbolic_reuse", "output": tempfile.mkdtemp()})
    return case_from_dict(d)


def trajectory(case, steps):
    """Run `steps` steps; per step the tensor cell (j, i) of every collocation point and the
    seconds of the stages outside PARDISO; the last step's Result."""
    dyn = Dynamics(case.scene, float(case.run["dt"]))
    grid = dyn.solver.fixed.grid
    st = State.initial(case.scene.centres, [p.theta for p in case.scene.particles], seed=1)
    cells, other, factor = [], [], []
    res = None
    for _ in range(steps):
        t0 = time.perf_counter()
        new, res = dyn.step(st)
        row = measure(res, st)
        t_all = time.perf_counter() - t0
        p = res.fields["points"]
        i = np.clip(np.searchsorted(grid.xlines, p[:, 0]) - 1, 0, len(grid.xlines) - 2)
        j = np.clip(np.searchsorted(grid.ylines, p[:, 1]) - 1, 0, len(grid.ylines) - 2)
        cells.append(np.stack([j, i], axis=1))
        tm = res.timings
        f = tm["analysis"] + tm["numeric"] + tm["solve"]
        factor.append(f)
        other.append(t_all - f)
        del row
        st = new
    return dyn, res, cells, np.array(other), np.array(factor)


def reanalysis_fraction(cells, k):
    """Fraction of steps 1.. that need a new analysis under the patch rule: a point may move up
    to (k - 1) / 2 cells (Chebyshev) from the cell it had at the last analysis."""
    r = (k - 1) // 2
    anchor, n = cells[0], 0
    for c in cells[1:]:
        if c.shape != anchor.shape or np.abs(c - anchor).max() > r:
            anchor, n = c, n + 1
    return n / max(len(cells) - 1, 1)


def padded(fs, sysm, points, k):
    """The system matrix with every multiplier row padded (explicit zeros) to the velocity dofs
    of the k x k patch of tensor cells centred on its point's cell."""
    if k == 1:
        return sysm.U
    grid, m = fs.grid, sysm.n_lam + sysm.n_rigid
    i = np.clip(np.searchsorted(grid.xlines, points[:, 0]) - 1, 0, len(grid.xlines) - 2)
    j = np.clip(np.searchsorted(grid.ylines, points[:, 1]) - 1, 0, len(grid.ylines) - 2)
    r = (k - 1) // 2
    off = np.arange(-r, r + 1)
    jj = np.clip(j[:, None, None] + off[None, :, None], 0, grid.cell_index.shape[0] - 1)
    ii = np.clip(i[:, None, None] + off[None, None, :], 0, grid.cell_index.shape[1] - 1)
    cells = grid.cell_index[jj, ii].reshape(points.shape[0], -1)            # (n, k*k)
    sd = fs.basis_s.element_dofs[:, cells]                                  # (9, n, k*k)
    sd = np.moveaxis(sd, 1, 0).reshape(points.shape[0], -1)                 # (n, 9 k*k)
    rows, cols = [], []
    for c in range(2):
        fi = fs.free_index[fs.vec_of_scalar[c][sd]]
        pt = np.broadcast_to(np.arange(points.shape[0])[:, None], fi.shape)
        keep = fi >= 0
        rows.append(2 * pt[keep] + c)
        cols.append(m + fi[keep])
    U = sysm.U.tocoo()
    R = np.concatenate([U.row, *rows])
    C = np.concatenate([U.col, *cols])
    V = np.concatenate([U.data, np.zeros(sum(x.size for x in rows))])
    P = sp.csr_matrix((V, (R, C)), shape=U.shape)        # duplicates summed, explicit zeros kept
    P.sort_indices()
    return P


def factor_times(fs, solver, sysm, U, repeat):
    """Median analysis / numeric / solve seconds of PARDISO on U (fixed-fluid ordering), and x."""
    perm = insert_multipliers(solver.fluid_positions, U, sysm.n_lam, sysm.n_rigid)
    t = {"analysis": [], "numeric": [], "solve": []}
    x = None
    for _ in range(repeat):
        fac = Pardiso(U, 0, perm=perm)
        t0 = time.perf_counter()
        x = fac.solve(sysm.b)
        t["solve"].append(time.perf_counter() - t0)
        t["analysis"].append(fac.stages["analysis"])
        t["numeric"].append(fac.stages["numeric"])
        fac.free()
    return {k: float(np.median(v)) for k, v in t.items()}, x


def analyse(particles=150, steps=30, repeat=3):
    """The measurement (the data of reports/symbolic_reuse_<particles>.json): a run of ``steps``
    steps, then each patch padding factorised ``repeat`` times."""
    from types import SimpleNamespace

    a = SimpleNamespace(particles=particles, steps=steps, repeat=repeat)
    cmd = f".venv/bin/python benchmarks/symbolic_reuse.py --particles {a.particles} --steps {a.steps} --repeat {a.repeat}"
    case = table_case(a.particles)
    t0 = time.perf_counter()
    dyn, res, cells, other, factor = trajectory(case, a.steps)
    solver, fs = dyn.solver, dyn.solver.fixed
    sysm, rg, _ = solver.system(res.scene)
    base_x = None
    rows = []
    for k in PATCHES:
        U = padded(fs, sysm, rg.points, k)
        times, x = factor_times(fs, solver, sysm, U, a.repeat)
        base_x = x if k == 1 else base_x
        rel = float(np.linalg.norm(x - base_x) / np.linalg.norm(base_x))
        res_k = float(np.linalg.norm(sysm.b - sym_matvec(sysm.U, x)) / np.linalg.norm(sysm.b))
        rows.append({"k": k, "nnz_upper": int(U.nnz), "top_nnz": int(U[:sysm.n_lam].nnz),
                     "reanalysis_fraction": reanalysis_fraction(cells, k), **times,
                     "x_rel_diff": rel, "residual": res_k})
    t_other = float(np.median(other[1:]))
    b = rows[0]
    today = t_other + b["analysis"] + b["numeric"] + b["solve"]
    for r in rows:
        r["expected_step"] = t_other + r["numeric"] + r["solve"] + r["reanalysis_fraction"] * r["analysis"]
        r["speedup"] = today / r["expected_step"]
    out = {"command": cmd, "particles": a.particles, "steps": a.steps, "repeat": a.repeat,
           "n_unknowns": int(sysm.U.shape[0]), "n_lambda": sysm.n_lam, "t_other_median": t_other,
           "t_factor_run_median": float(np.median(factor[1:])), "today_step": today, "patches": rows,
           "machine": platform.node(), "threads": os.environ.get("MKL_NUM_THREADS", "default"),
           "wall": time.perf_counter() - t0}
    return out


def write(out, folder=None):
    """reports/symbolic_reuse_<particles>.json (``folder``: another folder); returns the path."""
    path = os.path.join(folder, f"{os.path.basename(OUT)}_{out['particles']}.json") if folder else f"{OUT}_{out['particles']}.json"
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        json.dump(out, f, indent=2)
    return path


def headline(data):
    """The best padded-pattern speed-up and whether it ships."""
    best = max((r for r in data["patches"] if r["k"] > 1), key=lambda r: r["speedup"])
    return f"best padded pattern k = {best['k']}: {best['speedup']:.2f}x the step ({'shipped' if best['speedup'] >= 1.2 else 'not shipped'})"


def render(data, out_dir, made=None):
    """The report is its data: <out_dir>/symbolic_reuse_<particles>.json; returns the path."""
    return [write(data, out_dir)]


def load(particles=150, steps=None, repeat=None):
    """The stored measurement of ``particles`` disks, reports/symbolic_reuse_<particles>.json (no
    solve; ``steps`` and ``repeat`` are those it was measured with, read from it)."""
    with open(f"{OUT}_{particles}.json") as f:
        return json.load(f)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--particles", type=int, default=150)
    ap.add_argument("--steps", type=int, default=30)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args(argv)
    out = analyse(a.particles, a.steps, a.repeat)
    write(out)
    print(json.dumps(out, indent=2))
    return out


if __name__ == "__main__":
    main()
