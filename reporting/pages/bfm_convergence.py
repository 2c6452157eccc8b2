"""The page of the mesh-convergence study of the boundary-fitted reference (the study:
`cases.bfm_convergence`): ``reports/bfm_reference.md`` (tables; the producing command at the top)
and ``reports/bfm_convergence.png``, with the reference level, its error estimate and the rates
read from the stored levels."""
from __future__ import annotations

import os

import numpy as np

from . import _common as C

COMPONENTS = (("bulk", "xx"), ("bulk", "yy"), ("bulk", "xy"), ("fluid", "xx"), ("fluid", "yy"),
              ("particle", "xx"), ("particle", "yy"))
IDX = {"xx": (0, 0), "yy": (1, 1), "xy": (0, 1)}


def value(row, part, comp):
    """A stress component of a level (a row of `run_paper`)."""
    return float(row[part][IDX[comp]])


def rates(h, e):
    out = [""]
    for i in range(1, len(h)):
        out.append(f"{np.log(e[i - 1] / e[i]) / np.log(h[i - 1] / h[i]):.2f}")
    return out


def _reference(rows):
    """The reference (finest level of the highest order) and its error estimate (from its two
    finest levels and from the finest level of the next lower order)."""
    top = max(r["order"] for r in rows)
    tops = [r for r in rows if r["order"] == top]
    fin, prev = tops[-1], tops[-2]
    lower_row = [r for r in rows if r["order"] == top - 1][-1]
    ref = {pc: value(fin, *pc) for pc in COMPONENTS}
    est = {pc: max(abs(value(fin, *pc) - value(prev, *pc)), abs(value(fin, *pc) - value(lower_row, *pc)))
           for pc in COMPONENTS}
    return top, tops, lower_row, fin, ref, est


def _converged_lines(cmd, q, top, tops, lower_row, fin, ref, est):
    """The head of the page and the converged values (``q``: the study's quoted constants)."""
    L = ["# Boundary-fitted reference for the paper's Section 5 test\n", f"Produced by:\n\n```\n{cmd}\n```\n",
         f"Test: one fixed disk R = {q['radius']:g} at the centre of the unit box, eps = 0.5, eta = 1, Eq. (5) "
         "on the box, p = 0 at the bottom-left corner. gmsh mesh graded from h_surface on the circle to "
         f"h_far = {q['far_over_surface']:g} h_surface (at 3R from the surface), isoparametric circle of the "
         "velocity order, Taylor-Hood P_k-P_(k-1), NGSolve direct solver "
         f"({fin['inverse']}). Particle stress from the variational (residual) traction "
         "(1/A) sum int (sigma.n) x ds, n out of the particle; fluid stress (1/A) int_fluid sigma; "
         "bulk = fluid + particle (Eqs. 21-22), A = 1.\n", "## Converged values\n",
         f"Reference = P{top} at h_surface = R/{tops[-1]['d']}; error estimate = max(|change from R/"
         f"{tops[-2]['d']}|, |difference to P{top - 1} R/{lower_row['d']}|).\n",
         "| quantity | value | error estimate |", "|---|---|---|"]
    for pc in COMPONENTS:
        L.append(f"| {pc[0]} {pc[1]} | {ref[pc]:.10f} | {est[pc]:.1e} |")
    L.append(f"| particle xx direct sigma.n (cross-check) | {fin['direct'][0, 0]:.10f} | |")
    L.append(f"| 2 eta <D> - 2 eta E (max abs) | {fin['two_eta_D_minus_two_eta_E']:.1e} | |")
    L.append(f"| Einstein 4 pi eta R^2 eps / A | {4 * np.pi * q['radius'] ** 2 * 0.5:.10f} | |")
    return L + [""]


def _rel_errors(row, ref):
    """(variational, direct sigma.n) relative error of a level's particle xx."""
    px = ref[("particle", "xx")]
    return abs(value(row, "particle", "xx") - px) / abs(px), abs(row["direct"][0, 0] - px) / abs(px)


def _level_row(row, e, ed):
    b, t = row["bulk"], row["timings"]
    return (f"| P{row['order']} | R/{row['d']} | {row['ndof']} | {b[0, 0]:.8f} | {b[1, 1]:.8f} "
            f"| {b[0, 1]:.1e} | {row['fluid'][0, 0]:.8f} | {row['particle'][0, 0]:.8f} "
            f"| {row['particle'][1, 1]:.8f} | {e:.1e} | {ed:.1e} | {t['mesh']:.2f} | {t['assemble']:.2f} "
            f"| {t['solve']:.2f} | {t['post']:.2f} | {t['total']:.2f} |")


