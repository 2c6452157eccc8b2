"""Choosing settings for an accuracy: fdm's measured error over the area fraction phi and the
resolution R/h for every setting the project offers (grid, N_c rule, particle description,
near-contact model), beside the cost and the command that measured each number, and the
recommendation per regime computed from them. The contract of the report:

    analyse() -> dict            the data (`reporting.settings_data.analyse`: stored data only, the
                                 registry's ``load`` of the report; it stays on the report side,
                                 as it reads the registry's inputs)
    render(data, out_dir[, made])  out_dir/settings.md and out_dir/settings.png, from `data` only
    headline(data) -> str        the dashboard's line (`reporting.dashboard`)

    .venv/bin/fdm report settings
"""
from __future__ import annotations

import io
import math
import os


# --------------------------------------------------------------------------- recommendation
def in_band(cell, gauge, band):
    """True when `cell` lies in the regime `band` of `gauge` (phi: (lo, hi]; gap: [lo, hi))."""
    lo, hi = band[0], band[1]
    if gauge["regime"] == "gap":
        x = cell["gap_h"]
        return x is not None and x >= lo and (hi is None or x < hi)
    x = cell["phi"]
    return x is not None and x > lo and (hi is None or x <= hi)


def option_label(o):
    nc = "" if o["nc_rule"] == "default" else f", {_nc_text(o['nc_rule'])}"
    return f"{o['description']} + {o['model']}{nc}, {o['resolution']}"


def _factor(relative, description, model):
    """The measured cost ratio of (description, model), None where not measured."""
    return next((r["ratio"] for r in relative if r["description"] == description and r["model"] == model), None)


def bound(c):
    """|error| plus the spread over the cell's configurations (0 where it has one): the error a
    user of the setting should expect at most, which the recommendation compares with a target."""
    return abs(c["err_pct"]) + (c["std_pct"] or 0.0)


def options(cells, relative):
    """The settings (description, model, N_c rule, resolution) among `cells`, each with its worst
    cell (the largest |error| + spread, the bound a user can rely on), its largest R/h, its measured
    cost ratio and the phi / gap span of its cells."""
    groups = {}
    for c in cells:
        groups.setdefault((c["description"], c["model"], c["nc_rule"], c["resolution"]), []).append(c)
    out = []
    for (desc, model, rule, res), cs in groups.items():
        w = max(cs, key=bound)
        xs = [c["phi"] if c["phi"] is not None else c["gap_h"] for c in cs]
        o = {"description": desc, "model": model, "nc_rule": rule, "resolution": res, "worst_pct": w["err_pct"],
             "worst_std_pct": w["std_pct"], "bound_pct": bound(w), "r_over_h": max(c["r_over_h"] for c in cs),
             "factor": _factor(relative, desc, model), "x_min": min(xs), "x_max": max(xs), "n_cells": len(cs),
             "sources": sorted({c["source"] for c in cs})}
        o["label"] = option_label(o)
        out.append(o)
    return out


#: how the recommendation orders settings by cost (quoted on the page)
COST_RULE = ("cheapest = the smallest R/h (at a fixed radius the element count grows as (R/h)^2), then the smallest "
             "measured cost ratio of the description and model; a setting whose cost was not measured comes last")


def cost_key(o):
    """Sort key of `COST_RULE`: (R/h, measured cost ratio or inf, label)."""
    return (round(o["r_over_h"], 2), math.inf if o["factor"] is None else o["factor"], o["label"])


