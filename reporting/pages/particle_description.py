"""The particle descriptions side by side on every gauge of `cases.particle_description`:
reports/particle_description.md and .png, from the data of that study (``load_all`` reads
runs/particle_description/*.json, ``analyse`` measures what is missing first); ``render`` writes
the page and the figure from that data alone.

    .venv/bin/fdm report particle_description            render from the store
    .venv/bin/fdm report particle_description --solve    measure what is missing first
"""
from __future__ import annotations

import os

import numpy as np

from . import _common as C

#: the densest Fig. 23 run (225 disks, R 0.035)
DENSE = "n_particles225_radius0.035"
#: the free pair's target with the table model (near-contact dynamics)
PAIR_TARGET = 0.05

#: accuracy targets of a particle description: (label, gauge reader, bound)
TARGETS = (
    ("array R/h 6, phi <= 0.3: 1%", lambda d: _arr_max(d, "6", (0.05, 0.1, 0.2, 0.3)), 0.01),
    ("array R/h 6, phi 0.4: 3%", lambda d: _arr_max(d, "6", (0.4,)), 0.03),
    ("array R/h 3, phi <= 0.2: 2%", lambda d: _arr_max(d, "3", (0.05, 0.1, 0.2)), 0.02),
    ("array R/h 3, phi 0.3: 5%", lambda d: _arr_max(d, "3", (0.3,)), 0.05),
    ("random cell rms, grid 100: 3%", lambda d: d["random"]["100"]["rms"] if "random" in d else None, 0.03),
    ("Section 5, 50x50: 1%", lambda d: _s5(d, "50"), 0.01),
    ("Section 5, 100x100: 1%", lambda d: _s5(d, "100"), 0.01),
    ("snapshots, worst run mean: 1%", lambda d: _snap(d)[0], 0.01),
    ("snapshots, worst snapshot: 2%", lambda d: _snap(d)[1], 0.02),
    ("free pair with the table model, R/h 3, 5, 10, gaps 4-0.1 h: 5%", lambda d: _pair_max(d), PAIR_TARGET),
)


def _arr_max(d, rh, phis):
    if "array" not in d:
        return None
    a = d["array"]["by_r_over_h"]
    return max(abs(a[str(p)][rh]["err"]) for p in phis)


def _s5(d, g):
    return abs(d["section5"][g]["err"]) if "section5" in d else None


def by_run(snaps, key="err"):
    """{run name: (mean, std, n)} of the snapshot errors."""
    out = {}
    for s in snaps:
        out.setdefault(s["name"], []).append(s[key])
    return {k: (float(np.mean(v)), float(np.std(v, ddof=1)) if len(v) > 1 else 0.0, len(v)) for k, v in out.items()}


def _snap(d):
    """(worst run mean, worst snapshot) with the table model where measured (for the paper's ring:
    its stored table solves, as the runs were made), else without one."""
    snaps, key = d.get("snapshots_table"), "err"
    if not snaps and d["layout"]["name"] == "ring" and d.get("snapshots"):
        snaps, key = d["snapshots"], "err_table"
    snaps = snaps or d.get("snapshots")
    if not snaps:
        return None, None
    runs = by_run(snaps, key)
    return max(abs(m) for m, _, _ in runs.values()), max(abs(s[key]) for s in snaps)


def _pair_max(d):
    rows = d.get("pairs_table")
    if not rows:
        return None
    return max(abs(p["err_n"]) for p in rows if round(p["r_over_h"], 6) in (3.0, 5.0, 10.0))


def _f(x, pct=True):
    if x is None:
        return "-"
    return f"{100 * x:+.2f}%" if pct else f"{x:.3g}"


def _layout_lines(data):
    L = ["| layout | inner-ring depths [h] | inner density | ring density | ring inset [h] | retraction band | min R/h | "
         "points of a disk at R/h 3 (ring + interior) |", "|---|---|---|---|---|---|---|---|"]
    for d in data:
        lay, band = d["layout"], _desc(d["layout"]).band
        n_in = _interior_at(lay, 3.0)
        L.append(f"| {lay['name']} | {', '.join(f'{x:g}' for x in lay['depths']) or '-'} | {lay['density']:g} | "
                 f"{lay['ring_density']:g} | {lay['inset']:g} | {band_text(band)} | "
                 f"{lay['min_r_over_h']:g} | {_ring_at(lay, 3.0)} + {n_in} |")
    return L


