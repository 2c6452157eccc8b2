"""N_c,opt for the radii of Fig. 23, by the paper's procedure (Section 5.2): the
single-disk Section 5 test at radius R on 100x100 (h = 0.01, the A-region element of Table 1),
every even N_c from 0.6 to 1.7 points per element against the converged boundary-fitted
reference of that radius; N_c,opt = smallest |error| of the particle contribution. Beside it
the default rule 2 ceil(pi R / h) and the difference of the two errors, which times
(eta_r - 1) bounds what the choice can move a run's eta_r.

The page of that scan (the study: `cases.nc_opt_fig23`; the paragraph above is the page's
introduction, as it is the study's)."""
import os

from fdm.outputs import write_whole

#: the study's radii (tests read them to make data of the study's shape)
RADII = (0.02, 0.025, 0.03, 0.035, 0.04)
#: the study's introduction (the first paragraph of its docstring, and of this one)
INTRO = __doc__.split("\n\n")[0]
FROM_STUDY = {"INTRO": "__doc__.split('\\n\\n')[0]", "RADII": "RADII", "_row_line": "_row_line"}


def _row_line(grid, r):
    return (f"| {r['R']:g} | {r['R'] * grid:g} | {r['nc_opt']} | {100 * r['err_opt']:+.2f}% | {r['default']} | "
            f"{100 * r['err_default']:+.2f}% | {100 * (r['err_default'] - r['err_opt']):+.2f}% |")


def headline(data):
    """N_c,opt against the default N_c per radius, with the error of each."""
    return "R: N_c,opt (error) / default (error): " + ", ".join(
        f"{r['R']:g}: {r['nc_opt']} ({100 * r['err_opt']:+.2f}%) / {r['default']} ({100 * r['err_default']:+.2f}%)"
        for r in data["rows"])


def render(data, out_dir, made):
    """<out_dir>/nc_opt_fig23.md from `analyse`'s data (the wall time is not printed in it)."""
    cmd = made.command
    L = ["# N_c,opt for the Fig. 23 radii (single disk, 100x100, h = 0.01)\n", f"Command: `{cmd}`\n",
         INTRO.replace("\n", " ") + "\n",
         "| R | R/h | N_c,opt | err at N_c,opt | default 2 ceil(pi R/h) | err at default | default - opt |",
         "|---|---|---|---|---|---|---|"]
    L += [_row_line(data["grid"], r) for r in data["rows"]]
    out = os.path.join(out_dir, "nc_opt_fig23.md")
    write_whole(out, "\n".join(L) + "\n")
    return [out]
