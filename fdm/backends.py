"""Sparse direct solver backends for the symmetric saddle-point system (Eqs. 15-18).

A backend is registered by name with `@register` and turns the UPPER triangle (CSR, with every
diagonal entry stored, zeros included) of the symmetric matrix into a factor object with a
``solve(b)`` method. Order of preference (measured, 208k unknowns on 2 cores: PARDISO
symmetric-indefinite 2.5 s, MUMPS 14 s, UMFPACK 51 s, SuperLU 81 s):

- ``pardiso``  MKL PARDISO via pypardiso, mtype -2 (real symmetric indefinite; pivoting variants
  `Pardiso.variants`, tried in the order `Pardiso.variant_order`), a hard dependency;
- ``mumps``    python-mumps (optional extra, builds against Debian's libmumps-dev);
- ``umfpack``  scikit-umfpack (optional extra, builds against SuiteSparse);
- ``superlu``  scipy's SuperLU, always available (slow).

`solve` adds iterative refinement when the relative residual is above `refine_tol` (1e-13:
with PARDISO nearly every multiplier pivot is perturbed, see `perturbed_pivots`) and raises
`SolveError` when it stays above `rtol`.
"""
from __future__ import annotations

import logging
import os
import time

import numpy as np
import scipy.sparse as sp

from .errors import SceneError, SolveError

log = logging.getLogger(__name__)

#: Bit-reproducible PARDISO: MKL's conditional numerical reproducibility mode
#: (MKL_CBWR=AUTO, read when MKL loads, i.e. at the first PARDISO call) plus a fixed thread
#: count in iparm 34. Together with the fixed-fluid ordering (`fdm.ordering`) two solves of one
#: configuration give the same bits, so a resumed run continues exactly. FDM_REPRODUCIBLE=0 or
#: an MKL_CBWR set by the user turns it off / overrides it.
REPRODUCIBLE = os.environ.get("FDM_REPRODUCIBLE", "1") != "0"
if REPRODUCIBLE:
    os.environ.setdefault("MKL_CBWR", "AUTO")

#: largest accepted relative residual of a solve; above it the next pivoting variant is tried,
#: then SolveError. This tight because a solve that stops only a little above it after
#: refinement (10 disks moving with the flow, 200x200, METIS of the whole matrix) already moves
#: the particle stress measurably; the production runs stay below 1e-13.
#: `tests/test_solver_object.py` checks that every ordering agrees under it.
RTOL = 1e-12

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

    # iparm variants (1-based numbers as in the MKL manual): 0 = MKL's own defaults for mtype -2
    # (no scaling/matching, Bunch-Kaufman), 1 = 1x1 diagonal pivoting, 2 = scaling + weighted
    # matching. Measured: with matching on, a collocation point exactly on a grid vertex made
    # the factorization useless (residual 1e10) while the first two variants gave 1e-14.
    variants = ({11: 0, 13: 0, 21: 1}, {11: 0, 13: 0, 21: 0}, {11: 1, 13: 1, 21: 1})

    #: variants that keep a user ordering (weighted matching permutes the matrix itself)
    takes_perm = (True, True, False)

    #: order in which the variants are tried (`variant_order`). With a user ordering (the
    #: fixed-fluid path, `fdm.ordering`: no pressure and no multiplier meets a zero pivot) 1x1
    #: diagonal pivoting goes first. Bunch-Kaufman, restricted to PARDISO's supernodes, broke
    #: down on the 300x300 Section 5 box with no perturbed pivot at all (relative
    #: residual 7.3e-2, the error in one corner subtree; 4.8e-2 before the zero pivots were
    #: ordered away), while 1x1 pivoting of the same ordering gives 4e-15 there, and the same
    #: as Bunch-Kaufman (4e-15 to 2e-14) on the box at 250x250 and 400x400 and on the Table 1
    #: mesh at h/2, with a factorization no slower. PARDISO's own orderings ('metis-each-step',
    #: 'amd-each-step') leave hundreds of zero pivots and keep Bunch-Kaufman first.
    tries = {"perm": (1, 0, 2), "own": (0, 1, 2)}

    @classmethod
    def variant_order(cls, perm=None):
        """Indices into `variants`, in the order `solve` tries them, for a solve with a user
        ordering `perm` (or None: PARDISO orders the matrix itself)."""
        return cls.tries["own" if perm is None else "perm"]

    #: MKL's conditional numerical reproducibility (iparm 34 = number of threads, with MKL_CBWR
    #: set before MKL loads, `REPRODUCIBLE`): two solves of one matrix are bit-identical
    cnr = True

    def __init__(self, U, variant=0, perm=None, ordering="metis"):
        """Analysis + numeric factorization of the upper triangle `U`.

        perm : None, or the elimination order (0-based original index at each position,
            `fdm.ordering`) passed to PARDISO as a user permutation (iparm 5 = 1);
        ordering : 'metis' (iparm 2 = 2) or 'amd' (iparm 2 = 0) when no perm is given.
        """
        from pypardiso import PyPardisoSolver

        s = PyPardisoSolver(mtype=-2)
        # internal refinement off (iparm 8 = 0): `solve` refines against the true residual
        params = {1: 1, 2: {"metis": 2, "amd": 0}[ordering], 8: 0, 10: 8, 12: 0, 35: 0, **self.variants[variant]}
        self._perm = np.zeros(U.shape[0], dtype=np.int32)
        if perm is not None and self.takes_perm[variant]:
            # with the multipliers inserted after their fluid neighbours only a handful of pivots
            # are perturbed, and a smaller perturbation (1e-10 instead of 1e-8) keeps the
            # residual at ~1e-15 without refinement (measured: 5.5e-14 with 1e-8 on 40x40)
            params.update({5: 1, 10: 10})
            self._perm = np.ascontiguousarray(np.asarray(perm) + 1, dtype=np.int32)
        if self.cnr and REPRODUCIBLE:
            params[34] = int(s.libmkl.MKL_Get_Max_Threads())
        for i, v in params.items():
            s.set_iparm(i, v)
        self._s, self._U = s, U
        # 1-based int32 index arrays, converted once (pypardiso converts them on every call)
        self._ia = (U.indptr.astype(np.int32) + 1)
        self._ja = (U.indices.astype(np.int32) + 1)
        t0 = time.perf_counter()
        self._call(11, np.zeros(U.shape[0]))
        t1 = time.perf_counter()
        self._call(22, np.zeros(U.shape[0]))
        self.stages = {"analysis": t1 - t0, "numeric": time.perf_counter() - t1}
        self.perturbed_pivots = int(s.get_iparm(14))

    @classmethod
    def analysis_order(cls, U):
        """METIS elimination order PARDISO's analysis picks for `U` (iparm 5 = 2 returns it):
        original index (0-based) at each position."""
        from pypardiso import PyPardisoSolver

        self = cls.__new__(cls)
        s = PyPardisoSolver(mtype=-2)
        for i, v in {1: 1, 2: 2, 5: 2, 8: 0, 10: 8, 12: 0, 35: 0, **cls.variants[0]}.items():
            s.set_iparm(i, v)
        self._s, self._U, self._perm = s, U, np.zeros(U.shape[0], dtype=np.int32)
        self._ia, self._ja = U.indptr.astype(np.int32) + 1, U.indices.astype(np.int32) + 1
        self._call(11, np.zeros(U.shape[0]))
        order = self._perm.astype(np.int64) - 1
        self.free()
        return order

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
                       self._perm.ctypes.data_as(i32), ctypes.byref(ctypes.c_int32(1)), s.iparm.ctypes.data_as(i32),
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