def recommend(data):
    """Per gauge and regime: the cheapest setting whose worst |error| + spread there is within each
    threshold (None: no measured setting is), the most accurate one, and the number of cells."""
    out = []
    for g in data["gauges"]:
        cells = [c for c in data["cells"] if c["gauge"] == g["key"]]
        for band in g["bands"]:
            opts = options([c for c in cells if in_band(c, g, band)], data["costs"]["relative"])
            picks = {}
            for t in data["thresholds"]:
                ok = sorted((o for o in opts if o["bound_pct"] <= t), key=cost_key)
                picks[f"{t:g}"] = ok[0] if ok else None
            best = min(opts, key=lambda o: (o["bound_pct"], cost_key(o))) if opts else None
            out.append({"gauge": g["key"], "title": g["title"], "regime": band[2], "n_options": len(opts),
                        "n_cells": sum(o["n_cells"] for o in opts), "picks": picks, "best": best})
    return out


def no_setting(rec, threshold):
    """The regimes of `recommend`'s rows that hold measurements but no setting within `threshold`
    (a key of the picks, e.g. '1')."""
    return [r for r in rec if r["n_cells"] and r["picks"][threshold] is None]


def short_label(o):
    """A setting in a few words: description + model, the N_c rule where not the default, resolution."""
    nc = "" if o["nc_rule"] == "default" else f" {_nc_text(o['nc_rule'])}"
    return f"{o['description']} + {o['model']}{nc} {o['resolution']}"


def headline(data):
    """One line: per phi band, the cheapest setting within 1% on eta_r and on the square-array drag
    (its worst |error| + spread), or the best measured where none is."""
    rec = recommend(data)
    t = f"{data['thresholds'][0]:g}"
    parts = []
    for gauge, name in (("eta_r", "eta_r in A"), ("array", "square-array drag")):
        cells = []
        for r in (r for r in rec if r["gauge"] == gauge):
            p = r["picks"][t]
            if p is not None:
                cells.append(f"{r['regime']}: {short_label(p)} ({p['bound_pct']:.2f}%)")
            elif r["best"] is not None:
                cells.append(f"{r['regime']}: none (best {short_label(r['best'])}, {r['best']['bound_pct']:.2f}%)")
            else:
                cells.append(f"{r['regime']}: not measured")
        parts.append(f"{t}% on {name}: " + "; ".join(cells))
    return " | ".join(parts)


# ------------------------------------------------------------------------------------ render
def _fmt(c, foot):
    """One cell entry: signed (or rms) error in percent, +- spread, its source footnote."""
    v = f"{c['err_pct']:+.2f}%" if c["signed"] else f"{c['err_pct']:.2f}%"
    if c["std_pct"] is not None and c["n"] > 1:
        v += f" +- {c['std_pct']:.2f}"
    return f"{v}[^{foot[c['source']]}]"


def _nc_text(rule):
    """An N_c rule as the tables print it."""
    return rule if rule.startswith("N_c") else f"N_c {rule}"


def _column(c, gauge):
    """The table column of a cell: its phi band, phi, R/h or gap."""
    if gauge["columns"] == "band":
        return next(b[2] for b in gauge["bands"] if in_band(c, gauge, b))
    if gauge["columns"] == "phi":
        return f"phi {c['phi']:g}"
    if gauge["columns"] == "gap_h":
        return f"gap {c['gap_h']:g} h"
    return f"R/h {c['r_over_h']:.3g}"


def _row(c, gauge):
    """The table row of a cell: its setting, with the resolution unless the columns are R/h."""
    base = f"{c['description']} + {c['model']}"
    if gauge["columns"] != "gap_h":
        base += f", {_nc_text(c['nc_rule'])}"
    return base if gauge["columns"] == "r_over_h" else f"{base}, {c['resolution']}"


def _order(values, cells, gauge, axis):
    """Columns / rows in a stable, meaningful order."""
    if axis == "col" and gauge["columns"] == "band":
        return [b[2] for b in gauge["bands"] if b[2] in values]

    def num(v):
        c = next(c for c in cells if (_column(c, gauge) if axis == "col" else _row(c, gauge)) == v)
        if axis == "col":
            return (-c["gap_h"] if gauge["columns"] == "gap_h" else c["phi"] if gauge["columns"] == "phi" else c["r_over_h"],)
        return (c["description"] != "ring", c["description"], c["model"], c["nc_rule"], c["r_over_h"], v)
    return sorted(values, key=num)