def band_text(band):
    """max(a h, b R), and the crowded band after it where the band has one."""
    out = f"max({band.h:g} h, {band.radius:g} R)"
    return out if band.crowded is None else out + f"; crowded {band_text(band.crowded)}"


def _desc(lay):
    from fdm.description import Description

    return Description(**lay)


def _ring_at(lay, r_h):
    from fdm.scene import default_nc

    return default_nc(r_h, 1.0, lay["ring_density"])


def _interior_at(lay, r_h):
    return int(sum(_desc(lay).inner_counts(r_h, 1.0)[1]))


def target_values(d):
    """[(label, value or None where not measured, bound)] of the acceptance targets for one layout."""
    out = []
    for label, get, bound in TARGETS:
        try:
            v = get(d)
        except KeyError:
            v = None
        out.append((label, v, bound))
    return out


def _target_lines(data):
    L = ["| layout | " + " | ".join(t[0] for t in TARGETS) + " |", "|---|" + "---|" * len(TARGETS)]
    for d in data:
        cells = ["-" if v is None else f"{100 * v:.2f}% {'yes' if v <= bound else '**no**'}"
                 for _, v, bound in target_values(d)]
        L.append(f"| {d['layout']['name']} | " + " | ".join(cells) + " |")
    return L


def _section5_lines(data):
    L = ["| layout | 50x50 (R/h 2.5) | 100x100 (R/h 5) | 200x200 (R/h 10) | exact strain 50 | exact strain 100 | "
         "rotation spread (50x50, 6 angles) |", "|---|---|---|---|---|---|---|"]
    for d in data:
        s, e, r = d.get("section5", {}), d.get("exact", {}), d.get("rotation")
        L.append(f"| {d['layout']['name']} | " + " | ".join(_f(s[g]["err"]) if g in s else "-" for g in ("50", "100", "200"))
                 + " | " + " | ".join(_f(e[g]["err"]) if g in e else "-" for g in ("50", "100"))
                 + f" | {_f(r['spread']) if r else '-'} |")
    return L


def _array_lines(data, rh, phis):
    L = [f"| layout | " + " | ".join(f"phi {p:g}" for p in phis) + " |", "|---|" + "---|" * len(phis)]
    for d in data:
        if "array" not in d:
            continue
        a = d["array"]["by_r_over_h"]
        L.append(f"| {d['layout']['name']} | " + " | ".join(_f(a[str(p)][rh]["err"]) for p in phis) + " |")
    return L


def _grid_lines(data, phis):
    L = ["| layout | grid | " + " | ".join(f"phi {p:g}" for p in phis) + " |", "|---|---|" + "---|" * len(phis)]
    for d in data:
        if "array" not in d:
            continue
        a = d["array"]["by_grid"]
        for g in ("50", "100", "200"):
            cells = [_f(a[str(p)][g]["err"]) if g in a[str(p)] else "-" for p in phis]
            L.append(f"| {d['layout']['name']} | {g} | " + " | ".join(cells) + " |")
    return L


def _random_lines(data):
    L = ["| layout | grid 50 (R/h 2.3): rms / max / cell total | grid 100 (R/h 4.6): rms / max / cell total |", "|---|---|---|"]
    for d in data:
        if "random" not in d:
            continue
        r = d["random"]
        L.append(f"| {d['layout']['name']} | " + " | ".join(
            f"{100 * r[g]['rms']:.2f}% / {100 * r[g]['max']:.2f}% / {_f(r[g]['total'])}" for g in ("50", "100")) + " |")
    return L


