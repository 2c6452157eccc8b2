"""fdm.rheology against hand values (the one home of Eqs. 1, 29 and the region-A mask)."""
import numpy as np

from fdm.rheology import centre_in, eps_eff, half_difference, newtonian_stress, relative_viscosity


def test_the_formulas_against_hand_values():
    # pure elongation u = (eps x, -eps y), eps = 0.5, eta = 2, p = 3: sigma = diag(-3 + 2, -3 - 2)
    D = np.diag([0.5, -0.5])[:, :, None] * np.ones(4)
    s = newtonian_stress(np.full(4, 3.0), D, 2.0)
    assert np.allclose(s[:, :, 0], [[-1.0, 0.0], [0.0, -5.0]]) and s.shape == (2, 2, 4)
    assert half_difference(s[:, :, 0]) == 2.0
    assert eps_eff(D[:, :, 0]) == 0.5
    # Eq. (29): the fluid alone gives eta_r = 1 exactly (sigma_xx - sigma_yy = 4 eta eps)
    assert relative_viscosity(s[:, :, 0], 2.0, 0.5) == 1.0
    assert np.isnan(relative_viscosity(s[:, :, 0], 2.0, 0.0))
    inside = centre_in([[0.0, 0.0], [0.5, 0.0], [0.49, -0.49], [-0.6, 0.1]], (0.5, 0.5))
    assert inside.tolist() == [True, False, True, False]          # the boundary itself is outside
