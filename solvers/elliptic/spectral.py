"""Fast direct solvers: sine transforms (Dirichlet box) and FFT (periodic box).

Public API
----------
dst(problem, *, atol, rtol, tol, stop, maxiter, x0, remove_mean, parallel,
    workers=None) -> SolveResult
    Constant-coefficient Dirichlet box. The boundary data are lifted into the
    source; the interior is solved by a type-I sine transform along the
    contiguous trailing axes and, per transformed mode, a tridiagonal (Thomas)
    solve along axis 0 (vectorised across modes). This exact discrete solve
    needs one transform pair fewer than a full sine-transform solve. The DST-I
    of length ``m = n - 2`` runs as an FFT of length ``2(n - 1)``: fastest
    when ``n - 1`` has only small prime factors (``n = 2^p + 1``); other
    ``n`` stay O(N log N) (pocketfft's Bluestein path) but with a larger
    constant, see ``fast_length``. ``parallel`` chooses the tridiagonal
    solve's loop (None: parallel from ``operators.PARALLEL_MIN_POINTS``
    points; the result is the same). ``remove_mean`` is a no-op: a Dirichlet
    problem is not singular.
fft(problem, *, atol, rtol, tol, stop, maxiter, x0, remove_mean, parallel,
    workers=None) -> SolveResult
    Constant-coefficient periodic box (``n`` nodes per side, all unknowns).
    A source with non-zero mean raises ValueError unless ``remove_mean``;
    ``info["mean_removed"]`` says what was subtracted. The solution has zero
    mean.
fast_length(n) -> bool
    Whether ``2(n - 1)`` is 7-smooth (a fast DST-I length for this grid).

Both take the common method signature (``solvers.elliptic.methods``):
``atol``, ``rtol``, ``tol``, ``stop`` and ``maxiter`` are validated and not
used, ``x0`` is not used (and ``parallel`` not by ``fft``: scipy's
``workers`` sets its threads, default all cores); ``iterations`` is 0.
"""

from __future__ import annotations

import os
import time

import numpy as np
import scipy.fft as sfft
from numba import njit, prange

from ..compile_cache import twin
from .common import check_parallel, finish, prepare
from .grid import GridProblem, SolveResult
from .operators import PARALLEL_MIN_POINTS
from .stopping import check_arguments

SMOOTH_PRIMES = (2, 3, 5, 7)


def fast_length(n: int) -> bool:
    """True when the FFT length ``2(n - 1)`` behind the DST-I is 7-smooth."""
    m = 2 * (n - 1)
    for p in SMOOTH_PRIMES:
        while m % p == 0:
            m //= p
    return m == 1


# Columns per parallel task of the tridiagonal solve (contiguous, vectorised).
_THOMAS_CHUNK = 256


def _thomas_axis0_py(rhs, lam, ih2, cp):
    """Solve ``(e[p-1] - 2 e[p] + e[p+1]) ih2 + lam[q] e[p] = rhs[p, q]`` in
    place along axis 0 for every column ``q`` (zero ends); ``cp`` is scratch
    of ``rhs``'s shape. The inner loops run along the contiguous axis."""
    m, cols = rhs.shape
    nchunks = (cols + _THOMAS_CHUNK - 1) // _THOMAS_CHUNK
    for c in prange(nchunks):
        q0 = c * _THOMAS_CHUNK
        q1 = min(cols, q0 + _THOMAS_CHUNK)
        for q in range(q0, q1):
            beta = lam[q] - 2.0 * ih2
            cp[0, q] = ih2 / beta
            rhs[0, q] = rhs[0, q] / beta
        for p in range(1, m):
            for q in range(q0, q1):
                beta = lam[q] - 2.0 * ih2 - ih2 * cp[p - 1, q]
                cp[p, q] = ih2 / beta
                rhs[p, q] = (rhs[p, q] - ih2 * rhs[p - 1, q]) / beta
        for p in range(m - 2, -1, -1):
            for q in range(q0, q1):
                rhs[p, q] -= cp[p, q] * rhs[p + 1, q]


_thomas_par = njit(cache=True, parallel=True)(_thomas_axis0_py)
_thomas_ser = twin(_thomas_axis0_py, "_serial", cache=True)


def lifted_source(problem: GridProblem, f: np.ndarray) -> np.ndarray:
    """Interior right-hand side with the Dirichlet data moved into it
    (``k = 1``): ``f - (sum of boundary neighbours)/h^2`` on the interior."""
    dim = problem.dim
    inner = (slice(1, -1),) * dim
    rhs = np.array(f[inner], dtype=np.float64, order="C")
    b = problem.boundary
    ih2 = 1.0 / problem.h**2
    for a in range(dim):
        for side, face in ((0, 0), (-1, -1)):
            dst_idx = [slice(None)] * dim
            dst_idx[a] = side
            src_idx = list(inner)
            src_idx[a] = face
            rhs[tuple(dst_idx)] -= b[tuple(src_idx)] * ih2
    return rhs


