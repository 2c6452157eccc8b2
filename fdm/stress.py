"""Bulk stress from the multipliers (Section 4).

- Eq. (25): <sigma> = <sigma_hat> + (1/A) <lambda, x>, with <sigma_hat> the average over the
  whole domain of -p I + 2 eta D (exact quadrature, precomputed functionals).
- Eqs. (23)-(24), (26): particle part (1/A)[<lambda, x> + int_P sigma_hat] and fluid part
  <sigma_hat> - (1/A) int_P sigma_hat, with the interior integrals of p and D by the
  deterministic rule of `fdm.quadrature` (only when the scene asks for the split); with
  retracted rings (near-contact model 'table' or 'grid') P leaves out the unheld band next to a
  close neighbour (`interior_integrals`).

The sign of lambda is the one of Eq. (15) (+<v, lambda> in the momentum equation); with it,
Eq. (23) reads int t x ds = <lambda, x> + int_P sigma_hat dA (derived in the docs and checked by
the exact-solution test). x is the absolute position.
"""
from __future__ import annotations

import numpy as np

from .quadrature import disk_rule, evaluate
from .description import in_band


def domain_average(fs, u, p):
    """<sigma_hat> over the whole domain (2x2), Eq. (25) first term."""
    P = fs.int_p @ p
    G = fs.int_grad @ u                       # (2, 2): int du_i/dx_j
    D = 0.5 * (G + G.T)
    return (-P * np.eye(2) + 2.0 * fs.eta * D) / fs.area


def multiplier_moment(lam, points):
    """<lambda, x> = sum_k lambda_k x_k^T (2x2)."""
    return np.einsum("ki,kj->ij", lam, points)


def particle_stresslets(result):
    """Traction moment of every particle about its centre, (n, 2, 2) (row = force component):
    S_i = sum over its ring of lambda_k (x_k - X_i)^T, plus F_lub (x_c - X_i)^T for each corrected
    pair at its contact point x_c (`fdm.lubrication.pair_tractions`: the multipliers carry -F_lub).
    This is Eq. (23) per particle without the interior integrals of sigma_hat: their pressure
    part is isotropic and drops out of the deviator, the 2 eta int_P D leak is ~1e-4 of the
    particle part (reports/stress_split.md). Needs a solve with ``keep_fields=True``."""
    f = result.fields
    if "lam" not in f:
        from .errors import SceneError

        raise SceneError("particle_stresslets needs the multipliers: solve with keep_fields=True")
    c = result.scene.centres
    n = len(c)
    S = np.zeros((n, 2, 2))
    np.add.at(S, f["owner"], np.einsum("ki,kj->kij", f["lam"], f["points"] - c[f["owner"]]))
    tr = f.get("lubrication_tractions")
    if tr is not None:
        for side in ("i", "j"):
            idx = np.asarray(tr[side])
            np.add.at(S, idx, np.einsum("mi,mj->mij", tr["force_" + side], tr["contact"] - c[idx]))
    return S


def interior_integrals(fs, scene, u, p, n_outer=6, retract=None):
    """int_P p dA and int_P D dA of every particle, (n,) and (n, 2, 2), by `disk_rule`.

    With `retract` (the band, `fdm.description.Band`, of a retracting near-contact model),
    P is the part of the disk its retracted ring still holds rigid: the band next to a close
    neighbour (`fdm.description.in_band`), where the grid resolves the gap flow, is left to the
    fluid part (counted as particle, the resolved gap flow would be booked to the particle part;
    the bulk stress is the same either way)."""
    n = len(scene.particles)
    pts, wts, own = [], [], []
    for i, part in enumerate(scene.particles):
        P, W = disk_rule(fs.grid.xlines, fs.grid.ylines, part.centre, part.radius, n_outer=n_outer)
        pts.append(P)
        wts.append(W)
        own.append(np.full(W.size, i))
    P, W, own = np.concatenate(pts), np.concatenate(wts), np.concatenate(own)
    if retract is not None and n > 1:
        W = np.where(in_band(scene, retract, P, own), 0.0, W)
    pv, grad = evaluate(fs, u, p, P)
    ip = np.bincount(own, weights=W * pv, minlength=n)
    ig = np.stack([[np.bincount(own, weights=W * grad[i, j], minlength=n) for j in range(2)]
                   for i in range(2)])            # (2, 2, n)
    iD = 0.5 * (ig + ig.transpose(1, 0, 2))
    return ip, np.moveaxis(iD, 2, 0)
