"""Validation cases of Section 5. `add_commands` registers `fdm case NAME [--quick]`;
every report, these included, is made by `fdm report` (`reporting.registry`).

Every case is a module of this package with a docstring naming the paper's figure, a few
module-level parameters (those of the figure caption), ``run(quick) -> data`` (the analysis)
and ``render(data, outdir, made) -> [paths]`` (the page: ``<outdir>/<case>.md`` and its figures;
``made``: `reporting.store.Made`, the command and wall time of ``run``). `run_case` keeps what ``run`` returned in ``runs/reports/<case>.json``
(`reporting.store`), so `render_case` writes the same report again without solving.

Where it writes: ``fdm case NAME`` and ``fdm case NAME --quick`` (the smaller sweeps of the
regression gates in tests/test_cases.py) write the report and its data into the scratch folder
``./out/cases/`` (``--out`` another); only ``--publish`` (and ``fdm report NAME --solve``, the
registry's call) writes ``reports/`` and ``runs/reports/``.
"""
from __future__ import annotations

import importlib
import time

#: report order of `fdm report`
CASES = ("nc_convergence", "rotation_invariance", "stress_split", "local_fields", "exact_strain",
         "speed_vs_error", "hard_cases", "near_contact", "periodic_array")
#: cases of hours, run on their own (`fdm case NAME`, resumable), not by `fdm report`
LONG = ("production_accuracy", "near_contact_table")


def load(name):
    if name not in CASES + LONG:
        raise KeyError(f"unknown case {name!r}; known: {', '.join(CASES + LONG)}")
    return importlib.import_module(f"{__name__}.{name}")


def _keeps_own_files(name):
    """True when the case's registered report reads its data from the case's own resumable files
    (a ``load`` in `reporting.registry`), so that no copy goes to the report store."""
    from reporting.registry import BY_NAME

    return BY_NAME[name].load is not None


def run_case(name, quick=False, out=None):
    """Run one case and write its report; returns (data, [written paths])."""
    from . import _common as C

    from reporting import store

    mod = load(name)
    outdir = C.out_dir(quick, out)
    t0 = time.perf_counter()
    data = mod.run(quick=quick)
    made = store.Made(C.command(name, quick) + (" --publish" if out is None and not quick else
                                                "" if out in (None, C.QUICK_OUT) else f" --out {out}"),
                      time.perf_counter() - t0)
    # full runs keep their data beside the other runs; --quick / --out runs beside their report
    kept = [] if _keeps_own_files(name) else \
        [store.save(name, data, made.elapsed, made.command, folder=None if (out is None and not quick) else outdir)]
    return data, [*mod.render(data, outdir, made), *kept]


def render_case(name, folder=None, out=None):
    """Write the report of case ``name`` from its stored data (no solve); returns the paths."""
    from . import _common as C
    from reporting import store

    data, elapsed, cmd = store.load(name, folder)
    return load(name).render(data, C.out_dir(False, out), store.Made(cmd, elapsed))


#: cases that keep their resumable solves in runs/ whatever the report folder: published only
KEEPS_RUNS = {"production_accuracy": "runs/production_accuracy/", "near_contact_table": "runs/near_contact_table/"}


def _cmd_case(args):
    from fdm.errors import SceneError
    from fdm.outputs import check_folder

    from . import _common as C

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
    """Register the case subcommands on the `fdm` CLI (argparse subparsers)."""
    p = sub.add_parser("case", help="run one validation case of Section 5, both solvers side by side, into "
                       "out/cases/ (--publish: reports/)")
    p.add_argument("name", choices=CASES + LONG, metavar="NAME",
                   help=f"the case: {', '.join(CASES)}; hours each: {', '.join(LONG)}")
    p.add_argument("--quick", action="store_true", help="small sweep (the regression gates' size)")
    p.add_argument("--out", default=None, help="output folder for the report and its data (default out/cases/)")
    p.add_argument("--publish", action="store_true", help="write the full case into the checkout's reports/ and "
                   "runs/reports/ (what `fdm report NAME --solve` does)")
    p.set_defaults(fn=_cmd_case)
