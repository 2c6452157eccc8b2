"""Near contact (the paper does not address it): two equal free disks in the paper's box
(L = 1, eps = 0.5, eta = 1) at surface gaps from 4 h down to 0.1 h and slightly overlapping,
line of centres along x, along y and at 45 degrees, R = 0.05 and 0.03, fdm on 50x50, 100x100 and
200x200 (default N_c) without and with the near-contact models of `fdm.lubrication` ('cutoff',
'series', 'table'), against the boundary-fitted reference at the same configuration (P3, h_surface = R/10,
the gap refined to gap/2).

Calibration of the cut-off rule (`fdm.lubrication.cutoff_gap`): the pair moves with prescribed
velocities (closing speed 1, quiescent box), and what the grid resolves of the squeeze resistance,
G = c_n(gap) - (F_ref - F_fdm), is tabulated in units of eta (2 a*) / h; its level at gaps
0.5-1 h sets beta = `fdm.lubrication.GRID_RESISTANCE`.

Measured per configuration: the relative velocity U_2 - U_1 along (separation) and across the line
of centres, both rotation rates, and the particle bulk stress. Velocity errors are divided by
|U_2 - U_1| of the reference, rotation errors by eps, the particle-stress error by the reference
particle xx. Overlapping pairs are fdm-only (a boundary-fitted mesh cannot hold them).
"""
from __future__ import annotations

import json
import os
import time

import numpy as np

from . import _common as C

TITLE = "Near contact: a free pair at gaps 4 h to 0.1 h, without and with the lubrication correction"
RADII = (0.05, 0.03)
GRIDS = (50, 100, 200)
ANGLES = (0.0, 90.0, 45.0)
GAPS = (4.0, 2.0, 1.5, 1.0, 0.5, 0.25, 0.1)       # in element sizes h
OVERLAPS = (-0.1, -0.25)
CALIBRATION_GAPS = (1.0, 0.75, 0.5)
TANGENTIAL_GAPS = (2.0, 1.0, 0.5, 0.25)   # prescribed shear / rotation on 100x100
QUICK = {"radii": (0.05,), "grids": (100,), "angles": (0.0,), "gaps": (4.0, 1.0), "overlaps": (-0.25,),
         "calibration": (1.0,), "tangential": ()}
REF = {"order": 3, "divisor": 10}
#: accuracy targets of the table model: worst |error| of the relative velocity over gaps 4 h - 0.1 h, per R/h
TARGETS = {3.0: 0.05, 5.0: 0.05, 10.0: 0.05, 1.5: 0.10}


def SETTINGS(Lubrication):
    """The fdm settings compared: the paper's method, the three correction models."""
    return (("off", False), ("on", Lubrication(model="cutoff")), ("series", Lubrication(model="series")),
            ("table", Lubrication(model="table")))


def scene(radius, grid, angle, gap, lubrication=False):
    from fdm.scenes import box

    n = np.array([np.cos(np.radians(angle)), np.sin(np.radians(angle))])
    d = radius + 0.5 * gap
    return box([tuple(-d * n), tuple(d * n)], radius=radius, grid=grid, free=True,
               compute=("bulk", "split"), allow_overlap=gap <= 0, lubrication=lubrication)


def kinematics(rigid, angle):
    n = np.array([np.cos(np.radians(angle)), np.sin(np.radians(angle))])
    t = np.array([-n[1], n[0]])
    du = rigid[1, :2] - rigid[0, :2]
    return {"vn": float(du @ n), "vt": float(du @ t), "w1": float(rigid[0, 2]), "w2": float(rigid[1, 2])}


#: what else the 'table' setting's numbers depend on: the split that leaves the unheld bands of
#: the retracted rings to the fluid (fdm.stress.interior_integrals)
TABLE_SPLIT = b"unheld band counted as fluid"


def table_sha():
    """Fingerprint of the shipped near-contact table and of `TABLE_SPLIT` (a stored row's
    'table' entry is redone when either changed)."""
    import hashlib

    from fdm.lubrication import TABLE_PATH

    with open(TABLE_PATH, "rb") as fh:
        return hashlib.sha256(fh.read() + TABLE_SPLIT).hexdigest()[:16]


