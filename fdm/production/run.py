"""Production runs of suspension dynamics (Section 7): ``fdm run CASE.toml [--resume] [--steps N]``.

A case file is a scene file (`fdm.io`) plus a ``[run]`` table::

    [run]
    name = "suspension_150"
    dt = 0.05                 # time step (Eqs. 19-20)
    n_steps = 2000            # total number of configurations (--steps overrides)
    checkpoint_every = 10     # steps between checkpoints (and CSV flushes)
    snapshot_every = 100      # steps between VTK snapshots (0 = none)
    seed = 1                  # relocation RNG (initial positions: the [random] table's seed)
    output = "runs/suspension_150"     # series.csv, checkpoint.npz, PNG plots (small)
    snapshots = "out/suspension_150"      # VTK files (large, not committed); "" = none
    report = "reports/suspension_150.md"  # summary report ("" = none)
    max_draws = 1000          # relocation draws before giving up (SceneError)
    plots = true
    repulsion_range = 0.0     # Glowinski-type short-range repulsion (0 = off, as the paper)
    repulsion_stiffness = 1.0

Relative paths are relative to the current directory. Outputs: ``series.csv`` (one row per
configuration n, every quantity of `measure`), ``checkpoint.npz`` (`fdm.production.checkpoint`), VTK
snapshots ``step_NNNNNN.vtu`` (velocity and pressure at the mesh vertices, region tags), the
PNG plots and the report (`reporting.suspension_report`, found by its entry point), ``positions.npz`` (the positions of every
checkpoint step, `fdm.production.checkpoint.load_positions`) and ``case.toml`` (the case file the run was
started with). ``--resume`` continues from the last checkpoint: rows after it are dropped from
the CSV and recomputed, so the trajectory and the series are those of an uninterrupted run.
"The same" means to round-off: the checkpoint restores bit-identical state, but threaded
PARDISO is not bitwise reproducible from one call to the next (~1e-15), so two uninterrupted
runs differ at that level too (and, the dynamics being chaotic, such differences grow over
thousands of steps; statistics are unaffected).

A run folder owns its run (`fdm.production.run_folder`): a start over an existing run is refused
unless ``--overwrite`` (or ``--resume``) is given; ``run.lock`` keeps a second writer out (the
stale lock of a killed run is reported and taken over); ``--resume`` refuses a case whose
physics differs from the checkpoint's record (`fdm.production.checkpoint.verify`) and names what changed;
a damaged checkpoint or series is a one-line SceneError. The output paths (``output``,
``snapshots``, ``report``) are checked before the first step (`check_outputs`), and a refused
start leaves the disk as it found it: nothing is written until the run's solver is built.
"""
from __future__ import annotations

import logging
import os
import sys
import time

import numpy as np

from . import checkpoint
from .dynamics import Dynamics, State, overlaps
from .. import options
from ..errors import SceneError
from ..io import scene_from_dict
from ..rheology import centre_in
from .region import area_fraction, half_A, neighbour_distances, region_stress
from .run_folder import RunLock, case_toml, existing_run, record_case

log = logging.getLogger(__name__)

#: the [run] keys and their defaults (`fdm.options.RUN`)
RUN_KEYS = {k: o.default for k, o in options.RUN.items()}
#: the kind of each [run] key (`fdm.validate`)
RUN_SPEC = options.spec(options.RUN)

COLUMNS = ["step", "t", "strain", "phi", "n_A", "n_int", "n_cint", "n_cext", "sxx", "syy", "sxy", "syx",
           "eps_eff", "eta_r", "p_mean", "d_h", "d_v", "relocations", "clamps", "n_overlap", "min_gap",
           "n_dropped", "residual", "t_ring", "t_system", "t_factor", "t_solve", "t_bulk", "t_measure", "t_step",
           "rss_mb"]