_AVAILABLE = {}


def available():
    """Registered backends that can run on this machine, preferred first (probed once per
    process: probing PARDISO and the optional imports costs ~0.2 s)."""
    for n in names():
        if n not in _AVAILABLE:
            _AVAILABLE[n] = bool(_REGISTRY[n][1].available())
    return [n for n in names() if _AVAILABLE[n]]


def check_backend(name):
    """Raise SceneError for unknown or unavailable backend names."""
    if name not in _REGISTRY:
        raise SceneError(f"unknown backend {name!r}; known: {names()}")
    if name not in available():
        raise SceneError(f"backend {name!r} is not installed here; available: {available()}")


def choose(name=None):
    """The backend class for `name` (None: the best available one)."""
    if name is None:
        return _REGISTRY[available()[0]][1]
    check_backend(name)
    return _REGISTRY[name][1]


#: pivoting-variant fallbacks taken in this process (tests/conftest.py prints it at the end)
FALLBACKS = {"solves": 0, "fallbacks": 0}


def solve(U, b, backend=None, rtol=None, refine_tol=1e-13, max_refine=3, perm=None, ordering="metis"):
    """Factor and solve A x = b for A given by its upper triangle U.

    perm, ordering : fill-reducing ordering for PARDISO (`Pardiso`); other backends order
        the matrix themselves and ignore them.

    Returns
    -------
    x : ndarray
    info : dict with 'backend', 'residual', 'refinements', 'variant' (index into
        ``cls.variants`` of the one that held), 'tried' (how many variants were factored),
        'perturbed_pivots' and the seconds of 'analysis', 'numeric' (their sum 'factor') and
        'solve'
    """
    rtol = RTOL if rtol is None else rtol
    cls = choose(backend)
    order = cls.variant_order(perm) if hasattr(cls, "variant_order") else (0,)
    n_var = len(order)
    t = {"analysis": 0.0, "numeric": 0.0, "factor": 0.0, "solve": 0.0}
    FALLBACKS["solves"] += 1
    for variant in order:
        x, res, k, fac, t_f, t_s = _solve_once(cls, U, b, variant, refine_tol, max_refine, perm, ordering)
        t["factor"] += t_f
        t["solve"] += t_s
        for st, v in getattr(fac, "stages", {}).items():
            t[st] += v
        if np.isfinite(res) and res <= rtol:
            break
        FALLBACKS["fallbacks"] += 1
        log.warning("%s variant %d: residual %.2e, trying the next one", cls.name, variant, res)
    if not np.isfinite(res) or res > rtol:
        raise SolveError(f"{cls.name}: relative residual {res:.3e} above tolerance {rtol:.1e} "
                         f"after {k} refinement step(s) and {n_var} pivoting variant(s); "
                         f"the system is (nearly) singular")
    log.debug("%s: residual %.2e, %d refinement(s)", cls.name, res, k)
    return x, {"backend": cls.name, "residual": float(res), "refinements": k, "variant": variant,
               "tried": order.index(variant) + 1,
               "perturbed_pivots": getattr(fac, "perturbed_pivots", None), **t}


def _solve_once(cls, U, b, variant, refine_tol, max_refine, perm=None, ordering="metis"):
    t0 = time.perf_counter()
    try:
        fac = cls(U, variant, perm=perm, ordering=ordering) if hasattr(cls, "variants") else cls(U)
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
