"""The page of the N_c,opt scan at the radii of Fig. 23 (the study: `cases.nc_opt_fig23`, whose
docstring's first paragraph is the page's introduction, ``data["quoted"]["intro"]``)."""
import os

from fdm.outputs import write_whole


def _row_line(grid, r):
    """The table row of one radius."""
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
         data["quoted"]["intro"].replace("\n", " ") + "\n",
         "| R | R/h | N_c,opt | err at N_c,opt | default 2 ceil(pi R/h) | err at default | default - opt |",
         "|---|---|---|---|---|---|---|"]
    L += [_row_line(data["grid"], r) for r in data["rows"]]
    out = os.path.join(out_dir, "nc_opt_fig23.md")
    write_whole(out, "\n".join(L) + "\n")
    return [out]