def one(radius, grid, angle, g, row=None, only=None):
    """All solves of one (R, grid, angle, gap): the reference and every fdm setting; with `row`
    (a stored result) and `only` (setting names), just those settings again."""
    import bfm_reference
    import fdm

    h = 1.0 / grid
    gap = g * h
    if row is not None:
        row = dict(row)
    else:
        row = {"radius": radius, "grid": grid, "angle": angle, "gap_h": g, "gap": gap}
    if gap > 0 and "ref" not in row:
        t0 = time.perf_counter()
        ref = bfm_reference.solve(scene(radius, grid, angle, gap), h_surface=radius / REF["divisor"],
                                  order=REF["order"], estimate=False)  # level checked by the P3/P4 gate
        row["ref"] = {**kinematics(ref.rigid, angle), "pxx": float(ref.particle_stress[0, 0]),
                      "wall": time.perf_counter() - t0}
    from fdm.lubrication import Lubrication

    for key, lub in SETTINGS(Lubrication):
        if only is not None and key not in only:
            continue
        t0 = time.perf_counter()
        res = fdm.solve(scene(radius, grid, angle, gap, lubrication=lub), keep_fields=False)
        wall = time.perf_counter() - t0
        r = {**kinematics(res.rigid, angle), "pxx": float(res.particle_stress[0, 0]), "wall": wall,
             "residual": float(res.residual), "pairs": res.info.get("n_lubrication_pairs", 0),
             "lub_xx": None if res.lubrication_stress is None else float(res.lubrication_stress[0, 0]),
             "finite": bool(np.all(np.isfinite(res.rigid)))}
        if "ref" in row:
            rf = row["ref"]
            scale = np.hypot(rf["vn"], rf["vt"])
            r.update(err_n=(r["vn"] - rf["vn"]) / scale, err_t=(r["vt"] - rf["vt"]) / scale,
                     err_w=max(abs(r["w1"] - rf["w1"]), abs(r["w2"] - rf["w2"])) / C.PAPER["eps"],
                     err_p=(r["pxx"] - rf["pxx"]) / rf["pxx"])
        row[key] = r
    row["table_sha"] = table_sha()
    return row


def _moving_pair(radius, grid, g, velocity, omega):
    """A held pair at gap g h in a quiescent box: particle 1 moves with (velocity, omega),
    particle 2 with (-velocity, omega)."""
    from fdm.scene import Box, Particle, Scene

    d = radius + 0.5 * g / grid
    return Scene(domain=Box(nx=grid, ny=grid), eps=0.0,
                 particles=(Particle(centre=(-d, 0.0), radius=radius, velocity=velocity, omega=omega),
                            Particle(centre=(d, 0.0), radius=radius, velocity=(-velocity[0], -velocity[1]),
                                     omega=omega)))


def squeeze(radius, grid, g):
    """Prescribed-motion squeeze (closing speed 1, eps = 0): fdm and reference force, and what
    the grid resolves of the squeeze resistance in units of eta 2 a* / h."""
    import bfm_reference
    import fdm
    from fdm.lubrication import c_normal

    h = 1.0 / grid
    sc = _moving_pair(radius, grid, g, (0.5, 0.0), 0.0)
    f_fdm = -float(fdm.solve(sc).fields["forces"][0, 0])
    f_ref = -float(bfm_reference.solve(sc, h_surface=radius / REF["divisor"], order=REF["order"], estimate=False)
                   .info["particle_forces"][0][0])
    a_star = radius / 2
    cn = float(c_normal(g * h, a_star, C.PAPER["eta"]))
    G = cn - (f_ref - f_fdm)
    return {"radius": radius, "grid": grid, "gap_h": g, "f_fdm": f_fdm, "f_ref": f_ref, "c_n": cn, "G": G,
            "beta": G * h / (C.PAPER["eta"] * 2 * a_star)}


