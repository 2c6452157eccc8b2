"""N_c,opt for the radii of Fig. 23, by the paper's procedure (Section 5.2): the
single-disk Section 5 test at radius R on 100x100 (h = 0.01, the A-region element of Table 1),
every even N_c from 0.6 to 1.7 points per element against the converged boundary-fitted
reference of that radius; N_c,opt = smallest |error| of the particle contribution. Beside it
the default rule 2 ceil(pi R / h) and the difference of the two errors, which times
(eta_r - 1) bounds what the choice can move a run's eta_r.

    .venv/bin/fdm report nc_opt_fig23

``analyse() -> data`` scans (one row of numbers per radius), its page (`reporting.pages.nc_opt_fig23`)
writes; the registry keeps the data in runs/reports/nc_opt_fig23.json and renders it
again without solving.
"""

from . import nc_convergence as NC
from fdm.scene import default_nc  # noqa: E402

NAME = "nc_opt_fig23"
RADII, GRID = (0.02, 0.025, 0.03, 0.035, 0.04), 100
CMD = ".venv/bin/fdm report nc_opt_fig23"
#: what the page quotes (`reporting.registry`): its introduction, the first paragraph above
QUOTED = {"intro": __doc__.split("\n\n")[0]}


def _radius(R, grid):
    """N_c,opt and the default N_c of radius R with the error of each."""
    rows = NC.scan(grid, NC.scan_window(R, grid), R)
    a = NC.analyse(rows, R, grid)
    d = default_nc(R, 1.0 / grid)
    ed = [r["err"] for r in rows if r["nc"] == d]
    ed = ed[0] if ed else NC.scan(grid, [d], R)[0]["err"]
    return {"R": R, "nc_opt": int(a["nc_opt"]), "err_opt": float(a["err_opt"]), "default": int(d),
            "err_default": float(ed)}


def analyse():
    """{"grid": GRID, "rows": [{R, nc_opt, err_opt, default, err_default} per radius of RADII]}."""
    rows = []
    for R in RADII:
        rows.append(_radius(R, GRID))
        r = rows[-1]
        print(f"R = {R:g}: N_c,opt {r['nc_opt']} ({100 * r['err_opt']:+.2f}%), default {r['default']} "
              f"({100 * r['err_default']:+.2f}%)", flush=True)
    return {"grid": GRID, "rows": rows}
