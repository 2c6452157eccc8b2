"""Every report of `reports/`, what it reads, what it writes and how to make it.

A report is a few functions and a declaration (its `Report` below):

    analyse(**params) -> data         the study: plain data (`reporting.store` saves it); it may solve
    load() -> data                    instead of analyse, where the data is read from run folders,
                                      sweeps or benchmarks (stored files only, never a solve)
    render(data, out_dir, made) -> [paths]
                                      the page: reads nothing but ``data`` and writes only into
                                      ``out_dir``; ``made`` (`reporting.store.Made`) is the
                                      command and wall time that produced ``data``, which pages quote
    headline(data) -> str             the result in one line, with its numbers (the dashboard quotes it)
    make(out_dir) -> [paths]          instead of analyse and render, for a report that is one
                                      computation writing its files (the README figure); its
                                      ``load`` reads back the numbers the headline quotes

The study (``analyse``, ``load``) is a module of `cases`, the page (``render``, ``headline``) the
module of the same name in `reporting.pages`; this module is the one that names both
(tests/test_layering.py). A `Report` names them as ``"module:function"`` strings, imported when
the report is made (so that listing the registry imports no solver), with its inputs (run
folders, stored solves, other reports' JSON: paths or globs under the checkout), its outputs, the
reports whose outputs it reads (``after``) and the time a from-scratch run takes.

The constants of a study that its page quotes (a grid, a radius, a command, its docstring's
introduction) are declared once, in the study module's ``QUOTED`` dict (plain values: numbers,
strings, tuples, arrays). The page gets them as ``data["quoted"]`` (`page_data`, the one place
that hands data to a page: `render_page`, `page_headline`), so that a page imports no study and
keeps no copy of one; ``QUOTED`` is read when the page is made and never stored, the stored data
staying what the study computed. `make` alone runs the reports:

    fdm report NAME [NAME ...]   render from what is stored (`store.load`, or ``load()``)
    fdm report ... --solve       analyse first (minutes to hours: see --list), store, render
    fdm report --list            every report, in dependency order
    fdm report --all             every report that can be made from stored data, in order

`reporting.dashboard` turns the registry into reports/README.md.
"""
from __future__ import annotations

import glob
import importlib
import importlib.util
import os
import sys
import time
from dataclasses import dataclass, field

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@dataclass(frozen=True)
class Report:
    name: str
    about: str
    outputs: tuple
    inputs: tuple = ()
    after: tuple = ()
    cost: str = "seconds"
    #: ``"module:function"`` of ``analyse(**params) -> data`` (None: nothing to compute)
    analyse: str = None
    #: keyword arguments of ``analyse`` (of ``load`` where there is no analyse: the folder it reads)
    params: dict = field(default_factory=dict)
    #: ``"module:function"`` of ``load() -> data`` from stored files (instead of the store)
    load: str = None
    #: ``"module:function"`` of ``render(data, out_dir, made) -> [paths]``
    render: str = None
    #: ``"module:function"`` of ``headline(data) -> str``
    headline: str = None
    #: the command a ``load`` report's page quotes as the one that made its data (default: the
    #: report's own ``fdm report NAME``)
    made_by: str = None
    #: name of the stored data in `reporting.store` (default: the report's name)
    stored_as: str = None
    #: markdown file whose headline numbers the dashboard quotes (the first output by default)
    page: str = None
    tags: tuple = field(default_factory=tuple)
    #: ``"module:function"`` of ``make(out_dir) -> [paths]``, a report that is one computation
    #: writing its files: the README figure, whose fields are not stored (its ``load`` reads the
    #: numbers it wrote back, for the headline)
    make: str = None

    @property
    def stored(self):
        """True when the report regenerates from stored data alone."""
        return self.render is not None or self.make is not None

    @property
    def store_name(self):
        return self.stored_as or self.name

    def command(self, solve=False):
        return f".venv/bin/fdm report {self.name}" + (" --solve" if solve and self.computes else "")

    @property
    def computes(self):
        """True when ``--solve`` computes something (an analysis)."""
        return self.analyse is not None