def tangential(radius, grid, g):
    """Prescribed shear (U_t = +-0.5) and rotation (omega = 1 both) in a quiescent box: fdm and
    reference force / torque on particle 1 beside the analytic c_t and 2 R^2 c_t."""
    import bfm_reference
    import fdm
    from fdm.lubrication import c_tangential

    h = 1.0 / grid
    out = {"radius": radius, "grid": grid, "gap_h": g}
    ct = float(c_tangential(g * h, radius / 2, C.PAPER["eta"]))
    for mode, (v, w), comp, analytic in (("shear", ((0.0, 0.5), 0.0), "force", ct),
                                         ("rotation", ((0.0, 0.0), 1.0), "torque", 2 * radius ** 2 * ct)):
        sc = _moving_pair(radius, grid, g, v, w)
        rf = fdm.solve(sc)
        lam, pts, own = rf.fields["lam"], rf.fields["points"], rf.fields["owner"]
        rel = pts - sc.centres[own]
        ref = bfm_reference.solve(sc, h_surface=radius / REF["divisor"], order=REF["order"], estimate=False)
        if comp == "force":
            f_fdm, f_ref = -float(rf.fields["forces"][0, 1]), -float(ref.info["particle_forces"][0][1])
        else:
            f_fdm = -float(np.sum((rel[:, 0] * lam[:, 1] - rel[:, 1] * lam[:, 0])[own == 0]))
            f_ref = -float(np.ravel(ref.info["particle_torques"])[0])
        out[mode] = {"fdm": f_fdm, "ref": f_ref, "analytic": analytic}
    return out


def run(quick=False):
    cfg = QUICK if quick else {"radii": RADII, "grids": GRIDS, "angles": ANGLES, "gaps": GAPS,
                               "overlaps": OVERLAPS, "calibration": CALIBRATION_GAPS,
                               "tangential": TANGENTIAL_GAPS}
    tang = [tangential(cfg["radii"][0], 100, g) for g in cfg["tangential"]]
    calib = [squeeze(cfg["radii"][0], grid, g) for grid in cfg["grids"] for g in cfg["calibration"]]
    for c in calib:
        print(f"near_contact: squeeze {c['grid']}x{c['grid']} gap {c['gap_h']:g} h: grid resolves "
              f"beta = {c['beta']:.2f}", flush=True)
    rows = []
    store = None if quick else os.path.join("runs", "near_contact", "rows.json")
    done = {}
    if store and os.path.exists(store):
        with open(store) as fh:
            done = {tuple(r["key"]): r for r in json.load(fh)}
    for radius in cfg["radii"]:
        for grid in cfg["grids"]:
            for angle in cfg["angles"]:
                for g in cfg["gaps"] + cfg["overlaps"]:
                    key = (radius, grid, angle, g)
                    if key in done and done[key].get("table_sha") == table_sha():
                        rows.append(done[key])
                        continue
                    if key in done:                # the table changed: redo its setting only
                        rows.append(one(radius, grid, angle, g, row=done[key], only=("table",)))
                    else:
                        rows.append({"key": list(key), **one(radius, grid, angle, g)})
                    if store:                      # resumable: one row per (R, grid, angle, gap);
                        done[key] = rows[-1]       # rows not reached yet stay in the store
                        os.makedirs(os.path.dirname(store), exist_ok=True)
                        with open(store + ".tmp", "w") as fh:
                            json.dump(list(done.values()), fh)
                        os.replace(store + ".tmp", store)
                    r = rows[-1]
                    if "ref" in r:
                        key, what = ("err_t", "across") if angle == 45.0 else ("err_n", "along")
                        print(f"near_contact: R {radius} {grid}x{grid} {angle:g} deg gap {g:g} h: error of U2-U1 "
                              f"{what} off {C.pct(r['off'][key])}, on {C.pct(r['on'][key])}, series "
                              f"{C.pct(r['series'][key])}, table {C.pct(r['table'][key])}",
                              flush=True)
    return {"rows": rows, "calibration": calib, "tangential": tang}


