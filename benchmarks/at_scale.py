"""Solves at scale: every PARDISO pivoting variant on the fixed-fluid path, and
the production solve, on large meshes; one process per scene (so the peak RSS is the scene's).

For each scene: the size, the fluid ordering's cost (once per mesh) and its exact zero pivots
before and after `fdm.ordering.delay_zero_pivots`, then each variant of
`Pardiso.variant_order(perm)` factored on its own (relative residual before refinement and
after `fdm.backends` refinement, perturbed pivots, PARDISO's peak memory, seconds), and
`Solver.solve` as a run calls it (residual, variant that held, how many were factored, its
timings). Writes benchmarks/baselines/at_scale.json.

    MKL_NUM_THREADS=1 OMP_NUM_THREADS=1 .venv/bin/python benchmarks/at_scale.py \
        [--scenes box_300 box_250 box_400 three_layer_h2]

The row that gates the first variant is box_300: its first variant must hold (residual <= 1e-12,
``tried == 1``). With Bunch-Kaufman tried first (residual 4.8e-2 there)
every solve paid a second factorization.
"""
import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

SCENES = {
    "box_250": "fdm.scenes.paper_single(grid=250, nc=None)",
    "box_300": "fdm.scenes.paper_single(grid=300, nc=None)",
    "box_400": "fdm.scenes.paper_single(grid=400, nc=None)",
    # Table 1 mesh at h/2 with 5 free disks R = 0.03
    "three_layer_h2": "fdm.scenes.three_layer(5, 0.03, seed=0, nxA=200, nyA=200, nxB=50, nyB=50, nxC=14, nyC=14)",
}
DEFAULT = ("box_300",)
NAMES = {0: "bunch-kaufman", 1: "1x1-diagonal", 2: "scaling+matching"}


def one(name):
    import numpy as np

    import fdm
    from fdm import backends
    from fdm.backends import Pardiso, _solve_once
    from fdm.ordering import insert_multipliers, zero_pivots
    from fdm.solver import Solver

    scene = eval(SCENES[name], {"fdm": fdm})
    t0 = time.perf_counter()
    s = Solver(scene)
    t1 = time.perf_counter()
    pos = s.fluid_positions
    t2 = time.perf_counter()
    F = s.fixed.F
    metis = np.empty_like(pos)
    metis[Pardiso.analysis_order(F)] = np.arange(pos.size)
    row = {"scene": name, "build": SCENES[name], "t_fixed_blocks": t1 - t0, "t_fluid_ordering": t2 - t1,
           "zero_pivots_metis": zero_pivots(metis, F), "zero_pivots_ordered": zero_pivots(pos, F)}
    del metis

    sysm, _, _ = s.system(scene)
    perm = insert_multipliers(pos, sysm.U, sysm.n_lam, sysm.n_rigid)
    row.update(n_unknowns=int(sysm.U.shape[0]), nnz_upper=int(sysm.U.nnz), n_lambda=int(sysm.n_lam),
               n_rigid=int(sysm.n_rigid))
    variants = []
    for v in Pardiso.variant_order(perm):
        x, res, k, fac, t_f, t_s = _solve_once(Pardiso, sysm.U, sysm.b, v, 1e-13, 3, perm)
        ip = fac._s.get_iparm
        variants.append({"variant": v, "pivoting": NAMES.get(v, str(v)), "params": Pardiso.variants[v],
                         "residual": float(res), "refinements": k, "perturbed_pivots": fac.perturbed_pivots,
                         "pardiso_peak_mb": max(int(ip(15)), int(ip(16)) + int(ip(17))) / 1024.0,
                         "t_factor": t_f, "t_solve": t_s, **{f"t_{a}": b for a, b in fac.stages.items()}})
        del x, fac
    row["variants"] = [{**d, "params": {str(a): b for a, b in d["params"].items()}} for d in variants]
    row["first_variant_residual"] = variants[0]["residual"]

    before = dict(backends.FALLBACKS)
    r = s.solve(scene, keep_fields=False)
    row["production"] = {"residual": r.residual, "variant": r.info["variant"],
                         "tried": backends.FALLBACKS["fallbacks"] - before["fallbacks"] + 1,
                         "perturbed_pivots": r.info["perturbed_pivots"],
                         "timings": {a: float(b) for a, b in r.timings.items()}}
    row["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return row


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", nargs="+", default=list(DEFAULT), choices=list(SCENES))
    ap.add_argument("--one", choices=list(SCENES), help=argparse.SUPPRESS)
    ap.add_argument("--out", default=os.path.join(ROOT, "benchmarks", "baselines", "at_scale.json"))
    a = ap.parse_args(argv)
    if a.one:
        print("ROW " + json.dumps(one(a.one)))
        return
    rows = []
    for name in a.scenes:
        p = subprocess.run([sys.executable, os.path.abspath(__file__), "--one", name], capture_output=True, text=True)
        line = [ln for ln in p.stdout.splitlines() if ln.startswith("ROW ")]
        if p.returncode or not line:
            sys.exit(f"{name} failed:\n{p.stdout[-2000:]}\n{p.stderr[-4000:]}")
        row = json.loads(line[-1][4:])
        rows.append(row)
        pr = row["production"]
        print(f"{name}: {row['n_unknowns']} unknowns; zero pivots {row['zero_pivots_metis']} -> "
              f"{row['zero_pivots_ordered']}; " + "; ".join(
                  f"{v['pivoting']} {v['residual']:.1e} ({v['perturbed_pivots']} perturbed, {v['t_factor']:.1f} s)"
                  for v in row["variants"])
              + f"; solve: variant {pr['variant']} after {pr['tried']} factorization(s), residual {pr['residual']:.1e}, "
                f"{pr['timings']['total']:.1f} s; peak RSS {row['peak_rss_mb']:.0f} MB", flush=True)
    res = {"machine": f"{platform.machine()}, {os.cpu_count()} cores, MKL_NUM_THREADS="
                      f"{os.environ.get('MKL_NUM_THREADS', 'default')}",
           "command": "MKL_NUM_THREADS=%s .venv/bin/python benchmarks/at_scale.py --scenes %s"
                      % (os.environ.get("MKL_NUM_THREADS", "default"), " ".join(a.scenes)),
           "rows": rows}
    tmp = a.out + ".tmp"
    with open(tmp, "w") as f:
        json.dump(res, f, indent=2)
    os.replace(tmp, a.out)
    print("wrote", a.out)


if __name__ == "__main__":
    main()
