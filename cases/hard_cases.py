"""Hard cases (numerical stability): they must run and give defined results.

- Two fixed particles R = 0.05 on the x-axis at gaps 2h, h, 0.25h (100x100, h = 0.01, default
  N_c): residual and bulk stress against the boundary-fitted reference (P4, h_surface = R/8, its
  own error estimated by P3 at the same mesh), which is also stressed there (thin gaps).
- A slight overlap (gap -0.25h, Scene(..., allow_overlap=True)): fdm only; the reference cannot
  mesh overlapping disks and must say so.
- N_c at the maximum allowed (fdm.scene.max_nc, 4 points per element) on the Section 5 test:
  residual and error (the paper: growing overestimation at large N_c); max_nc + 1 must be refused.
- A particle centred on an element corner (the origin, a grid vertex; N_c = 32 puts 4 points on
  grid vertices) versus one centred in an element (h/2, h/2), each against its own reference.
"""
from __future__ import annotations

import time

import numpy as np

from . import _common as C

R, GRID = C.PAPER["radius"], 100
H = C.PAPER["L"] / GRID
GAPS, QUICK_GAPS = (2.0, 1.0, 0.25), (1.0, 0.25)
REF_LEVEL, CHECK_LEVEL = (4, 8), (3, 8)
QUICK_REF = (3, 8)
#: what the page quotes (`reporting.registry`)
QUOTED = {"radius": R, "grid": GRID, "h": H}
CORNER_NC = 32


def _fdm(scene):
    import fdm

    t0 = time.perf_counter()
    res = fdm.solve(scene, split=False, keep_fields=False)
    return res, time.perf_counter() - t0


def _bfm(scene, level):
    import bfm_reference

    order, div = level
    t0 = time.perf_counter()
    res = bfm_reference.solve(scene, h_surface=R / div, h_far=10 * R / div, order=order, estimate=False)
    return res, time.perf_counter() - t0


def _row(name, res, wall, ref=None, ref_err=None, note=""):
    b = res.bulk_stress
    r = {"case": name, "bulk_xx": float(b[0, 0]), "bulk_yy": float(b[1, 1]), "bulk_xy": float(b[0, 1]),
         "residual": float(res.residual), "refinements": res.info.get("refinements"), "wall": wall,
         "finite": bool(np.all(np.isfinite(b))), "note": note, "ref_bulk": None, "err": None, "ref_err": ref_err}
    if ref is not None:
        part = float(ref.particle_stress[0, 0])
        r.update(ref_bulk=float(ref.bulk_stress[0, 0]), err=(r["bulk_xx"] - ref.bulk_stress[0, 0]) / part)
    return r


def pair(gap, quick):
    from fdm.scenes import box

    d = R + 0.5 * gap * H
    sc = box([(-d, 0.0), (d, 0.0)], radius=R, free=False, grid=GRID, compute=("bulk",),
             allow_overlap=gap < 0)
    res, wall = _fdm(sc)
    if gap < 0:
        try:
            _bfm(sc, QUICK_REF)
            note = "bfm unexpectedly meshed the overlap"
        except Exception as exc:  # the reference must refuse, not return garbage
            note = f"bfm refuses: {type(exc).__name__}: {str(exc)[:90]}"
        nd = res.info.get("n_dropped")
        if nd is not None:
            note = f"{nd} covered collocation points dropped (fdm contact treatment); " + note
        return _row(f"overlap {gap:g} h", res, wall, note=note)
    ref, _ = _bfm(sc, QUICK_REF if quick else REF_LEVEL)
    ref_err = None
    if not quick:
        chk, _ = _bfm(sc, CHECK_LEVEL)
        ref_err = abs(chk.bulk_stress[0, 0] - ref.bulk_stress[0, 0]) / abs(ref.particle_stress[0, 0])
    return _row(f"pair, gap {gap:g} h", res, wall, ref, ref_err, note=f"N_c = {sc.nc_of(0)} each")


def max_nc_case(grid=GRID):
    from fdm.errors import SceneError
    from fdm.scene import max_nc
    from fdm.scenes import paper_single

    n = max_nc(R, C.PAPER["L"] / grid)
    res, wall = _fdm(paper_single(grid=grid, nc=n, compute=("bulk",)))
    try:
        paper_single(grid=grid, nc=n + 1)
        refused = False
    except SceneError:
        refused = True
    ref = C.reference()
    return _row(f"N_c = max_nc = {n}" + ("" if grid == GRID else f" ({grid}x{grid})"), res, wall, ref, note=f"N_c = {n + 1} refused: {refused}"), refused


def corner_centre(quick):
    from fdm.scene import Box, Particle, Scene

    rows = []
    for label, c in (("centre on a grid vertex", (0.0, 0.0)), ("centre in an element", (0.5 * H, 0.5 * H))):
        sc = Scene(domain=Box(nx=GRID, ny=GRID), particles=(Particle(centre=c, radius=R, nc=CORNER_NC),),
                   description=C.RING)
        res, wall = _fdm(sc)
        ref = C.reference() if c == (0.0, 0.0) else _bfm(sc, QUICK_REF if quick else REF_LEVEL)[0]
        rows.append(_row(f"{label} {c}", res, wall, ref, note=f"N_c = {CORNER_NC}"))
    return rows


def run(quick=False):
    rows = [pair(g, quick) for g in (QUICK_GAPS if quick else GAPS)]
    rows.append(pair(-0.25, quick))
    mrow, refused = max_nc_case()
    rows.append(mrow)
    rows += corner_centre(quick)
    return {"rows": rows, "max_nc_refused": refused,
            "ref_level": f"P{(QUICK_REF if quick else REF_LEVEL)[0]}, h_surface = R/{(QUICK_REF if quick else REF_LEVEL)[1]}"}