#: the machine-dependent columns (wall times, residual, memory): not part of a run's physics
TIMING = [c for c in COLUMNS if c.startswith("t_")] + ["residual", "rss_mb"]
#: the header of a series without the rss_mb column (older run folders): still resumable and readable
OLD_COLUMNS = COLUMNS[:-1]


class Case:
    """A parsed case file: the scene and the run options."""

    def __init__(self, scene, run, path=None):
        self.scene, self.run, self.path = scene, run, path


def case_from_dict(d, path=None):
    """Build a `Case` from the dict of a case file (scene part by `fdm.io.scene_from_dict`).

    Every [run] key is type-checked (`RUN_SPEC`); dt must not let a particle cross the whole
    relocation band in one step (`fdm.validate.max_time_step`)."""
    from ..backends import names
    from ..validate import check_table, check_time_step

    d = dict(d)
    run = check_table("run", d.pop("run", {}), {**{k: RUN_SPEC[k] for k in RUN_KEYS}, "backend": tuple(names())})
    opts = {**RUN_KEYS, **run}
    if opts["name"] is None:
        opts["name"] = os.path.splitext(os.path.basename(path))[0] if path else "run"
    if opts["output"] is None:
        opts["output"] = os.path.join("out", opts["name"])
    scene = scene_from_dict(d)
    if type(scene.domain).__name__ == "Periodic":
        raise SceneError("fdm run: time stepping in a periodic cell is not implemented (relocation and the "
                         "region stress assume a bounded domain); solve single configurations with fdm solve")
    check_time_step(opts["dt"], scene)
    return Case(scene, opts, path)


def read_case(path):
    """Read a TOML case file."""
    from ..io import load_toml

    d = load_toml(path, "case")
    return case_from_dict(d, path)


def measure(res, state):
    """Every per-configuration quantity of Section 6.2 / 7 for configuration `state` solved in
    `res` (one CSV row, dict in `COLUMNS` order)."""
    t0 = time.perf_counter()
    scene = res.scene
    half = half_A(scene.domain)
    rs = region_stress(res)
    c = state.centres
    dh, dv = neighbour_distances(c, half)
    nov, gap = overlaps(c, scene.radii)
    cin = centre_in(c, half)
    s, tm = rs.stress, res.timings
    row = {"step": state.step, "t": state.t, "strain": scene.eps * state.t,
           "phi": area_fraction(c, scene.radii, half), "n_A": int(cin.sum()), "n_int": rs.n_int,
           "n_cint": rs.n_cint, "n_cext": rs.n_cext, "sxx": s[0, 0], "syy": s[1, 1], "sxy": s[0, 1], "syx": s[1, 0],
           "eps_eff": rs.eps_eff, "eta_r": rs.eta_r, "p_mean": rs.p_mean, "d_h": dh, "d_v": dv,
           "relocations": state.relocations, "clamps": state.clamps, "n_overlap": nov, "min_gap": gap,
           "n_dropped": res.info.get("n_dropped", 0), "residual": res.residual, "t_ring": tm.get("ring", 0.0),
           "t_system": tm.get("system", 0.0), "t_factor": tm.get("ordering", 0.0) + tm.get("analysis", 0.0) + tm.get("numeric", 0.0), "t_solve": tm.get("solve", 0.0),
           "t_bulk": tm.get("bulk_stress", 0.0)}
    row["t_measure"] = time.perf_counter() - t0
    return row


def rss_mb(reset=True):
    """Peak resident set size of this process since the last call, MB (the ``rss_mb`` column:
    the peak within one step, the step's matrices and factor included).

    Reads VmHWM of /proc/self/status and then resets it (writing 5 to /proc/self/clear_refs,
    Linux >= 4.0); where the reset is refused it is the peak since the process started, and
    where /proc does not exist, nan."""
    vals = {}
    try:
        with open("/proc/self/status") as f:
            for ln in f:
                if ln.startswith(("VmHWM:", "VmRSS:")):
                    vals[ln.split(":")[0]] = int(ln.split()[1]) / 1024.0
    except OSError:
        return float("nan")
    if reset:
        try:
            with open("/proc/self/clear_refs", "w") as f:
                f.write("5")
        except OSError:
            pass
    return vals.get("VmHWM", vals.get("VmRSS", float("nan")))