def _stored_case(name, about, outputs, cost, **kw):
    """A case of `cases` (``cases.<name>:run(quick)`` analyses) whose page is
    `reporting.pages.<name>` and whose data is kept in runs/reports/<name>.json."""
    return Report(name, about, outputs, inputs=(f"runs/reports/{name}.json",) + kw.pop("inputs", ()), cost=cost,
                  analyse=f"cases.{name}:run", render=f"reporting.pages.{name}:render",
                  headline=f"reporting.pages.{name}:headline", **kw)


def _sweep(path):
    """The page of a viscosity sweep from its run folders (what ``fdm sweep PATH --report-only`` writes)."""
    return {"load": "reporting.sweep_data:load", "params": {"sweep_file": path},
            "render": "reporting.pages.viscosity_sweep:render", "headline": "reporting.pages.viscosity_sweep:headline"}


def _run(case):
    """The report of a finished `fdm run` from its run folder."""
    return {"load": "reporting.suspension_report:load", "params": {"case_file": case},
            "render": "reporting.pages.suspension_run:render", "headline": "reporting.pages.suspension_run:headline"}


S5 = "Section 5 validation case, both solvers side by side"

REPORTS = (
    # ---- Section 5: the single-disk validation cases (computed from scratch)
    _stored_case("nc_convergence", f"N_c convergence of the bulk stress (Figs. 4-6). {S5}", ("reports/nc_convergence.md", "reports/nc_convergence.png"), "~5 min"),
    _stored_case("rotation_invariance", f"Rotation of the collocation ring (Fig. 7). {S5}", ("reports/rotation_invariance.md", "reports/rotation_invariance.png"), "~2 min"),
    _stored_case("stress_split", f"Fluid / particle stress split (Eqs. 23, 26). {S5}", ("reports/stress_split.md", "reports/stress_split.png"), "~2 min"),
    _stored_case("local_fields", f"Local velocity and pressure (Fig. 3). {S5}", ("reports/local_fields.md", "reports/local_fields.png", "reports/local_fields.csv"), "~2 min"),
    _stored_case("exact_strain", f"Exact pure-strain solutions. {S5}", ("reports/exact_strain.md", "reports/exact_strain.png"), "~2 min"),
    _stored_case("speed_vs_error", f"Wall time against error, fdm and the reference. {S5}", ("reports/speed_vs_error.md", "reports/speed_vs_error.png"), "~5 min"),
    _stored_case("hard_cases", f"Near contact, overlap, region borders, too many points. {S5}", ("reports/hard_cases.md",), "~3 min"),
    Report("bfm_convergence", "The boundary-fitted reference against itself: order and mesh convergence on the Section 5 test", ("reports/bfm_reference.md", "reports/bfm_convergence.png"), cost="~10 min", inputs=("runs/reports/bfm_convergence.json",), analyse="cases.bfm_convergence:analyse", render="reporting.pages.bfm_convergence:render", headline="reporting.pages.bfm_convergence:headline"),
    Report("nc_opt_fig23", "N_c,opt of the single-disk scan at the Fig. 23 radii (Section 5.2)", ("reports/nc_opt_fig23.md",), cost="~10 min", inputs=("runs/reports/nc_opt_fig23.json",), analyse="cases.nc_opt_fig23:analyse", render="reporting.pages.nc_opt_fig23:render", headline="reporting.pages.nc_opt_fig23:headline"),
    Report("paper_single", "The README figure: the Section 5 test on 100x100, N_c = 28 (`fdm demo`; made by its 1-minute solve: the figure needs the fields, which are not stored)", ("reports/paper_single.png", "reports/paper_single.json"), cost="~1 min", make="cases.paper_single:make", load="cases.paper_single:load", headline="reporting.pages.paper_single:headline"),
    _stored_case("periodic_array", "Drag of a square array of cylinders against Sangani & Acrivos (1982) and the periodic reference", ("reports/periodic_array.md", "reports/periodic_array.png", "reports/periodic_array.json"), "~11 min"),
    Report("particle_description", "The paper's ring against rings with a held interior on every gauge: Section 5, exact strain, rotation, square array, random cell, pairs, the 36 Fig. 23 snapshots, cost", ("reports/particle_description.md", "reports/particle_description.png"), inputs=("runs/particle_description/*.json", "runs/radius_accuracy_table/*.json", "runs/near_contact/rows.json"), cost="~15 min per layout (resumable per gauge)", load="cases.particle_description:load_all", analyse="cases.particle_description:analyse", render="reporting.pages.particle_description:render", headline="reporting.pages.particle_description:headline"),
    # ---- near contact
    _stored_case("near_contact", "Error against gap of a held and a free pair, with and without the near-contact models", ("reports/near_contact.md", "reports/near_contact.png"), "~25 min", inputs=("runs/near_contact/rows.json",)),
    Report("near_contact_table", "The grid's own near-contact resistance, the table of `Lubrication(model='table')`", ("reports/near_contact_table.md", "reports/near_contact_table.png"), inputs=("runs/near_contact_table/*.json",), cost="~40 min (resumable)",
           made_by=".venv/bin/fdm case near_contact_table --publish", load="cases.near_contact_table:load", analyse="cases.near_contact_table:run", render="reporting.pages.near_contact_table:render", headline="reporting.pages.near_contact_table:headline"),
    Report("near_contact_offsets", "Free pair at R/h = 10: the error against the pair's offset on the grid", ("reports/near_contact_offsets.md", "reports/near_contact_offsets.png"), cost="~3 min", inputs=("runs/reports/near_contact_offsets.json",), analyse="cases.near_contact_offsets:analyse", render="reporting.pages.near_contact_offsets:render", headline="reporting.pages.near_contact_offsets:headline"),
    Report("near_contact_alignments", "Free pair at four grid alignments, R/h = 3", ("reports/near_contact_alignments_r3.md",), cost="~5 min", inputs=("runs/reports/near_contact_alignments_r3.json",), stored_as="near_contact_alignments_r3",
           analyse="cases.near_contact_alignments:analyse", params={"radius": 0.03, "grid": 100, "gaps": (4, 2, 1, 0.5, 0.25, 0.1)}, render="reporting.pages.near_contact_alignments:render", headline="reporting.pages.near_contact_alignments:headline"),
    Report("retraction_width", "Width of the ring-retraction band at R/h = 3 (the experiment behind the shipped 2.5 h)", ("reports/retraction_width.md",), inputs=("runs/retraction_width/*.json",), after=("near_contact_table",), cost="~5 min per width", load="cases.retraction_width:load", analyse="cases.retraction_width:analyse", params={"widths": (1.5, 2.0, 2.5)}, render="reporting.pages.retraction_width:render", headline="reporting.pages.retraction_width:headline"),
    Report("dynamic_crosscheck", "fdm against the remeshing reference along a trajectory (a pair, five disks)", ("reports/dynamic_crosscheck.md", "reports/dynamic_crosscheck.png"), cost="~5 min", inputs=("runs/reports/dynamic_crosscheck.json",), analyse="cases.dynamic_crosscheck:analyse", render="reporting.pages.dynamic_crosscheck:render", headline="reporting.pages.dynamic_crosscheck:headline"),
    Report("concentrated_crosscheck", "30 disks squeezed into near contact, 200 steps: fdm (three settings) against the reference remeshed every step", ("reports/concentrated_crosscheck.md", "reports/concentrated_crosscheck.png", "reports/concentrated_crosscheck.npz"), inputs=("runs/concentrated_crosscheck/*",), cost="~60 min (finished trajectories kept)", load="cases.concentrated_crosscheck:load", analyse="cases.concentrated_crosscheck:analyse", render="reporting.pages.concentrated_crosscheck:render", headline="reporting.pages.concentrated_crosscheck:headline"),
    # ---- production accuracy and the runs (Sections 6-7)
    Report("production_accuracy", "fdm against the reference on 12 production configurations: the systematic error of eta_r in A by phi band", ("reports/production_accuracy.md", "reports/production_accuracy.png", "reports/production_accuracy.json"), inputs=("runs/production_accuracy/*.json", "runs/suspension_150_positions", "runs/suspension_225", "runs/viscosity_curve"), cost="~5 min per configuration",
           load="cases.production_accuracy:stored", analyse="cases.production_accuracy:run", render="reporting.pages.production_accuracy:render", headline="reporting.pages.production_accuracy:headline"),
    Report("radius_accuracy", "The same error at the other Fig. 23 radii, three snapshots per run", ("reports/radius_accuracy.md", "reports/radius_accuracy.json"), inputs=("runs/radius_accuracy/*.json", "runs/viscosity_curve"), after=("production_accuracy",), cost="2-9 min per configuration", load="cases.radius_accuracy:load", analyse="cases.radius_accuracy:analyse", render="reporting.pages.radius_accuracy:render", headline="reporting.pages.radius_accuracy:headline"),
    Report("radius_accuracy_table", "The fixed-grid error of the table-model runs on their own configurations: per run, P3 vs P4, h/2, per-particle errors by gap and neighbours", ("reports/radius_accuracy_table.md", "reports/radius_accuracy_table.json"), inputs=("runs/radius_accuracy_table/*.json", "runs/viscosity_curve_table"), cost="~10 min per configuration (15 with h/2)", load="cases.radius_accuracy_table:load", analyse="cases.radius_accuracy_table:analyse", render="reporting.pages.radius_accuracy_table:render", headline="reporting.pages.radius_accuracy_table:headline"),
    Report("suspension_150", "The 150-disk production run (Figs. 16-22)", ("reports/suspension_150.md", "runs/suspension_150/series.png"), inputs=("runs/suspension_150",), cost="~3 h (the run)", **_run("cases/suspension_150.toml")),
    Report("suspension_225", "The 225-disk production run", ("reports/suspension_225.md", "runs/suspension_225/series.png"), inputs=("runs/suspension_225",), cost="~4 h (the run)", **_run("cases/suspension_225.toml")),
    Report("suspension_150_lub", "The 150-disk run with the cut-off lubrication model", ("reports/suspension_150_lub.md", "runs/suspension_150_lub/series.png"), inputs=("runs/suspension_150_lub",), cost="~3 h (the run)", **_run("cases/suspension_150_lub.toml")),
    Report("suspension_compare", "The 150- and 225-disk runs side by side (section of reports/suspension.md)", ("reports/suspension.md",), inputs=("runs/suspension_150", "runs/suspension_225", "runs/suspension_150_positions"), after=("production_accuracy", "suspension_150", "suspension_225"), load="reporting.suspension_compare:load", render="reporting.pages.suspension_compare:render", headline="reporting.pages.suspension_compare:headline"),
    Report("neighbour_distances", "Closest-neighbour distances of Fig. 21 under four definitions", ("reports/neighbour_distances.md",), inputs=("runs/suspension_150_positions", "runs/suspension_225"), load="cases.neighbour_distances:load", render="reporting.pages.neighbour_distances:render", headline="reporting.pages.neighbour_distances:headline"),
    Report("lubrication_effect", "The cut-off lubrication model's effect on the 150-disk run", ("reports/lubrication_effect.md",), inputs=("runs/suspension_150", "runs/suspension_150_lub"), load="cases.lubrication_effect:load", render="reporting.pages.lubrication_effect:render", headline="reporting.pages.lubrication_effect:headline"),
    Report("viscosity_curve", "Fig. 23 with the paper's method: eta_r against phi, fits, 225 against 150, eps_eff", ("reports/viscosity_curve.md", "reports/viscosity_curve.png", "reports/viscosity_curve_eps_eff.png"), inputs=("runs/viscosity_curve", "runs/suspension_150", "runs/suspension_225"), after=("production_accuracy", "radius_accuracy"), cost="hours per run (fdm sweep)", **_sweep("cases/viscosity_curve.toml")),
    Report("viscosity_curve_table", "Fig. 23 with the table near-contact model", ("reports/viscosity_curve_table.md", "reports/viscosity_curve_table.png", "reports/viscosity_curve_table_eps_eff.png", "reports/viscosity_curve_table_memory.png"), inputs=("runs/viscosity_curve_table",), after=("radius_accuracy_table",), cost="hours per run (fdm sweep)", **_sweep("cases/viscosity_curve_table.toml")),
    Report("viscosity_curve_compare", "Fig. 23 by both methods point by point: raw and corrected, fits, the paper's footnote 1", ("reports/viscosity_curve_compare.md", "reports/viscosity_curve_compare.png"), inputs=("runs/viscosity_curve", "runs/viscosity_curve_table"), after=("viscosity_curve", "viscosity_curve_table", "radius_accuracy", "radius_accuracy_table"), load="reporting.viscosity_curve_compare:load", render="reporting.pages.viscosity_curve_compare:render", headline="reporting.pages.viscosity_curve_compare:headline"),
    Report("performance", "Where a solve's time goes: orderings, reproducibility, the production step, the symbolic phase, memory", ("reports/performance.md",), inputs=("benchmarks/baselines/*", "reports/symbolic_reuse_*.json"), cost="seconds (the benchmarks: ~20 min)", load="cases.performance:load", render="reporting.pages.performance:render", headline="reporting.pages.performance:headline"),
    Report("symbolic_reuse", "PARDISO's analysis kept over steps by padded patterns? (input of performance)", ("reports/symbolic_reuse_150.json",), inputs=("reports/symbolic_reuse_150.json",), cost="~6 min", 
           load="benchmarks/symbolic_reuse.py:load", analyse="benchmarks/symbolic_reuse.py:analyse", params={"particles": 150, "steps": 16, "repeat": 3}, render="benchmarks/symbolic_reuse.py:render", headline="benchmarks/symbolic_reuse.py:headline"),
    # ---- the guide over all of the above (stored data only)
    Report("settings", "Choosing settings for an accuracy: fdm's measured error over phi and R/h per setting (grid, N_c rule, particle description, near-contact model), its cost, and the command behind each number", ("reports/settings.md", "reports/settings.png"),
           inputs=("reports/production_accuracy.json", "runs/production_accuracy/*.json", "reports/radius_accuracy.json", "reports/radius_accuracy_table.json",
                   "runs/particle_description/*.json", "reports/periodic_array.json", "runs/reports/nc_opt_fig23.json", "runs/reports/nc_convergence.json",
                   "runs/reports/speed_vs_error.json", "runs/near_contact/rows.json", "runs/viscosity_curve/results.csv", "runs/viscosity_curve_table/results.csv",
                   "runs/suspension_150/series.csv", "runs/suspension_150_lub/series.csv", "benchmarks/baselines/production_step.json",
                   "benchmarks/baselines/memory_suspension_225_after.csv"),
           after=("periodic_array", "production_accuracy", "radius_accuracy", "radius_accuracy_table", "viscosity_curve", "viscosity_curve_table"),
           cost="seconds", load="reporting.settings_data:analyse", render="reporting.pages.settings_guide:render", headline="reporting.pages.settings_guide:headline"),
)
BY_NAME = {r.name: r for r in REPORTS}


