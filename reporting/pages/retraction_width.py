"""The page of the ring-retraction band width of the table model at R/h = 3, an experiment
(the study: `cases.retraction_width`): reports/retraction_width.md from the stored widths."""
from __future__ import annotations

import os

import numpy as np

from fdm.production.statistics import spread
from fdm.outputs import write_whole

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
#: the report's command, quoted on the page
CMD = ".venv/bin/fdm report retraction_width"
FROM_STUDY = {"CMD": "CMD"}


def write(results, checks5=(), out_dir=os.path.join(ROOT, "reports")):
    L = ["# Ring-retraction width of the table model at R/h = 3 (an experiment)\n",
         f"Produced by: `{CMD} " + " ".join(f"{r['w']:g}" for r in results) + "` "
         "(per width: the R/h = 3 row of the near-contact table re-measured with that band, fdm only against "
         "the stored reference forces; the table model built on it against the stored references of the free "
         "pair and of the 12 production configurations). The shipped table has w = 3 (its numbers here come from "
         "the stored results of `fdm case near_contact` and `fdm case production_accuracy`).\n",
         "## Summary\n",
         "| w [h] | free pair R/h 3: worst velocity error 4 h - 0.1 h (0 / 90 / 45 deg) "
         "| eta_r in A: mean +- std | mean of abs | phi 0.2 / 0.3 mean | whole-domain particle part (deviatoric) | "
         "whole-domain bulk deviatoric |",
         "|---|---|---|---|---|---|---|"]

    def pair_cells(pair, suffix):
        if not pair:
            return " "
        pv = [max(abs(p["velocity" + suffix]) for p in pair if p["angle"] == a) for a in (0.0, 90.0, 45.0)]
        return " / ".join(f"{100 * v:.2f}%" for v in pv)

    def prod_cells(prod, suffix):
        def col(k, prefix=""):
            return np.array([p[k + suffix] for p in prod if p["name"].startswith(prefix)])
        e, pp, b = col("eta_r_A"), col("particle"), col("bulk")
        return (f"{100 * e.mean():+.2f}% +- {100 * spread(e):.2f}% | {100 * np.abs(e).mean():.2f}% | "
                f"{100 * col('eta_r_A', 's150').mean():+.2f}% / {100 * col('eta_r_A', 's225').mean():+.2f}% | "
                f"{100 * pp.mean():+.2f}% +- {100 * spread(pp):.2f}% | {100 * b.mean():+.2f}% +- {100 * spread(b):.2f}%")

    r0 = results[0]
    # the shipped table and the paper's method from the stored results kept beside each width
    L.append(f"| 3 (shipped) | {pair_cells(r0['pair'], '_w3')} | {prod_cells(r0['production'], '_table')} |")
    for r in results:
        L.append(f"| {r['w']:g} | {pair_cells(r['pair'], '')} | {prod_cells(r['production'], '')} |")
    L.append(f"| paper's method (no correction) | {pair_cells([], '')} | {prod_cells(r0['production'], '_off')} |")
    L += ["", "A narrower band leaves less of the pair resistance for the table to put back, and eta_r in A moves "
          "up with a smaller spread; but between w and 3 h the grid's resistance depends on the alignment again "
          "(the reason for the band), and the node-centred free pair drifts from the table's alignment mean. "
          "A width is adopted only with the whole table re-measured (`fdm case near_contact_table`) and the "
          "near-contact targets re-checked at every R/h. The particle part is the deviatoric one, with the unheld "
          "bands of the retracted rings counted as fluid (`fdm.stress.interior_integrals`); the free pair's "
          "particle xx, whose isotropic part moves with that split, is not shown.", ""]
    L += _width_sections(results) + _r5_lines(checks5)
    path = os.path.join(out_dir, "retraction_width.md")
    write_whole(path, "\n".join(L) + "\n")
    return path


def _width_sections(results):
    L = []
    for r in results:
        L += [f"## w = {r['w']:g} h ({r['seconds']:.0f} s)", "",
              "| angle | gap / h | velocity error | shipped table (w = 3) |", "|---|---|---|---|"]
        L += [f"| {p['angle']:g} | {p['gap_h']:g} | {100 * p['velocity']:+.2f}% | {100 * p['velocity_w3']:+.2f}% |"
              for p in r["pair"]]
        L += ["", "| configuration | eta_r in A | shipped table | paper's method | particle part | bulk deviatoric |",
              "|---|---|---|---|---|---|"]
        L += [f"| {p['name']} | {100 * p['eta_r_A']:+.2f}% | {100 * p['eta_r_A_table']:+.2f}% | "
              f"{100 * p['eta_r_A_off']:+.2f}% | {100 * p['particle']:+.2f}% | {100 * p['bulk']:+.2f}% |"
              for p in r["production"]]
        L += ["", "Re-measured row (G, T, Gs, Gr by gap / h " + ", ".join(f"{g:g}" for g in r["gaps"]) + "): G = "
              + ", ".join(f"{x:.3g}" for x in r["row"]["G"]), ""]
    return L


def _r5_lines(checks5):
    L = []
    if checks5:
        L += ["## R/h = 5 (R = 0.05 on 100x100): the free pair with the R/h = 5 row re-measured at the same width",
              "", f"`{CMD} --r-over-h5 " + " ".join(f"{r['w']:g}" for r in checks5) + "`", "",
              "| w [h] | worst velocity error 4 h - 0.1 h (0 / 90 / 45 deg) | shipped table (w = 3) |",
              "|---|---|---|"]
        for r in checks5:
            p = r["pair"]
            wv = [max(abs(x["velocity"]) for x in p if x["angle"] == a) for a in (0.0, 90.0, 45.0)]
            w3 = [max(abs(x["velocity_w3"]) for x in p if x["angle"] == a) for a in (0.0, 90.0, 45.0)]
            L.append(f"| {r['w']:g} | " + " / ".join(f"{100 * v:.2f}%" for v in wv) + " | "
                     + " / ".join(f"{100 * v:.2f}%" for v in w3) + " |")
        L.append("")
    return L


def render(data, out_dir, made=None):
    """<out_dir>/retraction_width.md from `load`'s data; returns the path."""
    return [write(data["results"], data["checks5"], out_dir)]