def _gauge_table(cells, gauge, foot):
    """Markdown table of one gauge: rows = settings, columns = phi bands / phi / R/h / gaps."""
    cols = _order({_column(c, gauge) for c in cells}, cells, gauge, "col")
    rows = _order({_row(c, gauge) for c in cells}, cells, gauge, "row")
    grid = {}
    for c in sorted(cells, key=lambda c: (c["phi"] or 0, c["r_over_h"])):
        grid.setdefault((_row(c, gauge), _column(c, gauge)), []).append(c)
    L = ["| setting | " + " | ".join(cols) + " |", "|---|" + "---|" * len(cols)]
    for r in rows:
        entries = []
        for col in cols:
            cs = grid.get((r, col), [])
            if gauge["columns"] == "band":
                entries.append("<br>".join(f"{_fmt(c, foot)} (phi {c['phi']:.2f})" for c in cs) or "-")
            else:
                entries.append("<br>".join(_fmt(c, foot) for c in cs) or "-")
        label = r
        if gauge["columns"] == "phi" and "grid" in r:
            rh = [c["r_over_h"] for (rr, _), cs in grid.items() if rr == r for c in cs]
            label += f" (R/h {min(rh):.3g}-{max(rh):.3g})"
        L.append(f"| {label} | " + " | ".join(entries) + " |")
    return L


def _cost_lines(cost, foot):
    """The cost section: relative cost per setting, seconds per step and memory, h/2, single disk."""
    L = ["Relative cost of one production solve, all settings timed interleaved in one process (best of its "
         "repeats; ratio to ring + table):", "", "| setting | " + " | ".join(
             f"{n} disks: s (ratio)" for n in cost["relative"][0]["by_n"]) + " | mean ratio |",
         "|---|" + "---|" * (len(cost["relative"][0]["by_n"]) + 1)]
    for r in cost["relative"]:
        L.append(f"| {r['description']} + {r['model']} | " + " | ".join(
            f"{r['seconds'][n]:.2f} ({r['by_n'][n]:.2f})" for n in r["by_n"]) + f" | {r['ratio']:.2f}[^{foot[r['source']]}] |")
    L += ["", "Seconds per production step and memory (shared 2-core machine; runs under different load):", "",
          "| setting | disks | what | s / step | memory: peak RSS of a step [MB] (sweeps: around step 50) |",
          "|---|---|---|---|---|"]
    for r in cost["steps"]:
        s = "-" if r["seconds"] is None else f"{r['seconds']:.2f}" + (
            f" ({r['seconds_range'][0]:.2f}-{r['seconds_range'][1]:.2f})" if r.get("seconds_range") else "")
        m = "-" if r["memory_mb"] is None else f"{r['memory_mb']:.0f}" + (
            f" ({r['memory_range'][0]:.0f}-{r['memory_range'][1]:.0f})" if r.get("memory_range") else "")
        L.append(f"| ring + {r['model']} | {r['n_particles']} | {r['what']}[^{foot[r['source']]}] | {s} | {m} |")
    h2 = cost["h2"]
    L += ["", f"Halving h (R/h doubled): one solve at h/2 takes {h2['median']:.2f}x the seconds of one at h (median over "
          f"{h2['n']} production configurations, {h2['min']:.2f}-{h2['max']:.2f})[^{foot[h2['source']]}].", "",
          "Single disk (the Section 5 test), seconds of one fdm solve:", "",
          "| level | backend | error | first solve [s] | warm [s] |", "|---|---|---|---|---|"]
    for r in cost["single"]:
        warm = "-" if r["seconds_warm"] is None else f"{r['seconds_warm']:.2f}"
        first = f"{r['seconds_first']:.2f}[^{foot[r['source']]}]"
        L.append(f"| {r['level']} | {r['backend']} | {r['err_pct']:+.2f}% | {first} | {warm} |")
    return L


