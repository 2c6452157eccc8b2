"""Bad input raises SceneError with the offending value; scene files; the CLI."""
import math
import subprocess
import sys

import numpy as np
import pytest

import fdm
from fdm import Box, Particle, Scene, SceneError, ThreeLayer
from fdm.io import read_scene
from fdm.mesh import build
from fdm.quadrature import disk_rule, monte_carlo_rule


@pytest.mark.parametrize("make, match", [
    (lambda: Scene(eta=0.0), "eta must be positive, got 0.0"),
    (lambda: Scene(eta=-1.0), "eta must be positive"),
    (lambda: Particle(centre=(0, 0), radius=-0.1), "radius must be positive, got -0.1"),
    (lambda: Box(nx=0), "nx must be a positive integer, got 0"),
    (lambda: Box(lx=float("nan")), "must be finite"),
    (lambda: Particle(centre=(0, float("inf")), radius=0.1), "must be finite"),
    (lambda: Scene(eps=float("nan")), "must be finite"),
    (lambda: Scene(particles=(Particle(centre=(0.48, 0), radius=0.05),)), r"particle 0 \(centre \(0.48, 0.0\)"),
    (lambda: Scene(domain=ThreeLayer(), particles=(Particle(centre=(0.74, 0), radius=0.03),)), "region C must stay particle-free"),
    (lambda: Scene(particles=(Particle(centre=(0, 0), radius=0.05), Particle(centre=(0.09, 0), radius=0.05))),
     "particles 0 and 1 overlap"),
    (lambda: Scene(particles=(Particle(centre=(0, 0), radius=0.05, nc=4),)), "N_c = 4 outside the allowed range"),
    (lambda: Scene(particles=(Particle(centre=(0, 0), radius=0.05, nc=200),)), r"N_c = 200 outside the allowed range \[8, 125\]"),
    (lambda: Scene(backend="nosuch"), "unknown backend 'nosuch'"),
    (lambda: Scene(pressure_corner="middle"), "pressure_corner must be one of"),
    (lambda: Scene(compute=("bulk", "everything")), "unknown compute entries"),
    (lambda: ThreeLayer(nxC=7, nyC=5), "nxC == nyC"),
])
def test_bad_input_raises_scene_error(make, match):
    with pytest.raises(SceneError, match=match):
        make()


def test_overlap_allowed_when_asked():
    s = Scene(particles=(Particle(centre=(0, 0), radius=0.05), Particle(centre=(0.09, 0), radius=0.05)),
              allow_overlap=True)
    assert len(s.particles) == 2


def test_three_layer_mesh_regions_and_sizes():
    g = build(ThreeLayer())
    counts = {k: len(v) for k, v in g.mesh.subdomains.items()}
    assert counts == {"A": 100 * 100, "B": 150 * 150 - 100 * 100, "C": 4 * 150 * 7}
    assert np.allclose(g.mesh.p.min(axis=1), -1.0) and np.allclose(g.mesh.p.max(axis=1), 1.0)
    assert list(g.region_of(np.array([0.0, 0.6, 0.74]), np.array([0.0, 0.0, 0.1]))) == ["A", "B", "B"]
    assert list(ThreeLayer().region(np.array([0.0, 0.6, 0.9]), np.zeros(3))) == ["A", "B", "C"]


def test_disk_rule_exact_for_polynomials_and_matches_monte_carlo():
    xl = np.linspace(-0.5, 0.5, 51)
    c, R = (0.0123, -0.0311), 0.047
    P, W = disk_rule(xl, xl, c, R)
    assert abs(W.sum() - math.pi * R**2) < 1e-14
    f = lambda x, y: 1 + x + 2 * y + 3 * x * y + x**2 * y**2
    exact = math.pi * R**2 * (1 + c[0] + 2 * c[1] + 3 * c[0] * c[1]) + \
        (math.pi * R**2) * (c[0] ** 2 * c[1] ** 2 + (R**2 / 4) * (c[0] ** 2 + c[1] ** 2) + R**4 / 24)
    assert abs(f(*P.T) @ W - exact) < 1e-15
    # piecewise field (|x - 0.02| has a kink on a grid line-free place): rule vs large Monte Carlo
    g = lambda x, y: np.abs(x - 0.02) * (1 + y)
    Pm, Wm = monte_carlo_rule(c, R, n=2_000_000, seed=1)
    assert abs(g(*P.T) @ W - g(*Pm.T) @ Wm) < 3e-3 * abs(g(*Pm.T) @ Wm)


def test_interior_integrals_exact_for_fdm_fields():
    """int_P p for a pressure field that is bilinear (so exactly in Q1) must be exact."""
    from fdm.assemble import fixed_system
    from fdm.stress import interior_integrals

    s = fdm.scenes.box([(0.013, -0.021)], radius=0.05, grid=20, free=False)
    fs = fixed_system(s)
    x, y = fs.basis_p.doflocs
    p = 1 + x + 2 * y + 3 * x * y
    X, Y = s.centres[0]
    ip, iD = interior_integrals(fs, s, fs.g * 0, p)
    # the outer rule is Gauss-Legendre in t on trigonometric polynomials: exponentially
    # convergent, not exact (6 points per segment: ~1e-12 relative)
    ref = math.pi * 0.05**2 * (1 + X + 2 * Y + 3 * X * Y)
    assert abs(ip[0] - ref) < 1e-10 * abs(ref)


def test_scene_file_roundtrip(tmp_path):
    s = read_scene("cases/paper_single.toml")
    assert s == fdm.scenes.paper_single(grid=100, nc=28)
    bad = tmp_path / "bad.toml"
    bad.write_text('[domain]\nkind = "box"\nnx = 10\nfoo = 1\n')
    with pytest.raises(SceneError, match=r"unknown key\(s\) \['foo'\] in \[domain\]"):
        read_scene(bad)


def test_cli_bad_input_exits_nonzero_without_traceback(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[fluid]\neta = -1\n')
    p = subprocess.run([sys.executable, "-m", "fdm", "solve", str(bad)], capture_output=True, text=True)
    assert p.returncode == 2
    assert "[fluid] eta must be a positive number, got -1" in p.stderr and "Traceback" not in p.stderr


def test_cli_solve_json(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('[domain]\nkind = "box"\nn = 20\n[[particles]]\ncentre = [0.1, 0.0]\nradius = 0.05\nfree = true\n[compute]\nsplit = true\n')
    p = subprocess.run([sys.executable, "-m", "fdm", "solve", str(f), "--json"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    import json

    d = json.loads(p.stdout)
    assert d["backend"] == "pardiso" and d["residual"] < 1e-10
    assert np.allclose(np.add(d["fluid_stress"], d["particle_stress"]), d["bulk_stress"])


def test_cli_demo_writes_plot_and_compares_with_reference(tmp_path):
    p = subprocess.run([sys.executable, "-m", "fdm", "demo", "--grid", "20", "--nc", "16", "--out", str(tmp_path)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "paper_single.png").stat().st_size > 10_000
    assert "boundary-fitted reference" in p.stdout and "particle contribution" in p.stdout
