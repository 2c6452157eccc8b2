"""reports/performance.md from the saved benchmark runs (issue 11): the per-configuration stage
table old path ('metis-each-step': METIS of the whole matrix every solve) against the new one
('fixed-fluid': the fixed fluid ordering reused, multipliers inserted), the pytest-benchmark
figures, and the production step of `fdm run` side by side.

    .venv/bin/python -m pytest benchmarks --benchmark-storage=benchmarks/baselines --benchmark-save=solver
    .venv/bin/python benchmarks/production_step.py
    .venv/bin/python reports/performance.py
"""
import glob
import json
import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BASE = os.path.join(ROOT, "benchmarks", "baselines")
CMD_BENCH = ".venv/bin/python -m pytest benchmarks --benchmark-storage=benchmarks/baselines --benchmark-save=solver"
CMD_NOCNR = ("FDM_REPRODUCIBLE=0 .venv/bin/python -m pytest benchmarks --benchmark-storage=benchmarks/baselines "
             "--benchmark-save=solver_nocnr")
CMD_PROD = ".venv/bin/python benchmarks/production_step.py"
CMD = "python reports/performance.py"
STAGES = ("ring", "system", "ordering", "analysis", "numeric", "solve", "bulk_stress", "total")


def latest_benchmark(name="solver"):
    files = sorted(glob.glob(os.path.join(BASE, "*", f"*_{name}.json")))
    if not files:
        return None, None
    with open(files[-1]) as f:
        return files[-1], json.load(f)


