"""Fig. 23 by both methods side by side: the paper's method
(`cases/viscosity_curve.toml`) and the table near-contact model (`cases/viscosity_curve_table.toml`),
point by point (same disks, radius, seeds and time step), raw and corrected for each method's own
fixed-grid error (`reports/radius_accuracy.json` / `reports/radius_accuracy_table.json`, through
`reporting.viscosity_fits.analyse`), each corrected curve fitted (Krieger-Dougherty, exponential),
and the paper's footnote 1 tested: "using a repulsion force ... the bulk stress is hardly
affected: the difference is within the statistical fluctuations". Here the near-contact model
plays the repulsion's part; the difference of eta_r between the methods per point is given in
combined SEs (raw: the runs' blocking SEs; corrected: with the spreads of the two corrections).

The page of Fig. 23 by both methods side by side, reports/viscosity_curve_compare.md and .png
(the data: `reporting.viscosity_curve_compare.load`, which reads both sweeps' run folders through
the sweep's analysis, `reporting.viscosity_fits`; the sweeps it names come with that data,
``data["quoted"]``). The first paragraph is the page's introduction.
"""
from __future__ import annotations

import os

import numpy as np

#: the page's introduction (the first paragraph of this docstring)
INTRO = __doc__.split("\n\n")[0]


def _cell(p, k, fmt):
    return fmt.format(p[k]) if p and k in p and np.isfinite(p[k]) else "-"


def _labels(data):
    """The labels of the two sweeps: the paper's method's, the table model's."""
    return tuple(lab for lab, _ in data["quoted"]["sweeps"])


def _table(rows, labels):
    P, T = labels
    L = ["| disks | R | phi (paper / table) | eta_r paper +- SE | eta_r table +- SE | systematic paper / table "
         "| corrected paper | corrected table | table - paper [combined SE] raw | corrected | overlaps per step "
         "paper / table | closest approach [h] paper / table | steps paper / table |", "|---" * 13 + "|"]
    for row in rows:
        p, t = row[P], row[T]
        sys_ = " / ".join(f"{100 * pt['sys']:+.2f}% +- {100 * pt['sys_sd']:.2f}%" if pt and "sys" in pt else "-" for pt in (p, t))
        cor = [f"{pt['eta_c']:.3f} +- {pt['se_c']:.3f}" if pt and "eta_c" in pt else "-" for pt in (p, t)]
        d = f"{row['diff']:+.3f} [{row['diff_se']:+.1f}]" if "diff" in row else "-"
        dc = f"{row['diff_c']:+.3f} [{row['diff_c_se']:+.1f}]" if "diff_c" in row else "-"
        L.append(f"| {row['key'][0]} | {row['key'][1]:g} | {_cell(p, 'phi', '{:.3f}')} / {_cell(t, 'phi', '{:.3f}')} | "
                 + " | ".join(f"{pt['eta_r']:.3f} +- {pt['se']:.3f}" + ("" if pt["done"] else " (running)") if pt else "-" for pt in (p, t))
                 + f" | {sys_} | {cor[0]} | {cor[1]} | {d} | {dc} | {_cell(p, 'overlaps', '{:.1f}')} / "
                 f"{_cell(t, 'overlaps', '{:.1f}')} | {_cell(p, 'closest', '{:+.3f}')} / {_cell(t, 'closest', '{:+.3f}')} | "
                 f"{p['steps'] if p else '-'} / {t['steps'] if t else '-'} |")
    return L


def _plot(data, path):
    from . import _common as C

    plt = C.pyplot()
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
    for lab, m in zip(_labels(data), ("o", "s")):
        pts = [r[lab] for r in data["rows"] if r[lab]]
        for k, (key, se, title) in enumerate((("eta_r", "se", "raw"), ("eta_c", "se_c", "corrected for the fixed grid"))):
            have = [p for p in pts if key in p]
            if have:
                ax[k].errorbar([p["phi"] for p in have], [p[key] for p in have], yerr=[p[se] for p in have], fmt=m,
                               mfc="none" if lab.startswith("table") else None, capsize=3, label=lab)
            ax[k].set(xlabel=r"$\phi$ in A", ylabel=r"$\eta_r$", title=title)
    for a_ in ax:
        x = np.linspace(0, 0.45, 50)
        a_.plot(x, 1 + 2 * x, "k:", lw=1, label="Einstein 1 + 2 phi")
    return C.save(fig, path, axes=ax)


