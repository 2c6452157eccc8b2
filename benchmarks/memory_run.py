"""RSS along a production run, with and without `forget_point_caches` (one process each).

Runs `steps` steps of a case's dynamics (no files but the CSV) and logs per step the resident
set size at the end of the step and the peak within it (VmHWM, reset every step). ``--before``
turns the clearing off (`fdm.assemble.FixedSystem.forget_point_caches` made a no-op, so
scikit-fem's Jacobian cache keeps every configuration's points).
Writes benchmarks/baselines/memory_<name>_<after|before>.csv; `cases/performance.py` reads them
and `reporting/pages/performance.py` tabulates them.

    .venv/bin/python benchmarks/memory_run.py cases/suspension_225.toml --steps 80 [--before]
"""
import argparse
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from fdm.production.dynamics import Dynamics, State  # noqa: E402
from fdm.production.run import measure, read_case, rss_mb  # noqa: E402


def vm_rss():
    with open("/proc/self/status") as f:
        for ln in f:
            if ln.startswith("VmRSS:"):
                return int(ln.split()[1]) / 1024.0
    return float("nan")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("case")
    ap.add_argument("--steps", type=int, default=80)
    ap.add_argument("--before", action="store_true", help="without clearing the Jacobian cache (forget_point_caches a no-op)")
    a = ap.parse_args(argv)
    if a.before:
        import fdm.assemble

        fdm.assemble.FixedSystem.forget_point_caches = lambda self: None
    case = read_case(a.case)
    dyn = Dynamics(case.scene, float(case.run["dt"]))
    st = State.initial(case.scene.centres, [p.theta for p in case.scene.particles], seed=int(case.run["seed"]))
    name = os.path.splitext(os.path.basename(a.case))[0]
    out = os.path.join(ROOT, "benchmarks", "baselines", f"memory_{name}_{'before' if a.before else 'after'}.csv")
    rss_mb()
    with open(out, "w") as f:
        f.write(f"# {' '.join(['.venv/bin/python benchmarks/memory_run.py', a.case, '--steps', str(a.steps)] + (['--before'] if a.before else []))}\n")
        f.write("step,rss_end_mb,rss_peak_mb,t_step\n")
        for k in range(a.steps):
            t0 = time.perf_counter()
            new, res = dyn.step(st)
            measure(res, st)
            del res
            st = new
            f.write(f"{k},{vm_rss():.1f},{rss_mb():.1f},{time.perf_counter() - t0:.2f}\n")
            f.flush()
    print("wrote", out)


if __name__ == "__main__":
    main()
