"""The page of the square array of cylinders, drag in a periodic cell (the study:
`cases.periodic_array`); also writes reports/periodic_array.json, the data the settings guide reads."""
from __future__ import annotations

import json
import math
import os

import numpy as np

from . import _common as C
from fdm.outputs import write_whole

TITLE = "Square array of cylinders: drag in a periodic cell"

NOTES = """Notes (what the numbers above say; regenerate with the command at the top):

- The reference is converged far below the printed digits: P4 -> P5 changes the drag by < 1e-9 and
  the mesh refinements agree (study table). It reproduces the printed value within its rounding at
  phi = 0.05, 0.1, 0.2, 0.4, 0.5 and 0.7, and not at 0.3 (102.881 against 102.90, 4 roundings),
  0.6 (1763.57 against 1.763e3, 1.1 roundings) and 0.75 (127532 against 1.263e5, +1%).
- The boundary integral, which shares no code and no discretisation with the finite elements,
  agrees with the reference to 1e-8 or better at every phi (column 'BIE / ref - 1'), including the
  three above, and its dilute limit reproduces Hasimoto's constant 0.738 and Sangani & Acrivos's
  coefficients -0.887 and 2.039 to their printed digits (`tests/test_periodic_bie.py`). Two
  independent methods thus give 102.8813 and 1763.573 where the quoted table prints 102.90 and
  1.763e3: the quoted values (third-hand, from Basilisk) are off there, by a typo or by the
  truncation of the original multipole series; the original table was not available here.
- Hasimoto's expansion is within 0.01% of the reference at phi = 0.05, 0.3% at 0.1 and 5.5% at 0.2 (it has a pole near 0.37).
- fdm is below the reference at every phi and grid (a rigid ring holds the fluid only at its
  points, so the disk is effectively smaller) and converges at about first order for phi = 0.2-0.5
  (fitted 0.8-1.2, the fictitious-domain rate O(h)). At phi = 0.05 the error falls 0.79% -> 0.17%
  -> 0.10% (fitted 1.5 over the three grids, 0.8 between the two finest); at 0.1 it is 0.01-0.06%
  and not monotone in h (the level of the N_c / grid alignment scatter), so its fitted -1.2 means
  nothing. From phi = 0.6 on, the gap 1 - 2R (0.126 at 0.6, 0.056 at 0.7, 0.023 at 0.75) holds too
  few elements: fdm misses most of the gap resistance (-64% at 0.7, -95% at 0.75 on 200x200) and is
  far from asymptotic. The near-contact model cannot help there (module docstring).
- At the production resolution R/h = 3 fdm reads -0.7% (phi 0.05), -0.4% (0.1), -5.9% (0.2),
  -20% (0.3), -29% (0.4) and -49% (0.5); at R/h = 6 -0.2%, -0.8%, -2.5%, -5.2%, -11%, -45%. Between
  the two the order is 1.2-2.1 for phi = 0.2-0.4 and below 0.2 from 0.5 on. What sets the error in
  a regular array is the gap in elements, not R/h: from gap/h below about 2 (phi >= 0.5 at R/h 3,
  phi >= 0.6 at R/h 6) the grid resolves almost none of the gap resistance. In the array every
  disk has four such gaps at once; the near-contact table, which corrects the suspensions, acts on
  free pairs and is not applied to fixed disks (module docstring).
- Random cell: per-disk force errors 5-7% rms, 10-14% max, hardly changing between 50 and 100
  (R/h = 2.3 and 4.6) and 5% rms on 200x200 (R/h = 9.2); the cell total is 3-4% low on all three
  grids, not monotone. This is much worse than the single disk at the same phi (-0.25% on 200x200):
  small disks (R/h below 10) with neighbours at 0.25-1 R are where fdm is weakest.
"""


def _plot(data, outdir):
    plt = C.pyplot()
    rows, grids, q = data["rows"], data["grids"], data["quoted"]
    phi = np.array([r["phi"] for r in rows])
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    ax[0].semilogy(phi, [r["published"] for r in rows], "ks", mfc="none", ms=9, label="Sangani & Acrivos 1982")
    ax[0].semilogy(phi, [r["ref"] for r in rows], "k-", lw=1, label=f"reference (bfm P{q['ref_order']})")
    ax[0].semilogy(q["hasimoto"]["phi"], q["hasimoto"]["drag"], "k--", lw=1, label="Hasimoto expansion")
    for g, m in zip(grids, "ov^"):
        ax[0].semilogy(phi, [r["fdm"][g]["drag"] for r in rows], m, ms=5, label=f"fdm {g}x{g}")
        ax[1].semilogy(phi, [abs(r["fdm"][g]["err"]) for r in rows], m + "-", ms=5, label=f"fdm {g}x{g}")
    ax[1].semilogy(phi, [abs(r["published"] / r["ref"] - 1) for r in rows], "ks", mfc="none",
                   label="|published / reference - 1|")
    rb = [r for r in rows if "bie" in r]
    if rb:
        pb = [r["phi"] for r in rb]
        ax[0].semilogy(pb, [r["bie"]["drag"] for r in rb], "r+", ms=10, label="boundary integral")
        ax[1].semilogy(pb, [max(abs(r["bie"]["drag"] / r["ref"] - 1), 1e-16) for r in rb], "r+-", ms=10,
                       label="|boundary integral / reference - 1|")
    ax[0].set(xlabel=r"area fraction $\phi$", ylabel=r"$F / (\eta U)$", title="drag per cylinder")
    ax[1].set(xlabel=r"area fraction $\phi$", ylabel="|relative error| against the reference")
    return C.save(fig, f"{outdir}/periodic_array.png", axes=ax)


