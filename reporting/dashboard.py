"""reports/README.md, the validation dashboard, and `fdm report --list`, both from the registry
(`reporting.registry`): every report with its headline numbers (read from its own outputs), its
inputs, its cost from scratch and the command that regenerates it."""
from __future__ import annotations

import csv
import json
import os
import re

from .registry import REPORTS, ROOT, ordered
from fdm.outputs import write_whole

PAGE = os.path.join("reports", "README.md")


def _json(path):
    p = os.path.join(ROOT, path)
    if not os.path.exists(p):
        return None
    with open(p) as f:
        return json.load(f)


def _production_accuracy():
    a = _json("reports/production_accuracy.json")
    if not a:
        return None
    return (f"eta_r in A, fdm - reference: {100 * a['eta_r_relative_error']:+.2f}% +- "
            f"{100 * a['eta_r_relative_error_std']:.2f}% over {a['eta_r_A_configurations']} configurations; by phi band: "
            + ", ".join(f"{100 * b['mean']:+.2f}% (phi {b['phi_min']:.2f}-{b['phi_max']:.2f})" for b in a["eta_r_by_phi"]))


def _radius_accuracy():
    a = _json("reports/radius_accuracy.json")
    if not a:
        return None
    runs = sorted(a["runs"], key=lambda r: r["phi"])
    return "eta_r in A error per run: " + ", ".join(
        f"{100 * r['eta_r_A']:+.1f}% (phi {r['phi']:.2f})" for r in runs)


def _sweep(folder):
    def read():
        p = os.path.join(ROOT, folder, "results.csv")
        if not os.path.exists(p):
            return None
        with open(p) as f:
            rows = list(csv.DictReader(f))
        done = [r for r in rows if r["stopped"] == "True" or int(r["steps"]) >= 2000]
        if not rows:
            return None
        lo, hi = min(rows, key=lambda r: float(r["phi"])), max(rows, key=lambda r: float(r["phi"]))
        return (f"{len(done)} of {len(rows)} runs finished; eta_r {float(lo['eta_r']):.3f} at phi {float(lo['phi']):.3f} "
                f"to {float(hi['eta_r']):.3f} at phi {float(hi['phi']):.3f}")
    return read


def _performance():
    p = _json("benchmarks/baselines/production_step.json")
    s = _json("reports/symbolic_reuse_150.json")
    out = []
    if p:
        out.append("production step, fixed-fluid / METIS-each-step: " + ", ".join(
            f"{r['ratio']:.2f} ({r['n_particles']} disks)" for r in p["runs"]))
    if s:
        best = max((r for r in s["patches"] if r["k"] > 1), key=lambda r: r["speedup"])
        out.append(f"padded-pattern symbolic reuse: best {best['speedup']:.2f}x (k = {best['k']}): not shipped")
    return "; ".join(out) or None


def _particle_description():
    from .particle_description import headline

    return headline()


HEADLINES = {"production_accuracy": _production_accuracy, "radius_accuracy": _radius_accuracy,
             "viscosity_curve": _sweep("runs/viscosity_curve"), "viscosity_curve_table": _sweep("runs/viscosity_curve_table"),
             "performance": _performance, "particle_description": _particle_description}
_SKIP = re.compile(r"^(Command|Regenerate|Run|Written|Generated|!\[|\||#|`)", re.I)


def headline(report):
    """The report's headline numbers: its ``headline(data)`` (`reporting.registry`) of what is
    stored, or a reader of its outputs here, else the first line of its page that states a number
    (a percentage or an equality); None if nothing is on disk."""
    from .registry import data_of, missing, resolve

    if report.headline is not None and not missing(report):
        h = resolve(report.headline)(data_of(report)[0])
        if h:
            return h
    if report.name in HEADLINES:
        h = HEADLINES[report.name]()
        if h:
            return h
    page = report.page or next((o for o in report.outputs if o.endswith(".md")), None)
    if page is None:
        there = [o for o in report.outputs if os.path.exists(os.path.join(ROOT, o))]
        return f"(a figure / data file: {', '.join(there)})" if there else None
    p = os.path.join(ROOT, page)
    if not os.path.exists(p):
        return None
    with open(p) as f:
        lines = [re.sub(r"\s+", " ", ln.strip()) for ln in f]
    text = [ln for ln in lines if ln and not _SKIP.match(ln)]
    pick = next((ln for ln in text if re.search(r"\d(\.\d+)?\s*%|= ?[-+]?\d", ln)), text[0] if text else None)
    if pick is None:
        return None
    return pick if len(pick) <= 220 else pick[:217] + "..."


def listing(names=None):
    """`fdm report --list [NAME ...]`: the reports `names` (default: every one) in dependency
    order; a name the registry does not hold is a SceneError (`reporting.registry.ordered`)."""
    L = []
    for r in ordered(names):
        how = "stored" if r.stored else "computed"
        L.append(f"{r.name}  [{how}; from scratch {r.cost}]  {r.about}")
        L.append(f"    outputs: {', '.join(r.outputs)}")
        if r.inputs:
            L.append(f"    inputs:  {', '.join(r.inputs)}")
        if r.after:
            L.append(f"    after:   {', '.join(r.after)}")
        L.append(f"    make:    {r.command(not r.stored)}" + (f"   (recompute: {r.command(True)})" if r.stored and r.solve else ""))
    return "\n".join(L)


def write():
    """reports/README.md from the registry and the reports on disk."""
    L = ["# Reports: the validation dashboard", "",
         "Generated by `.venv/bin/fdm report --all` (or any `fdm report NAME`) from `reporting/registry.py`; do not "
         "edit. Each report below: what it shows, its headline numbers as they stand in its own files, what it reads, "
         "and how to make it again. 'stored': regenerated from the run folders and stored solves in seconds; "
         "'computed': `fdm report NAME --solve` recomputes it (the cost is the from-scratch time on 2 cores). "
         "Reports are listed in dependency order (a report after the ones whose JSON it reads).", "",
         "| report | what | headline | inputs | make | from scratch |", "|---|---|---|---|---|---|"]
    for r in ordered():
        page = next((o for o in r.outputs if o.endswith(".md")), r.outputs[0])
        link = f"[{r.name}]({os.path.relpath(page, 'reports')})"
        h = headline(r) or "(not generated yet)"
        ins = "<br>".join(f"`{i}`" for i in r.inputs) or "-"
        make = f"`{r.command()}`" if r.stored else f"`{r.command(True)}`"
        L.append(f"| {link} | {r.about} | {h.replace('|', '/')} | {ins} | {make} | {r.cost} |")
    path = os.path.join(ROOT, PAGE)
    write_whole(path, "\n".join(L) + "\n")
    return path


__all__ = ["REPORTS", "headline", "listing", "write"]
