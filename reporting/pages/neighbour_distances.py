"""The page of the closest-neighbour distances of Fig. 21 under four definitions (the study:
`cases.neighbour_distances`, which reads the positions of the run folders):
reports/neighbour_distances.md."""
import os

from fdm.outputs import write_whole


def headline(data):
    """The one-sided component distances of each run against the paper's."""
    out, paper = [], data["quoted"]["paper"]
    for run in data["runs"]:
        r = next((r for r in run["rows"] if r["definition"] == "one-sided component"), None)
        if r is not None:
            out.append(f"{run['name']} {r['mean'][0]:.4f} / {r['mean'][1]:.4f}")
    return ("one-sided component, horizontal / vertical: " + ", ".join(out) + f" (paper {paper[0]} / {paper[1]})") if out else None


def render(data, out_dir, made):
    """<out_dir>/neighbour_distances.md from `load`'s data; returns the path."""
    paper = data["quoted"]["paper"]
    L = ["# Closest-neighbour distances under four definitions (Fig. 21)\n",
         f"Command: `{made.command}` (positions of every checkpoint in the run folders). Mean over the stored "
         "configurations (steps >= 100 for runs that store positions from the start) of the per-configuration "
         "mean over particles with centre in A; +- the blocking standard error over configurations. "
         f"Paper: horizontal {paper[0]}, vertical {paper[1]}.\n",
         "Definitions (`fdm.production.region.neighbour_distances`): 'two-sided' = closest centre within "
         "+-45 degrees of the axis on either side (the series' d_h, d_v); 'one-sided' = only to the right / above; "
         "'component' = the x (y) component |dx| (|dy|) instead of the centre distance; "
         "'one-sided component' = both.\n",
         "| run | configurations | steps | definition | horizontal | vertical | h / v |", "|---|---|---|---|---|---|---|"]
    for run in data["runs"]:
        if not run["rows"]:
            L.append(f"| {run['name']} | 0 | - | (no positions.npz yet) | | | |")
        for r in run["rows"]:
            m, se = r["mean"], r["se"]
            L.append(f"| {run['name']} | {r['n']} | {r['steps'][0]}-{r['steps'][1]} | {r['definition']} | "
                     f"{m[0]:.4f} +- {se[0]:.4f} | {m[1]:.4f} +- {se[1]:.4f} | {m[0] / m[1]:.3f} |")
    L += ["", f"The paper's ratio h / v is {paper[0] / paper[1]:.3f}."]
    out = os.path.join(out_dir, "neighbour_distances.md")
    write_whole(out, "\n".join(L) + "\n")
    return [out]