def _pair_lines(data):
    rhs = sorted({round(p["r_over_h"], 6) for d in data for p in d.get("pairs", [])})
    L = ["| layout | model | " + " | ".join(f"R/h {r:g}: max abs (at gap)" for r in rhs) + " |",
         "|---|---|" + "---|" * len(rhs)]
    for d in data:
        for key, model in (("pairs", "none"), ("pairs_table", "table")):
            if key not in d:
                continue
            cells = []
            for r in rhs:
                rows = [p for p in d[key] if round(p["r_over_h"], 6) == r]
                w = max(rows, key=lambda p: abs(p["err_n"])) if rows else None
                cells.append(f"{100 * abs(w['err_n']):.1f}% ({w['gap_h']:g} h)" if w else "-")
            L.append(f"| {d['layout']['name']} | {model} | " + " | ".join(cells) + " |")
    return L


def _snapshot_lines(data):
    names = [f"n_particles{n}_radius{R:g}" for n, R in ((225, 0.035), (150, 0.04), (150, 0.035), (225, 0.03), (150, 0.03),
                                                      (225, 0.025), (150, 0.025), (225, 0.02), (150, 0.02))]
    L = ["| layout | " + " | ".join(n.replace("n_particles", "").replace("_radius", " / R ") for n in names)
         + " | worst snapshot |", "|---|" + "---|" * (len(names) + 1)]
    rows = [(d["layout"]["name"] + " (no model)", d["snapshots"], "err") for d in data if "snapshots" in d]
    rows += [(d["layout"]["name"] + " + its table model", d["snapshots_table"], "err") for d in data
             if "snapshots_table" in d]
    ring = next((d for d in data if d["layout"]["name"] == "ring" and "snapshots" in d), None)
    if ring is not None:
        rows.insert(0, ("ring + table model (the runs)", ring["snapshots"], "err_table"))
    for label, snaps, key in rows:
        runs = by_run(snaps, key)
        cells = [f"{100 * runs[n][0]:+.2f}% +- {100 * runs[n][1]:.2f}" if n in runs else "-" for n in names]
        L.append(f"| {label} | " + " | ".join(cells) + f" | {100 * max(abs(s[key]) for s in snaps):.2f}% |")
    return L


def _dynamic_lines(data):
    """The dynamic cross-check's trajectories stepped by fdm with each layout, against the stored
    remeshed reference: the largest position difference over the largest displacement."""
    rows = [(d["layout"]["name"] + label, d[key]) for key, label in (("dynamic", " (no model)"),
                                                                  ("dynamic_table", " + its table model"))
            for d in data if key in d]
    if not rows:
        return ["Not measured yet (`--gauges dynamic,dynamic_table`)."]
    L = ["| layout | pair through near contact | five disks |", "|---|---|---|"]
    L += [f"| {label} | " + " | ".join(f"{100 * g[k]['rel_diff']:.2f}% ({g[k]['n_steps']} steps)" for k in ("pair", "five"))
          + " |" for label, g in rows]
    return L


def _concentrated_lines(data):
    """The concentrated cross-check stepped by fdm with each layout and its table model, against the
    stored remeshed reference: eta_r of the box and the position difference at the end."""
    rows = [(d["layout"]["name"] + " + its table model", d["concentrated_table"]) for d in data
            if "concentrated_table" in d]
    if not rows:
        return ["Not measured yet (`--gauges concentrated_table`)."]
    ring = rows[0][1]["ring_stored"]
    L = ["| layout | steps | eta_r of the box vs reference (mean over the steps) | position difference / R at the end: "
         "max / median | steps with an overlap | s / step |", "|---|---|---|---|---|---|"]
    for label, g in [("ring + table, as stored (reports/concentrated_crosscheck.md)", ring)] + rows:
        L.append(f"| {label} | {g['steps']} | {100 * g['eta_err']:+.2f}% | {g['end_max']:.3f} / {g['end_median']:.3f} | "
                 f"{g['steps_overlap']} | {g['s_per_step']:.2f} |")
    return L


