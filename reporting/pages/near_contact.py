"""The page of the near-contact case, a free pair at gaps 4 h to 0.1 h without and with the
lubrication correction (the study: `cases.near_contact`)."""
from __future__ import annotations

from . import _common as C

TITLE = "Near contact: a free pair at gaps 4 h to 0.1 h, without and with the lubrication correction"


_ROW_HEAD = ["grid", "gap/h", "ref U2-U1 along", "ref across", "along off", "along on", "along series",
             "along table", "across table", "across off", "across on", "omega off", "omega on", "particle xx off",
             "particle xx on", "particle xx table", "lub. part xx", "fdm on [s]"]


def summary(rows, angles, targets):
    """Worst |error| of U2-U1 (along at 0 and 90 degrees, across at 45) over the gaps, per
    (R/h, angle of `angles`) and setting, against the target of that R/h (`targets`: R/h -> the
    worst |error| of the table model the study accepts)."""
    out = []
    for r_h in sorted({r["radius"] * r["grid"] for r in rows}):
        for angle in angles:
            sel = [r for r in rows if abs(r["radius"] * r["grid"] - r_h) < 1e-9 and r["angle"] == angle]
            if not sel:
                continue
            key = "err_t" if angle == 45.0 else "err_n"
            worst = {k: max(abs(r[k][key]) for r in sel) for k in ("off", "on", "series", "table")}
            target = targets.get(round(r_h, 6))
            if target is not None and angle == 45.0:
                target = 0.10
            ok = "-" if target is None else ("yes" if worst["table"] <= target else "no")
            out.append((f"{r_h:g}", f"{sel[0]['radius']} on {sel[0]['grid']}x{sel[0]['grid']}", f"{angle:g}",
                        "along" if key == "err_n" else "across", *(f"{100 * worst[k]:.1f}%" for k in worst),
                        "-" if target is None else f"{100 * target:g}%", ok))
    return C.md_table(["R/h", "R on grid", "angle", "U2-U1", "off", "on (cutoff)", "series", "table", "target",
                       "table meets it"], out)


def _plot(plt, rows, radii, angles, grids, outdir):
    """Error of U2 - U1 against the gap, one panel per (R, angle), off / on / table per grid."""
    fig, axes = plt.subplots(len(radii), len(angles), figsize=(4.2 * len(angles), 3.4 * len(radii)),
                             squeeze=False)
    for i, radius in enumerate(radii):
        for j, angle in enumerate(angles):
            ax = axes[i, j]
            for k, grid in enumerate(grids):
                sel = sorted((r for r in rows if (r["radius"], r["angle"], r["grid"]) == (radius, angle, grid)),
                             key=lambda r: r["gap_h"])
                if not sel:
                    continue
                gh = [r["gap_h"] for r in sel]
                key = "err_n" if angle != 45.0 else "err_t"
                ax.plot(gh, [100 * r["off"][key] for r in sel], "--o", color=f"C{k}", mfc="none",
                        label=f"{grid}x{grid} off")
                ax.plot(gh, [100 * r["on"][key] for r in sel], "-s", color=f"C{k}", label=f"{grid}x{grid} on")
                ax.plot(gh, [100 * r["table"][key] for r in sel], "-.D", color=f"C{k}", ms=4,
                        label=f"{grid}x{grid} table")
            ax.axhspan(-5, 5, color="0.9")
            ax.axhline(0, color="k", lw=0.8)
            ax.set_xscale("log")
            ax.set_yscale("symlog", linthresh=10)
            comp = "along" if angle != 45.0 else "across"
            ax.set(xlabel="gap / h", ylabel=f"error of U2-U1 {comp} [%]", title=f"R = {radius}, {angle:g} deg")
            ax.legend(fontsize=6)
    return C.save(fig, f"{outdir}/near_contact.png")


def _settings_lines(data, rows, radii, angles, grids):
    """The settings paragraph, the worst-error summary and the beta calibration."""
    from fdm.lubrication import Lubrication, cutoff_gap

    q = data["quoted"]
    lub = Lubrication(model="cutoff")
    cuts = ", ".join(f"{cutoff_gap(lub, r / 2, 1.0 / g) * g:.2f} h ({g}x{g}, R = {r})" for r in radii for g in grids)
    return [f"Correction settings (`fdm.lubrication.Lubrication(model='cutoff')`): cut-off by the rule of "
            f"`fdm.lubrication.cutoff_gap` with beta = {lub.grid_resistance:g}: {cuts}; cap at "
            f"gap {lub.min_gap} a*, tangential modes {'on' if lub.tangential else 'off'}. Reference: bfm "
            f"P{q['ref']['order']}, h_surface = R/{q['ref']['divisor']}, gap refined to gap/2. 'off' = the paper's method; "
            "'series' = `Lubrication(model='series')` (same beta, range 8 h); 'table' = "
            "`Lubrication(model='table')` (analytic minus the grid-resolved squeeze resistance "
            "of `fdm/data/near_contact_table.json`, plus the missing drive, on rings retracted by "
            "max(2.5 h, R/2); the table is measured for R/h 1.5, 2, 3, 4, 5 on 100x100 and 6, 10 on 200x200, "
            "in four grid alignments, one of which, the line of centres along x with the pair centred on "
            "a node, is that of the 0- and 90-degree rows below; the 45-degree rows and R/h 2.5 are outside "
            "what it was measured on).",
            "### Worst error over gaps 4 h - 0.1 h (against the table model's targets)",
            summary(rows, angles, q["targets"]),
            "Errors of the relative velocity are divided by |U2 - U1| of the reference (so the 45-degree "
            "pair, which the strain shears rather than separates, is measured across the line of centres), "
            "rotation errors by eps, the particle-stress error by the reference particle xx. The grey band "
            "is +-5%.",
            "![near contact](near_contact.png)",
            "### Grid-resolved squeeze resistance (calibration of beta)",
            "Prescribed closing speed 1 in a quiescent box; G = c_n - (F_ref - F_fdm) is the part of the "
            "analytic resistance c_n the grid already has; beta = G h / (eta 2 a*).",
            C.md_table(["R", "grid", "gap/h", "F fdm", "F ref", "c_n", "G", "beta"],
                       [(f"{c['radius']}", f"{c['grid']}", f"{c['gap_h']:g}", f"{c['f_fdm']:.2f}", f"{c['f_ref']:.2f}",
                         f"{c['c_n']:.2f}", f"{c['G']:.2f}", f"{c['beta']:.2f}") for c in data["calibration"]])]


