"""The page of the exact cylinder-in-strain solution, error versus h (the study: `cases.exact_strain`)."""
from __future__ import annotations

from . import _common as C

TITLE = "Exact cylinder-in-strain solution: error versus h"


def headline(data):
    """fdm's and the reference's bulk error on their finest level, and fdm's fitted orders."""
    f, b = data["fdm"], data["bfm"]
    return (f"relative bulk deviatoric stress error: fdm {C.sci(f['rows'][-1]['bulk_err'])} ({f['rows'][-1]['label']}), "
            f"reference {C.sci(b['rows'][-1]['bulk_err'])} ({b['rows'][-1]['label']}); fdm's fitted orders: "
            + ", ".join(f"{k} {v[1]:.2f}" for k, v in f["orders"].items()))


def render(data, outdir, made):
    """The page of ``data`` into ``outdir`` (`reporting.registry`); returns the paths written."""
    cmd, elapsed = made
    plt = C.pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 5))
    for name, mk in (("fdm", "o"), ("bfm", "s")):
        rows = data[name]["rows"]
        h = [r["h"] for r in rows]
        for key, col in (("u_l2", "C0"), ("p_l2", "C1"), ("bulk_err", "C2")):
            fit = data[name]["orders"][key][1]
            ax.loglog(h, [r[key] for r in rows], mk + ("-" if name == "fdm" else "--"), color=col,
                      mfc="none" if name == "bfm" else col, label=f"{name} {key} (order {fit:.2f})")
    ax.set(xlabel="h (fdm element size; bfm surface element size)", ylabel="error",
           title="cylinder in strain, exact Dirichlet data")
    ax.legend(fontsize=7)
    png = C.save(fig, f"{outdir}/exact_strain.png")
    rows = []
    for name in ("fdm", "bfm"):
        d = data[name]
        for i, r in enumerate(d["rows"]):
            o = {k: d["orders"][k][0][i] for k in ("u_l2", "p_l2", "bulk_err")}
            f = lambda v: "" if v is None else f"{v:.2f}"  # noqa: E731
            rows.append((name, r["label"], f"{r['h']:.5g}", C.sci(r["u_l2"]), f(o["u_l2"]), C.sci(r["p_l2"]),
                         f(o["p_l2"]), C.sci(r["bulk_err"]), f(o["bulk_err"]), f"{r['wall']:.2f}"))
        fits = d["orders"]
        rows.append((name, "fitted order", "", "", f"{fits['u_l2'][1]:.2f}", "", f"{fits['p_l2'][1]:.2f}", "",
                     f"{fits['bulk_err'][1]:.2f}", ""))
    body = [f"Exact bulk deviatoric stress (sigma_xx - sigma_yy)/2 = {data['exact_dev']:.10f}, stresslet part "
            f"S_xx/A = {data['S']:.10f}. Errors as in the module docstring (`bulk err` relative to S_xx/A).",
            "![exact](exact_strain.png)",
            C.md_table(["solver", "level", "h", "u L2", "order", "p L2", "order", "bulk err", "order", "time [s]"], rows)]
    return [C.write_md(f"{outdir}/exact_strain.md", TITLE, cmd, "\n\n".join(body), elapsed), png]
