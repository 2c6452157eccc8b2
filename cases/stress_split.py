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

import time

import numpy as np

from . import _common as C
from .rotation_invariance import GRID, NC, QUICK_THETAS, THETAS, sweep

MC_POINTS, MC_SEEDS = 10_000, 10
CONVERGED_RULE = {"n_outer": 16, "n_inner": 4}
#: what the page quotes (`reporting.registry`)
QUOTED = {"grid": GRID, "nc": NC, "mc_points": MC_POINTS, "mc_seeds": MC_SEEDS, "converged_rule": CONVERGED_RULE}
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