def _config_lines(data, studies):
    """eta_r in A of the 12 + 21 stored production / radius-accuracy configurations, per layout
    and study: mean +- std and the worst configuration; the paper's method as stored beside."""
    rows = [(d["layout"]["name"] + " (no model)", d["configs"], "err") for d in data if "configs" in d]
    rows += [(d["layout"]["name"] + " + its table model", d["configs_table"], "err") for d in data if "configs_table" in d]
    if not rows:
        return ["Not measured yet (`--gauges configs,configs_table`)."]
    ring = next((d["configs"] for d in data if d["layout"]["name"] == "ring" and "configs" in d), None)
    if ring is not None:
        rows.insert(0, ("paper's method as stored (its own N_c)", ring, "err_stored_paper"))
    L = ["| layout | " + " | ".join(f"{s} (mean +- std, worst)" for s in studies) + " |",
         "|---|" + "---|" * len(studies)]
    for label, cfgs, key in rows:
        stats = _study_stats(cfgs, key)
        cells = [f"{100 * stats[st][0]:+.2f}% +- {100 * stats[st][1]:.2f}, {100 * stats[st][2]:.2f}% ({stats[st][3]})"
                 if st in stats else "-" for st in studies]
        L.append(f"| {label} | " + " | ".join(cells) + " |")
    return L


def _study_stats(cfgs, key="err"):
    """{study: (mean, std, worst |error|, count)} of the stored configurations' errors ``key``."""
    out = {}
    for st in dict.fromkeys(c["study"] for c in cfgs):
        e = np.array([c[key] for c in cfgs if c["study"] == st])
        out[st] = (e.mean(), e.std(ddof=1), np.abs(e).max(), e.size)
    return out


#: per-disk attribution: bins of the smallest gap / h and of the number of neighbours closer than 0.5 h
GAP_BINS, NEAR_BINS = ((0.0, 0.25), (0.25, 1.0), (1.0, 1e9)), ((0, 0), (1, 1), (2, 2), (3, 99))


def _disk_lines(data, runs, pool_phi):
    """Per-disk stresslet errors of the layouts' snapshots at phi in A >= `pool_phi` and of the
    runs' own solves (``runs``: `_stored_run_disks`)."""
    rows = []
    for d in data:
        for key, label, err in (("snapshots", "no model", "stresslet_err"), ("snapshots_table", "table model", "stresslet_err")):
            snaps = [s for s in d.get(key, []) if err in s and s["phi_A"] >= pool_phi]
            if snaps:
                rows.append((f"{d['layout']['name']} ({label})", snaps, err))
    if runs:
        rows.insert(0, ("ring (table model, as the runs)", runs, "stresslet_err"))
    if not rows:
        return ["(no per-disk stresslet errors stored yet)"]
    heads = [f"gap {lo:g}-{hi:g} h" if hi < 1e8 else f"gap >= {lo:g} h" for lo, hi in GAP_BINS] + \
            [f"{lo} neighbours" if lo == hi else f">= {lo} neighbours" for lo, hi in NEAR_BINS]
    L = [f"Mean signed error of each disk's stresslet deviator along the reference's, over the mean |reference| "
         f"(disks of the snapshots at phi in A >= {pool_phi}; neighbours: surface gap below 0.5 h); the number of disks in brackets.\n",
         "| setting | " + " | ".join(heads) + " |", "|---|" + "---|" * len(heads)]
    for label, snaps, err in rows:
        e = np.concatenate([s[err] for s in snaps])
        g = np.concatenate([s["gap_over_h"] for s in snaps])
        nb = np.concatenate([s["near_05h"] for s in snaps])
        masks = [(g >= lo) & (g < hi) for lo, hi in GAP_BINS] + [(nb >= lo) & (nb <= hi) for lo, hi in NEAR_BINS]
        L.append(f"| {label} | " + " | ".join(f"{100 * e[m].mean():+.2f}% ({int(m.sum())})" if m.any() else "-"
                                              for m in masks) + " |")
    return L


def _cost_lines(c, command):
    if c is None:
        return ["(not measured yet: `" + command + " --cost --layouts ...`)"]
    L = [f"Best of {c['repeat']} solves per setting, all timed in one process, interleaved "
         f"(`{command} --cost --layouts NAME,...`; 2-core machine, wall seconds of the step's solve).\n",
         "| configuration | setting | multipliers | unknowns | interior points | seconds | x ring + table |",
         "|---|---|---|---|---|---|---|"]
    for r in c["rows"]:
        L.append(f"| {r['n']} disks ({r['snapshot'].split('_step')[1]}) | {r['layout']} | {r['n_lambda']} | {r['n_unknowns']} | "
                 f"{r['n_interior']} | {r['seconds']:.2f} | {r['ratio']:.2f} |")
    return L