def summary(rows):
    """Worst |error| of U2-U1 (along at 0 and 90 degrees, across at 45) over the gaps, per
    (R/h, angle) and setting, against the target of that R/h (`TARGETS`)."""
    out = []
    for r_h in sorted({r["radius"] * r["grid"] for r in rows}):
        for angle in ANGLES:
            sel = [r for r in rows if abs(r["radius"] * r["grid"] - r_h) < 1e-9 and r["angle"] == angle]
            if not sel:
                continue
            key = "err_t" if angle == 45.0 else "err_n"
            worst = {k: max(abs(r[k][key]) for r in sel) for k in ("off", "on", "series", "table")}
            target = TARGETS.get(round(r_h, 6))
            if target is not None and angle == 45.0:
                target = 0.10
            ok = "-" if target is None else ("yes" if worst["table"] <= target else "no")
            out.append((f"{r_h:g}", f"{sel[0]['radius']} on {sel[0]['grid']}x{sel[0]['grid']}", f"{angle:g}",
                        "along" if key == "err_n" else "across", *(f"{100 * worst[k]:.1f}%" for k in worst),
                        "-" if target is None else f"{100 * target:g}%", ok))
    return C.md_table(["R/h", "R on grid", "angle", "U2-U1", "off", "on (cutoff)", "series", "table", "target",
                       "table meets it"], out)


def gate_row(data, radius=0.05, grid=100, angle=0.0, gap_h=1.0):
    """The gate row of the cut-off model (free pair at gap = h on 100x100)."""
    for r in data["rows"]:
        if (r["radius"], r["grid"], r["angle"], r["gap_h"]) == (radius, grid, angle, gap_h):
            return r
    raise KeyError((radius, grid, angle, gap_h))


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


def _settings_lines(data, rows, radii, grids):
    """The settings paragraph, the worst-error summary and the beta calibration."""
    from fdm.lubrication import Lubrication, cutoff_gap

    lub = Lubrication(model="cutoff")
    cuts = ", ".join(f"{cutoff_gap(lub, r / 2, 1.0 / g) * g:.2f} h ({g}x{g}, R = {r})" for r in radii for g in grids)
    return [f"Correction settings (`fdm.lubrication.Lubrication(model='cutoff')`): cut-off by the rule of "
            f"`fdm.lubrication.cutoff_gap` with beta = {lub.grid_resistance:g}: {cuts}; cap at "
            f"gap {lub.min_gap} a*, tangential modes {'on' if lub.tangential else 'off'}. Reference: bfm "
            f"P{REF['order']}, h_surface = R/{REF['divisor']}, gap refined to gap/2. 'off' = the paper's method; "
            "'series' = `Lubrication(model='series')` (same beta, range 8 h); 'table' = "
            "`Lubrication(model='table')` (analytic minus the grid-resolved squeeze resistance "
            "of `fdm/data/near_contact_table.json`, plus the missing drive, on rings retracted by "
            "max(2.5 h, R/2); the table is measured for R/h 1.5, 2, 3, 4, 5 on 100x100 and 6, 10 on 200x200, "
            "in four grid alignments, one of which, the line of centres along x with the pair centred on "
            "a node, is that of the 0- and 90-degree rows below; the 45-degree rows and R/h 2.5 are outside "
            "what it was measured on).",
            "### Worst error over gaps 4 h - 0.1 h (against the table model's targets)",
            summary(rows),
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


_ROW_HEAD = ["grid", "gap/h", "ref U2-U1 along", "ref across", "along off", "along on", "along series",
             "along table", "across table", "across off", "across on", "omega off", "omega on", "particle xx off",
             "particle xx on", "particle xx table", "lub. part xx", "fdm on [s]"]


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
    angles = [a for a in ANGLES if any(r["angle"] == a for r in rows)]
    grids = sorted({r["grid"] for r in rows})
    png = _plot(C.pyplot(), rows, radii, angles, grids, outdir)
    body = _settings_lines(data, rows, radii, grids) + _tangential_lines(data) + _row_lines(data, rows, radii, angles)
    C.write_md(f"{outdir}/near_contact.md", TITLE, cmd, "\n\n".join(body), elapsed)
    return [os.path.join(outdir, "near_contact.md"), png]
