"""The bulk-rheology formulas of Eqs. (21)-(30), one home for each: the Newtonian
stress of the fluid, the deviatoric normal stress of planar elongation, the effective
elongation rate over a region and the relative viscosity of Eq. (29), and which disks count as
inside region A. fdm (`fdm.production.region`), the reference (`bfm_reference.solver`) and the
cases use these, so that the two solvers' numbers are computed by one formula.

Imports only numpy."""
from __future__ import annotations

import numpy as np


def newtonian_stress(p, D, eta):
    """sigma = -p I + 2 eta D (the fluid of Eq. 1) at m points: p (m,), D (2, 2, m) -> (2, 2, m)."""
    return -np.asarray(p)[None, None, :] * np.eye(2)[:, :, None] + 2.0 * eta * np.asarray(D)


def half_difference(s):
    """(s_xx - s_yy) / 2 of a 2x2 tensor: the deviatoric normal stress of planar elongation."""
    return 0.5 * float(s[0, 0] - s[1, 1])


def eps_eff(D_mean):
    """Effective elongation rate of a region from its mean rate of strain <D>: (D_xx - D_yy) / 2
    (= D_xx for an incompressible flow), the eps_eff of Eq. (29)."""
    return 0.5 * float(D_mean[0, 0] - D_mean[1, 1])


def relative_viscosity(sigma, eta, eps):
    """Eq. (29): eta_1,r = (sigma_xx - sigma_yy) / (4 eta eps), with eps the (effective)
    elongation rate; nan where eps = 0."""
    return float(sigma[0, 0] - sigma[1, 1]) / (4.0 * eta * eps) if eps != 0 else float("nan")


def centre_in(centres, half):
    """(n,) bool: the centre lies inside the rectangle |x| < half[0], |y| < half[1] (region A:
    which disks count as inside for Eqs. 27-28)."""
    c = np.asarray(centres, float).reshape(-1, 2)
    return (np.abs(c[:, 0]) < half[0]) & (np.abs(c[:, 1]) < half[1])
