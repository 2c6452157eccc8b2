"""``fdm case NAME [--quick | --out DIR | --publish]``: one validation case of `cases`, its study
(the registry's ``analyse``, ``run(quick)``) and its page (the registry's ``render``), with the data
kept by `reporting.store` beside the page (``--quick``, ``--out``) or in runs/reports/
(``--publish``).

Where it writes: ``fdm case NAME`` and ``fdm case NAME --quick`` (the smaller sweeps of the
regression gates in tests/test_cases.py) write the report and its data into the scratch folder
``./out/cases/`` (``--out`` another); only ``--publish`` (and ``fdm report NAME --solve``, the
registry's call) writes ``reports/`` and ``runs/reports/``.
"""
from __future__ import annotations

import time

#: cases that keep their resumable solves in runs/ whatever the report folder: published only
KEEPS_RUNS = {"production_accuracy": "runs/production_accuracy/", "near_contact_table": "runs/near_contact_table/"}


def _entry(name):
    from cases import CASES, LONG

    from .registry import BY_NAME

    if name not in CASES + LONG:
        raise KeyError(f"unknown case {name!r}; known: {', '.join(CASES + LONG)}")
    return BY_NAME[name]


def run_case(name, quick=False, out=None):
    """Run one case (its study, then its page); returns (data, [written paths])."""
    from cases import _common as C

    from . import store
    from .registry import render_page, resolve

    entry = _entry(name)
    outdir = C.out_dir(quick, out)
    t0 = time.perf_counter()
    data = resolve(entry.analyse)(quick=quick)
    made = store.Made(C.command(name, quick) + (" --publish" if out is None and not quick else
                                                "" if out in (None, C.QUICK_OUT) else f" --out {out}"),
                      time.perf_counter() - t0)
    # full runs keep their data beside the other runs; --quick / --out runs beside their report;
    # a case whose report reads its own resumable files (a ``load``) keeps no copy
    kept = [] if entry.load is not None else \
        [store.save(name, data, made.elapsed, made.command, folder=None if (out is None and not quick) else outdir)]
    return data, [*render_page(entry, data, outdir, made), *kept]


def render_case(name, folder=None, out=None):
    """Write the report of case ``name`` from its stored data (no solve); returns the paths."""
    from cases import _common as C

    from . import store
    from .registry import render_page

    data, elapsed, cmd = store.load(name, folder)
    return render_page(_entry(name), data, C.out_dir(False, out), store.Made(cmd, elapsed))


def _cmd_case(args):
    from cases import _common as C
    from fdm.errors import SceneError
    from fdm.outputs import check_folder

    if args.publish and (args.quick or args.out is not None):
        raise SceneError("--publish writes the full case into reports/ and runs/reports/; it takes neither "
                         "--quick nor --out")
    if args.name in KEEPS_RUNS and not (args.publish or args.quick):
        raise SceneError(f"case {args.name} keeps its resumable solves in {KEEPS_RUNS[args.name]}: run it with "
                         f"--publish (writes reports/ and runs/), or --quick for a scratch run into {C.QUICK_OUT}/")
    out = None if args.publish else (args.out if args.out is not None else C.QUICK_OUT)
    # the report folder is checked before the case computes (minutes), not when it writes
    check_folder(out if out is not None else C.REPORTS, "--out" if args.out is not None else "the report folder")
    _, paths = run_case(args.name, quick=args.quick, out=out)
    print("wrote " + ", ".join(paths))


def add_commands(sub):
    """Register ``fdm case`` on the `fdm` CLI (argparse subparsers; entry point ``case``)."""
    from cases import CASES, LONG

    p = sub.add_parser("case", help="run one validation case of Section 5, both solvers side by side, into "
                       "out/cases/ (--publish: reports/)")
    p.add_argument("name", choices=CASES + LONG, metavar="NAME",
                   help=f"the case: {', '.join(CASES)}; hours each: {', '.join(LONG)}")
    p.add_argument("--quick", action="store_true", help="small sweep (the regression gates' size)")
    p.add_argument("--out", default=None, help="output folder for the report and its data (default out/cases/)")
    p.add_argument("--publish", action="store_true", help="write the full case into the checkout's reports/ and "
                   "runs/reports/ (what `fdm report NAME --solve` does)")
    p.set_defaults(fn=_cmd_case)
