"""Fig. 3: velocity magnitude and pressure along the positive x-axis, fdm (100x100, N_c = 28)
against the boundary-fitted reference (solid line); CSV + plot; the distance from the particle
surface at which the fdm pressure departs from the reference (paper: about 0.01).

Caption parameters: one fixed disk R = 0.05 at the centre of the unit box, eps = 0.5, eta = 1,
p = 0 at the bottom-left corner (both solvers).

Departure distance: the outermost x at which |p_fdm - p_ref| exceeds a fraction (TOLS) of the
reference surface pressure |p_ref(R)|, minus R.
"""
from __future__ import annotations

import csv
import os

import numpy as np

from . import _common as C
from fdm.outputs import write_whole

TITLE = "Fig. 3: local fields on the positive x-axis"
GRID, NC = 100, 28
N_POINTS, QUICK_POINTS = 1001, 201
TOLS = (0.02, 0.05, 0.10)
MAIN_TOL = 0.05


def reference_fields(x):
    """|u| and p of the converged boundary-fitted reference at (x, 0), x >= R (NaN inside)."""
    import bfm_reference
    from bfm_reference.reference import PAPER_LEVEL
    from fdm.scenes import paper_single

    R = C.PAPER["radius"]
    hs = R * PAPER_LEVEL["h_surface_over_R"]
    sol = bfm_reference.solve_fields(paper_single(), h_surface=hs, h_far=PAPER_LEVEL["h_far_over_h_surface"] * hs,
                                     order=PAPER_LEVEL["order"])
    m = sol.bmesh.mesh
    out = x >= R
    xs = np.clip(x[out], R, None)
    mp = m(xs, np.zeros_like(xs))
    speed, p = np.full(x.shape, np.nan), np.full(x.shape, np.nan)
    uv = np.asarray(sol.u(mp)).reshape(-1, 2)
    speed[out] = np.hypot(uv[:, 0], uv[:, 1])
    p[out] = np.asarray(sol.p(mp)).ravel()
    return speed, p


def fdm_fields(x):
    from fdm.quadrature import evaluate

    res, _ = C.fdm_paper(GRID, NC)
    fs = res.fields["fixed"]
    pts = np.stack([x, np.zeros_like(x)], axis=1)
    p, _ = evaluate(fs, res.fields["u"], res.fields["p"], pts)
    P = fs.basis_u.probes(pts.T) @ res.fields["u"]
    return np.hypot(P[: len(x)], P[len(x):]), p


def departure(x, p_f, p_r, tol):
    R = C.PAPER["radius"]
    ok = np.isfinite(p_r)
    bad = ok & (np.abs(p_f - p_r) > tol * np.abs(p_r[ok][0]))
    return float(x[bad].max() - R) if bad.any() else 0.0


def run(quick=False):
    x = np.linspace(0.0, 0.5, QUICK_POINTS if quick else N_POINTS)[:-1]
    sf, pf = fdm_fields(x)
    sr, pr = reference_fields(x)
    R, h = C.PAPER["radius"], C.PAPER["L"] / GRID
    out = np.isfinite(pr)
    inside = x < R
    return {"x": x, "speed_fdm": sf, "p_fdm": pf, "speed_ref": sr, "p_ref": pr, "h": h,
            "departure": {t: departure(x, pf, pr, t) for t in TOLS},
            "speed_err_max": float(np.max(np.abs(sf[out] - sr[out])) / np.max(sr[out])),
            "p_surface_ref": float(pr[out][0]), "p_surface_fdm": float(pf[out][0]),
            "speed_inside_max": float(np.max(sf[inside])),
            "p_inside_range": (float(pf[inside].min()), float(pf[inside].max())),
            "far": float(np.max(np.abs(pf[x > 0.2] - pr[x > 0.2])))}


def headline(data):
    """The largest speed error on y = 0 and the surface pressure of both solvers."""
    return (f"max |u| error on y = 0: {data['speed_err_max']:.2e}; surface pressure fdm {data['p_surface_fdm']:.4f}, "
            f"reference {data['p_surface_ref']:.4f}")


def render(data, outdir, made):
    """The page of ``data`` into ``outdir`` (`reporting.registry`); returns the paths written."""
    cmd, elapsed = made
    plt = C.pyplot()
    x, R = data["x"], C.PAPER["radius"]
    path_csv = f"{outdir}/local_fields.csv"
    def rows(fh):
        w = csv.writer(fh)
        w.writerow(["x", "speed_fdm", "p_fdm", "speed_ref", "p_ref"])
        for row in zip(x, data["speed_fdm"], data["p_fdm"], data["speed_ref"], data["p_ref"]):
            w.writerow([f"{v:.10g}" for v in row])

    write_whole(path_csv, rows, newline="")
    fig, ax = plt.subplots(1, 3, figsize=(15, 4))
    sub = slice(None, None, max(1, len(x) // 125))
    for a, key, lab in ((ax[0], "speed", "|u|"), (ax[1], "p", "p"), (ax[2], "p", "p (zoom)")):
        a.plot(x, data[f"{key}_ref"], "k-", lw=1.2, label="reference (bfm)")
        a.plot(x[sub], data[f"{key}_fdm"][sub], "o", mfc="none", ms=4, label=f"fdm {GRID}x{GRID}, N_c = {NC}")
        a.axvline(R, color="0.5", ls="--", lw=0.8)
        a.set(xlabel="x (y = 0)", ylabel=lab)
    d = data["departure"][MAIN_TOL]
    ax[2].axvline(R + d, color="C3", ls=":", lw=1, label=f"departure ({100 * MAIN_TOL:.0f}%): {d:.4f}")
    ax[2].set_xlim(0.0, 0.15)
    png = C.save(fig, f"{outdir}/local_fields.png", axes=ax)
    lo, hi = data["p_inside_range"]
    body = [
        f"fdm {GRID}x{GRID} (h = {data['h']}), N_c = {NC}; reference = bfm P4, h_surface = R/8 (the converged level). "
        f"{len(x)} points on y = 0, 0 <= x < 0.5. Data: `local_fields.csv` (reference NaN inside the particle).",
        "![local fields](local_fields.png)",
        C.md_table(["quantity", "value", "paper"], [
            *[(f"departure distance from the surface, abs(dp) > {100 * t:.0f}% of abs(p_ref(R))",
               f"{data['departure'][t]:.4f} ({data['departure'][t] / data['h']:.2f} h)", "~0.01" if t == MAIN_TOL else "")
              for t in TOLS],
            ("p on the surface: reference / fdm", f"{data['p_surface_ref']:.4f} / {data['p_surface_fdm']:.4f}",
             "bfm minimum on the surface, fdm goes up"),
            ("fdm p inside the particle (min .. max)", f"{lo:.4f} .. {hi:.4f}", "not constant, not zero"),
            ("max abs(p_fdm - p_ref) for x > 0.2", C.sci(data["far"]), "both ~0 far away"),
            ("max abs(speed_fdm - speed_ref) / max speed_ref, outside", C.sci(data["speed_err_max"]), "matches"),
            ("max speed_fdm inside the particle", C.sci(data["speed_inside_max"]), "~0 (fixed particle)"),
        ]),
    ]
    C.write_md(f"{outdir}/local_fields.md", TITLE, cmd, "\n\n".join(body), elapsed)
    return [os.path.join(outdir, "local_fields.md"), png, path_csv]