def ordered(names=None):
    """Reports in dependency order (each after the reports it reads), registry order otherwise."""
    want = list(BY_NAME) if names is None else list(names)
    unknown = [n for n in want if n not in BY_NAME]
    if unknown:
        from fdm.errors import SceneError

        raise SceneError(f"no report {', '.join(map(repr, unknown))}; `fdm report --list` lists them")
    out, seen = [], set()

    def visit(n, stack=()):
        if n in seen:
            return
        if n in stack:
            raise RuntimeError(f"report dependency cycle through {n}")
        for d in BY_NAME[n].after:
            if d in want:
                visit(d, stack + (n,))
        seen.add(n)
        out.append(BY_NAME[n])

    for n in want:
        visit(n)
    return out


def resolve(ref):
    """The function a ``"module:function"`` string names (a module path ending in .py: a script
    of the checkout, benchmarks/ being no package); a callable is returned as it is."""
    if callable(ref):
        return ref
    mod, _, fn = ref.partition(":")
    return getattr(_module(mod), fn)


def _module(mod):
    """The module `mod` names: a dotted name, or a script of the checkout (a path ending in .py)."""
    if not mod.endswith(".py"):
        return importlib.import_module(mod)
    s = importlib.util.spec_from_file_location(os.path.basename(mod)[:-3], os.path.join(ROOT, mod))
    m = importlib.util.module_from_spec(s)
    s.loader.exec_module(m)
    return m


