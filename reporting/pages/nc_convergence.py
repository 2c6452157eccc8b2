"""The page of Fig. 4, bulk stress versus N_c (the study: `cases.nc_convergence`)."""
from __future__ import annotations

import math

from . import _common as C

TITLE = "Fig. 4: bulk stress versus N_c"


def headline(data):
    """N_c,opt and the particle-contribution error there per grid, and the plateau level."""
    return "N_c,opt (fdm - reference at it; plateau mean): " + ", ".join(
        f"{g}x{g}: {s['nc_opt']} ({C.pct(s['err_opt'])}; {C.pct(s['plateau_mean'])})"
        for g, s in sorted(data["summary"].items()))


def render(data, outdir, made):
    cmd, elapsed = made           # the page of ``data`` into ``outdir``; returns the paths written
    plt = C.pyplot()
    ref = data["ref"]
    grids = list(data["scans"])
    fig, axes = plt.subplots(2, len(grids), figsize=(5 * len(grids), 7), squeeze=False)
    for j, g in enumerate(grids):
        rows, s = data["scans"][g], data["summary"][g]
        nc = [r["nc"] for r in rows]
        a = axes[0, j]
        a.plot(nc, [r["bulk_xx"] for r in rows], "ko", ms=4, label=r"$\sigma_{xx}$ fdm")
        a.plot(nc, [-r["bulk_yy"] for r in rows], "o", mfc="none", mec="C0", ms=6, label=r"$|\sigma_{yy}|$ fdm")
        a.axhline(ref["bulk_xx"], color="k", lw=1, label="reference (bfm)")
        a.axvline(s["n_one"], color="0.6", ls=":", lw=1, label=r"$2\pi R/h$")
        a.set(title=f"{g}x{g}", xlabel="$N_c$", ylabel="bulk stress")
        a.legend(fontsize=8)
        b = axes[1, j]
        b.plot(nc, [100 * r["err"] for r in rows], "ko-", ms=3)
        b.axhline(0, color="k", lw=0.8)
        b.axvline(s["nc_opt"], color="C3", ls="--", lw=1, label=f"N_c,opt = {s['nc_opt']}")
        b.set(xlabel="$N_c$", ylabel="error of particle contribution [%]")
        b.legend(fontsize=8)
    png = C.save(fig, f"{outdir}/nc_convergence.png")

    body = [f"Reference (bfm_reference.converged_paper_reference, P4, h_surface = R/8): bulk xx "
            f"{ref['bulk_xx']:.10f}, particle xx {ref['particle_xx']:.10f}. Error = (bulk_xx[fdm] - "
            f"bulk_xx[ref]) / particle_xx[ref]. fdm backend: default (pardiso).",
            "![nc convergence](nc_convergence.png)", "## Summary per grid (R = 0.05)",
            "N_c,opt, sign change and plateau over even N_c (odd rings break the y -> -y mirror symmetry of the "
            "flow and scatter by up to +-25% on 50x50; they are in the full tables below).",
            C.md_table(["grid", "2 pi R/h", "N_c,opt (min abs err)", "err at N_c,opt", "first sign change",
                        f"plateau N_c >= {data['quoted']['plateau']} x 2piR/h", "plateau mean err", "plateau min..max", "paper"],
                       [(f"{g}x{g}", f"{s['n_one']:.1f}", s["nc_opt"], C.pct(s["err_opt"]), s["crossing"],
                         s["plateau_from"], C.pct(s["plateau_mean"]),
                         f"{C.pct(s['plateau_min'])} .. {C.pct(s['plateau_max'])}",
                         {50: "N_c,opt ~15, plateau ~6%", 100: "N_c,opt ~28, plateau ~2%"}.get(g, ""))
                        for g, s in data["summary"].items()])]
    for g, rows in data["scans"].items():
        body.append(f"## {g}x{g}")
        body.append(C.md_table(["N_c", "bulk xx", "bulk yy", "err particle", "particle xx (Eq. 23)",
                                "residual", "solve [s]"],
                               [(r["nc"], f"{r['bulk_xx']:.8f}", f"{r['bulk_yy']:.8f}", C.pct(r["err"]),
                                 f"{r['particle_xx']:.8f}", C.sci(r["residual"]), f"{r['wall']:.2f}")
                                for r in rows]))
    if data["radii"]:
        body.append("## Preliminary N_c,opt(R, h) (Section 5.2)")
        body.append("For each radius the test is solved for every even N_c from 0.6 to 1.7 points per element "
                    "(at least 8, at most `fdm.scene.max_nc`) and compared with the bfm reference of that "
                    "radius. `ratio` = N_c,opt / (2 pi R / h) (points per element at the optimum).")
        body.append(C.md_table(["R", "grid", "R/h", "reference particle xx", "2 pi R/h", "N_c,opt",
                                "err at opt", "ratio", "first sign change", "plateau mean err",
                                "fdm default_nc", "err at default", "proposed 2 ceil(pi R/h)", "err at proposed"],
                               [(d["radius"], d["grid"], f"{d['radius'] * d['grid']:.1f}", f"{d['ref']:.8f}",
                                 f"{d['n_one']:.1f}", d["nc_opt"], C.pct(d["err_opt"]),
                                 f"{d['nc_opt'] / d['n_one']:.2f}", d["crossing"], C.pct(d["plateau_mean"]),
                                 _default(d["radius"], d["grid"]), C.pct(d["err_default"]),
                                 _proposed(d), _err_at(d, _proposed(d)))
                                for d in data["radii"]]))
    return [C.write_md(f"{outdir}/nc_convergence.md", TITLE, cmd, "\n\n".join(body), elapsed), png]


def _proposed(d):
    """The rule the scan suggests (`cases.nc_convergence.proposed_nc`): the smallest even N_c of
    at least one point per element, from the row's 2 pi R/h."""
    return 2 * math.ceil(0.5 * d["n_one"])


def _err_at(d, nc):
    r = [r for r in d["rows"] if r["nc"] == nc]
    return C.pct(r[0]["err"]) if r else "(not scanned)"


def _default(radius, grid):
    from fdm.scene import default_nc

    return default_nc(radius, 1.0 / grid)