def _workers(workers):
    return workers if workers is not None else (os.cpu_count() or 1)


def _require_constant(problem, method, bc):
    if problem.bc != bc:
        raise ValueError(f"{method} needs a {bc} problem; this one is {problem.bc}")
    if problem.k is not None:
        raise ValueError(f"{method} needs constant coefficients (k = None); "
                         "use cg, multigrid or direct for variable k")


def dst(problem: GridProblem, *, atol: float | None = None, rtol: float | None = None,
        tol: float | None = None, stop: str = "residual", maxiter: int | None = None,
        x0: np.ndarray | None = None, remove_mean: bool = False,
        parallel: bool | None = None, workers: int | None = None) -> SolveResult:
    """Sine-transform direct solve of a Dirichlet box; see module docstring.

    Parameters
    ----------
    problem : GridProblem
        Dirichlet, ``k = None``.
    atol, rtol, tol, stop, maxiter, x0
        Accepted for the common signature (values validated) and not used.
    remove_mean : bool
        No effect (a Dirichlet problem is not singular).
    parallel : bool, optional
        Loop of the tridiagonal solve (None: by grid size).
    workers : int, optional
        scipy.fft worker threads (default: all cores).

    Returns
    -------
    SolveResult
        ``iterations == 0``; ``info`` records ``fast_length`` and ``fft_length``.
    """
    check_arguments(stop, tol, atol=atol, rtol=rtol, maxiter=maxiter)
    parallel = check_parallel(parallel)
    _require_constant(problem, "dst", "dirichlet")
    t0 = time.perf_counter()
    u, f, info = prepare(problem, None)
    w = _workers(workers)
    dim, n, h = problem.dim, problem.n, problem.h
    m = n - 2
    inner = (slice(1, -1),) * dim
    rhs = lifted_source(problem, f)
    k = np.arange(1, m + 1)
    lam1 = (2.0 * np.cos(np.pi * k / (m + 1)) - 2.0) / h**2
    # transform the contiguous trailing axes, tridiagonal solve along axis 0
    axes = tuple(range(1, dim))
    rhat = sfft.dstn(rhs, type=1, axes=axes, workers=w, overwrite_x=True)
    lam = lam1 if dim == 2 else (lam1[:, None] + lam1[None, :]).ravel()
    flat = np.ascontiguousarray(rhat.reshape(m, -1))
    par = flat.size >= PARALLEL_MIN_POINTS if parallel is None else parallel
    thomas = _thomas_par if par else _thomas_ser
    thomas(flat, lam, 1.0 / h**2, np.empty_like(flat))
    e = sfft.idstn(flat.reshape(rhat.shape), type=1, axes=axes, workers=w,
                   overwrite_x=True)
    u[inner] = e
    info.update(fast_length=fast_length(n), fft_length=2 * (n - 1))
    return finish(problem, u, f, "dst", 0, [], True, "direct solve", t0, info)


def fft(problem: GridProblem, *, atol: float | None = None, rtol: float | None = None,
        tol: float | None = None, stop: str = "residual", maxiter: int | None = None,
        x0: np.ndarray | None = None, remove_mean: bool = False,
        parallel: bool | None = None, workers: int | None = None) -> SolveResult:
    """FFT direct solve of a periodic box; see module docstring.

    Parameters
    ----------
    problem : GridProblem
        Periodic, ``k = None``.
    atol, rtol, tol, stop, maxiter, x0, parallel
        Accepted for the common signature (values validated) and not used.
    remove_mean : bool
        Subtract a non-zero source mean instead of refusing the problem.
    workers : int, optional
        scipy.fft worker threads (default: all cores).

    Returns
    -------
    SolveResult
        ``iterations == 0``; zero-mean solution; ``info["mean_removed"]``.
    """
    check_arguments(stop, tol, atol=atol, rtol=rtol, maxiter=maxiter)
    check_parallel(parallel)
    _require_constant(problem, "fft", "periodic")
    t0 = time.perf_counter()
    u, f, info = prepare(problem, None, remove_mean)
    w = _workers(workers)
    dim, n, h = problem.dim, problem.n, problem.h
    fhat = sfft.rfftn(f, workers=w)
    sym = (2.0 * np.cos(2.0 * np.pi * np.arange(n) / n) - 2.0) / h**2
    last = sym[: n // 2 + 1]
    lam = np.zeros(fhat.shape)
    for a in range(dim):
        vals = last if a == dim - 1 else sym
        shape = [1] * dim
        shape[a] = vals.size
        lam = lam + vals.reshape(shape)
    lam.flat[0] = 1.0  # the zero mode: the mean, fixed to zero below
    fhat /= lam
    fhat.flat[0] = 0.0
    u[...] = sfft.irfftn(fhat, s=f.shape, workers=w)
    return finish(problem, u, f, "fft", 0, [], True, "direct solve", t0, info)