def _fmt(v):
    return repr(int(v)) if isinstance(v, (int, np.integer)) else repr(float(v))


def read_series(path):
    """The CSV time series as a dict of float arrays (complete rows only)."""
    with open(path) as f:
        head = f.readline().strip().split(",")
        rows = [ln.strip().split(",") for ln in f]
    rows = [r for r in rows if len(r) == len(head)]
    arr = np.array(rows, dtype=float).reshape(-1, len(head))
    return {k: arr[:, i] for i, k in enumerate(head)}


def _kept_series(path, step):
    """The lines of the series `path` a resume at checkpoint `step` keeps: the header and the
    complete rows with step < `step`. The rows kept must be steps 0 .. step-1; otherwise
    (missing, empty or short series) a SceneError is raised. Reads only."""
    if not os.path.isfile(path):
        raise SceneError(f"time series {path!r} is missing: cannot resume from checkpoint step {step} "
                         "(restore it or start over with --overwrite)")
    with open(path, encoding="utf-8", errors="replace") as f:
        lines = f.readlines()
    header = lines[0].rstrip("\n").split(",") if lines else None
    if header not in (COLUMNS, OLD_COLUMNS):
        what = "empty" if not lines else "without the expected header"
        raise SceneError(f"time series {path!r} is {what}: cannot resume from checkpoint step {step} "
                         "(restore it or start over with --overwrite)")
    n = len(header)
    pad = ",nan" * (len(COLUMNS) - n)     # a series from before rss_mb: its rows get rss_mb = nan
    keep, steps = [",".join(COLUMNS) + "\n"], []
    for ln in lines[1:]:
        head = ln.split(",", 1)[0]
        if ln.endswith("\n") and len(ln.split(",")) == n and head.isdigit() and int(head) < step:
            keep.append(ln[:-1] + pad + "\n")
            steps.append(int(head))
    if steps != list(range(step)):
        raise SceneError(f"time series {path!r} has {len(steps)} rows before checkpoint step {step}, expected steps "
                         f"0..{step - 1}: cannot resume (restore it or start over with --overwrite)")
    return keep


def _truncate_series(path, step):
    """Keep the header and the complete rows with step < `step` (resume after a kill).

    The rows kept must be steps 0 .. step-1; otherwise (missing, empty or short series) a
    SceneError is raised before the file is touched. The file is rewritten atomically."""
    from ..outputs import write_whole

    write_whole(path, "".join(_kept_series(path, step)))


def write_vtk(res, path, state=None):
    """VTK snapshot (meshio): velocity and pressure at the mesh vertices, region tag per cell,
    and the particle centres/radii as field data."""
    import meshio

    from ..outputs import write_whole_by_path

    fs = res.fields["fixed"]
    m = fs.grid.mesh
    u, p = res.fields["u"], res.fields["p"]
    pts = np.column_stack([m.p.T, np.zeros(m.p.shape[1])])
    vel = u[fs.basis_u.nodal_dofs].T
    pv = p[fs.basis_p.nodal_dofs[0]]
    reg = np.searchsorted(np.array(["A", "B", "C"]), fs.grid.region)
    fd = {}
    if state is not None:
        fd = {"centres": state.centres, "radii": res.scene.radii, "time": np.array([state.t])}
    mesh = meshio.Mesh(pts, [("quad", m.t.T)], point_data={"velocity": np.column_stack([vel, np.zeros(len(vel))]),
                                                           "pressure": pv},
                       cell_data={"region": [reg]}, field_data=fd)
    # written whole: a temporary .vtu in the same folder, moved into place (meshio writes VTU by
    # path only); a full disk is a one-line SceneError naming `path`, the old snapshot is kept
    write_whole_by_path(path, lambda tmp: mesh.write(tmp, file_format="vtu"))


