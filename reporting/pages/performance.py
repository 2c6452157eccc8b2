"""The page of fdm's performance, reports/performance.md (the study: `cases.performance`, which
reads the saved benchmark runs): the per-configuration stage table of 'metis-each-step' against
the default 'fixed-fluid', the pytest-benchmark figures, the production step, the symbolic phase
and memory along a run."""
import os

from fdm.outputs import write_whole

STAGES = ("ring", "system", "ordering", "analysis", "numeric", "solve", "bulk_stress", "total")


_CHANGES = ["## Where the time goes, by ordering", "",
            "- 'metis-each-step' (old): PARDISO's analysis (METIS of the whole 246k matrix, iparm 2 = 2) every configuration, "
            "75-80% of a production step, and 5988 perturbed pivots (the multipliers' zero diagonal).",
            "- 'fixed-fluid' (new, the default; `fdm.ordering`): METIS of the fixed fluid block once per run; each multiplier row is placed "
            "right after the latest-ordered fluid unknown it touches, rigid unknowns last, and the result is given "
            "to PARDISO as a user permutation (iparm 5 = 1). Analysis drops to the symbolic factorization; 5 "
            "perturbed pivots remain, so the pivot perturbation is 1e-10 (iparm 10 = 10) and no refinement step "
            "is needed (residual ~1e-14).",
            "- Determinism: MKL's conditional numerical reproducibility (MKL_CBWR=AUTO, iparm 34 = threads) is on "
            "by default (`FDM_REPRODUCIBLE=0` turns it off); two solves of one configuration are bit-identical "
            "(`tests/test_solver_object.py`), so a resumed run continues exactly; its cost is the table above.", ""]


def headline(data):
    """The production step's fixed-fluid / METIS-each-step ratio per size, and the symbolic-reuse verdict."""
    p, out = data["production"], []
    if p:
        out.append("production step, fixed-fluid / METIS-each-step: " + ", ".join(
            f"{r['ratio']:.2f} ({r['n_particles']} disks)" for r in p["runs"]))
    for s in data["symbolic"][:1]:
        best = max((r for r in s["patches"] if r["k"] > 1), key=lambda r: r["speedup"])
        out.append(f"padded-pattern symbolic reuse: best {best['speedup']:.2f}x (k = {best['k']}): not shipped")
    return "; ".join(out) or None


def symbolic_section(runs):
    """The patch-pattern experiment of benchmarks/symbolic_reuse.py (measured, not shipped):
    ``runs``, the JSON of each reports/symbolic_reuse_*.json."""
    if not runs:
        return []
    L = ["## The symbolic phase: keep the pattern fixed inside a patch?", "",
         "PARDISO can skip its analysis only when the pattern (and the permutation) is that of the last analysis. "
         "The multiplier rows move with the points, so today every step is analysed. The idea measured: pad each "
         "multiplier row with explicit zeros to the velocity dofs of a k x k patch of cells around its point's cell "
         "at the last analysis, and analyse again only when some point leaves its patch. k = 1 is today's path. "
         "Re-analysis fraction: replay of the rule over the collocation points of a real run of the table-campaign "
         "case; times: PARDISO on the last configuration of that run with each padding (one process, medians); "
         "expected step = the run's other stages + numeric + solve + fraction x analysis.", ""]
    for d in runs:
        L += [f"{d['particles']} disks, {d['steps']} steps, {d['n_unknowns']} unknowns ({d['n_lambda']} multipliers), "
              f"MKL threads {d['threads']}; other stages of the step {d['t_other_median']:.2f} s. Command: "
              f"`{d['command']}`.", "",
              "| patch k | multiplier-row nonzeros | upper nnz | steps needing analysis | analysis [s] | numeric [s] | "
              "solve [s] | expected step [s] | today / expected | solution vs k = 1 |", "|---|---|---|---|---|---|---|---|---|---|"]
        for r in d["patches"]:
            L.append(f"| {r['k']} | {r['top_nnz']} | {r['nnz_upper']} | {r['reanalysis_fraction']:.0%} | "
                     f"{r['analysis']:.3f} | {r['numeric']:.3f} | {r['solve']:.3f} | {r['expected_step']:.2f} | "
                     f"**{r['speedup']:.2f}** | {r['x_rel_diff']:.1e} |")
        best = max((r for r in d["patches"] if r["k"] > 1), key=lambda r: r["speedup"])
        verdict = ("shipped" if best["speedup"] >= 1.2 else
                   f"not shipped: the best patch (k = {best['k']}) gives {best['speedup']:.2f}x, below the 1.2x "
                   "that shipping it requires")
        L += ["", f"Verdict: {verdict}.", ""]
    L += ["Why it cannot pay at the production time step: a disk moves up to eps |x| dt ~ 0.5 x 0.75 x 0.05 = 0.019 "
          "(about 2 h) per step near the outflow sides of B, a rotating ring moves its points further, and every "
          "relocation (a few per step in a 150-disk run) moves a disk across the domain; so among the ~3000 "
          "collocation points some point leaves even a 7 x 7 patch every step, while the padding makes every numeric "
          "factorisation dearer (the multiplier rows' nonzeros grow as k^2). (Lubrication pairs that form or break change the rigid block's pattern too; "
          "padding that block fully would be cheap, 3 n x 3 n, but does not help while the rows move.)", ""]
    return L


