"""Markdown and figure writers shared by the pages (`reporting.pages`): tables, percentages,
the page's head and time line, matplotlib without a display, whole-file PNG writes."""
from __future__ import annotations

from fdm.outputs import write_whole


def md_table(headers, rows):
    def fmt(v):
        if isinstance(v, float):
            return f"{v:.4g}" if abs(v) < 1e-3 or abs(v) >= 1e4 else f"{v:.6g}"
        return str(v)

    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(fmt(v) for v in r) + " |" for r in rows]
    return "\n".join(lines)


def write_md(path, title, cmd, body, elapsed, stored=None):
    """Write a case report: title, the reproducing command at the top, body, total time
    (`stored`: where the rows read back instead of solved live, named in the time line)."""
    how = (f"this call; rows already stored in {stored} are read back, not solved again, and their solve times above "
           "are those of the run that measured them" if stored else
           "2-core machine; the single-solve times above are wall seconds of that run")
    write_whole(path, f"# {title}\n\nProduced by:\n\n```\n{cmd}\n```\n\n{body.strip()}\n\n"
                      f"Total case time {elapsed:.1f} s ({how}).\n")
    return path


def write_lines(path, lines):
    """Write the Markdown `lines` to `path` whole, one a line; returns the path."""
    write_whole(path, "\n".join(lines) + "\n")
    return path


def by_phi(runs, key="eta_r_A"):
    """'+0.7% (phi 0.09), ...': each run's mean error `key` in percent, the runs in order of phi."""
    return ", ".join(f"{100 * r[key]:+.1f}% (phi {r['phi']:.2f})" for r in sorted(runs, key=lambda r: r["phi"]))


def pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig, path, axes=(), dpi=110):
    """Legends on `axes`, tight layout, write the PNG whole, close the figure (also when the
    write fails); returns the path."""
    import matplotlib.pyplot as plt

    for a in axes:
        a.legend(fontsize=8)
    fig.tight_layout()
    try:
        write_whole(path, lambda f: fig.savefig(f, format="png", dpi=dpi), binary=True)
    finally:
        fig.clf()
        plt.close(fig)
    return path


def pct(x):
    return f"{100.0 * x:+.2f}%"


def sci(x, d=2):
    return f"{x:.{d}e}"