def _resolution_table(rows):
    """Markdown table of fdm at R/h = 3 and 6 (`by_resolution`), '-' before it was measured."""
    gap = lambda r, lv: (1.0 - 2.0 * math.sqrt(r["phi"] / math.pi)) * lv["grid"]       # gap / h
    rh = [(f"{r['phi']:.2f}", *[f"{lv['grid']} ({lv['r_over_h']:.2f}, {gap(r, lv):.2f}, {lv['nc']})" for lv in r["resolution"]],
           *[f"{lv['drag']:.6g}" for lv in r["resolution"]], *[C.pct(lv["err"]) for lv in r["resolution"]],
           f"{r['resolution_order']:.2f}", *[f"{lv['wall']:.2f}" for lv in r["resolution"]])
          for r in rows if "resolution_order" in r]
    ks = [lv["target"] for lv in rows[0].get("resolution", [])]
    table = C.md_table(["phi"] + [f"grid (R/h, gap/h, N_c) at {k}" for k in ks] + [f"fdm at {k}" for k in ks]
                       + [f"err at {k}" for k in ks] + ["order"] + [f"wall at {k}" for k in ks], rh) if rh else "-"
    return ks, table


def _drag_tables(rows, grids, q):
    """Header and rows of the drag table (published, both references, fdm per grid) and of the
    wall-time table (``q``: the study's quoted constants)."""
    head = ["phi", "published", "reference", "boundary integral", "BIE / ref - 1", "ref - pub [%]", "ref - pub [roundings]",
            "Hasimoto"] + [f"fdm {g}" for g in grids] + [f"err {g}" for g in grids] + ["order"]
    bie = lambda r: (f"{r['bie']['drag']:.10g}", C.sci(r["bie"]["drag"] / r["ref"] - 1)) if "bie" in r else ("-", "-")
    table = [(f"{r['phi']:.2f}", q["printed"][r["phi"]], f"{r['ref']:.10g}", *bie(r), f"{100 * (r['ref'] / r['published'] - 1):+.3f}",
              f"{r['ref_minus_pub_units']:+.2f}", f"{r['hasimoto']:.5g}" if r["phi"] <= q["hasimoto_max"] else "-", *[f"{r['fdm'][g]['drag']:.6g}" for g in grids],
              *[C.pct(r["fdm"][g]["err"]) for g in grids], f"{r['order']:.2f}") for r in rows]
    times = [(f"{r['phi']:.2f}", r["ref_ndof"], f"{r['ref_time']:.2f}",
              f"{r['bie']['n_points']} / {C.sci(r['bie']['change'])} / {r['bie']['time']:.2f}" if "bie" in r else "-",
              *[f"{r['fdm'][g]['nc']} / {r['fdm'][g]['t_fixed']:.2f} / {r['fdm'][g]['t_solve']:.2f}" for g in grids])
             for r in rows]
    return head, table, times


def headline(data):
    """fdm's drag error against the reference on the finest grid, per phi."""
    g = data["grids"][-1]
    return f"fdm drag - reference on {g}x{g}: " + ", ".join(f"{C.pct(r['fdm'][g]['err'])} (phi {r['phi']:g})"
                                                        for r in data["rows"])