def _pick(o):
    if o is None:
        return "**none**"
    f = "cost not measured" if o["factor"] is None else f"x{o['factor']:.2f}"
    sd = f" +- {o['worst_std_pct']:.2f}" if o["worst_std_pct"] is not None else ""
    cells = f"{o['n_cells']} cell{'s' if o['n_cells'] > 1 else ''}"
    return f"{o['label']}: {abs(o['worst_pct']):.2f}%{sd} ({cells}, {_span(o)}; {f})"


def _span(o):
    lo, hi = o["x_min"], o["x_max"]
    return f"at {lo:.2g}" if lo == hi else f"{lo:.2g}-{hi:.2g}"


def _recommend_lines(data):
    """The recommendation table, the regimes without a setting within the first threshold and the
    regimes without a measurement."""
    rec = recommend(data)
    ts = [f"{t:g}" for t in data["thresholds"]]
    L = ["Per gauge and regime, the cheapest measured setting whose worst |error| + spread over its cells in the "
         f"regime (the error to expect at most) is within each target ({COST_RULE}); the worst cell's |error| and its "
         "spread over its configurations after +-, the phi "
         "(gap) span of its cells and its measured cost ratio (relative cost table) in brackets. A pick rests on the "
         "cells named: it is not an interpolation to other phi or R/h, and an eta_r cell is a run's mean (one "
         "configuration scatters by its +-).", "",
         "| gauge | regime | " + " | ".join(f"<= {t}%" for t in ts) + " | most accurate measured |",
         "|---|---|" + "---|" * (len(ts) + 1)]
    for r in rec:
        if r["n_cells"] == 0:
            L.append(f"| {r['gauge']} | {r['regime']} | " + " | ".join("no measurement" for _ in ts) + " | - |")
            continue
        L.append(f"| {r['gauge']} | {r['regime']} | " + " | ".join(_pick(r["picks"][t]) for t in ts)
                 + f" | {_pick(r['best'])} |")
    none, empty = no_setting(rec, ts[0]), [r for r in rec if not r["n_cells"]]
    L += ["", f"Regimes where no measured setting reaches {ts[0]}%:", ""]
    L += [f"- {r['gauge']}, {r['regime']}: best {_pick(r['best'])}" for r in none] or ["- none"]
    L += ["", "Regimes without any measurement (no stored data: nothing can be said there):", ""]
    L += [f"- {r['gauge']}, {r['regime']}" for r in empty] or ["- none"]
    return L


def _check_lines(checks):
    """Sources that measured the same setting at the same point: count and largest difference."""
    pairs = {}
    for c in checks:
        pairs.setdefault((c["gauge"], c["kept"], c["other"]), []).append(abs(c["diff_pct"]))
    if not pairs:
        return ["(no point was measured by two sources)"]
    L = ["| gauge | kept (the owner's file) | also measured in | points | largest difference [%-points] |",
         "|---|---|---|---|---|"]
    for (g, a, b), d in sorted(pairs.items()):
        L.append(f"| {g} | `{a}` | `{b}` | {len(d)} | {max(d):.2g} |")
    return L


def _settings_lines(s):
    differ = ", ".join(f"R/h {d['r_over_h']:g} (N_c,opt {d['nc_opt']}, default {d['default']})" for d in s["nc_opt_differs"])
    return [f"- grid: R/h = disk radius over element size (the Table 1 A-region element for the production runs; "
            "halving h doubles it).",
            f"- N_c rule: `default` = `fdm.scene.default_nc`, 2 ceil(density pi R/h); `N_c,opt` = the single-disk "
            f"scan's optimum (reports/nc_opt_fig23.md for the Fig. 23 radii; it differs from the default only at "
            f"{differ or 'no radius'}; where both agree the cell says `default`); `{s['paper_nc']} (the paper's)`; "
            "`round(2 pi R/h)` = the former default some production runs keep.",
            f"- particle description (`fdm.description`): named {', '.join(s['descriptions'])}; default "
            f"**{s['default_description']}**"
            + (" (the paper's ring)" if s["default_description"] == "ring" else
               " (chosen by measurement: reports/particle_description.md, Verdict; the paper's ring is `ring`)")
            + "; the other layouts are those measured by `cases.particle_description`.",
            f"- near-contact model: `none` = the paper's method; `fdm.lubrication.Lubrication(model=...)` with models "
            f"{', '.join(s['models'])}; `Lubrication()` defaults to **{s['default_model']}** (the production setting)."]