def _plot(data, path, phis):
    plt = C.pyplot()
    fig, ax = plt.subplots(1, 4, figsize=(17, 4.2))
    phis = np.array(phis)
    for i, d in enumerate(data):
        name, col = d["layout"]["name"], f"C{i % 10}"        # one colour per layout in every panel
        if "array" in d:
            for k, rh in enumerate(("3", "6")):
                a = d["array"]["by_r_over_h"]
                ax[k].plot(phis, [100 * a[str(p)][rh]["err"] for p in phis], "o-", ms=3, color=col, label=name)
        if "section5" in d:
            g = np.array([50, 100, 200])
            ax[2].plot(0.05 * g, [100 * d["section5"][str(x)]["err"] for x in g], "o-", ms=3, color=col, label=name)
        for key, mark, lab in (("snapshots", "o", ""), ("snapshots_table", "x", " + table")):
            if key in d:
                s = d[key]
                ax[3].plot([x["phi_A"] for x in s], [100 * x["err"] for x in s], mark, ms=3, color=col, label=name + lab)
        if d["layout"]["name"] == "ring" and "snapshots" in d:
            s = d["snapshots"]
            ax[3].plot([x["phi_A"] for x in s], [100 * x["err_table"] for x in s], "x", ms=3, color="k", label="ring + table (the runs)")
    for a, t, xl in zip(ax, ("square array, R/h 3", "square array, R/h 6", "Section 5 test (single disk)",
                             "Fig. 23 snapshots, eta_r in A"), ("phi", "phi", "R/h", "phi in A")):
        a.axhline(0, color="k", lw=0.6)
        a.set_title(t, fontsize=10)
        a.set_xlabel(xl)
        a.set_ylabel("fdm error against the reference [%]")
    for a in ax[:2]:
        a.set_ylim(-30, 10)
    ax[2].set_xscale("log")
    return C.save(fig, path, axes=ax[:4])


def missed_targets(d):
    """["label (value%)"] of the acceptance targets one stored layout misses."""
    return [f"{label} ({100 * v:.2f}%)" for label, v, bound in target_values(d) if v is not None and v > bound]


def worst_ratio(d):
    """(largest error / target over the acceptance targets, its label) of one stored layout: how
    far it is from meeting all of them (below 1: it meets every target)."""
    return max((v / bound, label) for label, v, bound in target_values(d) if v is not None)


def targets_met(d):
    """(met, measured) of the acceptance targets for one stored layout."""
    vals = [v <= bound for _, v, bound in target_values(d) if v is not None]
    return sum(vals), len(vals)


def headline(data):
    """One line: the acceptance targets each layout measured on every gauge meets, and the
    densest Fig. 23 run's eta_r error with the production model (``data``: `load`'s)."""
    data = data["layouts"]
    full = [d for d in data if targets_met(d)[1] == len(TARGETS)]
    if not full:
        return None
    parts = [f"{d['layout']['name']} {targets_met(d)[0]}/{len(TARGETS)}" for d in full]
    out = "targets met: " + ", ".join(parts)
    for d in full:
        snaps = d.get("snapshots_table")
        if snaps:
            out += f"; densest run ({DENSE}) with the table model: {d['layout']['name']} {100 * by_run(snaps)[DENSE][0]:+.2f}%"
    ring = next((d for d in data if d["layout"]["name"] == "ring" and "snapshots" in d), None)
    if ring:
        out += f", ring {100 * by_run(ring['snapshots'], 'err_table')[DENSE][0]:+.2f}%"
    return out