def data_of(report):
    """(data, made) of `report` from what is stored: its ``load()``, or its stored analysis."""
    from . import store

    if report.load is not None:
        t0 = time.perf_counter()
        data = resolve(report.load)(**({} if report.analyse else report.params))
        return data, store.Made(report.made_by or report.command(), time.perf_counter() - t0)
    data, elapsed, cmd = store.load(report.store_name, report=report.name)
    return data, store.Made(cmd, elapsed)


def study_module(report):
    """The module of `report`'s study (of its ``load``, else of its ``analyse``); None for a
    report without one."""
    ref = report.load or report.analyse
    if ref is None:
        return None
    if callable(ref):
        return sys.modules.get(ref.__module__)
    return _module(ref.partition(":")[0])


def quoted(report):
    """The constants `report`'s page quotes: its study module's ``QUOTED`` ({} where it declares none)."""
    return dict(getattr(study_module(report), "QUOTED", {}))


def page_data(report, data):
    """``data`` as `report`'s page reads it: a copy holding the study's `quoted` constants as
    ``data["quoted"]`` (``data`` itself where the study quotes none)."""
    q = quoted(report)
    return {**data, "quoted": q} if q else data


def render_page(report, data, out_dir, made):
    """`report`'s page (its ``render``) of the study's ``data`` into ``out_dir``; returns the paths."""
    return resolve(report.render)(page_data(report, data), out_dir, made)