def _hms(s):
    s = int(max(s, 0))
    return f"{s // 3600}h{s % 3600 // 60:02d}m{s % 60:02d}s"


def make_dynamics(case, ordering="fixed-fluid"):
    """The `Dynamics` (scene template, time step, relocation rule and the `fdm.solver.Solver`
    with its fixed fluid blocks) of a case; `run_case(dynamics=)` reuses one across calls."""
    o = case.run
    return Dynamics(case.scene, float(o["dt"]), max_draws=int(o["max_draws"]), backend=o["backend"],
                    repulsion_range=float(o["repulsion_range"]),
                    repulsion_stiffness=float(o["repulsion_stiffness"]), ordering=ordering)


def _same_dynamics(dyn, case, ordering):
    """Refuse a reused `Dynamics` that is not the one `make_dynamics(case, ordering)` builds."""
    o = case.run
    mine = (float(o["dt"]), int(o["max_draws"]), o["backend"], float(o["repulsion_range"]),
            float(o["repulsion_stiffness"]), ordering)
    theirs = (dyn.dt, dyn.max_draws, dyn.backend, dyn.repulsion_range, dyn.repulsion_stiffness, dyn.ordering)
    same_particles = ([(p.radius, p.nc) for p in dyn.scene.particles] == [(p.radius, p.nc) for p in case.scene.particles]
                      and dyn.scene.lubrication == case.scene.lubrication and dyn.scene.compute == case.scene.compute)
    if mine != theirs or not same_particles:
        raise SceneError(f"run {o['name']}: the Dynamics given to reuse was built for another case "
                         f"(dt, max_draws, backend, repulsion, ordering: {theirs} against {mine})")
    dyn.solver.check(case.scene)


def run_case(case, resume=False, steps=None, progress=True, on_step=None, overwrite=False, ordering="fixed-fluid",
             dynamics=None):
    """Run (or resume) a case.

    Parameters
    ----------
    case : Case or path
    resume : continue from ``output/checkpoint.npz`` (refused if the case's physics differs
        from the checkpoint's record)
    steps : total number of configurations (overrides ``[run] n_steps``)
    progress : print one progress line per step to stderr, numbered like the series (from 0)
    on_step : callable(step, row) called after each row is written (tests use it to stop a run)
    overwrite : start over in an output folder that already holds a run; without it (and
        without `resume`) such a start is refused
    ordering : PARDISO ordering of the run's `fdm.solver.Solver` ('fixed-fluid';
        'metis-each-step' is there for benchmarks; answers agree to round-off)
    dynamics : a `Dynamics` of this case to reuse (`make_dynamics`; a sweep's chunks share one,
        so the fixed blocks and the fluid ordering are built once per run), or None

    Returns
    -------
    (State after the last step, path of the CSV series). A resume of a run that already has
    the steps asked for (or more) checks the run folder and writes nothing.
    """
    if resume and overwrite:
        raise SceneError("--resume and --overwrite exclude each other: continue the run or start it over")
    if steps is not None and (isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 1):
        raise SceneError(f"number of steps (--steps) must be an integer >= 1 (the total number of configurations "
                         f"of the run), got {steps!r}")
    if not isinstance(case, Case):
        case = read_case(case)
    o = case.run
    out = o["output"]
    n_total = int(steps if steps is not None else o["n_steps"])
    if n_total < 1:
        raise SceneError(f"number of steps must be >= 1 (the total number of configurations of the run), got {n_total}")
    Dynamics.check(case.scene, float(o["dt"]))
    if dynamics is not None:
        _same_dynamics(dynamics, case, ordering)

    check_outputs(case)

    def _dynamics():   # built after the run folder's checks: a refused start costs no assembly
        return dynamics if dynamics is not None else make_dynamics(case, ordering)
    made = _missing_folders(out)
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as exc:
        raise SceneError(f"run folder {out!r} cannot be created ({exc.strerror or exc})") from None
    try:
        with RunLock(out):
            return _run_locked(case, _dynamics, resume, overwrite, n_total, progress, on_step)
    except BaseException:
        for folder in made:   # a refused start leaves no folder behind (a run that wrote files keeps it)
            try:
                os.rmdir(folder)
            except OSError:
                break
        raise


