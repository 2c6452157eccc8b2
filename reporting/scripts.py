"""``python -m reporting.scripts NAME [ARGS ...]``: a study's own command line, then its page into
reports/. The study (`cases.NAME`) parses ARGS and computes in ``script(argv) -> (data, command)``;
the page is the registry's ``render`` of report NAME (`reporting.registry`), with ``made`` the
command and its wall time. The studies whose length or selection the registry's
``fdm report NAME --solve`` does not cover have one (``--steps``, ``--stored-only``, widths)."""
from __future__ import annotations

import os
import sys
import time

#: the studies with a ``script``
SCRIPTS = ("concentrated_crosscheck", "production_accuracy", "retraction_width")


def main(argv=None):
    from .registry import BY_NAME, ROOT, render_page, resolve
    from .store import Made

    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] not in SCRIPTS:
        raise SystemExit(f"usage: python -m reporting.scripts NAME [ARGS ...]; NAME: {', '.join(SCRIPTS)}")
    name = argv.pop(0)
    t0 = time.perf_counter()
    data, command = resolve(f"cases.{name}:script")(argv)
    made = Made(command, time.perf_counter() - t0)
    print("wrote", *render_page(BY_NAME[name], data, os.path.join(ROOT, "reports"), made))


if __name__ == "__main__":
    from fdm.cli import script

    script(main, sys.argv[1:])
