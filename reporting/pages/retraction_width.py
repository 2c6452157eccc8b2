"""The page of the ring-retraction band width of the table model at R/h = 3, an experiment
(the study: `cases.retraction_width`): reports/retraction_width.md from the stored widths."""
from __future__ import annotations

import os

import numpy as np

from fdm.production.statistics import spread
from fdm.outputs import write_whole

#: the free pair's angles, in the order the page lists them
ANGLES = (0.0, 90.0, 45.0)


def _worst_velocity(pair, suffix=""):
    """The free pair's worst |velocity error| over the gaps at each of `ANGLES` (``suffix``
    "_w3": of the table measured with w = 3 h before the experiment)."""
    return [max(abs(p["velocity" + suffix]) for p in pair if p["angle"] == a) for a in ANGLES]


def _column(prod, key, prefix=""):
    """One error of the production configurations (those whose name starts with ``prefix``)."""
    return np.array([p[key] for p in prod if p["name"].startswith(prefix)])


def _pair_cells(pair, suffix):
    return " / ".join(f"{100 * v:.2f}%" for v in _worst_velocity(pair, suffix)) if pair else " "


def _prod_cells(prod, suffix):
    e, pp, b = (_column(prod, k + suffix) for k in ("eta_r_A", "particle", "bulk"))
    return (f"{100 * e.mean():+.2f}% +- {100 * spread(e):.2f}% | {100 * np.abs(e).mean():.2f}% | "
            f"{100 * _column(prod, 'eta_r_A' + suffix, 's150').mean():+.2f}% / "
            f"{100 * _column(prod, 'eta_r_A' + suffix, 's225').mean():+.2f}% | "
            f"{100 * pp.mean():+.2f}% +- {100 * spread(pp):.2f}% | {100 * b.mean():+.2f}% +- {100 * spread(b):.2f}%")


def headline(data):
    """eta_r in A with the table model (mean +- spread over the production configurations) and
    the free pair's worst velocity error, per band width, beside the paper's method."""
    res = data["results"]
    if not res:
        return None
    r0 = res[0]
    rows = [("3 (table before)", r0["pair"], r0["production"], "_w3", "_table")]
    rows += [(f"{r['w']:g}", r["pair"], r["production"], "", "") for r in res]
    cells = []
    for w, pair, prod, pair_suffix, suffix in rows:
        e = _column(prod, "eta_r_A" + suffix)
        cells.append(f"w {w}: {100 * e.mean():+.2f}% +- {100 * spread(e):.2f}% "
                     f"(pair {100 * max(_worst_velocity(pair, pair_suffix)):.2f}%)")
    off = _column(r0["production"], "eta_r_A_off")
    return ("eta_r in A with the table model by ring-retraction width at R/h = 3 (worst free-pair velocity "
            f"error): {', '.join(cells)}; paper's method {100 * off.mean():+.2f}% +- {100 * spread(off):.2f}%")