def _missing_folders(path):
    """The folders `os.makedirs(path)` would create, deepest first."""
    made, p = [], os.path.abspath(path)
    while not os.path.lexists(p):
        made.append(p)
        p = os.path.dirname(p)
    return made


#: what a run writes into its run folder (none of it may be the report or the case file)
RUN_FOLDER_FILES = ("series.csv", "checkpoint.npz", "positions.npz", "case.toml", "run.lock", "memory.json",
                    "series.png", "fields.png", "stopped.json")


def check_outputs(case):
    """Refuse, before the first step, a case whose output paths cannot be used: the run folder
    and the snapshot folder must be folders that exist or can be made, the report a file that can
    be written; none of them may be the case file, and the report no file of the run folder."""
    from ..outputs import check_file, check_folder

    o = case.run
    src = (("the case file", case.path),) if case.path else ()
    check_folder(o["output"], "[run] output", inputs=src)
    if o["snapshots"] and int(o["snapshot_every"]) > 0:
        check_folder(o["snapshots"], "[run] snapshots", inputs=src)
    if o["report"]:
        own = tuple((f"the run's own {f}", os.path.join(o["output"], f)) for f in RUN_FOLDER_FILES)
        check_file(o["report"], "[run] report", inputs=src + own, make_folder=True)


def _case_text(case, physics):
    """The text of the case file the run was given, if that file still describes this case's
    physics (a Case built from an edited dict may name a file it no longer matches); else the
    case written out as TOML (`fdm.production.run_folder.case_toml`)."""
    if case.path and os.path.isfile(case.path):
        try:
            with open(case.path, encoding="utf-8") as f:
                text = f.read()
            src = read_case(case.path)
            same = checkpoint.physics_hash(checkpoint.physics_record(src.scene, src.run)) == checkpoint.physics_hash(physics)
            if same:
                return text
        except (OSError, UnicodeDecodeError, ValueError) as exc:   # SceneError is a ValueError
            log.warning("case file %s cannot be re-read (%s): writing the parsed case instead", case.path, exc)
    return case_toml(case.scene, case.run)


def _check_start(case, resume, overwrite):
    """(state, positions, begin) of a start, after the run folder's checks (`run_case`, lock
    held). Nothing is written until ``begin()`` is called: a start refused before it leaves the
    run folder as it was."""
    o = case.run
    out = o["output"]
    ck, csv = os.path.join(out, "checkpoint.npz"), os.path.join(out, "series.csv")
    n = len(case.scene.particles)
    if resume:
        state, info = checkpoint.load_info(ck)
        checkpoint.verify(ck, state, info, checkpoint.physics_record(case.scene, o))
        positions = checkpoint.PositionLog.resume(out, n, state.step)
        keep = _kept_series(csv, state.step)

        def begin():
            from ..outputs import write_whole

            write_whole(csv, "".join(keep))
            log.info("resuming %s at step %d", o["name"], state.step)
        return state, positions, begin
    found = existing_run(out)
    if found and not overwrite:
        raise SceneError(f"run folder {out!r} already holds a run ({', '.join(found)}): continue it with --resume "
                         "or start over with --overwrite")

    def begin():
        from ..outputs import fs_error, write_whole

        if found:
            log.warning("run folder %s: starting over (overwrite), replacing %s", out, ", ".join(found))
        for f in ("checkpoint.npz", checkpoint.POSITIONS):
            try:
                if os.path.exists(os.path.join(out, f)):
                    os.remove(os.path.join(out, f))
            except OSError as exc:
                raise fs_error(exc, os.path.join(out, f), "cannot remove") from None
        write_whole(csv, ",".join(COLUMNS) + "\n")
    state = State.initial(case.scene.centres, [p.theta for p in case.scene.particles], seed=int(o["seed"]))
    return state, checkpoint.PositionLog(out, n), begin


