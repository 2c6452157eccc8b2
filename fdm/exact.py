"""Exact Stokes solution of a fixed cylinder (radius a, centred at the origin) in unbounded
planar strain, used to verify both solvers.

Stream function (Batchelor-type 2D stresslet solution)::

    psi = (eps/2) sin(2 theta) (r^2 - 2 a^2 + a^4 / r^2) = eps x y (1 - 2a^2/r^2 + a^4/r^4)

with u = d psi/dy, v = -d psi/dx, so that u -> eps x, v -> -eps y far away (Eq. 5 of the
paper) and u = 0 on r = a. The pressure is p = -4 eta eps a^2 cos(2 theta) / r^2 (+ const) and the
stresslet is S = 4 pi eta a^2 E with E = diag(eps, -eps), i.e. the 2D Einstein law 1 + 2 phi.
The tests check these formulas against the Stokes equations by finite differences, so nothing
here is taken on trust.
"""
from __future__ import annotations

import numpy as np


def velocity(x, y, eps=0.5, a=0.05, centre=(0.0, 0.0)):
    """Exact velocity (u, v) at points (x, y) (arrays of any equal shape)."""
    x = np.asarray(x, dtype=float) - centre[0]
    y = np.asarray(y, dtype=float) - centre[1]
    s = x * x + y * y
    f = 1.0 - 2.0 * a**2 / s + a**4 / s**2
    fp = 2.0 * a**2 / s**2 - 2.0 * a**4 / s**3  # df/ds
    u = eps * x * (f + 2.0 * y * y * fp)
    v = -eps * y * (f + 2.0 * x * x * fp)
    return u, v


def pressure(x, y, eps=0.5, a=0.05, eta=1.0, centre=(0.0, 0.0)):
    """Exact pressure, with p -> 0 at infinity."""
    x = np.asarray(x, dtype=float) - centre[0]
    y = np.asarray(y, dtype=float) - centre[1]
    s = x * x + y * y
    return -4.0 * eta * eps * a**2 * (x * x - y * y) / s**2


def stresslet(eps=0.5, a=0.05, eta=1.0):
    """Stresslet S = 4 pi eta a^2 E of the cylinder (2x2 array)."""
    return 4.0 * np.pi * eta * a**2 * np.diag([eps, -eps])


def boundary_data(eps=0.5, a=0.05, centre=(0.0, 0.0)):
    """A Dirichlet-data callable ``g(x, y) -> (u, v)`` for `fdm.scene.Scene.boundary_velocity`."""
    return ExactStrainBC(eps=eps, a=a, centre=tuple(centre))


class ExactStrainBC:
    """Hashable Dirichlet data equal to the exact cylinder-in-strain velocity."""

    def __init__(self, eps=0.5, a=0.05, centre=(0.0, 0.0)):
        self.eps, self.a, self.centre = float(eps), float(a), (float(centre[0]), float(centre[1]))

    def __call__(self, x, y):
        return velocity(x, y, self.eps, self.a, self.centre)

    def _key(self):
        return (self.eps, self.a, self.centre)

    def __eq__(self, other):
        return isinstance(other, ExactStrainBC) and self._key() == other._key()

    def __hash__(self):
        return hash(("ExactStrainBC",) + self._key())

    def __repr__(self):
        return f"ExactStrainBC(eps={self.eps}, a={self.a}, centre={self.centre})"
