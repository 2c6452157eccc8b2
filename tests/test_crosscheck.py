"""Gate of the dynamic cross-check: two free disks stepped with the same integrator
(Euler, then AB2) by fdm and by the remeshing boundary-fitted reference."""
from cases.dynamic_crosscheck import R, compare


def test_pair_trajectories_agree_with_reference():
    """Coarse version of `cases.dynamic_crosscheck` (50x50, reference P2 at R/6, 6 steps).

    Measured: trajectory difference 0.21% of the largest displacement, velocity difference
    0.62% of the largest velocity (the full case on 100x100 gives 0.05% / 0.4% over 40 steps of
    a pair at this separation). The fdm velocities of separated particles carry the O(h^2)
    error of the static test (~1% at h = R/2.5), so 1% and 2% are the gates: an error in the
    integrator, the rigid-body map or the sign of the multipliers gives tens of percent.
    """
    c = compare([(0.04, 0.12), (-0.04, -0.12)], 6, grid=50, h_surface=R / 6)
    assert c["rel_diff"] < 0.01, c["rel_diff"]
    assert c["vel_rel"] < 0.02, c["vel_rel"]
