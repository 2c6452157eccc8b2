"""Command line: ``fdm solve SCENE.toml [--json]``, ``fdm demo``, ``fdm matrix``, ``fdm backends``
(and the subcommands of the packages above fdm, `fdm.plugins`).

Bad input (SceneError) and failed solves (SolveError) print one line and exit with status 2
and 3, an unusable path of the user's (OSError naming a file) or a failing file system (full,
read-only, forbidden) with status 4, without a traceback; so do bad arguments (an unknown
option or name: status 2, `Parser`). Global options (``-v``) are accepted before or after the
subcommand, and a command that writes files ends by naming them.
"""
from __future__ import annotations

import argparse
import errno
import json
import logging
import os
import sys

import numpy as np

from .errors import SceneError, SolveError
from .plugins import COMMANDS, REFERENCES, entry_points, plugin
from .validate import cap, show

log = logging.getLogger(__name__)

#: longest error line printed (a message is cut there and put on one line)
MESSAGE_WIDTH = 1000
#: failures of the file system (full disk or quota, read-only, permission, I/O) that name no path:
#: still one line, not a traceback
DISK_ERRNOS = {errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EACCES, errno.EPERM, errno.EIO}


def _table(result):
    rows = [("bulk", result.bulk_stress), ("fluid", result.fluid_stress), ("particle", result.particle_stress),
            ("lub. part", result.lubrication_stress)]
    out = [f"{'stress':<10}{'xx':>14}{'yy':>14}{'xy':>14}"]
    for name, s in rows:
        if s is not None:
            out.append(f"{name:<10}{s[0, 0]:>14.7f}{s[1, 1]:>14.7f}{s[0, 1]:>14.2e}")
    if result.lubrication_stress is not None:
        out.append(f"lub. part = pair stresslet of the lubrication correction ({result.info['n_lubrication_pairs']} "
                   "pairs), contained in bulk and particle")
    out.append(f"backend {result.backend}, relative residual {result.residual:.2e}, "
               f"{result.info.get('n_unknowns', '?')} unknowns")
    out.append("timings [s]: " + ", ".join(f"{k} {v:.3f}" for k, v in result.timings.items()))
    if result.mean_pressure_gradient is not None:
        g = result.mean_pressure_gradient
        out.append(f"periodic cell: mean pressure gradient ({g[0]:+.8e}, {g[1]:+.8e}); force on each particle:")
        out += [f"  {i:4d} {fx:+.8e} {fy:+.8e}" for i, (fx, fy) in enumerate(result.force)]
    if len(result.rigid) and result.scene.free.any():
        out.append("free particles U, V, omega:")
        out += [f"  {i:4d} {u:+.6e} {v:+.6e} {w:+.6e}" for i, (u, v, w) in enumerate(result.rigid) if result.scene.free[i]]
    return "\n".join(out)


def check_output_path(path, what, inputs=()):
    """SceneError unless `path` can be written as a file: its folder exists and is writable, it
    is not a folder itself and not one of the command's `inputs` (checked before a solve, not
    after; `fdm.outputs.check_file`)."""
    from .outputs import check_file

    check_file(path, what, inputs=inputs)


def cmd_solve(args):
    from . import solve
    from .io import read_scene, write_result

    scene = read_scene(args.scene)
    if args.output:
        check_output_path(args.output, "-o", inputs=(args.scene,))
    res = solve(scene, backend=args.backend)
    if args.output:
        write_result(res, args.output)
    print(json.dumps(res.summary(), indent=2) if args.json else _table(res))
    if args.output:              # after the result; on stderr with --json, so that stdout stays JSON
        print(f"wrote {args.output} (the result as JSON)", file=sys.stderr if args.json else sys.stdout)


def cmd_matrix(args):
    from .io import read_scene
    from .matrix import rhs_path, system, write_mtx

    scene = read_scene(args.scene)
    rhs = rhs_path(args.output)
    check_output_path(args.output, "OUT (the matrix file)", inputs=(args.scene,))
    check_output_path(rhs, f"the right-hand side file of OUT {show(args.output, 200)}", inputs=(args.scene,))
    data = system(scene)
    mtx, rhs = write_mtx(data, args.output)
    lay = data.layout
    print("layout: " + ", ".join(f"{k} {lay[k]}" for k in ("n_lambda", "n_rigid", "n_velocity_free", "n_pressure_free",
                                                           "n_mean_gradient")))
    print(f"wrote {mtx} (the matrix: {lay['n_unknowns']} unknowns, {data.U.nnz} nonzeros in the upper triangle; "
          f"symmetric) and {rhs} (the right-hand side)")


def cmd_backends(args):
    from . import backends

    for n in backends.names():
        print(f"{n:<10} {'available' if n in backends.available() else 'not installed'}")