def render(data, outdir, made):
    """The page of ``data`` into ``outdir`` (`reporting.registry`); returns the paths written."""
    cmd, elapsed = made
    png = _plot(data, outdir)
    rows, grids, q = data["rows"], data["grids"], data["quoted"]
    head, table, times = _drag_tables(rows, grids, q)
    study = [(f"{s['phi']:.2f}", f"P{s['order']}", f"1/{s['scale']}", s["ndof"], f"{s['drag']:.10g}",
              C.sci(s["diff"]), f"{s['time']:.2f}") for s in data["study"]]
    mesh_orders = ", ".join(f"{o:.2f} at phi = {p}" for p, o in data["ref_mesh_order"].items())
    rnd = data["random"]
    rtab = [(r["grid"], C.pct(r["rms"]).lstrip("+"), C.pct(r["max"]).lstrip("+"), f"{r['total']:.6g}",
             C.pct(r["total"] / rnd["ref_total"] - 1), f"{r['wall']:.2f}") for r in rnd["rows"]]
    ords = [r["order"] for r in rows]
    ks, rtable = _resolution_table(rows)
    body = [
        "One fixed disk of radius R = sqrt(phi/pi) in the periodic unit cell, mean (superficial) velocity "
        "U = (1, 0), eta = 1 (`fdm.scenes.periodic_array`); F = force on the disk (fdm: its multipliers; "
        "= -A <dp/dx> to round-off). Published values: Sangani & Acrivos (1982) Table 1 as quoted by the "
        "Basilisk test `src/test/cylinders.c` (the paper itself was not available; see "
        "`cases/periodic_array.py`). Hasimoto: 4 pi / (-ln(phi)/2 - 0.738 + phi - 0.887 phi^2), shown for "
        f"phi <= {q['hasimoto_max']}. ref - pub [roundings]: the difference in units of half the last printed digit "
        "(within +-1: the reference reproduces the printed value). Boundary integral: a second reference that shares "
        "nothing with the finite elements (`bfm_reference.periodic_bie`: the single layer of Hasimoto's periodic "
        "Stokeslet, Ewald-summed, Kress quadrature; exponential in the points, doubled from 128 until two agree to "
        f"{q['bie_tol']:g}).",
        f"![drag](periodic_array.png)",
        f"Drag F/(eta U) and fdm errors against the reference (`{cmd}`); order = slope of log|err| "
        "against log h over the three grids:",
        C.md_table(head, table),
        f"fdm at the production resolution and twice it (`{cmd}`): grid = round(k / R) elements per cell "
        f"side for R/h = k = {', '.join(map(str, ks))}, gap = 1 - 2R between neighbours (the Fig. 23 production runs have R/h = 2-4: R = 0.02-0.04 "
        "on the Table 1 mesh, h = 0.01); error against the reference, observed order between the two, wall seconds "
        "(Solver build + solve):",
        rtable,
        f"Observed fdm orders (`{cmd}`): {', '.join(f'{o:.2f}' for o in ords)} "
        f"(mean {np.mean(ords):.2f}); see the notes below.",
        f"Wall seconds (`{cmd}`): reference (dofs, total incl. meshing) and fdm per grid as "
        "N_c / Solver build (fixed blocks) / solve:",
        C.md_table(["phi", "ref dofs", "ref [s]", "BIE points / last change / [s]"] + [f"fdm {g}" for g in grids], times),
        f"Reference convergence (`{cmd}`): drag by velocity order on the default mesh (scale 1) and on the "
        "default mesh refined by 1/2, 1/4 (h_surface and h_far together); difference to the highest order "
        "on the default mesh:",
        C.md_table(["phi", "order", "mesh", "dofs", "drag", "rel. diff", "time [s]"], study),
        f"Observed P2 mesh order of the reference drag (`{cmd}`; slope of log(rel. diff) against the mesh "
        f"scale): {mesh_orders or '-'} (the traction functional superconverges beyond the P2 energy rate 2).",
        f"Random periodic configuration (`{cmd}`): {q['n_random']} fixed disks, R = {rnd['radius']:.4f} "
        f"(phi = {q['phi_random']}), seed {q['seed']}, periodic gaps >= {q['min_gap']} R, {rnd['n_cross']} disks cross the "
        f"cell sides; reference P3 ({rnd['ref_ndof']} dofs; P2 differs from P3 by {C.sci(rnd['p2_p3'])} of the "
        f"mean |F|, both in {rnd['ref_time']:.1f} s). Error of each disk's force |F_fdm - F_ref| / mean |F_ref| "
        f"(mean |F_ref| = {rnd['scale']:.5g}), and the cell total sum F_x (= -A <dp/dx>; reference "
        f"{rnd['ref_total']:.7g}):",
        C.md_table(["grid", "rms error", "max error", "sum F_x", "err sum", "wall [s]"], rtab),
    ]
    C.write_md(f"{outdir}/periodic_array.md", TITLE, cmd, "\n\n".join(body) + "\n\n" + NOTES, elapsed)
    computed = {k: v for k, v in data.items() if k != "quoted"}
    write_whole(f"{outdir}/periodic_array.json", lambda fh: json.dump({**computed, "cmd": cmd, "elapsed": elapsed}, fh, indent=1))  # read by the settings guide
    return [os.path.join(outdir, "periodic_array.md"), png]
