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
#: what the page quotes (`reporting.registry`)
QUOTED = {"angles": ANGLES, "ref": REF, "targets": TARGETS}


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
                                     omega=omega)), description=C.RING)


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


def gate_row(data, radius=0.05, grid=100, angle=0.0, gap_h=1.0):
    """The gate row of the cut-off model (free pair at gap = h on 100x100)."""
    for r in data["rows"]:
        if (r["radius"], r["grid"], r["angle"], r["gap_h"]) == (radius, grid, angle, gap_h):
            return r
    raise KeyError((radius, grid, angle, gap_h))