def main():
    L = ["# Performance of fdm (issue 11): the fixed fluid ordering against METIS every solve\n",
         f"Regenerate: `{CMD_BENCH}`, then `{CMD_PROD}`, then `{CMD}`. Both paths run in the same process "
         "(`fdm.Solver(scene, ordering=...)`), so their ratio is meaningful even on a shared machine; "
         "absolute seconds are not (2 cores, other jobs at low priority).\n"]
    path, bench = latest_benchmark()
    if bench:
        L += [f"## One configuration, held solver (pytest-benchmark, `{os.path.relpath(path, ROOT)}`)\n",
              f"Machine: {bench['machine_info'].get('machine')} / {bench['machine_info'].get('cpu', {}).get('brand_raw', '?')}, "
              f"{bench['datetime'][:19]}. Medians of 5 rounds; stage seconds are those of the last round.\n",
              "| scene | unknowns | ordering | median [s] | min [s] | " + " | ".join(STAGES[:-1]) +
              " | perturbed pivots |", "|---|---|---|---|---|" + "---|" * (len(STAGES) - 1) + "---|"]
        by = {}
        for b in bench["benchmarks"]:
            e = b["extra_info"]
            by.setdefault(b["group"], {})[b["params"]["ordering"]] = b
            L.append(f"| {b['group']} | {e.get('n_unknowns', '')} | {b['params']['ordering']} | {b['stats']['median']:.3f} | "
                     f"{b['stats']['min']:.3f} | " + " | ".join(f"{e.get(k, 0.0):.3f}" for k in STAGES[:-1]) +
                     f" | {e.get('perturbed_pivots', '')} |")
        L += ["", "| scene | median new / old | analysis new / old | new total / (new numeric + solve) |", "|---|---|---|---|"]
        for g, d in by.items():
            if "fixed-fluid" in d and "metis-each-step" in d:
                n, o = d["fixed-fluid"], d["metis-each-step"]
                ne = n["extra_info"]
                L.append(f"| {g} | **{n['stats']['median'] / o['stats']['median']:.2f}** | "
                         f"{ne['analysis'] / max(o['extra_info']['analysis'], 1e-12):.2f} | "
                         f"{ne['total'] / max(ne['numeric'] + ne['solve'], 1e-12):.2f} |")
        L.append("")
        path2, nocnr = latest_benchmark("solver_nocnr")
        if nocnr:
            L += [f"Cost of bit-reproducibility (MKL CNR mode): `{CMD_NOCNR}` saved `{os.path.relpath(path2, ROOT)}`.", "",
                  "| scene | ordering | median, CNR on [s] | median, CNR off [s] | on / off |", "|---|---|---|---|---|"]
            off = {(b["group"], b["params"]["ordering"]): b["stats"]["median"] for b in nocnr["benchmarks"]}
            for b in bench["benchmarks"]:
                k = (b["group"], b["params"]["ordering"])
                if k in off:
                    L.append(f"| {k[0]} | {k[1]} | {b['stats']['median']:.3f} | {off[k]:.3f} | "
                             f"{b['stats']['median'] / off[k]:.2f} |")
            L.append("")
    prod = os.path.join(BASE, "production_step.json")
    if os.path.exists(prod):
        with open(prod) as f:
            p = json.load(f)
        L += ["## Production step (`fdm run`, steps 2-10, everything included)\n",
              f"Command: `{p['command']}` ({p['machine']}).\n",
              "| case | disks | old median step [s] | new median step [s] | new / old | max rel. diff eta_r | "
              "max rel. diff sxx (pressure gauge) |", "|---|---|---|---|---|---|---|"]
        for r in p["runs"]:
            m = r["median_t_step"]
            L.append(f"| {r['case']} | {r['n_particles']} | {m['metis-each-step']:.3f} | {m['fixed-fluid']:.3f} | "
                     f"**{r['ratio']:.2f}** | {r['max_rel_diff']['eta_r']:.1e} | {r['max_rel_diff']['sxx']:.1e} |")
        L += ["", "Median stages per step [s]:", "", "| disks | ordering | " + " | ".join(
            k[2:] for k in p["runs"][0]["stages"]["fixed-fluid"]) + " |",
              "|---|---|" + "---|" * len(p["runs"][0]["stages"]["fixed-fluid"])]
        for r in p["runs"]:
            for o, st in r["stages"].items():
                L.append(f"| {r['n_particles']} | {o} | " + " | ".join(f"{v:.3f}" for v in st.values()) + " |")
        res = p["resume_suspension_150"]
        L += ["", f"The committed `reports/suspension_150` run resumed from its last checkpoint for one more step (step "
              f"{res['step']}) with "
              f"both paths: eta_r {res['eta_r']['fixed-fluid']:.10f} (new) vs {res['eta_r']['metis-each-step']:.10f} "
              f"(old), max relative difference {max(res['max_rel_diff'].values()):.1e} (sxx/syy: the isotropic "
              "pressure level, pinned at one corner, is the worst-conditioned output; the deviatoric stress, "
              "eta_r and the rigid velocities agree to ~1e-13).", ""]
    L += ["## Where the time went and what changed", "",
          "- Before: PARDISO's analysis (METIS of the whole 246k matrix, iparm 2 = 2) every configuration, "
          "75-80% of a production step, and 5988 perturbed pivots (the multipliers' zero diagonal).",
          "- Now (`fdm.ordering`): METIS of the fixed fluid block once per run; each multiplier row is placed "
          "right after the latest-ordered fluid unknown it touches, rigid unknowns last, and the result is given "
          "to PARDISO as a user permutation (iparm 5 = 1). Analysis drops to the symbolic factorization; 5 "
          "perturbed pivots remain, so the pivot perturbation is 1e-10 (iparm 10 = 10) and no refinement step "
          "is needed (residual ~1e-14).",
          "- Determinism: MKL's conditional numerical reproducibility (MKL_CBWR=AUTO, iparm 34 = threads) is on "
          "by default (`FDM_REPRODUCIBLE=0` turns it off); two solves of one configuration are bit-identical "
          "(`tests/test_solver_object.py`), so a resumed run continues exactly; its cost is the table above.", ""]
    out = os.path.join(ROOT, "reports", "performance.md")
    with open(out, "w") as f:
        f.write("\n".join(L) + "\n")
    print("wrote", out)


if __name__ == "__main__":
    main()
