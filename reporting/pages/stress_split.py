"""The page of Figs. 7-8, fluid and particle parts of the bulk stress (the study: `cases.stress_split`)."""
from __future__ import annotations

import numpy as np

from . import _common as C

TITLE = "Figs. 7-8: fluid and particle parts of the bulk stress"


def _plot(rows, ref, outdir):
    plt = C.pyplot()
    th = np.degrees([r["theta"] for r in rows])
    fig, ax = plt.subplots(1, 3, figsize=(15, 4))
    ax[0].plot(th, [r["fluid_xx"] for r in rows], "ko", label=r"fluid $\sigma_{xx}$, Eq. (26)")
    ax[0].plot(th, [r["fluid_noD"] for r in rows], "s", mfc="none", mec="C2", label="Eq. (26) without the D term")
    ax[0].axhline(ref["fluid_xx"], color="k", lw=1, label="reference fluid part")
    ax[0].set(xlabel=r"$\theta$ [deg]", title="fluid contribution")
    ax[1].plot(th, [r["particle_xx"] for r in rows], "ko", label=r"particle $\sigma_{xx}$, Eq. (23)")
    ax[1].plot(th, [-r["particle_yy"] for r in rows], "o", mfc="none", mec="C0", ms=8, label=r"$|\sigma_{yy}|$")
    ax[1].plot(th, [r["particle_noD"] for r in rows], "s", mfc="none", mec="C2", label="Eq. (23) without the D term")
    ax[1].axhline(ref["particle_xx"], color="k", lw=1, label="reference particle part")
    ax[1].set(xlabel=r"$\theta$ [deg]", title="particle contribution")
    ax[2].plot(th, [r["ip"] for r in rows], "ko", label=r"$\frac{1}{A}\int_P p\,dA$")
    ax[2].plot(th, [r["iD_xx"] for r in rows], "^", mfc="none", mec="C3", label=r"$\frac{1}{A}\int_P D_{xx}\,dA$")
    ax[2].set(xlabel=r"$\theta$ [deg]", title="interior integrals (Fig. 8)")
    return C.save(fig, f"{outdir}/stress_split.png", axes=ax)


def _quadrature_table(quad, mc_points):
    return C.md_table(["rule", "points", "(1/A) int p", "error p", "(1/A) int D_xx", "error D_xx", "cost [s]"], [
        ("converged disk_rule", "", C.sci(quad["conv_p"], 6), "", C.sci(quad["conv_D"], 6), "", ""),
        ("disk_rule (fdm default, n_outer=6)", quad["det_n"], C.sci(quad["det_p"], 6), C.sci(quad["det_p_err"]),
         C.sci(quad["det_D"], 6), C.sci(quad["det_D_err"]), f"{quad['det_t']:.4f}"),
        (f"Monte Carlo {mc_points}", mc_points, "", C.sci(quad["mc_p_rms"]), "", C.sci(quad["mc_D_rms"]),
         f"{quad['mc_t']:.4f}"),
    ])


def headline(data):
    """The particle contribution's error over the ring's rotations and the fluid part's."""
    s = data["summary"]
    return (f"particle contribution: mean error {C.pct(s['particle_err_mean'])}, spread "
            f"{C.pct(s['particle_spread']).lstrip('+')} over the rotations; fluid deviatoric part {C.pct(s['fluid_dev_mean'])}")


def render(data, outdir, made):
    """The page of ``data`` into ``outdir`` (`reporting.registry`); returns the paths written."""
    cmd, elapsed = made
    rows, ref, quad, s, q = data["rows"], data["ref"], data["quad"], data["summary"], data["quoted"]
    png = _plot(rows, ref, outdir)

    def srow(r):
        return (f"{r['theta']:.4f}", f"{r['fluid_xx']:.7f}", f"{r['particle_xx']:.8f}", f"{r['particle_yy']:.8f}",
                C.sci(r["ip"]), C.sci(r["iD_xx"]), f"{r['fluid_noD']:.7f}", f"{r['particle_noD']:.8f}",
                f"{r['wall']:.2f}")

    body = [
        f"fdm {q['grid']}x{q['grid']}, N_c = {q['nc']}. Reference (bfm, converged): fluid xx {ref['fluid_xx']:.8f}, particle xx "
        f"{ref['particle_xx']:.10f}. fdm's split: particle = (<lambda, x> - int_P p I + 2 eta int_P D) / A "
        "(Eqs. 23-24), fluid = bulk - particle (Eq. 26); the `without D` columns drop the 2 eta int_P D term "
        "(what the paper does after finding it negligible).",
        "![split](stress_split.png)",
        "## Summary",
        C.md_table(["quantity", "value"], [
            ("mean error of fdm particle part (Eq. 23) vs reference", C.pct(s["particle_err_mean"])),
            ("spread of particle part over theta / reference particle", C.pct(s["particle_spread"]).lstrip("+")),
            ("mean fluid part - reference fluid part (Eq. 26)", C.sci(s["fluid_dev_mean"])),
            ("same, without the D term", C.sci(s["fluid_noD_dev_mean"])),
            ("mean (1/A) int_P D_xx (paper: ~1e-5)", C.sci(s["iD_mean"])),
            ("max abs (1/A) int_P p over theta", C.sci(s["ip_max"])),
            ("spread of (1/A) int_P p over theta", C.sci(s["ip_spread"])),
        ]),
        "## Versus theta",
        C.md_table(["theta", "fluid xx", "particle xx", "particle yy", "(1/A) int p", "(1/A) int D_xx",
                    "fluid xx w/o D", "particle xx w/o D", "solve [s]"], [srow(r) for r in rows]),
        "## Where the fluid part is off: the D leak versus h",
        "bulk (Eq. 25) = <sigma_hat> + <lambda,x>/A does not depend on the split. The fluid part of Eq. (26) is "
        "<sigma_hat> - (1/A) int_P sigma_hat; <2 eta D> over the whole box is fixed exactly by the boundary data "
        "(divergence theorem), so every bit of 2 eta D that the discrete velocity puts inside the ring "
        "(the velocity-gradient jump at the surface is smeared over the cut elements) is taken away from the "
        "fluid part and given to the particle part. The reference has D = 0 in the particle and fluid xx = 1.",
        C.md_table(["grid", "N_c", "bulk err", "fluid xx - ref", "2 eta (1/A) int_P D_xx", "(1/A) int_P p",
                    "fluid w/o D - ref", "particle err (Eq. 23)", "particle err w/o D"],
                   [(f"{r['grid']}x{r['grid']}", r["nc"], C.pct(r["err"]), C.sci(r["fluid_xx"] - ref["fluid_xx"]),
                     C.sci(r["dleak"]), C.sci(r["ip"]), C.sci(r["fluid_noD"] - ref["fluid_xx"]),
                     C.pct((r["particle_xx"] - ref["particle_xx"]) / ref["particle_xx"]),
                     C.pct((r["particle_noD"] - ref["particle_xx"]) / ref["particle_xx"])) for r in data["hrows"]]),
        "## Interior quadrature: deterministic rule versus Monte Carlo (theta = 0)",
        f"Converged value: `disk_rule(n_outer={q['converged_rule']['n_outer']}, n_inner={q['converged_rule']['n_inner']})`. "
        f"Monte Carlo: {q['mc_points']} uniform points, RMS error over {q['mc_seeds']} seeds. Cost = rule construction + "
        "field evaluation.",
        _quadrature_table(quad, q["mc_points"]),
    ]
    return [C.write_md(f"{outdir}/stress_split.md", TITLE, cmd, "\n\n".join(body), elapsed), png]
