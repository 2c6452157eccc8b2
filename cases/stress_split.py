"""Figs. 7-8: fluid part (Eq. 26) and particle part (Eq. 23) of the bulk stress versus theta
against the reference's fluid and particle parts; the interior pressure integral (Fig. 8) and
the interior D integral (paper: ~1e-5); fdm's deterministic quadrature (`fdm.quadrature.disk_rule`)
against a 10,000-point Monte Carlo (`monte_carlo_rule`, as the paper did): error against a
converged quadrature, and cost.

Caption parameters: as Figs. 5-6 (N_c = 30 on 100x100, theta in [0, pi/15]); R = 0.05, eps = 0.5,
eta = 1. The decomposition below explains where fdm's fluid part is off: Eq. (26) subtracts
2 eta int_P D from the fluid part, and the discrete D inside the ring is not zero.
"""
from __future__ import annotations

import os
import time

import numpy as np

from . import _common as C
from .rotation_invariance import GRID, NC, QUICK_THETAS, THETAS, sweep

TITLE = "Figs. 7-8: fluid and particle parts of the bulk stress"
MC_POINTS, MC_SEEDS = 10_000, 10
CONVERGED_RULE = {"n_outer": 16, "n_inner": 4}
#: extra rows: the paper's 100x100 N_c = 28 test and finer grids, to show how the D leak scales with h
H_STUDY = ((50, 16), (100, 28), (200, 64))


def interior(res, rule):
    """int_P p dA / A and int_P D_xx dA / A of the one particle with quadrature `rule`."""
    from fdm.quadrature import evaluate

    fs, u, p = res.fields["fixed"], res.fields["u"], res.fields["p"]
    t0 = time.perf_counter()
    pts, w = rule()
    pv, grad = evaluate(fs, u, p, pts)
    A = res.scene.area
    return float(w @ pv) / A, float(w @ grad[0, 0]) / A, time.perf_counter() - t0


def quadrature_study(res):
    from fdm.quadrature import disk_rule, monte_carlo_rule

    fs, prt = res.fields["fixed"], res.scene.particles[0]
    xl, yl = fs.grid.xlines, fs.grid.ylines
    conv = interior(res, lambda: disk_rule(xl, yl, prt.centre, prt.radius, **CONVERGED_RULE))
    det = interior(res, lambda: disk_rule(xl, yl, prt.centre, prt.radius))
    npts = disk_rule(xl, yl, prt.centre, prt.radius)[1].size
    mc = [interior(res, lambda s=s: monte_carlo_rule(prt.centre, prt.radius, n=MC_POINTS, seed=s))
          for s in range(MC_SEEDS)]
    mcp, mcd, mct = (np.array(c) for c in zip(*mc))
    return {"conv_p": conv[0], "conv_D": conv[1], "det_p": det[0], "det_D": det[1], "det_t": det[2],
            "det_n": int(npts), "mc_p_rms": float(np.sqrt(np.mean((mcp - conv[0]) ** 2))),
            "mc_D_rms": float(np.sqrt(np.mean((mcd - conv[1]) ** 2))), "mc_t": float(np.mean(mct)),
            "det_p_err": abs(det[0] - conv[0]), "det_D_err": abs(det[1] - conv[1])}


def split_row(res, wall, theta=0.0):
    eta = res.scene.eta
    r = dict(C.row_of(res), theta=float(theta), wall=wall, grid=res.scene.domain.nx, nc=res.scene.nc_of(0))
    ip, iD = res.info["interior_pressure"], res.info["interior_D"]
    r.update(ip=ip, iD_xx=iD[0][0], iD_yy=iD[1][1], dleak=2.0 * eta * iD[0][0])
    r["fluid_noD"] = r["fluid_xx"] + r["dleak"]
    r["particle_noD"] = r["particle_xx"] - r["dleak"]
    r["particle_yy"] = float(res.particle_stress[1, 1])
    return r


