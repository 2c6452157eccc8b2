"""The page of speed versus error, fdm against the boundary-fitted reference (the study: `cases.speed_vs_error`)."""
from __future__ import annotations

import numpy as np

from . import _common as C

TITLE = "Speed versus error: fdm against the boundary-fitted reference"


def cheapest(rows, target, solver, warm=False):
    ok = [r for r in rows if r["solver"] == solver and abs(r["err"]) <= target]
    if not ok:
        return None
    key = "warm" if warm and solver == "fdm" else "time"
    return min(ok, key=lambda r: r[key])


def verdict(rows, label, targets):
    """Which solver reaches each error of `targets` first, and at what cost."""
    out = []
    for t in targets:
        f, b = cheapest(rows, t, "fdm"), cheapest(rows, t, "bfm")
        fw = cheapest(rows, t, "fdm", warm=True)
        fs = f"fdm {f['time']:.2f} s ({f['level']}, {f['backend']})" if f else "fdm: no run reached it"
        if fw:
            fs += f"; warm {fw['warm']:.2f} s"
        bs = f"bfm {b['time']:.2f} s ({b['level']})" if b else "bfm: no run reached it"
        if f and b:
            win = "fdm" if f["time"] < b["time"] else "the boundary-fitted reference"
            who = f"**{win} is cheaper** (x{max(f['time'], b['time']) / min(f['time'], b['time']):.1f})"
        else:
            who = "**" + ("fdm" if f else "bfm" if b else "neither") + " only**"
        out.append(f"- {label}, error <= {100 * t:g}%: {who}: {fs}; {bs}.")
    return "\n".join(out)


def _table(rows):
    return C.md_table(["solver", "level", "backend", "err particle xx", "wall [s] (first solve)",
                       "wall [s] (warm, cached fixed blocks)"],
                      [(r["solver"], r["level"], r["backend"], C.pct(r["err"]), f"{r['time']:.2f}",
                        "" if r["warm"] is None else f"{r['warm']:.2f}") for r in rows])


def _plot(ax, rows, title, targets):
    marks = {"default": "o", "optimal": "D", "P2": "s", "P3": "^", "P4": "v"}
    for r in rows:
        col = ("C0" if r["backend"] == "pardiso" else "C1") if r["solver"] == "fdm" else "C3"
        ax.loglog(r["time"], max(abs(r["err"]), 1e-9), marks.get(r["kind"], "o"), color=col,
                  mfc="none" if r["solver"] == "bfm" else col)
        if r["solver"] == "fdm" and r["warm"] is not None and r["backend"] == "pardiso":
            ax.loglog(r["warm"], max(abs(r["err"]), 1e-9), marks[r["kind"]], color="C2", mfc="none")
    for s, col in (("fdm", "C0"), ("bfm", "C3")):
        pts = sorted((r["time"], abs(r["err"])) for r in rows if r["solver"] == s)
        front, best = [], np.inf
        for t, e in pts:
            if e < best:
                front.append((t, e))
                best = e
        if front:
            ax.loglog(*zip(*front), "-", color=col, lw=1, alpha=0.7)
    for t in targets:
        ax.axhline(t, color="0.6", ls=":", lw=0.8)
    ax.set(xlabel="wall time [s]", ylabel="abs error of particle contribution (xx)", title=title)
    from matplotlib.lines import Line2D

    ax.legend(handles=[Line2D([], [], color="C0", marker="o", ls="", label="fdm pardiso (o default, D optimal N_c)"),
                       Line2D([], [], color="C1", marker="o", ls="", label="fdm superlu"),
                       Line2D([], [], color="C2", marker="o", mfc="none", ls="", label="fdm warm (cached fixed blocks)"),
                       Line2D([], [], color="C3", marker="s", mfc="none", ls="", label="bfm (s P2, ^ P3, v P4)")],
              fontsize=7)


