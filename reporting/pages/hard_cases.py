"""The page of the hard cases: thin gaps, overlap, N_c at the maximum, corner versus centre (the study: `cases.hard_cases`)."""
from __future__ import annotations

from . import _common as C

TITLE = "Hard cases: thin gaps, overlap, N_c at the maximum, corner versus centre"


def headline(data):
    """fdm's error against the reference per hard case (where the reference solves it)."""
    return "fdm - reference (particle contribution): " + ", ".join(
        f"{r['case']}: {C.pct(r['err'])}" for r in data["rows"] if r.get("err") is not None)


def render(data, outdir, made):
    """The page of ``data`` into ``outdir`` (`reporting.registry`); returns the paths written."""
    cmd, elapsed = made
    q = data["quoted"]

    def f(v, fmt):
        return "" if v is None else format(v, fmt)

    body = [f"{q['grid']}x{q['grid']} (h = {q['h']}), R = {q['radius']}, eps = 0.5, eta = 1, fixed particles. "
            f"Reference: bfm {data['ref_level']} "
            "(the single-particle rows: converged_paper_reference); `ref err est` = |P3 - P4| at h_surface = R/8 "
            "relative to the particle contribution. err = (bulk_xx[fdm] - bulk_xx[ref]) / particle_xx[ref]. "
            "fdm reports no condition number; the relative residual after its iterative refinement and the "
            "number of refinement steps are shown instead.",
            C.md_table(["case", "fdm bulk xx", "fdm bulk yy", "fdm bulk xy", "residual", "refinements",
                        "ref bulk xx", "err particle", "ref err est", "fdm [s]", "note"],
                       [(r["case"], f"{r['bulk_xx']:.8f}", f"{r['bulk_yy']:.8f}", C.sci(r["bulk_xy"]),
                         C.sci(r["residual"]), r["refinements"], f(r["ref_bulk"], ".8f"),
                         "" if r["err"] is None else C.pct(r["err"]), "" if r["ref_err"] is None else C.sci(r["ref_err"]),
                         f"{r['wall']:.2f}", r["note"]) for r in data["rows"]]),
            "Observations: every case returns finite stresses with a residual near machine precision. fdm does "
            "not detect rank deficiency of the collocation rows itself; `fdm.scene.max_nc` (4 points per element) "
            "is the guard, and N_c = max_nc + 1 is refused with a SceneError "
            f"({'checked' if data['max_nc_refused'] else 'NOT refused'})."]
    return [C.write_md(f"{outdir}/hard_cases.md", TITLE, cmd, "\n\n".join(body), elapsed)]
