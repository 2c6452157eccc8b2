"""Sparse direct solver backends for the symmetric saddle-point system (Eqs. 15-18).

A backend is registered by name with `@register` and turns the UPPER triangle (CSR, with every
diagonal entry stored, zeros included) of the symmetric matrix into a factor object with a
``solve(b)`` method. Order of preference (measured, 208k unknowns on 2 cores: PARDISO
symmetric-indefinite 2.5 s, MUMPS 14 s, UMFPACK 51 s, SuperLU 81 s):

- ``pardiso``  MKL PARDISO via pypardiso, mtype -2 (real symmetric indefinite, Bunch-Kaufman
  pivoting with weighted matching), a hard dependency;
- ``mumps``    python-mumps (optional extra, builds against Debian's libmumps-dev);
- ``umfpack``  scikit-umfpack (optional extra, builds against SuiteSparse);
- ``superlu``  scipy's SuperLU, always available (slow).

`solve` adds iterative refinement when the relative residual is above `refine_tol` (1e-13:
with PARDISO nearly every multiplier pivot is perturbed, see `perturbed_pivots`) and raises
`SolveError` when it stays above `rtol`.
"""
from __future__ import annotations

import logging
import time

import numpy as np
import scipy.sparse as sp

from .errors import SceneError, SolveError

log = logging.getLogger(__name__)

_REGISTRY = {}


def register(name, priority):
    """Class decorator: register a backend under `name` (lower priority = preferred)."""

    def deco(cls):
        cls.name = name
        _REGISTRY[name] = (priority, cls)
        return cls

    return deco


def full_from_upper(U):
    """The full symmetric matrix U + U^T - diag(U)."""
    return (U + U.T - sp.diags(U.diagonal())).tocsr()


def sym_matvec(U, x):
    """A x for the symmetric A stored as its upper triangle U."""
    return U @ x + U.T @ x - U.diagonal() * x


@register("pardiso", 0)
class Pardiso:
    """MKL PARDISO, real symmetric indefinite (mtype -2), upper triangle, 1-based CSR."""

    @staticmethod
    def available():
        try:
            import pypardiso  # noqa: F401

            pypardiso.PyPardisoSolver(mtype=-2)
            return True
        except Exception:  # pragma: no cover - depends on the machine
            return False

    # iparm variants (1-based numbers as in the MKL manual), tried in order until the residual
    # is small: MKL's own defaults for mtype -2 (no scaling/matching, Bunch-Kaufman), then 1x1
    # diagonal pivoting, then scaling + weighted matching. Measured: with matching on, a
    # collocation point exactly on a grid vertex made the factorization useless (residual
    # 1e10) while the first two variants gave 1e-14.
    variants = ({11: 0, 13: 0, 21: 1}, {11: 0, 13: 0, 21: 0}, {11: 1, 13: 1, 21: 1})

    def __init__(self, U, variant=0):
        from pypardiso import PyPardisoSolver

        s = PyPardisoSolver(mtype=-2)
        # internal refinement off (iparm 8 = 0): `solve` refines against the true residual
        params = {1: 1, 2: 2, 8: 0, 10: 8, 12: 0, 35: 0, **self.variants[variant]}
        for i, v in params.items():
            s.set_iparm(i, v)
        self._s, self._U = s, U
        # 1-based int32 index arrays, converted once (pypardiso converts them on every call)
        self._ia = (U.indptr.astype(np.int32) + 1)
        self._ja = (U.indices.astype(np.int32) + 1)
        self._call(12, np.zeros(U.shape[0]))
        self.perturbed_pivots = int(s.get_iparm(14))

    def _call(self, phase, b):
        import ctypes

        s, U = self._s, self._U
        b = np.asfortranarray(b, dtype=np.float64)
        x = np.zeros_like(b)
        err = ctypes.c_int32(0)
        i32 = ctypes.POINTER(ctypes.c_int32)
        f64 = ctypes.POINTER(ctypes.c_double)
        s._mkl_pardiso(s.pt.ctypes.data_as(ctypes.POINTER(s._pt_type[0])), ctypes.byref(ctypes.c_int32(1)),
                       ctypes.byref(ctypes.c_int32(1)), ctypes.byref(ctypes.c_int32(-2)),
                       ctypes.byref(ctypes.c_int32(phase)), ctypes.byref(ctypes.c_int32(U.shape[0])),
                       U.data.ctypes.data_as(f64), self._ia.ctypes.data_as(i32), self._ja.ctypes.data_as(i32),
                       s.perm.ctypes.data_as(i32), ctypes.byref(ctypes.c_int32(1)), s.iparm.ctypes.data_as(i32),
                       ctypes.byref(ctypes.c_int32(0)), b.ctypes.data_as(f64), x.ctypes.data_as(f64),
                       ctypes.byref(err))
        if err.value != 0:
            raise RuntimeError(f"PARDISO error {err.value} in phase {phase}")
        return x

    def solve(self, b):
        return self._call(33, b)

    def free(self):
        self._call(-1, np.zeros(self._U.shape[0]))