def _page(data, png):
    """The Markdown page from `data`."""
    sources = data["sources"]
    foot = {s["path"]: f"s{i + 1}" for i, s in enumerate(sources)}
    L = ["# Choosing settings for an accuracy", "",
         f"Generated by `{data['command']}` from stored report data only (no solve). fdm's measured error on "
         f"{len(data['gauges'])} gauges ({', '.join(g['key'] for g in data['gauges'])}), for every setting combination "
         "that was measured, over the area fraction phi and the resolution R/h, beside the cost of each setting and the "
         "command that measured each number (the footnote of each cell). Sign convention: **fdm minus reference**, "
         "relative to the reference (a negative error: fdm reads low); the random cell's rms is a magnitude. Errors are "
         "in percent. Where a table has '-', that setting was not measured there.", "",
         f"![error map]({os.path.basename(png)})", "", "## The settings", "", *_settings_lines(data["settings"]), ""]
    for g in data["gauges"]:
        cells = [c for c in data["cells"] if c["gauge"] == g["key"]]
        L += [f"## {g['title']}", "", f"Measured: {g['what']}. Error: `{g['error']}`.", ""]
        L += _gauge_table(cells, g, foot) if cells else ["(no stored measurement)"]
        L.append("")
    L += ["## Cost", "", *_cost_lines(data["costs"], foot), "", "## Recommendation per regime", "",
          *_recommend_lines(data), "", "## Sources that measured the same point", "", *_check_lines(data["cross_checks"]),
          "", "## Regenerate", "", f"This page: `{data['command']}`. The sources (each number's footnote) and the "
          "command that regenerates each:", ""]
    for cmd in dict.fromkeys(s["command"] for s in sources):
        L.append(f"- `{cmd}`: " + ", ".join(f"`{s['path']}`" for s in sources if s["command"] == cmd))
    L.append("")
    for s in sources:
        by = f"; measured by `{s['measured_by']}`" if s["measured_by"] else ""
        L.append(f"[^{foot[s['path']]}]: `{s['path']}` (report {s['report']}): `{s['command']}`{by}")
    return "\n".join(L) + "\n"


def _style(data):
    """Colour per (description, model): the named descriptions each their own, the other measured
    layouts grey; the same in every panel."""
    import matplotlib

    named = set(data["settings"]["descriptions"])
    keys = sorted({(c["description"], c["model"]) for c in data["cells"] if c["description"] in named},
                  key=lambda k: (k[0] != "ring", k))
    cmap = matplotlib.colormaps["tab10"]
    colour = {k: cmap(i % 10) for i, k in enumerate(keys)}
    return lambda c: colour.get((c["description"], c["model"]), "0.7"), colour


def _marker_of(g):
    """What the marker shows in a panel: the N_c rule where the x axis is R/h, else the resolution."""
    return "nc_rule" if g["x"] == "r_over_h" else "resolution"