def _start(case, resume, overwrite):
    """The state to start from, after the run folder's checks, with the series started (or
    truncated to the checkpoint on a resume)."""
    state, positions, begin = _check_start(case, resume, overwrite)
    begin()
    return state, positions


def _append(f, text, path, sync=False):
    """Append `text` to the open series `f` of `path` and flush it (and fsync with `sync`); a
    failing disk is a one-line SceneError naming the series."""
    try:
        f.write(text)
        f.flush()
        if sync:
            os.fsync(f.fileno())
    except OSError as exc:
        from ..outputs import fs_error

        raise fs_error(exc, path, "cannot append to", "the complete rows and the last checkpoint are kept: "
                       "make room, then continue with --resume") from None


def _run_locked(case, dynamics, resume, overwrite, n_total, progress, on_step):
    o = case.run
    out = o["output"]
    ck, csv = os.path.join(out, "checkpoint.npz"), os.path.join(out, "series.csv")
    state, positions, begin = _check_start(case, resume, overwrite)
    if resume and state.step >= n_total:   # a finished run: checked, nothing run, nothing rewritten
        log.info("%s: the checkpoint is at step %d, the run asks for %d: nothing to do", o["name"], state.step, n_total)
        return state, csv
    dyn = dynamics()
    begin()                         # the first write to the run folder: every check is behind it
    physics = checkpoint.physics_record(case.scene, o)
    record_case(out, _case_text(case, physics))
    meta = {"name": o["name"], "n_particles": len(case.scene.particles), "dt": dyn.dt, "case": case.path,
            "physics": physics, "physics_hash": checkpoint.physics_hash(physics)}

    def save():
        positions.add(state)        # first: a kill in between leaves a log the resume truncates
        checkpoint.save(ck, state, meta)

    snap = o["snapshots"] if int(o["snapshot_every"]) > 0 else ""
    if snap:
        try:
            os.makedirs(snap, exist_ok=True)
        except OSError as exc:
            raise SceneError(f"[run] snapshots {snap!r} cannot be created ({exc.strerror or exc})") from None
    res, t_start, n0, times = None, time.perf_counter(), state.step, []
    rss_mb()                        # the first row's peak counts from here
    with open(csv, "a") as f:
        while state.step < n_total:
            t0 = time.perf_counter()
            new, res = dyn.step(state)
            row = measure(res, state)
            row["t_step"] = time.perf_counter() - t0
            row["rss_mb"] = rss_mb()
            _append(f, ",".join(_fmt(row[c]) for c in COLUMNS) + "\n", csv)
            if snap and state.step % int(o["snapshot_every"]) == 0:
                write_vtk(res, os.path.join(snap, f"step_{state.step:06d}.vtu"), state)
            times.append(row["t_step"])
            if progress:
                sps = float(np.mean(times[-20:]))
                print(f"{o['name']}: step {state.step} ({state.step + 1} of {n_total}) strain {row['strain']:.3f} "
                      f"phi {row['phi']:.4f} eta_r {row['eta_r']:.4f} {sps:.2f} s/step "
                      f"ETA {_hms(sps * (n_total - state.step - 1))}", file=sys.stderr, flush=True)
            if on_step is not None:
                on_step(state.step, row)
            state = new
            if state.step % int(o["checkpoint_every"]) == 0:
                _append(f, "", csv, sync=True)    # the rows before a checkpoint are on disk before it is
                save()
        _append(f, "", csv, sync=True)
    save()
    log.info("%s: %d steps in %.1f s", o["name"], state.step - n0, time.perf_counter() - t_start)
    if o["plots"] or o["report"]:
        from ..plugins import RUN_REPORT, plugin

        finish = plugin(RUN_REPORT)        # reporting.suspension_report.finish (pyproject.toml)
        if finish is None:
            log.warning("%s: no run renderer installed (entry point %s): no plots or report", o["name"], RUN_REPORT)
        else:
            finish(case, read_series(csv), res, state)
    _write_memory(out, csv)
    return state, csv


