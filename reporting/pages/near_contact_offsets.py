"""The page of the grid-offset scan of the free pair in elongation at R/h = 10, gap 4 h (the
study: `cases.near_contact_offsets`): reports/near_contact_offsets.md and .png."""
from __future__ import annotations

import os

import numpy as np

from . import _common as C


def _cell_summary(rows, cell_offsets, weights):
    """The sentence on the cell average and range over the uniform grid of offsets (`cell_offsets`
    along x and y, with their trapezoid `weights`)."""
    wt = {(x, y): wx * wy for x, wx in zip(cell_offsets, weights) for y, wy in zip(cell_offsets, weights)}
    cell = [r for r in rows if tuple(r["offset"]) in wt]
    w = np.array([wt[tuple(r["offset"])] for r in cell])
    off = np.array([r["off"] for r in cell])
    tab = np.array([r["table"] for r in cell])
    return (f"Over the uniform {len(cell_offsets)}x{len(cell_offsets)} grid of offsets (cell average with trapezoid weights, "
            f"which by the mirror symmetries is the average over all positions): paper's method "
            f"{C.pct(w @ off)}, range {C.pct(off.min())} .. {C.pct(off.max())}; table model {C.pct(w @ tab)}, "
            f"range {C.pct(tab.min())} .. {C.pct(tab.max())}, |error| <= 5% at {int(np.sum(np.abs(tab) <= 0.05))} "
            f"of {len(cell)}.")


def _plot(rows, q, out_dir):
    """<out_dir>/near_contact_offsets.png: the error along the x and the y offsets (``q``: the
    study's quoted constants); returns the path."""
    plt = C.pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    xs = sorted([r for r in rows if r["offset"][1] == 0.0], key=lambda r: r["offset"][0])
    ys = sorted([r for r in rows if r["offset"][0] == 0.0], key=lambda r: r["offset"][1])
    for sel, lab, k in ((xs, "x", 0), (ys, "y", 1)):
        o = [r["offset"][k] for r in sel]
        ax.plot(o, [100 * r["off"] for r in sel], "o-", label=f"paper's method, offset along {lab}")
        ax.plot(o, [100 * r["table"] for r in sel], "s--", label=f"table model, offset along {lab}")
    ax.axhspan(-5, 5, color="0.9")
    ax.set(xlabel="midpoint offset / h", ylabel="separation velocity error [%]",
           title=f"R/h = {q['radius'] * q['grid']:g}, gap {q['gap']:g} h: grid-offset dependence")
    return C.save(fig, os.path.join(out_dir, "near_contact_offsets.png"), [ax])


def headline(data):
    """The error range over the offsets, paper's method and table model."""
    off, tab = [r["off"] for r in data["rows"]], [r["table"] for r in data["rows"]]
    return (f"separation velocity error over {len(off)} offsets: paper's method {C.pct(min(off))} .. {C.pct(max(off))}, "
            f"table model {C.pct(min(tab))} .. {C.pct(max(tab))}")


def render(data, out_dir, made):
    """<out_dir>/near_contact_offsets.md and .png from `analyse`'s data; returns the paths."""
    cmd, elapsed = made
    rows, q = data["rows"], data["quoted"]
    R, grid = q["radius"], q["grid"]
    lines = [f"Free pair R = {R} on {grid}x{grid} (R/h = {R * grid:g}), gap {q['gap']:g} h, line of centres along x, "
             f"eps = {q['eps']}; reference separation velocity {data['v_ref']:.5f} (bfm P3, R/10, centred). "
             "Offset = the pair's midpoint in units of h from the node it sits on in `cases/near_contact` "
             "(0, 0 is the alignment of the near-contact targets).",
             C.md_table(["midpoint offset (x, y) / h", "paper's method", "table model"],
                        [[f"({r['offset'][0]:g}, {r['offset'][1]:g})", C.pct(r["off"]), C.pct(r["table"])]
                         for r in rows]),
             _cell_summary(rows, q["cell"], q["weights"]),
             "The error changes continuously with the offset (it is not a singular point of the node-centred "
             "position): the grid's resistance depends on where the surfaces lie in their elements, and the "
             "node-centred position, with the line of centres on a grid line, is the least resisted one. "
             "A table in (gap/h, R/h) holds the mean over alignments; the spread around it is the part of the "
             "fixed-grid error it cannot remove."]
    png = _plot(rows, q, out_dir)
    lines.append(f"![offsets]({os.path.basename(png)})")
    md = C.write_md(os.path.join(out_dir, "near_contact_offsets.md"),
                    "Near contact at R/h = 10, gap 4 h: the grid-offset dependence", cmd, "\n\n".join(lines), elapsed)
    return [md, png]