def _verdict_lines(data):
    """Which layout meets most targets, what it misses, and the library's default."""
    from fdm.description import DEFAULT

    full = [d for d in data if targets_met(d)[1] == len(TARGETS)]
    if not full:
        return ["(no layout measured on every gauge yet)"]
    best = max(full, key=lambda d: targets_met(d)[0])
    missed = missed_targets(best)
    L = [f"- Measured on every gauge: {', '.join(d['layout']['name'] + f' {targets_met(d)[0]}/{len(TARGETS)}' for d in full)} "
         f"targets met. Most: **{best['layout']['name']}**; it misses {'; '.join(missed) or 'none'}.",
         *_production_lines(full, DEFAULT)]
    ring = next((d for d in full if d["layout"]["name"] == "ring"), None)
    if ring is not None and best is not ring and "snapshots_table" in best:
        runs, base = by_run(best["snapshots_table"]), by_run(ring["snapshots"], "err_table")
        worse = [n for n in runs if abs(runs[n][0]) > abs(base[n][0])]
        phi = {s["name"]: s["phi_A"] for s in best["snapshots_table"]}
        dilute = [n for n in runs if phi[n] < 0.3]

        def span(r):
            v = [100 * r[n][0] for n in dilute]
            return f"{min(v):+.1f}% to {max(v):+.1f}%"

        better = sorted((n for n in runs if n not in worse), key=lambda n: -phi[n])
        L.append(f"- With the table near-contact model (the production setting), {best['layout']['name']} is worse than "
                 f"the paper's ring on {len(worse)} of {len(runs)} Fig. 23 runs (its systematic is {span(runs)} on the runs "
                 f"below phi 0.3, where the ring's is {span(base)}) and better on {', '.join(better) or 'none'}; without "
                 f"the model its densest run is {100 * by_run(best['snapshots'])[DENSE][0]:+.2f}%, with it "
                 f"{100 * runs[DENSE][0]:+.2f}% (band {band_text(_desc(best['layout']).band)}).")
    return L


def _production_summary(d, ring=False):
    """(worst run mean, worst snapshot, {study: (mean, std, worst)}) of eta_r in A with the table
    model: the layout's own table gauges, or (``ring``) the runs' stored ring + table solves."""
    snaps, key = (d["snapshots"], "err_table") if ring else (d["snapshots_table"], "err")
    stats = _study_stats(d["configs_table"])
    runs = by_run(snaps, key)
    return max(abs(r[0]) for r in runs.values()), max(abs(s[key]) for s in snaps), {k: stats[k] for k in sorted(stats)}


def _production_lines(full, default):
    """The most accurate layout in the production setting (the table model; by its worst Fig. 23
    run mean) against the paper's ring as the runs solved it, and why the default is what it is."""
    cands = [d for d in full if "snapshots_table" in d and "configs_table" in d]
    ring = next((d for d in full if d["layout"]["name"] == "ring" and "configs_table" in d), None)
    mine = next((d for d in cands if d["layout"]["name"] == default), None)
    if not cands or ring is None or mine is None:
        return [f"- The library's default description is **{default}** (`fdm.description.DEFAULT`)."]
    best = min(cands, key=lambda d: _production_summary(d)[0])

    def text(summary):
        run, snap, st = summary
        return (f"worst run mean {100 * run:.2f}%, worst snapshot {100 * snap:.2f}%; "
                + "; ".join(f"{k} {100 * m:+.2f}% +- {100 * sd:.2f} (worst {100 * w:.2f}%)" for k, (m, sd, w, _) in st.items()))

    L = [f"- In the production setting (each layout with its own near-contact table), eta_r in A is closest to the "
         f"reference with **{best['layout']['name']}**: {text(_production_summary(best))}. The paper's ring with its "
         f"table (the runs): {text(_production_summary(ring, ring=True))}."]
    pairs = [(a, b) for (label, a, _), (_, b, _) in zip(target_values(mine), target_values(ring))
             if a is not None and b is not None]
    closer = sum(a < b for a, b in pairs)
    runs, base = by_run(mine["snapshots_table"]), by_run(ring["snapshots"], "err_table")
    run_closer = sum(abs(runs[n][0]) < abs(base[n][0]) for n in runs)
    pick = min(full, key=lambda d: worst_ratio(d)[0])
    (r_mine, at_mine), (r_ring, at_ring) = worst_ratio(mine), worst_ratio(ring)
    rule = ("the layout whose largest error relative to its target is the smallest over the "
            f"{len(TARGETS)} targets" if pick is mine else
            f"not the layout with the smallest largest error relative to its target ({pick['layout']['name']})")
    L.append(f"- The library's default description is **{default}** (`fdm.description.DEFAULT`): {rule}, "
             f"{r_mine:.2f} times its target at worst ({at_mine}), where the paper's ring is {r_ring:.2f} times "
             f"({at_ring}). It is closer to the reference than the ring on {closer} of the {len(pairs)} target gauges "
             f"(the static ones measured without a near-contact model) and on {run_closer} of {len(runs)} Fig. 23 runs "
             f"with its table ({text(_production_summary(mine))}); its free pair with the table model errs by "
             f"{100 * _pair_max(mine):.2f}% (the ring: {100 * _pair_max(ring):.2f}%). It meets "
             f"{targets_met(mine)[0]} of the targets (the ring: {targets_met(ring)[0]}); missed: "
             f"{'; '.join(missed_targets(mine)) or 'none'}. The cases that reproduce the paper keep the paper's ring, pinned in "
             "their files.")
    return L


