"""Free pair in elongation at four grid alignments: separation velocity error of fdm
without correction, with the cutoff model, with the table model and with the table model without
its drive term, against the boundary-fitted reference (P3, R/10). Alignments 15 degrees offset
(0.23, -0.31) h and 60 degrees offset (0.4, 0.1) h are not in the near-contact table.

The page of that study (the study: `cases.near_contact_alignments`; the paragraph above is the
page's introduction, as it is the study's)."""
import os

from fdm.outputs import write_whole

#: the study's introduction (the first paragraph of its docstring, and of this one)
INTRO = __doc__.split("\n\n")[0]
FROM_STUDY = {"INTRO": "__doc__.split('\\n\\n')[0]", "_row_line": "_row_line"}


def _row_line(names, row):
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
         f"Regenerate: `{cmd}`\n", " ".join(INTRO.split()) + "\n",
         "| gap / h | angle | offset / h | " + " | ".join(names) + " |", "|---|---|---|" + "---|" * len(names)]
    L += [_row_line(names, row) for row in data["rows"]]
    path = os.path.join(out_dir, f"near_contact_alignments_r{r_h:g}.md")
    write_whole(path, "\n".join(L) + "\n")
    return [path]
