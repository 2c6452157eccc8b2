"""One configuration solved by a held `fdm.Solver`, old ordering path vs new, per scene:
the Table 1 production scene (150 free disks R = 0.03), a 20-disk three-layer scene and the
100x100 single-disk paper test. Fixed blocks and the fluid ordering are built outside the timing
(they are once-per-run costs); everything per configuration is inside it."""
import numpy as np
import pytest

import fdm
from fdm.solver import Solver

SCENES = {
    "production_150": lambda: fdm.scenes.three_layer(150, 0.03, seed=0).replace(allow_overlap=True),
    "three_layer_20": lambda: fdm.scenes.three_layer(20, 0.03, seed=0).replace(allow_overlap=True),
    "single_100": lambda: fdm.scenes.paper_single(grid=100, nc=28, compute=("bulk",)),
}
_SOLVERS = {}


def _solver(name):
    if name not in _SOLVERS:
        scene = SCENES[name]()
        s = Solver(scene)
        s.fluid_positions  # once per run
        _SOLVERS[name] = (scene, s)
    return _SOLVERS[name]


@pytest.mark.parametrize("ordering", ["fixed-fluid", "metis-each-step"])
@pytest.mark.parametrize("name", list(SCENES))
def test_configuration(benchmark, name, ordering):
    scene, s = _solver(name)
    s.ordering = ordering
    benchmark.group = name
    benchmark.extra_info["path"] = ordering
    res = benchmark.pedantic(s.solve, args=(scene,), kwargs={"keep_fields": False}, rounds=5, warmup_rounds=1)
    benchmark.extra_info.update({k: float(v) for k, v in res.timings.items()})
    benchmark.extra_info["perturbed_pivots"] = res.info["perturbed_pivots"]
    benchmark.extra_info["n_unknowns"] = res.info["n_unknowns"]
    assert res.residual < 1e-12 and np.isfinite(res.bulk_stress).all()