def _variant_lines(data, reset, describe, gauges, order):
    """Layouts that differ only in the fields of ``reset`` (field -> a common value), compared
    within each such group: the first member by ``order(layout)`` that has every gauge measured
    is the base, and each other measured member gets one line, ``describe(layout, base)`` and
    each of ``gauges`` ((label, reader of a layout's data)) of the base -> of the member."""
    def values(d):
        try:
            return [get(d) for _, get in gauges]
        except (KeyError, TypeError):        # a gauge not measured
            return None

    groups = {}
    for d in data:
        groups.setdefault(_desc({**d["layout"], "name": "x", **reset}), []).append(d)
    L = []
    for members in groups.values():
        measured = [d for d in sorted(members, key=lambda d: order(d["layout"])) if values(d) is not None]
        for d in measured[1:]:
            b = measured[0]
            cells = [f"{label} {100 * x:+.2f}% -> {100 * y:+.2f}%" for (label, _), x, y in zip(gauges, values(b), values(d))]
            L.append(f"  - {describe(d['layout'], b['layout'])}: " + ", ".join(cells) + ".")
    return L


def _inset_lines(data):
    """What an inset ring (R - inset h) changes against the same layout on the circle."""
    L = _variant_lines(data, {"inset": 0.0}, lambda lay, base: f"{lay['name']} (the ring of {base['name']} at R - "
                       f"{lay['inset']:g} h instead of R - {base['inset']:g} h)",
                       (("Section 5 on 50x50", lambda d: d["section5"]["50"]["err"]),
                        ("array R/h 6 phi 0.3", lambda d: d["array"]["by_r_over_h"]["0.3"]["6"]["err"]),
                        ("densest Fig. 23 run (no model)", lambda d: by_run(d["snapshots"])[DENSE][0])),
                       order=lambda lay: lay["inset"])
    return ["- An inset ring removes the single disk's excess and takes more from every dense gauge:", *L] if L else []


def _band_lines(data):
    """What a narrower retraction band (with the table measured for it) changes."""
    def band(lay):
        b = _desc(lay).band
        return f"max({b.h:g} h, {b.radius:g} R)"

    L = _variant_lines(data, {"retract": None, "retract_radius": None},
                       lambda lay, base: f"{lay['name']} (band {band(lay)} instead of {band(base)}, each with its table)",
                       (("densest Fig. 23 run", lambda d: by_run(d["snapshots_table"])[DENSE][0]),
                        ("worst snapshot", lambda d: max(abs(s["err"]) for s in d["snapshots_table"])),
                        ("free pair's worst error", lambda d: _pair_max(d))),
                       order=lambda lay: -_desc(lay).band.h)
    return ["- A narrower retraction band holds more of a disk beside its close neighbours and lets the grid's "
            "near-contact resistance depend on the alignment again:", *L] if L else []