def headline(data):
    """The cheapest setting of each solver that reaches 1% and 0.1% on the single particle."""
    rows, out = data["single"]["rows"], []
    for tol in (0.01, 0.001):
        for solver in ("fdm", "bfm"):
            ok = [r for r in rows if r["solver"] == solver and r["err"] is not None and abs(r["err"]) <= tol]
            if ok:
                r = min(ok, key=lambda r: r["time"])
                out.append(f"{solver} {r['time']:.2f} s ({r['level']})")
            else:
                out.append(f"{solver} -")
    return f"one particle, fastest to 1%: {out[0]}, {out[1]}; to 0.1%: {out[2]}, {out[3]}"


def render(data, outdir, made):
    """The page of ``data`` into ``outdir`` (`reporting.registry`); returns the paths written."""
    cmd, elapsed = made
    q = data["quoted"]
    n, targets = q["multi_n"], q["targets"]
    plt = C.pyplot()
    multi_d = data["multi"]
    variants = multi_d["variants"] if multi_d else {}
    fig, axes = plt.subplots(1, 1 + len(variants), figsize=(6 * (1 + len(variants)), 5), squeeze=False)
    _plot(axes[0, 0], data["single"]["rows"], "one particle (Section 5 test)", targets)
    for k, (name, v) in enumerate(variants.items()):
        _plot(axes[0, 1 + k], v["rows"], f"{n} fixed particles {name}", targets)
    png = C.save(fig, f"{outdir}/speed_vs_error.png")
    s = data["single"]
    body = ["## Verdict", verdict(s["rows"], "one particle", targets)]
    for name, v in variants.items():
        body.append(verdict(v["rows"], f"{n} fixed particles {name} (fdm first solve)", targets))
        wf = [r for r in v["rows"] if r["solver"] == "fdm"]
        body.append(f"- {name}: with cached fixed blocks (every later time step on the same mesh) fdm costs "
                    + ", ".join(f"{r['warm']:.2f} s ({r['level'].split(',')[0]})" for r in wf) + ".")
    body.append("fdm's `optimal` N_c is a-posteriori (picked from the nc_convergence scan against the reference); "
                "its error sits on a sign change of an N_c-sawtooth and is luck more than convergence; the "
                "`default` rows (N_c = 2 ceil(pi R/h), `fdm.scene.default_nc`) are what a user gets.")
    body += ["![speed vs error](speed_vs_error.png)", "## One particle (Section 5 test)",
             f"Reference: bfm_reference.converged_paper_reference (particle xx {s['ref']['particle_xx']:.10f}). "
             "fdm error: (bulk_xx - bulk_xx[ref]) / particle_xx[ref] (fdm's bulk from Eq. 25); bfm error: its "
             "particle part against the converged one. fdm first solve = fresh fixed blocks (cache cleared) + "
             "factorisation; bfm = gmsh meshing + assembly + solve + post.", _table(s["rows"])]
    if multi_d:
        R, wall = q["radius"], q["multi_wall"]
        body += [f"## {n} fixed particles",
                 f"R = {R}, centres `fdm.scenes.random_centres({n}, {R}, ({0.5 - wall + R:g}, "
                 f"{0.5 - wall + R:g}), seed={q['multi_seed']}, min_gap={q['multi_gap']})` (surfaces at least {wall - R:g} "
                 f"from the wall; `multi_scenes` says why): "
                 + ", ".join(f"({x:.3f}, {y:.3f})" for x, y in multi_d["centres"]) + ". fdm grids get the same scene with another Box resolution."]
        for name, v in variants.items():
            body += [f"### {name}",
                     f"Reference: bfm {v['ref_level']} (bulk xx {v['ref_bulk']:.8f}, fluid xx {v['ref_fluid']:.8f}, "
                     f"particle xx {v['ref_particle']:.8f}, {v['ref_time']:.2f} s); its own error is at most the "
                     f"difference to P3 R/8 / P4 R/4: {C.sci(v['ref_err_est'] or float('nan'))}.", _table(v["rows"])]
    return [C.write_md(f"{outdir}/speed_vs_error.md", TITLE, cmd, "\n\n".join(body), elapsed), png]
