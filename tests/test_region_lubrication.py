"""Eq. (28) with the lubrication correction: a corrected pair straddling a side of region A.

The multipliers of a disk in a corrected pair carry -F_lub, so a per-disk sum of multiplier
moments holds -F_lub X_i, which only cancels when both disks are counted. Eq. (28) counts the
disks with their centre in A, so a pair astride A's side would add F_lub times its distance
from the origin; the gap tractions at the contact point (`fdm.lubrication.pair_tractions`) take
that back, as the traction moment of the boundary-fitted reference has it. Checked against the
reference's exact region integrals (`bfm_reference.solve(..., region=True)`).
"""
import numpy as np
import pytest

import bfm_reference
import fdm
from fdm.lubrication import Lubrication
from fdm.production.region import region_stress
from fdm.scene import Particle, Scene, ThreeLayer

R, H = 0.03, 0.01
#: a small three-layer domain with the production element size h = 0.01 in A
DOMAIN = ThreeLayer(lxA=0.5, lyA=0.5, nxA=50, nyA=50, lxB=0.1, lyB=0.1, nxB=10, nyB=10, lxC=0.1, lyC=0.1,
                    nxC=3, nyC=3)


def _scene(lub, gap_h=0.5):
    """A free pair along x at gap `gap_h` h: the left disk's centre inside A (0.01 from its side,
    the disk crossing it), the right one outside."""
    x0 = 0.25 - 0.01
    cs = ((x0, 0.05), (x0 + 2 * R + gap_h * H, 0.05))
    return Scene(description="ring", domain=DOMAIN, particles=tuple(Particle(centre=c, radius=R, free=True) for c in cs), eps=0.5,
                 eta=1.0, lubrication=lub)


@pytest.fixture(scope="module")
def reference():
    return bfm_reference.solve(_scene(None), h_surface=R / 10, order=3, estimate=False, region=True).info["region"]


@pytest.mark.parametrize("lub", [Lubrication(model="cutoff"), Lubrication(model="table")], ids=["cutoff", "table"])
def test_straddling_pair_region_stress_against_the_reference(reference, lub):
    """The particle contribution eta_r - 1 in A within 4% of the reference's (measured here:
    cutoff +1.6%, table +2.2%, the paper's method -8.4%; without the gap tractions -325% / -479%)."""
    res = fdm.solve(_scene(lub), keep_fields=True)
    assert res.info["n_lubrication_pairs"] == 1
    reg = region_stress(res)
    assert (reg.n_cint, reg.n_int) == (1, 0)
    err = (reg.eta_r - 1) / (reference["eta_r"] - 1) - 1
    assert abs(err) < 0.04, err
    # the same solve without the gap tractions: the straddling pair's spurious moment
    res.fields.pop("lubrication_tractions")
    assert abs((region_stress(res).eta_r - 1) / (reference["eta_r"] - 1) - 1) > 1.0


@pytest.fixture(scope="module")
def stresslet_pair():
    """A free pair at R/h = 5 (R 0.05 on 100x100), gap 1.2 h, off the grid axes; fdm with the
    paper's method and with the table model, and the reference P3 (h_surface = R/10)."""
    from fdm.scene import Box
    from fdm.stress import particle_stresslets

    def scene(lub):
        return Scene(description="ring", domain=Box(nx=100, ny=100), particles=(Particle(centre=(-0.06, 0.01), radius=0.05, free=True),
                     Particle(centre=(0.0505, -0.01), radius=0.05, free=True)), eps=0.5, compute=("bulk",), lubrication=lub)

    out = {}
    for name, lub in (("off", False), ("table", Lubrication(model="table"))):
        sc = scene(lub)
        out[name] = particle_stresslets(fdm.Solver(sc).solve(sc, keep_fields=True))
    ref = bfm_reference.solve(scene(False), order=3, h_surface=0.005)
    T, F = np.asarray(ref.info["particle_traction_moments"]), np.asarray(ref.info["particle_forces"])
    out["ref"] = T - np.einsum("ni,nj->nij", F, ref.scene.centres)
    return out


def _dev(S):
    return 0.5 * (S[:, 0, 0] - S[:, 1, 1])


def test_particle_stresslets_of_a_close_pair_against_the_reference(stresslet_pair):
    """Each disk's traction moment about its centre (`fdm.stress.particle_stresslets`) against
    the boundary-fitted traction integral. Measured: (S_xx - S_yy)/2 of the two disks -5.3% and
    -4.9% with the paper's method (the grid misses the gap resistance) and -0.3% / -0.2% with the
    table model, whose gap tractions are counted at the contact point. Gates: paper's method
    -3% .. -7%, table within 1%."""
    ref = _dev(stresslet_pair["ref"])
    off = _dev(stresslet_pair["off"]) / ref - 1
    tab = _dev(stresslet_pair["table"]) / ref - 1
    assert np.all((-0.07 < off) & (off < -0.03)), off
    assert np.all(np.abs(tab) < 0.01), tab