def _tangential_lines(data):
    if not data.get("tangential"):
        return []
    return ["### Tangential modes (why they are off by default)",
            "Prescribed shear (U_t = +-0.5, surface-speed difference 1) and rotation (omega = 1 for both) "
            "in a quiescent box, force / torque on particle 1. The grid already has the whole tangential "
            "resistance at 2 h and more than the reference below h, so the analytic delta^(-1/2) modes "
            "would be counted twice (`Lubrication(tangential=True)` adds them anyway).",
            C.md_table(["R", "grid", "gap/h", "shear F fdm", "F ref", "fdm/ref", "c_t", "rotation T fdm",
                        "T ref", "fdm/ref", "2 R^2 c_t"],
                       [(f"{t['radius']}", f"{t['grid']}", f"{t['gap_h']:g}", f"{t['shear']['fdm']:.3f}",
                         f"{t['shear']['ref']:.3f}", f"{t['shear']['fdm'] / t['shear']['ref']:.3f}",
                         f"{t['shear']['analytic']:.3f}", f"{t['rotation']['fdm']:.4f}",
                         f"{t['rotation']['ref']:.4f}", f"{t['rotation']['fdm'] / t['rotation']['ref']:.3f}",
                         f"{t['rotation']['analytic']:.4f}") for t in data["tangential"]])]


def _row_cells(r):
    return (f"{r['grid']}", f"{r['gap_h']:g}", f"{r['ref']['vn']:.5f}", C.sci(r["ref"]["vt"]),
            C.pct(r["off"]["err_n"]), C.pct(r["on"]["err_n"]), C.pct(r["series"]["err_n"]),
            C.pct(r["table"]["err_n"]), C.pct(r["table"]["err_t"]),
            C.pct(r["off"]["err_t"]),
            C.pct(r["on"]["err_t"]), C.sci(r["off"]["err_w"]), C.sci(r["on"]["err_w"]),
            C.pct(r["off"]["err_p"]), C.pct(r["on"]["err_p"]), C.pct(r["table"]["err_p"]),
            "-" if not r["on"]["lub_xx"] else C.sci(r["on"]["lub_xx"]), f"{r['on']['wall']:.2f}")


def _row_lines(data, rows, radii, angles):
    """One table per (R, angle) of every setting, and the overlapping pairs."""
    body = []
    for radius in radii:
        for angle in angles:
            sel = sorted((r for r in rows if (r["radius"], r["angle"]) == (radius, angle)),
                         key=lambda r: (r["grid"], -r["gap_h"]))
            if sel:
                body.append(f"### R = {radius}, line of centres at {angle:g} degrees")
                body.append(C.md_table(_ROW_HEAD, [_row_cells(r) for r in sel]))
    over = [r for r in data["rows"] if "ref" not in r]
    if over:
        body.append("### Overlapping pairs (fdm only; covered collocation points dropped)")
        body.append(C.md_table(
            ["R", "grid", "angle", "gap/h", "U2-U1 along off", "along on", "finite", "residual on",
             "lub. part xx"],
            [(f"{r['radius']}", f"{r['grid']}", f"{r['angle']:g}", f"{r['gap_h']:g}", f"{r['off']['vn']:.5f}",
              f"{r['on']['vn']:.5f}", str(r["on"]["finite"]), C.sci(r["on"]["residual"]),
              C.sci(r["on"]["lub_xx"] or 0.0)) for r in over]))
    return body


def headline(data):
    """The table model's worst velocity error of each R/h (over angles and gaps) against its target."""
    out, rows = [], [r for r in data["rows"] if "ref" in r]          # the rows with a reference (as the page)
    for r_h in sorted({r["radius"] * r["grid"] for r in rows}):
        sel = [r for r in rows if abs(r["radius"] * r["grid"] - r_h) < 1e-9]
        worst = max(abs(r["table"]["err_t" if r["angle"] == 45.0 else "err_n"]) for r in sel)
        out.append(f"R/h {r_h:g} {100 * worst:.1f}%")
    return "table model, worst |U2-U1 error| over gaps and angles: " + ", ".join(out)


def render(data, outdir, made):
    """The page of ``data`` into ``outdir`` (`reporting.registry`); returns the paths written."""
    cmd, elapsed = made
    rows = [r for r in data["rows"] if "ref" in r]
    radii = sorted({r["radius"] for r in rows}, reverse=True)
    angles = [a for a in data["quoted"]["angles"] if any(r["angle"] == a for r in rows)]
    grids = sorted({r["grid"] for r in rows})
    png = _plot(C.pyplot(), rows, radii, angles, grids, outdir)
    body = _settings_lines(data, rows, radii, angles, grids) + _tangential_lines(data) + _row_lines(data, rows, radii, angles)
    return [C.write_md(f"{outdir}/near_contact.md", TITLE, cmd, "\n\n".join(body), elapsed), png]