def memory_section(rows):
    """RSS along a run with scikit-fem's Jacobian cache left unbounded ('before') and cleared every
    solve ('after', what `Solver.solve` does), benchmarks/memory_run.py (`memory_rows`)."""
    if not rows:
        return []
    L = ["## Memory along a run", "",
         "Peak RSS within each step (VmHWM reset every step) of the same case, one process each: 'before' with "
         "scikit-fem's cache left as it is (`MappingIsoparametric.J` keeps every Jacobian it evaluates, keyed on the "
         "points, in an unbounded dict; the collocation points move every step), 'after' with it cleared "
         "(`fdm.assemble.FixedSystem.forget_point_caches`, called by every `Solver.solve`).", "",
         "| run | steps | peak step 10 [MB] | peak step 50 [MB] | peak last step [MB] | growth per step after 10 [MB] | command |",
         "|---|---|---|---|---|---|---|"]
    for tag, path, cmd, c in rows:
        pk, n = c["rss_peak_mb"], len(c["step"])
        hwm = [max(pk[:i + 1]) for i in range(n)]
        at = (lambda s: f"{hwm[s]:.0f}" if s < n else "-")
        slope = (hwm[-1] - hwm[10]) / (n - 1 - 10) if n > 12 else float("nan")
        L.append(f"| {tag} | {n} | {at(10)} | {at(50)} | {hwm[-1]:.0f} | {slope:.2f} | `{cmd}` |")
    L += ["", "(Peak so far: the running maximum of the per-step peaks.) The runs of the Fig. 23 table campaign log the "
          "same per-step peak as the `rss_mb` column of their series; `reports/viscosity_curve_table.md` gives each "
          "run's growth after step 50.", ""]
    return L


def _header(q):
    """The title and the commands that regenerate the page (``q``: the study's quoted commands)."""
    return ["# Performance of fdm: the fixed fluid ordering against METIS every solve\n",
            f"Regenerate: `{q['bench']}`, then `{q['production']}`, then `{q['report']}`. Both paths run in the same process "
            "(`fdm.Solver(scene, ordering=...)`), so their ratio is meaningful even on a shared machine; "
            "absolute seconds are not (2 cores, other jobs at low priority).\n"]


def benchmark_section(data):
    """The pytest-benchmark stage table, old ordering against new, and the cost of CNR mode."""
    path, bench = data["bench"]
    if not bench:
        return []
    L = [f"## One configuration, held solver (pytest-benchmark, `{path}`)\n",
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
    path2, nocnr = data["nocnr"]
    if nocnr:
        L += [f"Cost of bit-reproducibility (MKL CNR mode): `{data['quoted']['nocnr']}` saved `{path2}`.", "",
              "| scene | ordering | median, CNR on [s] | median, CNR off [s] | on / off |", "|---|---|---|---|---|"]
        off = {(b["group"], b["params"]["ordering"]): b["stats"]["median"] for b in nocnr["benchmarks"]}
        for b in bench["benchmarks"]:
            k = (b["group"], b["params"]["ordering"])
            if k in off:
                L.append(f"| {k[0]} | {k[1]} | {b['stats']['median']:.3f} | {off[k]:.3f} | "
                         f"{b['stats']['median'] / off[k]:.2f} |")
        L.append("")
    return L


def production_section(p):
    """The production step of `fdm run` with both orderings (benchmarks/production_step.py's JSON)."""
    if not p:
        return []
    L = ["## Production step (`fdm run`, steps 2-10, everything included)\n",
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
    return L + ["", f"The committed `runs/suspension_150` run resumed from its last checkpoint for one more step (step "
                f"{res['step']}) with "
                f"both paths: eta_r {res['eta_r']['fixed-fluid']:.10f} (new) vs {res['eta_r']['metis-each-step']:.10f} "
                f"(old), max relative difference {max(res['max_rel_diff'].values()):.1e} (sxx/syy: the isotropic "
                "pressure level, pinned at one corner, is the worst-conditioned output; the deviatoric stress, "
                "eta_r and the rigid velocities agree to ~1e-13).", ""]


def render(data, out_dir, made=None):
    """<out_dir>/performance.md from `load`'s data; returns the path."""
    L = (_header(data["quoted"]) + benchmark_section(data) + production_section(data["production"]) + _CHANGES
         + symbolic_section(data["symbolic"]) + memory_section(data["memory"]))
    out = os.path.join(out_dir, "performance.md")
    write_whole(out, "\n".join(L) + "\n")
    return [out]