def demo_plot(res, path):
    """Velocity magnitude and pressure along the positive x-axis (Fig. 3) and a pressure map."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .quadrature import evaluate

    fs = res.fields["fixed"]
    R = res.scene.particles[0].radius
    x = np.linspace(0.0, 0.5, 400)[:-1]
    pts = np.stack([x, np.zeros_like(x)], axis=1)
    pv, _ = evaluate(fs, res.fields["u"], res.fields["p"], pts)
    P = fs.basis_u.probes(pts.T) @ res.fields["u"]
    speed = np.hypot(P[: len(x)], P[len(x):])
    fig, ax = plt.subplots(1, 3, figsize=(14, 4))
    ax[0].plot(x, speed, "o", ms=2)
    ax[0].set(xlabel="x", ylabel="|u|", title="velocity magnitude on y = 0")
    ax[1].plot(x, pv, "o", ms=2)
    ax[1].set(xlabel="x", ylabel="p", title="pressure on y = 0")
    for a in ax[:2]:
        a.axvline(R, color="k", lw=0.8, ls="--")
    g = np.linspace(-0.2, 0.2, 161)
    X, Y = np.meshgrid(g, g)
    pp, _ = evaluate(fs, res.fields["u"], res.fields["p"], np.stack([X.ravel(), Y.ravel()], axis=1))
    cs = ax[2].contourf(X, Y, pp.reshape(X.shape), 30, cmap="RdBu_r")
    ax[2].plot(*res.fields["points"].T, "k.", ms=3)
    ax[2].set_aspect("equal")
    ax[2].set_title("pressure (fictitious fluid inside), collocation points")
    fig.colorbar(cs, ax=ax[2])
    fig.tight_layout()
    from .outputs import write_whole

    try:
        write_whole(path, lambda f: fig.savefig(f, format="png", dpi=110), binary=True)
    finally:
        plt.close(fig)


def demo_scene(grid, nc=None):
    """The scene of `fdm demo` and why it has its N_c: `nc` if given, else the paper's N_c on
    the paper's grid and the default rule (`fdm.scene.default_nc`) on any other, so that
    ``--grid`` alone gives a ring that fits the grid."""
    from . import scenes

    if nc is not None:
        why = "--nc"
    elif grid == scenes.PAPER_GRID:
        nc, why = scenes.PAPER_NC, f"the paper's on {grid}x{grid}"
    else:
        why = f"default rule 2 ceil(pi R / h), h = 1/{grid}"
    scene = scenes.paper_single(grid=grid, nc=nc, radius=0.05)
    return scene, why


def cmd_demo(args):
    from . import solve
    from .outputs import check_file, check_folder

    scene, why = demo_scene(args.grid, args.nc)
    check_folder(args.out, "--out")
    for name in ("paper_single.png", "paper_single.json"):
        check_file(os.path.join(args.out, name), "--out file", make_folder=True)
    print(f"Section 5 test: fixed disk R = 0.05 at the centre of the unit box, eps = 0.5, eta = 1, "
          f"{args.grid}x{args.grid} Q2-Q1, N_c = {scene.nc_of(0)} ({why})")
    res = solve(scene, backend=args.backend)
    print(_table(res))
    try:
        os.makedirs(args.out, exist_ok=True)
    except OSError as exc:
        raise SceneError(f"--out {show(args.out, 200)} cannot be created ({exc.strerror or exc})") from None
    path = os.path.join(args.out, "paper_single.png")
    demo_plot(res, path)
    from .io import write_result

    write_result(res, os.path.join(args.out, "paper_single.json"))
    print(f"particle contribution to the bulk stress: xx {res.particle_stress[0, 0]:.6f}, "
          f"yy {res.particle_stress[1, 1]:.6f}")
    reference = None if args.no_reference else plugin(REFERENCES, "paper_single")
    if reference is not None:
        import time

        t0 = time.perf_counter()
        ref = reference()
        tr = time.perf_counter() - t0
        pr = ref.particle_stress[0, 0]
        err = (res.bulk_stress[0, 0] - ref.bulk_stress[0, 0]) / pr
        print(f"boundary-fitted reference (NGSolve P4, {tr:.1f} s): bulk xx {ref.bulk_stress[0, 0]:.7f}, "
              f"fluid xx {ref.fluid_stress[0, 0]:.7f}, particle xx {pr:.7f} (estimated relative error "
              f"{ref.info['error_estimate']:.1e}: difference to P5)")
        print(f"fdm bulk xx error relative to the particle contribution: {100 * err:+.2f}% "
              f"(fdm {res.timings['total']:.1f} s); see reports/nc_convergence.md for N_c and grids")
    elif not args.no_reference:
        print("no boundary-fitted reference installed (entry point fdm.references:paper_single): fdm alone")
    print(f"wrote {path} and {os.path.join(args.out, 'paper_single.json')}")


class Parser(argparse.ArgumentParser):
    """argparse whose errors (an unknown option, a missing argument, a name not among the
    choices) are one line on stderr and exit status 2, like every other failure of the CLI."""

    def error(self, message):
        self.exit(2, f"{self.prog}: {cap(message, MESSAGE_WIDTH)} (`{self.prog} --help` shows the arguments)\n")


def global_options(p, default):
    """The options of the `fdm` command itself, accepted before the subcommand (`default` False)
    and after it (`argparse.SUPPRESS`: a subcommand that is not given one leaves the value of
    the command line before it)."""
    p.add_argument("-v", "--verbose", action="store_true", default=default,
                   help="log what is done (INFO messages) to stderr")


def parser():
    """The `fdm` argument parser, the subcommands of `fdm.plugins` included."""
    ap = Parser(prog="fdm", description="Fictitious-domain Stokes solver for rigid disks")
    global_options(ap, False)
    sub = ap.add_subparsers(dest="cmd", required=True, metavar="COMMAND")
    p = sub.add_parser("solve", help="solve one scene file")
    p.add_argument("scene", metavar="SCENE", help="scene file (TOML; e.g. cases/paper_single.toml)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--backend", default=None, help="linear solver (`fdm backends` lists them; default: the scene's, "
                   "else the best available)")
    p.add_argument("-o", "--output", default=None, help="also write the result as JSON to this file")
    p.set_defaults(fn=cmd_solve)
    p = sub.add_parser("demo", help="the paper's Section 5 test: print bulk stress, write a plot")
    p.add_argument("--grid", type=int, default=100, help="elements per side of the unit box (default 100, the paper's)")
    p.add_argument("--nc", type=int, default=None, help="collocation points on the ring (default: 28, the paper's, "
                   "on the 100x100 grid; the default rule 2 ceil(pi R / h) on any other --grid)")
    p.add_argument("--backend", default=None, help="linear solver (`fdm backends` lists them)")
    p.add_argument("--out", default="out", help="folder for paper_single.png and paper_single.json (default out)")
    p.add_argument("--no-reference", action="store_true", help="skip the boundary-fitted reference solve")
    p.set_defaults(fn=cmd_demo)
    p = sub.add_parser("matrix", help="write the linear system of a scene as Matrix Market (symmetric) + rhs")
    p.add_argument("scene", metavar="SCENE", help="scene file (TOML)")
    p.add_argument("output", metavar="OUT", help="matrix file, written under this exact name (e.g. OUT.mtx); "
                   "the right-hand side goes beside it (OUT.mtx -> OUT.rhs.mtx, OUT -> OUT.rhs.mtx)")
    p.set_defaults(fn=cmd_matrix)
    p = sub.add_parser("backends", help="list linear solver backends")
    p.set_defaults(fn=cmd_backends)
    # subcommands owned by other modules (`fdm run`, `fdm sweep`, `fdm case` / `fdm report`), found
    # by their entry points so that the CLI imports none of them
    for ep in entry_points(COMMANDS):
        add = plugin(COMMANDS, ep.name)
        if add is not None:
            add(sub)
    for p in sub.choices.values():
        global_options(p, argparse.SUPPRESS)
    return ap


def main(argv=None):
    try:
        args = parser().parse_args(argv)
    except SystemExit as exc:      # --help (0) or a bad argument (2, one line on stderr)
        return exc.code
    level = logging.INFO if args.verbose else logging.WARNING
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    for h in logging.getLogger().handlers:  # libraries that set their own logger levels (dask)
        h.setLevel(level)
    return guarded(lambda: args.fn(args))


def guarded(fn, prog="fdm"):
    """Run ``fn()`` and turn the project's errors into one line on stderr and an exit status (2 bad
    input, 3 failed solve, 4 unusable file or failing file system); 0 on success."""
    try:
        fn()
    except SceneError as exc:
        print(f"{prog}: invalid input: {cap(exc, MESSAGE_WIDTH)}", file=sys.stderr)
        return 2
    except SolveError as exc:
        print(f"{prog}: solve failed: {cap(exc, MESSAGE_WIDTH)}", file=sys.stderr)
        return 3
    except BrokenPipeError:
        # the reader of stdout went away (`fdm demo | head`): stop quietly, as a Unix tool does
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            pass
        return 0
    except OSError as exc:
        if exc.filename is None:
            if exc.errno not in DISK_ERRNOS:  # not about a path of the user's: a bug or a system failure
                raise
            print(f"{prog}: file system error: {exc.strerror or exc}", file=sys.stderr)
            return 4
        print(f"{prog}: cannot use {show(str(exc.filename), 200)}: {exc.strerror or exc}", file=sys.stderr)
        return 4
    return 0


def script(main_fn, argv=None):
    """The `__main__` of a ``python -m cases.X`` / ``reporting.X`` script: ``main_fn(argv)``
    under `guarded`, then exit with its status (no traceback on bad input or a failing disk)."""
    prog = os.path.basename(sys.argv[0]) or "python"
    sys.exit(guarded(lambda: main_fn(argv), prog=prog))


if __name__ == "__main__":
    sys.exit(main())
