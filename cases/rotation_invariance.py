"""Figs. 5-6: bulk stress versus the phase shift theta of the collocation points, N_c = 30 on
the 100x100 grid, theta in [0, pi/15] (for N_c = 30 the configuration repeats with period
2 pi / 30 = pi/15, so theta = pi/15 must reproduce theta = 0), with the reference line; the
spread (max - min) relative to the particle contribution.

Caption parameters: one fixed disk R = 0.05 at the centre of the unit box, eps = 0.5, eta = 1.
"""
from __future__ import annotations

import os
import numpy as np

from . import _common as C

TITLE = "Figs. 5-6: rotation invariance of the bulk stress"
GRID, NC = 100, 30
THETAS = tuple(np.linspace(0.0, np.pi / 15, 11))
QUICK_THETAS = tuple(np.linspace(0.0, np.pi / 15, 4)[:3]) + (np.pi / 15,)


def sweep(thetas, grid=GRID, nc=NC):
    rows = []
    for th in thetas:
        res, wall = C.fdm_paper(grid, nc, theta=th)
        rows.append(dict(C.row_of(res), theta=float(th), wall=wall, info=res.info))
    return rows


def run(quick=False):
    rows = sweep(QUICK_THETAS if quick else THETAS)
    ref = C.ref_values()
    xx = [r["bulk_xx"] for r in rows]
    yy = [r["bulk_yy"] for r in rows]
    return {"ref": ref, "rows": rows,
            "spread_xx": C.spread(xx) / ref["particle_xx"], "spread_yy": C.spread(yy) / ref["particle_xx"],
            "mean_err": float(np.mean([r["err"] for r in rows])),
            "period_diff": abs(rows[-1]["bulk_xx"] - rows[0]["bulk_xx"]) / ref["particle_xx"]}


def headline(data):
    """The mean error over the ring's rotations and the spread they cause."""
    return (f"particle contribution over {len(data['rows'])} ring rotations: mean error {C.pct(data['mean_err'])}, "
            f"spread of bulk xx {C.pct(data['spread_xx']).lstrip('+')} of the reference particle xx")


def render(data, outdir, made):
    """The page of ``data`` into ``outdir`` (`reporting.registry`); returns the paths written."""
    cmd, elapsed = made
    plt = C.pyplot()
    rows, ref = data["rows"], data["ref"]
    th = np.degrees([r["theta"] for r in rows])
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(th, [r["bulk_xx"] for r in rows], "ko", label=r"$\sigma_{xx}$ fdm")
    ax[0].plot(th, [-r["bulk_yy"] for r in rows], "o", mfc="none", mec="C0", ms=8, label=r"$|\sigma_{yy}|$ fdm")
    ax[0].axhline(ref["bulk_xx"], color="k", lw=1, label="reference (bfm)")
    ax[0].set(xlabel=r"$\theta$ [deg]", ylabel="bulk stress", title=f"{GRID}x{GRID}, N_c = {NC}")
    ax[0].legend(fontsize=8)
    ax[1].plot(th, [100 * r["err"] for r in rows], "ko-")
    ax[1].axhline(0, color="k", lw=0.8)
    ax[1].set(xlabel=r"$\theta$ [deg]", ylabel="error of particle contribution [%]")
    png = C.save(fig, f"{outdir}/rotation_invariance.png")
    body = [f"fdm {GRID}x{GRID}, N_c = {NC}, theta in [0, pi/15] ({len(rows)} values, endpoints equivalent). "
            f"Reference bulk xx {ref['bulk_xx']:.10f}, particle xx {ref['particle_xx']:.10f}.",
            "![rotation](rotation_invariance.png)",
            C.md_table(["quantity", "value"], [
                ("spread (max-min) of bulk xx / reference particle xx", C.pct(data["spread_xx"]).lstrip("+")),
                ("spread (max-min) of bulk yy / reference particle xx", C.pct(data["spread_yy"]).lstrip("+")),
                ("mean error of the particle contribution over theta", C.pct(data["mean_err"])),
                ("abs(bulk xx(pi/15) - bulk xx(0)) / particle xx (periodicity check)", C.sci(data["period_diff"])),
            ]),
            C.md_table(["theta [rad]", "theta [deg]", "bulk xx", "bulk yy", "bulk xy", "err particle",
                        "residual", "solve [s]"],
                       [(f"{r['theta']:.5f}", f"{np.degrees(r['theta']):.2f}", f"{r['bulk_xx']:.8f}",
                         f"{r['bulk_yy']:.8f}", C.sci(r["bulk_xy"]), C.pct(r["err"]), C.sci(r["residual"]),
                         f"{r['wall']:.2f}")
                        for r in rows])]
    C.write_md(f"{outdir}/rotation_invariance.md", TITLE, cmd, "\n\n".join(body), elapsed)
    return [os.path.join(outdir, "rotation_invariance.md"), png]