def _write_memory(out, csv):
    """``memory.json`` in the run folder: the rss_mb summary of the series
    (`fdm.production.memory`) and the peak RSS of the end of the run (last checkpoint, plots and
    report), which no series row holds."""
    import json

    from ..outputs import write_whole
    from .memory import summary

    rec = {"steps": summary(read_series(csv)), "end_of_run_peak_mb": rss_mb()}
    write_whole(os.path.join(out, "memory.json"), json.dumps(rec, indent=2))


def written(case):
    """The files a run leaves (run folder files that exist, the report, the snapshot folder), for
    the command's last line."""
    o = case.run
    out = o["output"]
    names = ["series.csv", "checkpoint.npz", checkpoint.POSITIONS, "case.toml", "memory.json"]
    names += ["series.png", "fields.png"] if o["plots"] else []
    files = [f for f in names if os.path.isfile(os.path.join(out, f))]
    text = f"{out}{os.sep}: {', '.join(files)}"
    if o["report"] and os.path.isfile(o["report"]):
        text += f"; report {o['report']}"
    if o["snapshots"] and int(o["snapshot_every"]) > 0 and os.path.isdir(o["snapshots"]):
        text += f"; snapshots in {o['snapshots']}"
    return text


def _span(first, last):
    """'steps 3-7', 'step 3' or 'no step' (series steps `first` to `last`)."""
    return "no step" if last < first else f"step {first}" if last == first else f"steps {first}-{last}"


def cmd_run(args):
    case = read_case(args.case)
    n_total = int(args.steps if args.steps is not None else case.run["n_steps"])
    ran = []
    state, csv = run_case(case, resume=args.resume, steps=args.steps, progress=not args.quiet,
                          overwrite=args.overwrite, ordering=args.ordering, on_step=lambda step, row: ran.append(step))
    name, have = case.run["name"], _span(0, state.step - 1)
    if args.resume and not ran:
        asks = "--steps" if args.steps is not None else "[run] n_steps"
        print(f"{name}: nothing to do: the series already has {have} and {asks} asks for {n_total} steps; "
              f"nothing written (to go on: --steps N with N > {state.step})")
        return
    ran = _span(ran[0], ran[-1]) if ran else "no step"
    print(f"{name}: ran {ran} (the series has {have}), {state.relocations} relocations; wrote {written(case)}")


def add_commands(sub):
    """Register the run subcommands on the `fdm` CLI (argparse subparsers)."""
    p = sub.add_parser("run", help="run (or resume) a suspension dynamics case into its run folder")
    p.add_argument("case", help="case file: a scene TOML with a [run] table")
    p.add_argument("--resume", action="store_true", help="continue from the case's last checkpoint")
    p.add_argument("--overwrite", action="store_true",
                   help="start over in an output folder that already holds a run (its series is lost)")
    p.add_argument("--steps", type=int, default=None, help="total number of steps (overrides [run] n_steps)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress line per step")
    p.add_argument("--ordering", default="fixed-fluid", choices=["fixed-fluid", "metis-each-step", "amd-each-step"],
                   help="PARDISO ordering (default fixed-fluid; metis-each-step and amd-each-step order the whole matrix every step, for benchmarks)")
    p.set_defaults(fn=cmd_run)
