"""Per-stage cost of one fdm configuration on the Table 1 three-layer mesh with 150 random
non-overlapping free disks R = 0.03 (seed 0), PARDISO against the SuperLU fallback in the same
run. Writes reports/performance.md.

Run:  python reports/performance.py [--no-superlu]   (about 3 minutes with SuperLU)
"""
import argparse
import os
import platform
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import fdm  # noqa: E402
from fdm import backends  # noqa: E402
from fdm.assemble import _fixed, build_system, collocation_rows, fixed_system, unpack  # noqa: E402
from fdm.rigid_ring import ring  # noqa: E402
from fdm.stress import domain_average, multiplier_moment  # noqa: E402

CMD = "python reports/performance.py"


def stages(scene, backend):
    t = {}
    t0 = time.perf_counter()
    fs = fixed_system(scene)
    t["fixed blocks (cached)"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    rg = ring(scene)
    collocation_rows(fs, rg.points)
    t["collocation rows"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    sysm = build_system(fs, scene, rg)
    t["system build (incl. rows)"] = time.perf_counter() - t0
    x, info = backends.solve(sysm.U, sysm.b, backend=backend)
    t["factorization"] = info["factor"]
    t["solve + refinement"] = info["solve"]
    t0 = time.perf_counter()
    lam, rig, u, p = unpack(fs, sysm, x)
    bulk = domain_average(fs, u, p) + multiplier_moment(lam, rg.points) / fs.area
    t["bulk stress"] = time.perf_counter() - t0
    return t, info, sysm, bulk


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--no-superlu", action="store_true")
    args = ap.parse_args()
    scene = fdm.scenes.three_layer(n_particles=150, radius=0.03, seed=0)
    _fixed.cache_clear()
    t0 = time.perf_counter()
    fixed_system(scene)
    t_fixed = time.perf_counter() - t0
    runs = []
    for k in range(3):  # three configurations: the particles move a little between them
        sc = scene.with_particles([fdm.Particle(centre=(p.centre[0] * (1 + 0.002 * k), p.centre[1] * (1 - 0.002 * k)),
                                                radius=p.radius, free=True) for p in scene.particles])
        runs.append(stages(sc, "pardiso"))
    t_p, info_p, sysm, bulk_p = runs[-1]
    rows = [(k, [r[0][k] for r in runs]) for k in t_p]
    lines = [f"# Performance of one fdm configuration\n",
             f"Command: `{CMD}` ({platform.machine()}, {os.cpu_count()} cores, "
             f"python {platform.python_version()})\n",
             f"Scene: Table 1 three-layer mesh (A 100x100, B 25, C 7 rings), 150 free disks R = 0.03, seed 0, "
             f"default N_c = {scene.nc_of(0)}; {sysm.U.shape[0]} unknowns, {sysm.U.nnz} nonzeros in the upper triangle.\n",
             f"Fixed-block assembly (once per mesh, scikit-fem): **{t_fixed:.2f} s**\n",
             "| stage (PARDISO, 3 configurations) | run 1 [s] | run 2 [s] | run 3 [s] |", "|---|---|---|---|"]
    lines += [f"| {k} | " + " | ".join(f"{v:.3f}" for v in vals) + " |" for k, vals in rows]
    per_cfg = [r[0]["system build (incl. rows)"] + r[0]["solve + refinement"] + r[0]["bulk stress"] for r in runs]
    fac = [r[0]["factorization"] for r in runs]
    ratio = np.median(per_cfg) / np.median(fac)
    lines += ["", f"Per-configuration cost except the factorization (rows + system + solve + bulk stress): "
              f"median {np.median(per_cfg):.3f} s = **{100 * ratio:.0f}%** of the factorization "
              f"({np.median(fac):.3f} s); target < 25%.",
              f"PARDISO residual {info_p['residual']:.1e} (pivoting variant {info_p['variant']}, "
              f"{info_p['refinements']} refinement step(s)).", ""]
    print("\n".join(lines))
    if not args.no_superlu:
        t_s, info_s, _, bulk_s = stages(runs[-1][2] and sc, "superlu")
        lines += ["| stage | PARDISO [s] | SuperLU [s] |", "|---|---|---|"]
        lines += [f"| {k} | {t_p[k]:.3f} | {t_s[k]:.3f} |" for k in t_p]
        tot_p, tot_s = sum(t_p.values()), sum(t_s.values())
        lines += [f"| total | {tot_p:.2f} | {tot_s:.2f} |", "",
                  f"SuperLU / PARDISO: factorization **{t_s['factorization'] / t_p['factorization']:.1f}x**, "
                  f"total **{tot_s / tot_p:.1f}x**; SuperLU residual {info_s['residual']:.1e}; "
                  f"bulk stress difference {np.abs(bulk_s - bulk_p).max():.1e}.", ""]
        print("\n".join(lines[-8:]))
    series = os.path.join(os.path.dirname(os.path.abspath(__file__)), "suspension_150", "series.csv")
    if os.path.exists(series):
        from fdm.run import read_series

        c = read_series(series)
        keys = ["t_ring", "t_system", "t_factor", "t_solve", "t_bulk", "t_measure", "t_step"]
        med = {k: float(np.median(c[k])) for k in keys}
        rest = med["t_step"] - med["t_factor"]
        lines += ["## Per time step of the production run (`fdm run cases/suspension_150.toml`)", "",
                  f"Medians over the {c['step'].size} steps in `reports/suspension_150/series.csv` (Table 1 mesh, "
                  "150 free disks R = 0.03; measured while other jobs shared the 2 cores). Nothing that never "
                  "changes is rebuilt in the loop (the fixed blocks are cached per mesh).", "",
                  "| stage | median [s] |", "|---|---|"]
        lines += [f"| {k[2:]} | {med[k]:.3f} |" for k in keys]
        lines += ["", f"Everything but the factorization: {rest:.3f} s = **{100 * rest / med['t_factor']:.0f}%** "
                  "of the factorization (target < 25%).", ""]
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "performance.md")
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("wrote", out)


if __name__ == "__main__":
    main()