def headline(data):
    """The corrected Krieger-Dougherty phi_m of each method."""
    import re

    out = []
    for lab in _labels(data):
        kd_ = next((f for f in data["fits"][lab]["corrected"] if f.startswith("KD")), None)
        m = kd_ and re.search(r"phi_m = ([0-9.]+ \+- [0-9.]+)", kd_)
        out.append(f"{lab} {m.group(1) if m else '-'}")
    return "fitted phi_m (KD, fixed-grid error removed): " + ", ".join(out)


def render(data, out_dir, made=None):
    """<out_dir>/viscosity_curve_compare.md and .png from `load`'s data; returns the paths."""
    cmd, labels = made.command, _labels(data)
    path_md, path_png = (os.path.join(out_dir, "viscosity_curve_compare" + e) for e in (".md", ".png"))
    _plot(data, path_png)
    fits = data["fits"]
    L = ["# Fig. 23 by both methods: the paper's and the table near-contact model", "",
         f"Produced by `{cmd}` from the run folders and each method's stored fixed-grid error.", "",
         " ".join(INTRO.split()), "", f"![both curves]({os.path.basename(path_png)})", "",
         f"## Point by point (`{cmd}`)", "", *_table(data["rows"], labels), "",
         "Systematic: fdm - reference of eta_r in A for the run (measured on its own configurations, or interpolated "
         "in phi; see each curve's report); corrected = eta_r / (1 + systematic), its SE with the systematic's "
         "spread. A '(running)' point is not finished: its numbers will move.", "",
         f"## Fits (`{cmd}`; finished points only)", ""]
    for lab in labels:
        L += [f"- {lab}, raw: " + "; ".join(fits[lab]["raw"]),
              f"- {lab}, corrected: " + ("; ".join(fits[lab]["corrected"]) or "- (no correction measured)")]
    L += [f"- table model with the paper-method dilute points: " + ("; ".join(fits[labels[1]].get("with_dilute", []))
                                                                    or "- (not yet: the short table runs must agree and two table points must be finished)")]
    L += ["", f"## The dilute points (`{cmd}`)", "", *_dilute_lines(data.get("dilute", []), data["quoted"]["dilute"]), "",
          _footnote(data["rows"], labels), ""]
    with open(path_md, "w") as f:
        f.write("\n".join(L) + "\n")
    return [path_md, path_png]


def _dilute_lines(dilute, sweep_file):
    if not dilute:
        return [f"The short table runs (`.venv/bin/fdm sweep {sweep_file}`) are not on disk yet."]
    L = [f"Short table-model runs (`.venv/bin/fdm sweep {sweep_file}`) against the paper-method runs of the same disks "
         "and radius: if every one agrees within 2 combined SEs, the paper-method dilute points stand for the table "
         "curve too (the fits above).", "",
         "| disks | R | steps | eta_r table +- SE | eta_r paper +- SE | table - paper [combined SE] | overlaps per step table / paper |",
         "|---|---|---|---|---|---|---|"]
    for d in dilute:
        L.append(f"| {d['n']} | {d['radius']:g} | {d['steps']}/{d['target']} | {d['eta_r']:.4f} +- {d['se']:.4f} | "
                 f"{d['paper']:.4f} +- {d['paper_se']:.4f} | {d['diff']:+.4f} [{d['diff_se']:+.1f}] | "
                 f"{d['overlaps']:.2f} / {d['paper_overlaps']:.2f} |")
    return L


def _footnote(rows, labels):
    both = [r for r in rows if "diff" in r and r[labels[0]]["done"] and r[labels[1]]["done"]]
    if not both:
        return ("Footnote 1 (the repulsion hardly changes the bulk stress): not testable yet, no point is finished "
                "by both methods.")
    raw = [abs(r["diff_se"]) for r in both]
    cor = [abs(r["diff_c_se"]) for r in both if "diff_c_se" in r]
    return (f"Footnote 1 (the repulsion hardly changes the bulk stress) over {len(both)} point(s) finished by both: "
            f"|table - paper| is {', '.join(f'{x:.1f}' for x in raw)} combined SEs raw"
            + (f", {', '.join(f'{x:.1f}' for x in cor)} corrected" if cor else "")
            + f"; {sum(x > 2 for x in raw)} raw point(s) beyond 2 SE.")
