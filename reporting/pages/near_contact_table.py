"""The page of the grid's own near-contact resistance, the table of `Lubrication(model='table')`
(the study: `cases.near_contact_table`, whose data carries the table it builds from the rows)."""
from __future__ import annotations

import os

import numpy as np

from . import _common as C

TITLE = "The grid's own near-contact resistance (the table of Lubrication(model='table'))"


def shipped_differs(tab, ship, keys):
    """True when the package table's numbers ``ship`` are not those of `tab` (the stored rows;
    `keys`: the table key of each mode)."""
    return any(ship.get(k) != tab[k] for k in ("r_over_h", "gap_over_h", "retract", "retract_radius", *keys.values()))


def headline(data):
    """What the retracted grid alone gets wrong of the reference squeeze force (the part the table
    adds back), over every measured R/h and gap, and the table's size."""
    err = [abs((a["f_fdm"] - a["f_ref"]) / a["f_ref"]) for r in data["rows"] for a in r["squeeze"]]
    rh, gaps = data["r_over_h"], data["gaps"]
    return (f"{len(data['rows'])} rows (R/h {min(rh):g}-{max(rh):g}, gaps {min(gaps):g}-{max(gaps):g} h, 4 alignments): "
            f"the retracted grid alone misses up to {100 * max(err):.0f}% of the reference squeeze force "
            f"(median {100 * float(np.median(err)):.1f}%), which the table adds back")


def render(data, outdir, made):
    """The page of ``data`` into ``outdir`` (`reporting.registry`); returns the paths written."""
    cmd, elapsed = made
    tab, q = data["table"], data["quoted"]
    retract, retract_r = tab["retract"], tab["retract_radius"]
    plt = C.pyplot()
    fig, axes = plt.subplots(1, 4, figsize=(18, 4))
    for i, r_h in enumerate(tab["r_over_h"]):
        for ax, key in zip(axes, q["keys"].values()):
            m, sp = np.array(tab[key][i]), np.array(tab[key + "_spread"][i])
            ax.errorbar(tab["gap_over_h"], m, yerr=sp / 2, fmt="-o", ms=3, capsize=2, label=f"R/h = {r_h:g}")
    for ax, (title, yl) in zip(axes, (("squeeze: grid-resolved G", "G [eta 2 a* / h]"),
                                      ("drive: missing T of a held pair", "T [eta R eps]"),
                                      ("shear: grid-resolved Gs", "Gs [eta]"), ("roll: grid-resolved Gr", "Gr [eta]"))):
        ax.set(xscale="log", xlabel="gap / h", ylabel=yl, title=title + " (bars: alignment spread)")
    png = C.save(fig, os.path.join(outdir, "near_contact_table.png"), axes)
    heads = ["R/h"] + [f"{g:g} h" for g in tab["gap_over_h"]]

    def grid_table(key):
        return C.md_table(heads, [[f"{r_h:g}"] + [f"{m:.3g} +- {s / 2:.2g}" for m, s in
                                                  zip(tab[key][i], tab[key + "_spread"][i])]
                                  for i, r_h in enumerate(tab["r_over_h"])])

    rel = []
    for r in data["rows"]:
        for mode in q["modes"]:
            e = [(a["f_fdm"] - a["f_ref"]) / abs(a["f_ref"]) for a in r[mode]]
            rel.append((f"{r['r_over_h']:g}", f"{r['gap_h']:g}", mode, f"{r[mode][0]['f_ref']:.4g}",
                        ", ".join(C.pct(x) for x in e)))
    grids = ", ".join(f"R/h {r_h:g}: {n}x{n}" for r_h, n in zip(tab["r_over_h"], tab["grid"]))
    body = [f"Grids ({grids}), R = (R/h) h, alignments (angle, midpoint offset in h): "
            + "; ".join(f"({a:g} deg, {o})" for a, o in q["alignments"]) + f". Reference bfm P{q['ref']['order']}, "
            f"h_surface = R/{q['ref']['divisor']}; fdm rings retracted by max({retract:g} h, {retract_r:g} R) (R/h = 10: {float(max(retract, retract_r * 10.0)):g} h). The table below "
            "(mean +- half the spread over the alignments) is the solver's `fdm/data/near_contact_table.json`, "
            "written from these rows by `.venv/bin/python -m cases.near_contact_table --write-table`"
            + (" (**the shipped table differs from these rows: run that command**)." if not data["quick"]
               and data.get("shipped") is not None and shipped_differs(tab, data["shipped"], q["keys"]) else "."),
            f"![table]({os.path.basename(png)})",
            "### G: grid-resolved squeeze resistance, units eta 2 a* / h", grid_table("G"),
            "### T: missing driving force of a held pair in elongation, units eta R eps cos 2 alpha",
            grid_table("T"),
            "### Gs: grid-resolved shear (Delta-mode) resistance, units eta", grid_table("Gs"),
            "### Gr: grid-resolved roll (S-mode) resistance, units eta", grid_table("Gr"),
            "### fdm (retracted rings, no correction) against the reference, per alignment",
            C.md_table(["R/h", "gap/h", "mode", "ref", "(fdm - ref) / ref per alignment"], rel)]
    C.write_md(os.path.join(outdir, "near_contact_table.md"), TITLE, cmd, "\n\n".join(body), elapsed,
               stored=q["store"] if not data.get("quick") else None)
    return [os.path.join(outdir, "near_contact_table.md"), png]