def write(results, checks5, command, band, out_dir):
    """<out_dir>/retraction_width.md of the stored widths (``command``: the report's, quoted;
    ``band``: (h part, R part) of the band the shipped table is measured with); returns the path."""
    L = ["# Ring-retraction width of the table model at R/h = 3 (an experiment)\n",
         f"Produced by: `{command} --solve`, widths " + ", ".join(f"{r['w']:g}" for r in results) + " h "
         "(per width: the R/h = 3 row of the near-contact table re-measured with that band, fdm only against "
         "the stored reference forces; the table model built on it against the stored references of the free "
         "pair and of the 12 production configurations). The row w = 3 is the table measured with a 3 h band before "
         "this experiment (its numbers come from the stored results of `fdm case near_contact` and "
         f"`fdm case production_accuracy`); the shipped table is now measured with max({band[0]:g} h, {band[1]:g} R), "
         f"{max(band[0], 3 * band[1]):g} h at R/h = 3.\n",
         "## Summary\n",
         "| w [h] | free pair R/h 3: worst velocity error 4 h - 0.1 h (0 / 90 / 45 deg) "
         "| eta_r in A: mean +- std | mean of abs | phi 0.2 / 0.3 mean | whole-domain particle part (deviatoric) | "
         "whole-domain bulk deviatoric |",
         "|---|---|---|---|---|---|---|"]
    r0 = results[0]
    # the 3 h table and the paper's method from the stored results kept beside each width
    L.append(f"| 3 (table before) | {_pair_cells(r0['pair'], '_w3')} | {_prod_cells(r0['production'], '_table')} |")
    for r in results:
        L.append(f"| {r['w']:g} | {_pair_cells(r['pair'], '')} | {_prod_cells(r['production'], '')} |")
    L.append(f"| paper's method (no correction) | {_pair_cells([], '')} | {_prod_cells(r0['production'], '_off')} |")
    L += ["", "A narrower band leaves less of the pair resistance for the table to put back, and eta_r in A moves "
          "up with a smaller spread; but between w and 3 h the grid's resistance depends on the alignment again "
          "(the reason for the band), and the node-centred free pair drifts from the table's alignment mean. "
          "A width is adopted only with the whole table re-measured (`fdm case near_contact_table`) and the "
          "near-contact targets re-checked at every R/h. The particle part is the deviatoric one, with the unheld "
          "bands of the retracted rings counted as fluid (`fdm.stress.interior_integrals`); the free pair's "
          "particle xx, whose isotropic part moves with that split, is not shown.", ""]
    L += _width_sections(results) + _r5_lines(checks5, command)
    path = os.path.join(out_dir, "retraction_width.md")
    write_whole(path, "\n".join(L) + "\n")
    return path


def _width_sections(results):
    L = []
    for r in results:
        L += [f"## w = {r['w']:g} h ({r['seconds']:.0f} s)", "",
              "| angle | gap / h | velocity error | table before (w = 3) |", "|---|---|---|---|"]
        L += [f"| {p['angle']:g} | {p['gap_h']:g} | {100 * p['velocity']:+.2f}% | {100 * p['velocity_w3']:+.2f}% |"
              for p in r["pair"]]
        L += ["", "| configuration | eta_r in A | table before (w = 3) | paper's method | particle part | bulk deviatoric |",
              "|---|---|---|---|---|---|"]
        L += [f"| {p['name']} | {100 * p['eta_r_A']:+.2f}% | {100 * p['eta_r_A_table']:+.2f}% | "
              f"{100 * p['eta_r_A_off']:+.2f}% | {100 * p['particle']:+.2f}% | {100 * p['bulk']:+.2f}% |"
              for p in r["production"]]
        L += ["", "Re-measured row (G, T, Gs, Gr by gap / h " + ", ".join(f"{g:g}" for g in r["gaps"]) + "): G = "
              + ", ".join(f"{x:.3g}" for x in r["row"]["G"]), ""]
    return L


def _r5_lines(checks5, command):
    L = []
    if checks5:
        L += ["## R/h = 5 (R = 0.05 on 100x100): the free pair with the R/h = 5 row re-measured at the same width",
              "", f"`{command} --r-over-h5 " + " ".join(f"{r['w']:g}" for r in checks5) + "`", "",
              "| w [h] | worst velocity error 4 h - 0.1 h (0 / 90 / 45 deg) | table before (w = 3) |",
              "|---|---|---|"]
        for r in checks5:
            wv, w3 = _worst_velocity(r["pair"]), _worst_velocity(r["pair"], "_w3")
            L.append(f"| {r['w']:g} | " + " / ".join(f"{100 * v:.2f}%" for v in wv) + " | "
                     + " / ".join(f"{100 * v:.2f}%" for v in w3) + " |")
        L.append("")
    return L


def render(data, out_dir, made=None):
    """<out_dir>/retraction_width.md from `load`'s data; returns the path."""
    q = data["quoted"]
    return [write(data["results"], data["checks5"], q["command"], q["shipped_band"], out_dir)]
