"""Sparse assembly of the grid operator and the sparse direct (reference) solve.

Public API
----------
assemble(problem) -> (A, unknowns, b)
    ``A`` (scipy CSR) is ``L`` restricted to the unknowns, ``unknowns`` the
    flat full-grid indices of the unknowns, ``b`` the source with the Dirichlet
    data moved to the right-hand side.
direct(problem, *, atol, rtol, tol, stop, maxiter, x0, remove_mean, parallel)
    -> SolveResult
    SuperLU factorisation (COLAMD ordering). Singular problems are made
    regular by pinning the first unknown to zero (the dropped equation then
    holds by compatibility) and the result is shifted to zero weighted mean.
    It takes the common method signature (``solvers.elliptic.methods``):
    ``atol``, ``rtol``, ``tol``, ``stop`` and ``maxiter`` are validated and
    not used, nor are ``x0`` and ``parallel``.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from .common import check_parallel, finish, prepare
from .grid import GridProblem, SolveResult, stencil_offsets
from .stopping import check_arguments


def axis_neighbours(n: int, bc: str) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                               np.ndarray]:
    """Per-index (minus, plus) neighbour and (minus, plus) face indices, as
    arrays of length ``n``; mirrors ``stencil.nbr``."""
    i = np.arange(n)
    im, ip, fw, fe = i - 1, i + 1, i - 1, i.copy()
    if bc == "periodic":
        im, ip, fw = im % n, ip % n, im % n
    elif bc == "neumann":
        im[0], fw[0] = 1, 0
        ip[-1], fe[-1] = n - 2, n - 2
    return im, ip, fw, fe


def assemble(problem: GridProblem) -> tuple[sp.csr_matrix, np.ndarray, np.ndarray]:
    """Assemble ``L`` on the unknowns.

    Returns
    -------
    A : scipy.sparse.csr_matrix
        ``L`` restricted to the unknowns.
    unknowns : ndarray of int
        Flat full-grid indices of the unknowns.
    b : ndarray
        The source on the unknowns with the Dirichlet data moved into it.
    """
    if problem.stencil is not None:
        return _assemble_stencil(problem)
    n, dim, h2 = problem.n, problem.dim, problem.h ** 2
    shape = problem.f.shape
    flat = np.arange(problem.f.size).reshape(shape)
    if problem.bc == "dirichlet":
        inner = (slice(1, -1),) * dim
        ufull = problem.initial_guess()  # boundary values, zero interior
    else:
        inner = (slice(None),) * dim
        ufull = np.zeros(shape)
    unknowns = flat[inner].ravel()
    pos = np.full(problem.f.size, -1)
    pos[unknowns] = np.arange(unknowns.size)
    kf = problem.face_coefficients()
    im, ip, fw, fe = axis_neighbours(n, problem.bc)
    rows, cols, vals = [], [], []
    b = problem.f[inner].ravel().copy()
    diag = np.zeros(unknowns.size)
    me = np.arange(unknowns.size)
    for a in range(dim):
        for nb_idx, face_idx in ((im, fw), (ip, fe)):
            nb = np.take(flat, nb_idx, axis=a, mode="wrap")[inner].ravel()
            if kf is None:
                c = np.ones(unknowns.size)
            else:
                c = np.take(kf[a], face_idx, axis=a, mode="wrap")[inner].ravel()
            diag -= c
            col = pos[nb]
            known = col < 0
            b[known] -= c[known] * ufull.ravel()[nb[known]] / h2
            rows.append(me[~known])
            cols.append(col[~known])
            vals.append(c[~known])
    rows.append(me)
    cols.append(me)
    vals.append(diag)
    A = sp.csr_matrix((np.concatenate(vals) / h2, (np.concatenate(rows),
                                                   np.concatenate(cols))),
                      shape=(unknowns.size, unknowns.size))
    return A, unknowns, b


def _assemble_stencil(problem):
    """``assemble`` for a general-stencil problem (``GridProblem.stencil``)."""
    dim, shape = problem.dim, problem.f.shape
    flat = np.arange(problem.f.size).reshape(shape)
    dirichlet = problem.bc == "dirichlet"
    inner = (slice(1, -1),) * dim if dirichlet else (slice(None),) * dim
    ufull = problem.initial_guess() if dirichlet else np.zeros(shape)
    unknowns = flat[inner].ravel()
    pos = np.full(problem.f.size, -1)
    pos[unknowns] = np.arange(unknowns.size)
    me = np.arange(unknowns.size)
    b = problem.f[inner].ravel().copy()
    rows, cols, vals = [], [], []
    for s, o in enumerate(stencil_offsets(dim)):
        nb = flat
        for a, d in enumerate(o):
            if d:
                nb = np.roll(nb, -int(d), axis=a)  # nb[idx] = flat[idx + o] (wraps)
        nb = nb[inner].ravel()
        c = problem.stencil[s][inner].ravel()
        col = pos[nb]
        known = col < 0  # a Dirichlet boundary node: its value moves to b
        b[known] -= c[known] * ufull.ravel()[nb[known]]
        rows.append(me[~known])
        cols.append(col[~known])
        vals.append(c[~known])
    A = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(unknowns.size, unknowns.size))
    return A, unknowns, b


def direct(problem: GridProblem, *, atol: float | None = None,
           rtol: float | None = None, tol: float | None = None, stop: str = "residual",
           maxiter: int | None = None, x0: np.ndarray | None = None,
           remove_mean: bool = False, parallel: bool | None = None) -> SolveResult:
    """Sparse direct (SuperLU) solve; see module docstring.

    Parameters
    ----------
    problem : GridProblem
    atol, rtol, tol, stop, maxiter, x0, parallel
        Accepted for the common signature (values validated) and not used.
    remove_mean : bool
        Subtract a non-zero source mean of a singular problem.

    Returns
    -------
    SolveResult
        ``iterations == 0``.
    """
    check_arguments(stop, tol, atol=atol, rtol=rtol, maxiter=maxiter)
    check_parallel(parallel)
    t0 = time.perf_counter()
    u, f, info = prepare(problem, None, remove_mean)
    A, unknowns, b = assemble(problem)
    if problem.singular:
        b = b - info["mean_removed"]
        keep = np.ones(A.shape[0])
        keep[0] = 0.0
        pin = sp.csr_matrix(([1.0], ([0], [0])), shape=A.shape)
        A = sp.diags(keep) @ A + pin
        b[0] = 0.0
    lu = splu(sp.csc_matrix(A), permc_spec="COLAMD")
    u.ravel()[unknowns] = lu.solve(b)
    return finish(problem, u, f, "direct", 0, [], True, "direct solve", t0, info)