def page_headline(report, data):
    """`report`'s ``headline`` of the study's ``data``: the result in one line."""
    return resolve(report.headline)(page_data(report, data))


def make(report, solve=False):
    """Make `report` into reports/: with ``solve`` its analysis runs first and is stored
    (`reporting.store.save`), else the stored data (`data_of`) is rendered; returns the paths."""
    from . import store

    out_dir = os.path.join(ROOT, "reports")
    if isinstance(report.make, str):             # one computation that writes its files
        return resolve(report.make)(out_dir)
    if solve and report.analyse is not None:
        t0 = time.perf_counter()
        data = resolve(report.analyse)(**report.params)
        made = store.Made(report.made_by or report.command(True), time.perf_counter() - t0)
        if report.load is None:              # a report with a load keeps its data in its own files
            store.save(report.store_name, data, made.elapsed, made.command)
    else:
        data, made = data_of(report)
    return render_page(report, data, out_dir, made)


def missing(report):
    """Inputs of `report` that are not on disk (paths or globs, relative to the checkout)."""
    return [p for p in report.inputs if not glob.glob(os.path.join(ROOT, p))]


def readable(report):
    """True when `data_of` can read `report`'s data: its inputs are on disk and, for a report
    made by one computation (``make``), the outputs its ``load`` reads back."""
    made = report.make is None or all(os.path.exists(os.path.join(ROOT, o)) for o in report.outputs)
    return made and not missing(report)
