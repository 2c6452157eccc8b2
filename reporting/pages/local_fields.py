"""The page of Fig. 3, local fields on the positive x-axis (the study: `cases.local_fields`)."""
from __future__ import annotations

import csv

from fdm.outputs import write_whole

from . import _common as C

TITLE = "Fig. 3: local fields on the positive x-axis"


def headline(data):
    """The largest speed error on y = 0 and the surface pressure of both solvers."""
    return (f"max |u| error on y = 0: {data['speed_err_max']:.2e}; surface pressure fdm {data['p_surface_fdm']:.4f}, "
            f"reference {data['p_surface_ref']:.4f}")


def render(data, outdir, made):
    """<outdir>/local_fields.md, its figure and the fields on y = 0 as CSV; returns the paths."""
    q, (cmd, elapsed) = data["quoted"], made
    grid, nc, R, main_tol = q["grid"], q["nc"], q["radius"], q["main_tol"]
    plt = C.pyplot()
    x = data["x"]
    path_csv = f"{outdir}/local_fields.csv"

    def rows(fh):
        w = csv.writer(fh)
        w.writerow(["x", "speed_fdm", "p_fdm", "speed_ref", "p_ref"])
        for row in zip(x, data["speed_fdm"], data["p_fdm"], data["speed_ref"], data["p_ref"]):
            w.writerow([f"{v:.10g}" for v in row])

    write_whole(path_csv, rows, newline="")
    fig, ax = plt.subplots(1, 3, figsize=(15, 4))
    sub = slice(None, None, max(1, len(x) // 125))
    for a, key, lab in ((ax[0], "speed", "|u|"), (ax[1], "p", "p"), (ax[2], "p", "p (zoom)")):
        a.plot(x, data[f"{key}_ref"], "k-", lw=1.2, label="reference (bfm)")
        a.plot(x[sub], data[f"{key}_fdm"][sub], "o", mfc="none", ms=4, label=f"fdm {grid}x{grid}, N_c = {nc}")
        a.axvline(R, color="0.5", ls="--", lw=0.8)
        a.set(xlabel="x (y = 0)", ylabel=lab)
    d = data["departure"][main_tol]
    ax[2].axvline(R + d, color="C3", ls=":", lw=1, label=f"departure ({100 * main_tol:.0f}%): {d:.4f}")
    ax[2].set_xlim(0.0, 0.15)
    png = C.save(fig, f"{outdir}/local_fields.png", axes=ax)
    lo, hi = data["p_inside_range"]
    body = [
        f"fdm {grid}x{grid} (h = {data['h']}), N_c = {nc}; reference = bfm P4, h_surface = R/8 (the converged level). "
        f"{len(x)} points on y = 0, 0 <= x < 0.5. Data: `local_fields.csv` (reference NaN inside the particle).",
        "![local fields](local_fields.png)",
        C.md_table(["quantity", "value", "paper"], [
            *[(f"departure distance from the surface, abs(dp) > {100 * t:.0f}% of abs(p_ref(R))",
               f"{data['departure'][t]:.4f} ({data['departure'][t] / data['h']:.2f} h)", "~0.01" if t == main_tol else "")
              for t in q["tols"]],
            ("p on the surface: reference / fdm", f"{data['p_surface_ref']:.4f} / {data['p_surface_fdm']:.4f}",
             "bfm minimum on the surface, fdm goes up"),
            ("fdm p inside the particle (min .. max)", f"{lo:.4f} .. {hi:.4f}", "not constant, not zero"),
            ("max abs(p_fdm - p_ref) for x > 0.2", C.sci(data["far"]), "both ~0 far away"),
            ("max abs(speed_fdm - speed_ref) / max speed_ref, outside", C.sci(data["speed_err_max"]), "matches"),
            ("max speed_fdm inside the particle", C.sci(data["speed_inside_max"]), "~0 (fixed particle)"),
        ]),
    ]
    return [C.write_md(f"{outdir}/local_fields.md", TITLE, cmd, "\n\n".join(body), elapsed), png, path_csv]