def _axes_format(ax, signed):
    """Symmetric-log error axis with plain percent labels, the +-1% band shaded."""
    from matplotlib.ticker import FixedLocator, FuncFormatter

    if signed:
        ax.set_yscale("symlog", linthresh=1.0, linscale=0.6)
        ticks = [-100, -10, -5, -2, -1, 0, 1, 2, 5, 10, 100, 1000]
        ax.axhspan(-1.0, 1.0, color="0.88", zorder=0)
        ax.axhline(0.0, color="k", lw=0.5)
    else:
        ax.set_yscale("log")
        ticks = [0.1, 0.5, 1, 2, 5, 10, 100]
        ax.set_ylim(bottom=min(ax.get_ylim()[0], 0.5))
        ax.axhspan(ax.get_ylim()[0], 1.0, color="0.88", zorder=0)
    lo, hi = ax.get_ylim()
    ax.yaxis.set_major_locator(FixedLocator([t for t in ticks if lo <= t <= hi]))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}%"))
    ax.yaxis.set_minor_locator(FixedLocator([]))


def _panel(ax, cells, g, colour_of):
    """One gauge: error against its x axis, one line per table row (setting), markers by the
    resolution (or the N_c rule), a legend of the markers."""
    from matplotlib.lines import Line2D

    x, what = g["x"], _marker_of(g)
    kinds = sorted({c[what] for c in cells})
    marker = {k: "osD^v<>phX*8d"[i % 13] for i, k in enumerate(kinds)}
    groups = {}
    for c in cells:
        groups.setdefault(_row(c, g), []).append(c)
    for _, cs in sorted(groups.items(), key=lambda kv: colour_of(kv[1][0]) != "0.7"):   # grey first, below
        cs = sorted(cs, key=lambda c: c[x])
        grey = colour_of(cs[0]) == "0.7"
        ax.plot([c[x] for c in cs], [c["err_pct"] for c in cs], "-", lw=0.5 if grey else 0.9, color=colour_of(cs[0]),
                alpha=0.6 if grey else 0.9)
        for c in cs:
            ax.plot(c[x], c["err_pct"], marker[c[what]], ms=3.5, color=colour_of(c), alpha=0.6 if grey else 0.95)
    _axes_format(ax, bool(cells) and cells[0]["signed"])
    if x == "gap_h":
        ax.set_xscale("log")
        ax.invert_xaxis()
    ax.set_xlabel({"phi": "phi", "r_over_h": "R/h", "gap_h": "surface gap / h"}[x])
    ax.set_ylabel("fdm - reference" if cells and cells[0]["signed"] else "rms error")
    ax.set_title(g["title"], fontsize=9)
    ax.legend(handles=[Line2D([], [], color="0.3", ls="", marker=marker[k], label=_nc_text(k) if what == "nc_rule" else k)
                       for k in kinds], fontsize=5.5, ncol=2, loc="best", framealpha=0.7)


def _figure(data):
    """PNG bytes of the error map: one panel per gauge, the colour legend in the last."""
    from ._common import pyplot
    from matplotlib.lines import Line2D

    plt = pyplot()
    colour_of, colour = _style(data)
    fig, axes = plt.subplots(2, 3, figsize=(17, 9.5))
    for ax, g in zip(axes.flat, data["gauges"]):
        _panel(ax, [c for c in data["cells"] if c["gauge"] == g["key"]], g, colour_of)
    leg = axes.flat[-1]
    leg.axis("off")
    handles = [Line2D([], [], color=v, lw=2, label=f"{k[0]} + {k[1]}") for k, v in colour.items()]
    handles.append(Line2D([], [], color="0.7", lw=2, label="other measured layouts (grey)"))
    leg.legend(handles=handles, ncol=2, fontsize=8, loc="center", title="colour: description + near-contact model\n"
               "marker: resolution (R/h panels: N_c rule)\ngrey band: within 1%", title_fontsize=8)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    return buf.getvalue()


def render(data, out_dir, made=None):
    """out_dir/settings.md and out_dir/settings.png from `data` (nothing else is read); both are
    written whole together (`fdm.outputs.write_many`). Returns the paths."""
    from fdm.outputs import write_many

    md, png = os.path.join(out_dir, "settings.md"), os.path.join(out_dir, "settings.png")
    write_many([(png, _figure(data)), (md, _page(data, png).encode("utf-8"))], binary=True)
    return [md, png]
