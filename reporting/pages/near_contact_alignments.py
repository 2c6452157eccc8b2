"""The page of the free pair at four grid alignments (the study: `cases.near_contact_alignments`,
whose docstring's first paragraph is the page's introduction, ``data["quoted"]["intro"]``)."""
import os

from fdm.outputs import write_whole


def _row_line(names, row):
    """The table row of one gap and alignment."""
    e = row["errors"]
    return f"| {row['gap']:g} | {row['angle']} | {row['offset']} | " + " | ".join(f"{100 * e[n]:+.1f}%" for n in names) + " |"


def headline(data):
    """The worst |error| of each setting over the gaps and alignments."""
    return f"free pair R/h {data['radius'] * data['grid']:g}, worst |separation velocity error| over gaps and alignments: " + \
        ", ".join(f"{n} {100 * max(abs(r['errors'][n]) for r in data['rows']):.1f}%" for n in data["names"])


def render(data, out_dir, made):
    """<out_dir>/near_contact_alignments_r<R/h>.md from `analyse`'s data (the wall time is not
    printed in it; the command is the regenerate line); returns the path."""
    cmd = made.command
    r_h, names = data["radius"] * data["grid"], data["names"]
    L = [f"# Free pair at four grid alignments, R/h = {r_h:g}\n",
         f"Regenerate: `{cmd}`\n", " ".join(data["quoted"]["intro"].split()) + "\n",
         "| gap / h | angle | offset / h | " + " | ".join(names) + " |", "|---|---|---|" + "---|" * len(names)]
    L += [_row_line(names, row) for row in data["rows"]]
    path = os.path.join(out_dir, f"near_contact_alignments_r{r_h:g}.md")
    write_whole(path, "\n".join(L) + "\n")
    return [path]