def run(quick=False):
    ref = C.ref_values()
    thetas = QUICK_THETAS if quick else THETAS
    sweep(thetas)  # the same (cached) solves as rotation_invariance
    rows = [split_row(*C.fdm_paper(GRID, NC, theta=th), theta=th) for th in thetas]
    hrows = [split_row(*C.fdm_paper(g, nc)) for g, nc in (H_STUDY[1:2] if quick else H_STUDY)]
    quad = quadrature_study(C.fdm_paper(GRID, NC, theta=thetas[0])[0])
    pe = lambda v: (v - ref["particle_xx"]) / ref["particle_xx"]  # noqa: E731
    summ = {"particle_err_mean": float(np.mean([pe(r["particle_xx"]) for r in rows])),
            "particle_spread": C.spread([r["particle_xx"] for r in rows]) / ref["particle_xx"],
            "fluid_dev_mean": float(np.mean([r["fluid_xx"] - ref["fluid_xx"] for r in rows])),
            "fluid_noD_dev_mean": float(np.mean([r["fluid_noD"] - ref["fluid_xx"] for r in rows])),
            "iD_mean": float(np.mean([r["iD_xx"] for r in rows])),
            "ip_spread": C.spread([r["ip"] for r in rows]),
            "ip_max": float(np.max(np.abs([r["ip"] for r in rows])))}
    return {"ref": ref, "rows": rows, "hrows": hrows, "quad": quad, "summary": summ}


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


def _quadrature_table(q):
    return C.md_table(["rule", "points", "(1/A) int p", "error p", "(1/A) int D_xx", "error D_xx", "cost [s]"], [
        ("converged disk_rule", "", C.sci(q["conv_p"], 6), "", C.sci(q["conv_D"], 6), "", ""),
        ("disk_rule (fdm default, n_outer=6)", q["det_n"], C.sci(q["det_p"], 6), C.sci(q["det_p_err"]),
         C.sci(q["det_D"], 6), C.sci(q["det_D_err"]), f"{q['det_t']:.4f}"),
        (f"Monte Carlo {MC_POINTS}", MC_POINTS, "", C.sci(q["mc_p_rms"]), "", C.sci(q["mc_D_rms"]),
         f"{q['mc_t']:.4f}"),
    ])


def headline(data):
    """The particle contribution's error over the ring's rotations and the fluid part's."""
    s = data["summary"]
    return (f"particle contribution: mean error {C.pct(s['particle_err_mean'])}, spread "
            f"{C.pct(s['particle_spread']).lstrip('+')} over the rotations; fluid deviatoric part {C.pct(s['fluid_dev_mean'])}")


def render(data, outdir, made):
    """The page of ``data`` into ``outdir`` (`reporting.registry`); returns the paths written."""
    cmd, elapsed = made
    rows, ref, q, s = data["rows"], data["ref"], data["quad"], data["summary"]
    png = _plot(rows, ref, outdir)

    def srow(r):
        return (f"{r['theta']:.4f}", f"{r['fluid_xx']:.7f}", f"{r['particle_xx']:.8f}", f"{r['particle_yy']:.8f}",
                C.sci(r["ip"]), C.sci(r["iD_xx"]), f"{r['fluid_noD']:.7f}", f"{r['particle_noD']:.8f}",
                f"{r['wall']:.2f}")

    body = [
        f"fdm {GRID}x{GRID}, N_c = {NC}. Reference (bfm, converged): fluid xx {ref['fluid_xx']:.8f}, particle xx "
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
        f"Converged value: `disk_rule(n_outer={CONVERGED_RULE['n_outer']}, n_inner={CONVERGED_RULE['n_inner']})`. "
        f"Monte Carlo: {MC_POINTS} uniform points, RMS error over {MC_SEEDS} seeds. Cost = rule construction + "
        "field evaluation.",
        _quadrature_table(q),
    ]
    C.write_md(f"{outdir}/stress_split.md", TITLE, cmd, "\n\n".join(body), elapsed)
    return [os.path.join(outdir, "stress_split.md"), png]
