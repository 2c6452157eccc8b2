"""The page of Figs. 5-6, rotation invariance of the bulk stress (the study:
`cases.rotation_invariance`)."""
from __future__ import annotations

import numpy as np

from . import _common as C

TITLE = "Figs. 5-6: rotation invariance of the bulk stress"


def headline(data):
    """The mean error over the ring's rotations and the spread they cause."""
    return (f"particle contribution over {len(data['rows'])} ring rotations: mean error {C.pct(data['mean_err'])}, "
            f"spread of bulk xx {C.pct(data['spread_xx']).lstrip('+')} of the reference particle xx")


def render(data, outdir, made):
    """<outdir>/rotation_invariance.md and its figure (bulk stress and error against the ring's
    phase); returns the paths."""
    rows, ref, grid, nc = data["rows"], data["ref"], data["quoted"]["grid"], data["quoted"]["nc"]
    cmd, elapsed = made
    plt = C.pyplot()
    th = np.degrees([r["theta"] for r in rows])
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(th, [r["bulk_xx"] for r in rows], "ko", label=r"$\sigma_{xx}$ fdm")
    ax[0].plot(th, [-r["bulk_yy"] for r in rows], "o", mfc="none", mec="C0", ms=8, label=r"$|\sigma_{yy}|$ fdm")
    ax[0].axhline(ref["bulk_xx"], color="k", lw=1, label="reference (bfm)")
    ax[0].set(xlabel=r"$\theta$ [deg]", ylabel="bulk stress", title=f"{grid}x{grid}, N_c = {nc}")
    ax[0].legend(fontsize=8)
    ax[1].plot(th, [100 * r["err"] for r in rows], "ko-")
    ax[1].axhline(0, color="k", lw=0.8)
    ax[1].set(xlabel=r"$\theta$ [deg]", ylabel="error of particle contribution [%]")
    png = C.save(fig, f"{outdir}/rotation_invariance.png")
    body = [f"fdm {grid}x{grid}, N_c = {nc}, theta in [0, pi/15] ({len(rows)} values, endpoints equivalent). "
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
    return [C.write_md(f"{outdir}/rotation_invariance.md", TITLE, cmd, "\n\n".join(body), elapsed), png]
