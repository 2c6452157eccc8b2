"""The report layer: every report of `reports/` is registered in
`reporting.registry` (inputs, outputs, cost, its study in `cases` and its page in
`reporting.pages`), `reporting.dashboard` writes reports/README.md from the registry, and the
other modules here are the sweep's analysis and the loaders of the reports read from run folders,
sweeps and stored files (plain data, which their pages render). `add_commands` registers
``fdm report`` (entry point ``fdm.commands``; ``fdm case`` is `reporting.case_command`)."""
from __future__ import annotations

import os
import time


def _cmd_report(args):
    from fdm.errors import SceneError

    from . import dashboard, registry

    if args.list:                    # the named reports only (an unknown name refused), or every one
        print(dashboard.listing(args.names or None))
        return
    if not args.names and not args.all:
        raise SceneError("name reports (`fdm report --list` lists them) or give --all")
    todo = registry.ordered(None if args.all else args.names)
    from fdm.outputs import check_file

    for r in todo:                       # every page and figure writable before the first report is made
        for out in r.outputs:
            check_file(os.path.join(registry.ROOT, out), f"{r.name} output", make_folder=True)
    t_all, made = time.perf_counter(), 0
    for r in todo:
        solve = args.solve and r.computes
        if not solve and not r.stored:
            msg = f"{r.name}: nothing stored to make it from; `{r.command(True)}` computes it ({r.cost})"
            if args.all:
                print("skipped " + msg, flush=True)
                continue
            raise SceneError(msg)
        gone = registry.missing(r)
        if gone and not solve:
            fix = f"; `{r.command(True)}` computes {'them' if len(gone) > 1 else 'it'} ({r.cost})" if r.computes else ""
            msg = f"{r.name}: stored input(s) missing: {', '.join(gone)}{fix}"
            if args.all:                      # --all makes what it can and says what it skipped
                print("skipped " + msg, flush=True)
                continue
            raise SceneError(msg)
        t0 = time.perf_counter()
        registry.make(r, solve=solve)
        made += 1
        print(f"{r.name}: {time.perf_counter() - t0:.1f} s -> {', '.join(r.outputs)}", flush=True)
    path = dashboard.write()
    skipped = f", {len(todo) - made} skipped" if made < len(todo) else ""
    print(f"wrote {made} report(s) (files above{skipped}) in {time.perf_counter() - t_all:.0f} s "
          f"and the dashboard {path}")


def add_commands(sub):
    """`fdm report` (argparse subparsers of the fdm CLI)."""
    p = sub.add_parser("report", help="regenerate reports from stored data (--list: every report, in dependency order)")
    p.add_argument("names", nargs="*", metavar="NAME",
                   help="reports to make, or with --list to list (default: none; --all: every one that is stored)")
    p.add_argument("--list", action="store_true",
                   help="list the named reports, or every one: inputs, outputs, cost, command (writes nothing)")
    p.add_argument("--all", action="store_true", help="every report that can be made from stored data, in order")
    p.add_argument("--solve", action="store_true", help="compute what is missing first (see the costs in --list)")
    p.set_defaults(fn=_cmd_report)
