"""Fig. 4: bulk stress sigma_xx and |sigma_yy| versus the number of collocation points N_c on
50x50 and 100x100 grids (and 200x200, coarser N_c sampling), with the boundary-fitted reference
line; N_c,opt per grid (paper: ~15 and ~28) and the error of the particle contribution at large
N_c (paper: ~6% and ~2%). Plus the preliminary N_c,opt(R, h) analysis of Section 5.2 for
R = 0.02, 0.03, 0.04, 0.05 (the reference for each R from bfm_reference).

Caption parameters: one fixed disk R = 0.05 at the centre of the unit box, eps = 0.5, eta = 1.
"""
from __future__ import annotations

import math
import os

import numpy as np

from . import _common as C

TITLE = "Fig. 4: bulk stress versus N_c"
GRIDS = {50: range(8, 45), 100: range(12, 73, 2), 200: range(40, 101, 4)}
QUICK_GRIDS = {100: (24, 28, 32, 34, 36, 48, 56)}
RADII = (0.02, 0.03, 0.04, 0.05)
RADII_GRIDS = (50, 100)
#: "large N_c": at least PLATEAU points per element along the circumference
PLATEAU = 1.5


def n_one(radius, grid):
    """2 pi R / h: N_c of one point per element."""
    return 2.0 * math.pi * radius * grid / C.PAPER["L"]


def scan_window(radius, grid):
    """The even N_c of the paper's N_c,opt scan (Section 5.2): 0.6 to 1.7 points per element along
    the circumference, at least `fdm.scene.MIN_NC`, at most `fdm.scene.max_nc`."""
    from fdm.scene import MIN_NC, max_nc

    n1 = n_one(radius, grid)
    lo, hi = max(MIN_NC, int(0.6 * n1)), min(max_nc(radius, 1.0 / grid), int(math.ceil(1.7 * n1)))
    return range(lo + lo % 2, hi + 1, 2)


def scan(grid, ncs, radius=C.PAPER["radius"]):
    rows = []
    for nc in ncs:
        res, wall = C.fdm_paper(grid, nc, radius)
        rows.append(dict(C.row_of(res, radius), nc=int(nc), wall=wall))
    return rows


def analyse(rows, radius, grid):
    """N_c,opt (smallest |err|), the first sign change of err, and the large-N_c plateau, over
    even N_c only: an even ring (first point at the top) has both mirror symmetries of the flow
    (bulk xy = 0); an odd one lacks the y -> -y mirror and its error jumps by up to +-25%
    (50x50, N_c = 9), which would make the optimum a lottery (see the full tables)."""
    rows = [r for r in rows if r["nc"] % 2 == 0]
    nc = np.array([r["nc"] for r in rows])
    err = np.array([r["err"] for r in rows])
    k = int(np.argmin(np.abs(err)))
    up = np.flatnonzero((err[:-1] < 0) & (err[1:] >= 0))
    big = nc >= PLATEAU * n_one(radius, grid)
    plateau = err[big] if big.any() else np.array([np.nan])
    return {"grid": grid, "radius": radius, "n_one": n_one(radius, grid), "nc_opt": int(nc[k]),
            "err_opt": float(err[k]), "crossing": int(nc[up[0] + 1]) if up.size else None,
            "plateau_mean": float(np.mean(plateau)), "plateau_min": float(np.min(plateau)),
            "plateau_max": float(np.max(plateau)), "plateau_from": int(math.ceil(PLATEAU * n_one(radius, grid)))}


def run(quick=False):
    grids = QUICK_GRIDS if quick else GRIDS
    data = {"ref": C.ref_values(), "scans": {}, "summary": {}, "radii": []}
    for g, ncs in grids.items():
        data["scans"][g] = scan(g, ncs)
        data["summary"][g] = analyse(data["scans"][g], C.PAPER["radius"], g)
    if not quick:
        for R in RADII:
            for g in RADII_GRIDS:
                rows = scan(g, scan_window(R, g), R)
                dflt = scan(g, [_default(R, g)], R)[0]
                data["radii"].append(dict(analyse(rows, R, g), ref=C.ref_values(R)["particle_xx"], rows=rows,
                                          err_default=dflt["err"]))
    return data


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
                        f"plateau N_c >= {PLATEAU} x 2piR/h", "plateau mean err", "plateau min..max", "paper"],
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
                                 proposed_nc(d["radius"], d["grid"]), _err_at(d, proposed_nc(d["radius"], d["grid"])))
                                for d in data["radii"]]))
    C.write_md(f"{outdir}/nc_convergence.md", TITLE, cmd, "\n\n".join(body), elapsed)
    return [os.path.join(outdir, "nc_convergence.md"), png]


def proposed_nc(radius, grid):
    """The rule this scan suggests: the smallest even N_c of at least one point per element."""
    return 2 * math.ceil(0.5 * n_one(radius, grid))


def _err_at(d, nc):
    r = [r for r in d["rows"] if r["nc"] == nc]
    return C.pct(r[0]["err"]) if r else "(not scanned)"


def _default(radius, grid):
    from fdm.scene import default_nc

    return default_nc(radius, 1.0 / grid)