def _crowded_lines(data):
    """What a crowded band changes against the layouts of its two bands alone (`fdm.description.Band.crowded`):
    the free pair of the wide one, the dense configurations of the narrow one."""
    by_name = {d["layout"]["name"]: d for d in data}
    gauges = (("densest Fig. 23 run", lambda d: by_run(d["snapshots_table"])[DENSE][0]),
              ("worst run mean", lambda d: _snap(d)[0]), ("worst snapshot", lambda d: _snap(d)[1]),
              ("free pair's worst error", _pair_max),
              ("production_accuracy worst", lambda d: _study_stats(d["configs_table"])["production_accuracy"][2]),
              ("radius_accuracy worst", lambda d: _study_stats(d["configs_table"])["radius_accuracy"][2]))
    L = []
    for d in data:
        desc = _desc(d["layout"])
        if desc.band.crowded is None:
            continue
        try:
            mine = [get(d) for _, get in gauges]
            sib = [(s.name, [get(by_name[s.name]) for _, get in gauges])
                   for s in (desc.sibling(desc.band.alone), desc.sibling(desc.band.crowded))]
        except (KeyError, TypeError):          # a gauge or a sibling not measured
            continue
        cells = [f"{label} {100 * v:+.2f}% ({sib[0][0]} {100 * sib[0][1][k]:+.2f}%, {sib[1][0]} {100 * sib[1][1][k]:+.2f}%)"
                 for k, ((label, _), v) in enumerate(zip(gauges, mine))]
        L.append(f"  - {desc.name} (band {band_text(desc.band)}): " + ", ".join(cells) + ".")
    return ["- A crowded band keeps the wide band for an isolated pair and the narrow one where a disk has a second "
            "close neighbour (each band's table, blended with the crowding), against the two layouts of its bands alone:",
            *L] if L else []


def render(all_data, out_dir, made=None):
    """<out_dir>/particle_description.md and .png from `load`'s data; returns the paths."""
    data, q = all_data["layouts"], all_data["quoted"]
    phis = list(q["bie_phis"])
    md, png = (os.path.join(out_dir, "particle_description" + e) for e in (".md", ".png"))
    _plot(data, png, phis)
    cmd, solve = ".venv/bin/fdm report particle_description", f"{q['command']} [--layouts NAME,...] [--gauges G,...]"
    L = ["# Particle descriptions: the paper's ring against a held interior\n",
         f"Rendered by `{cmd}` from runs/particle_description/*.json; measured by `{solve}`.\n",
         " ".join(q["intro"].split()) + "\n",
         f"![errors]({os.path.basename(png)})\n", "## Verdict\n", *_verdict_lines(data), *_inset_lines(data), *_band_lines(data),
         *_crowded_lines(data), "",
         "## Layouts\n",
         *_layout_lines(data),
         "\n## The acceptance targets (absolute errors; yes = met)\n", *_target_lines(data),
         "\n## Single disk: the Section 5 test, the exact strain solution, rotation\n", *_section5_lines(data),
         "\n## Square array: drag against the boundary-integral values, at R/h 3\n", *_array_lines(data, "3", phis),
         "\n## ... at R/h 6\n", *_array_lines(data, "6", phis), "\n## ... at R/h 10\n", *_array_lines(data, "10", phis),
         "\n## ... on fixed grids (R/h = grid sqrt(phi / pi))\n", *_grid_lines(data, phis),
         "\n## Random periodic cell (30 disks, phi 0.2): per-disk force error over the mean force\n", *_random_lines(data),
         "\n## Free pair near contact (no near-contact model): separation-velocity error, gaps 4 h to 0.1 h\n",
         *_pair_lines(data),
         "\n## Fig. 23 snapshots: eta_r in A against P3, per run (mean +- std over its snapshots)\n",
         *_snapshot_lines(data), "\n## Fig. 23 snapshots per disk: stresslet errors by gap and by close neighbours\n",
         *_disk_lines(data, all_data["run_disks"], q["pool_phi"]),
         "\n## Stored production and radius-accuracy configurations: eta_r in A against P3 (fdm only)\n",
         *_config_lines(data, list(q["config_studies"])),
         "\n## Dynamic cross-check: fdm's trajectories against the reference remeshed every step\n",
         *_dynamic_lines(data),
         "\n## Concentrated cross-check: 30 disks in a strip, 200 steps, against the reference remeshed every step\n",
         *_concentrated_lines(data), "\n## Cost of a production solve\n", *_cost_lines(all_data["cost"], q["command"]), ""]
    from fdm.outputs import write_whole

    write_whole(md, "\n".join(L) + "\n")
    return [md, png]
