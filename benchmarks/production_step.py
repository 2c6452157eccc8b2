"""Production step side by side: `fdm run` of the 150-disk Table 1 case and of a 20-disk case
for 10 steps with the default ordering ('fixed-fluid') and with METIS of the whole matrix every
solve ('metis-each-step'), in one process; medians of t_step over steps 2-10 (everything included),
the answers of both paths compared, and the committed suspension_150 checkpoint resumed one
step with both. Writes benchmarks/baselines/production_step.json (read by cases/performance.py).

    .venv/bin/python benchmarks/production_step.py [--steps 10]
"""
import argparse
import json
import os
import platform
import shutil
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from fdm.production.run import read_case, read_series, run_case  # noqa: E402

ORDERINGS = ("metis-each-step", "fixed-fluid")
COMPARE = ("sxx", "syy", "eta_r", "eps_eff", "phi", "d_h", "d_v")


def _case(path, n_particles, out):
    case = read_case(os.path.join(ROOT, path))
    if n_particles is not None and n_particles != len(case.scene.particles):
        from fdm.io import load_toml
        from fdm.production.run import case_from_dict

        d = load_toml(os.path.join(ROOT, path))
        d["random"]["n_particles"] = n_particles
        case = case_from_dict(d)
    case.run.update({"output": out, "snapshots": "", "snapshot_every": 0, "report": "", "plots": False})
    return case


def side_by_side(path, n_particles, steps, tmp):
    out = {}
    for o in ORDERINGS:
        case = _case(path, n_particles, os.path.join(tmp, f"{n_particles}_{o}"))
        _, csv = run_case(case, steps=steps, progress=False, ordering=o)
        out[o] = read_series(csv)
    old, new = (out[o] for o in ORDERINGS)
    med = {o: float(np.median(out[o]["t_step"][1:])) for o in ORDERINGS}
    stages = {o: {k: float(np.median(out[o][k][1:])) for k in out[o] if k.startswith("t_")} for o in ORDERINGS}
    diff = {k: float(np.max(np.abs(new[k] - old[k]) / np.maximum(np.abs(old[k]), 1e-300))) for k in COMPARE}
    return {"case": path, "n_particles": int(n_particles or len(read_case(os.path.join(ROOT, path)).scene.particles)),
            "steps": steps, "median_t_step": med, "ratio": med["fixed-fluid"] / med["metis-each-step"],
            "stages": stages, "max_rel_diff": diff}


def resume_committed(tmp):
    """Resume runs/suspension_150 (checkpoint at its last step) one step with both paths."""
    src = os.path.join(ROOT, "runs", "suspension_150")
    rows = {}
    for o in ORDERINGS:
        dst = os.path.join(tmp, f"resume_{o}")
        os.makedirs(dst)
        for f in ("checkpoint.npz", "series.csv"):
            shutil.copy(os.path.join(src, f), dst)
        case = _case("cases/suspension_150.toml", None, dst)
        st, csv = run_case(case, resume=True, steps=st_steps(dst) + 1, progress=False, ordering=o)
        rows[o] = {k: float(v[-1]) for k, v in read_series(csv).items()}
    old, new = (rows[o] for o in ORDERINGS)
    return {"step": int(new["step"]), "eta_r": {o: rows[o]["eta_r"] for o in ORDERINGS},
            "max_rel_diff": {k: abs(new[k] - old[k]) / max(abs(old[k]), 1e-300) for k in COMPARE}}


def st_steps(folder):
    from fdm.production import checkpoint

    state, _ = checkpoint.load(os.path.join(folder, "checkpoint.npz"))
    return int(state.step)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=10)
    args = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="fdm_bench_")
    try:
        res = {"machine": f"{platform.machine()}, {os.cpu_count()} cores, MKL_NUM_THREADS="
                          f"{os.environ.get('MKL_NUM_THREADS', 'default')}",
               "command": ".venv/bin/python benchmarks/production_step.py --steps %d" % args.steps,
               "runs": [side_by_side("cases/suspension_150.toml", 150, args.steps, tmp),
                        side_by_side("cases/suspension_225.toml", 20, args.steps, tmp)],
               "resume_suspension_150": resume_committed(tmp)}
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(os.path.join(ROOT, "benchmarks", "baselines"), exist_ok=True)
    path = os.path.join(ROOT, "benchmarks", "baselines", "production_step.json")
    with open(path, "w") as f:
        json.dump(res, f, indent=2)
    for r in res["runs"]:
        print(f"{r['n_particles']} disks: median step {r['median_t_step']['metis-each-step']:.2f} s -> "
              f"{r['median_t_step']['fixed-fluid']:.2f} s (ratio {r['ratio']:.2f}); max rel. diff {r['max_rel_diff']}")
    print("resume of suspension_150:", res["resume_suspension_150"])
    print("wrote", path)


if __name__ == "__main__":
    main()