def _level_lines(rows, fin, ref):
    L = ["## Levels\n", "Errors are relative to the reference above (particle xx: |value - ref| / ref). "
         "Times in seconds (mesh = gmsh + import + curving).\n",
         "| order | h_surface | ndof | bulk xx | bulk yy | bulk xy | fluid xx | particle xx | particle yy "
         "| rel err particle xx | direct sigma.n rel err | mesh | assemble | solve | post | total |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    five_digit = None
    for row in rows:
        e, ed = _rel_errors(row, ref)
        total = row["timings"]["total"]
        if e < 1e-5 and row is not fin and (five_digit is None or total < five_digit[2]):
            five_digit = (row["order"], row["d"], total, e)
        L.append(_level_row(row, e, ed))
    L.append("")
    if five_digit:
        L.append(f"Cheapest level with 5-digit particle contribution (rel. err < 1e-5): P{five_digit[0]} at "
                 f"h_surface = R/{five_digit[1]}, {five_digit[2]:.2f} s total (error {five_digit[3]:.1e}).\n")
    return L


def _exact_lines(ex):
    L = ["## Exact solution (cylinder in unbounded strain, `fdm.exact`)\n",
         "Fixed disk a = 0.05 at the origin of the unit box, Dirichlet data = exact velocity; h_far = 4 "
         "h_surface. Pressure compared up to a constant (mean-free). S error: max |dev(particle stress) - "
         "S/A| / max|S|, variational vs direct sigma.n quadrature.\n",
         "| order | h_surface | ndof | u L2 | rate | p L2 | rate | S err variational | S err direct | time |",
         "|---|---|---|---|---|---|---|---|---|---|"]
    for order in dict.fromkeys(r[0] for r in ex):      # the orders of EXACT, in its order
        sub = [r for r in ex if r[0] == order]
        h = [r[2] for r in sub]
        ru, rp = rates(h, [r[4] for r in sub]), rates(h, [r[5] for r in sub])
        for r, a_, b_ in zip(sub, ru, rp):
            L.append(f"| P{r[0]} | a/{r[1]} | {r[3]} | {r[4]:.3e} | {a_} | {r[5]:.3e} | {b_} | {r[6]:.1e} | {r[7]:.1e} | {r[8]:.2f} |")
        fit_u = np.polyfit(np.log(h), np.log([r[4] for r in sub]), 1)[0]
        fit_p = np.polyfit(np.log(h), np.log([r[5] for r in sub]), 1)[0]
        L.append(f"| P{order} fitted order | | | | {fit_u:.2f} | | {fit_p:.2f} | | | |")
    return L + [""]


def _plot(rows, fin, ref, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for order in sorted({r["order"] for r in rows}):
        sub = [r for r in rows if r["order"] == order and r is not fin]
        nd = [r["ndof"] for r in sub]
        px = ref[("particle", "xx")]
        e = [abs(value(r, "particle", "xx") - px) / px for r in sub]
        ed = [abs(r["direct"][0, 0] - px) / px for r in sub]
        tt = [r["timings"]["total"] for r in sub]
        ax[0].loglog(nd, e, "o-", label=f"P{order} variational")
        ax[0].loglog(nd, ed, "x--", label=f"P{order} direct")
        ax[1].loglog(tt, e, "o-", label=f"P{order}")
    ax[0].set_xlabel("ndof")
    ax[0].set_ylabel("rel. error particle stress xx")
    ax[1].set_xlabel("total time [s]")
    ax[1].set_ylabel("rel. error particle stress xx")
    for a_ in ax:
        a_.grid(True, which="both", alpha=0.3)
        a_.legend(fontsize=7)
    fig.suptitle("BFM reference, paper Section 5 test (vs finest highest-order level)")
    C.save(fig, path, dpi=120)


def headline(data):
    """The converged reference of the Section 5 test with its error estimate, and the fitted
    velocity orders on the exact solution."""
    top, _, _, fin, ref, est = _reference(data["paper"])
    ex = data["exact"]
    fits = []
    for order in dict.fromkeys(r[0] for r in ex):
        sub = [r for r in ex if r[0] == order]
        fits.append(f"P{order} {np.polyfit(np.log([r[2] for r in sub]), np.log([r[4] for r in sub]), 1)[0]:.2f}")
    return (f"Section 5 reference P{top}, h_surface R/{fin['d']}: particle xx {ref[('particle', 'xx')]:.7f} "
            f"+- {est[('particle', 'xx')]:.1e}; exact solution, fitted velocity L2 orders {', '.join(fits)}")


def render(data, out_dir, made):
    """<out_dir>/bfm_reference.md and bfm_convergence.png from `analyse`'s data; returns the paths."""
    cmd, elapsed = made
    rows, ex = data["paper"], data["exact"]
    top, tops, lower_row, fin, ref, est = _reference(rows)
    L = (_converged_lines(cmd, data["quoted"], top, tops, lower_row, fin, ref, est) + _level_lines(rows, fin, ref)
         + _exact_lines(ex))
    L.append(f"Total script time {elapsed:.1f} s (2-core machine).\n")
    md, png = os.path.join(out_dir, "bfm_reference.md"), os.path.join(out_dir, "bfm_convergence.png")
    with open(md, "w") as f:
        f.write("\n".join(L))
    _plot(rows, fin, ref, png)
    return [md, png]