@register("mumps", 1)
class Mumps:
    """MUMPS (symmetric general mode) via python-mumps, if installed."""

    @staticmethod
    def available():
        try:
            import mumps  # noqa: F401

            return True
        except Exception:
            return False

    def __init__(self, U):
        import mumps

        self._ctx = mumps.Context()
        self._ctx.factor(full_from_upper(U).tocoo())

    def solve(self, b):
        return self._ctx.solve(b)


@register("umfpack", 2)
class Umfpack:
    """UMFPACK via scikit-umfpack, if installed (unsymmetric LU of the full matrix)."""

    @staticmethod
    def available():
        try:
            import scikits.umfpack  # noqa: F401

            return True
        except Exception:
            return False

    def __init__(self, U):
        from scikits.umfpack import splu

        self._lu = splu(full_from_upper(U).tocsc())

    def solve(self, b):
        return self._lu.solve(b)


@register("superlu", 9)
class SuperLU:
    """scipy.sparse.linalg.splu on the full matrix (always available, slow)."""

    @staticmethod
    def available():
        return True

    def __init__(self, U):
        from scipy.sparse.linalg import splu

        self._lu = splu(full_from_upper(U).tocsc(), permc_spec="COLAMD")

    def solve(self, b):
        return self._lu.solve(b)


def names():
    """All registered backend names, preferred first."""
    return [n for n, _ in sorted(_REGISTRY.items(), key=lambda kv: kv[1][0])]


def available():
    """Registered backends that can run on this machine, preferred first."""
    return [n for n in names() if _REGISTRY[n][1].available()]


def check_backend(name):
    """Raise SceneError for unknown or unavailable backend names."""
    if name not in _REGISTRY:
        raise SceneError(f"unknown backend {name!r}; known: {names()}")
    if not _REGISTRY[name][1].available():
        raise SceneError(f"backend {name!r} is not installed here; available: {available()}")


def choose(name=None):
    """The backend class for `name` (None: the best available one)."""
    if name is None:
        return _REGISTRY[available()[0]][1]
    check_backend(name)
    return _REGISTRY[name][1]


def solve(U, b, backend=None, rtol=1e-8, refine_tol=1e-13, max_refine=3):
    """Factor and solve A x = b for A given by its upper triangle U.

    Returns
    -------
    x : ndarray
    info : dict with 'backend', 'residual', 'refinements', 'factor' and 'solve' seconds
    """
    cls = choose(backend)
    n_var = len(getattr(cls, "variants", (None,)))
    t_fac = t_sol = 0.0
    for variant in range(n_var):
        x, res, k, fac, t_f, t_s = _solve_once(cls, U, b, variant, refine_tol, max_refine)
        t_fac, t_sol = t_fac + t_f, t_sol + t_s
        if np.isfinite(res) and res <= rtol:
            break
        log.warning("%s variant %d: residual %.2e, trying the next one", cls.name, variant, res)
    if not np.isfinite(res) or res > rtol:
        raise SolveError(f"{cls.name}: relative residual {res:.3e} above tolerance {rtol:.1e} "
                         f"after {k} refinement step(s) and {n_var} pivoting variant(s); "
                         f"the system is (nearly) singular")
    log.debug("%s: residual %.2e, %d refinement(s)", cls.name, res, k)
    return x, {"backend": cls.name, "residual": float(res), "refinements": k, "variant": variant,
               "factor": t_fac, "solve": t_sol}


def _solve_once(cls, U, b, variant, refine_tol, max_refine):
    t0 = time.perf_counter()
    try:
        fac = cls(U, variant) if hasattr(cls, "variants") else cls(U)
    except Exception as exc:
        raise SolveError(f"{cls.name} factorization failed: {exc}") from exc
    t1 = time.perf_counter()
    x = fac.solve(b)
    bnorm = np.linalg.norm(b) or 1.0
    r = b - sym_matvec(U, x)
    res = np.linalg.norm(r) / bnorm
    k = 0
    while (not np.isfinite(res) or res > refine_tol) and k < max_refine and np.all(np.isfinite(x)):
        x_new = x + fac.solve(r)
        r_new = b - sym_matvec(U, x_new)
        new = np.linalg.norm(r_new) / bnorm
        k += 1
        if not new < res:  # refinement stalled: keep the better iterate
            break
        improved = new < 0.5 * res
        x, r, res = x_new, r_new, new
        if not improved:
            break
    t2 = time.perf_counter()
    if hasattr(fac, "free"):
        fac.free()
    return x, res, k, fac, t1 - t0, t2 - t1
