"""Classical relaxation methods: Jacobi, Gauss-Seidel, red-black GS and SOR.

Public API (every method has the common signature of ``solvers.elliptic.methods``)
----------------------------------------------------------------------------------
jacobi(problem, *, atol, rtol, tol, stop, maxiter, x0, remove_mean, parallel)
    -> SolveResult
gauss_seidel(...)   lexicographic (i outer, j inner, ascending), in place
red_black(..., omega=1.0)
                    red points ((i+j) even) first, then black; ``omega`` != 1
                    gives red-black SOR
sor(..., omega=None)
                    lexicographic SOR; ``omega`` in (0, 2), default optimal
optimal_omega(problem) -> float
    ``2/(1 + sin(pi h))`` from ``rho_J = cos(pi h)``, the Jacobi spectral radius
    of the constant-coefficient Dirichlet box (a guess elsewhere).

Common options: the tolerances and ``stop``/``maxiter`` build the stopping rule
(``stopping.make_rule``), ``x0`` is the initial guess, ``remove_mean`` handles
singular problems, ``parallel`` (None: automatic by size, at least
``operators.PARALLEL_MIN_POINTS`` points; True/False to force). The whole
iteration loop runs in numba (``kernels2d``, ``kernels3d``, ``fused2d``);
serial and parallel runs give identical iterates. Jacobi on periodic/Neumann
grids has the eigenvalue -1 (checkerboard mode) and does not converge there;
the stagnation test ends it (status ``stagnated``).

Honest stopping (``stopping.Monitor``): the default ``maxiter`` and the
stagnation window follow the model-problem work of each method
(``budget.per_decade``: ``rho_J = cos(pi h)`` for Jacobi, ``rho_J^2`` for
Gauss-Seidel and red-black, Young's radius for SOR with the ``omega`` used);
stagnation and divergence are tested inside the compiled loop.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..budget import per_decade
from ..common import check_parallel, finish, prepare
from ..grid import GridProblem, SolveResult
from ..operators import PARALLEL_MIN_POINTS, residual_norm, source_norm
from ..stencil import kernel_faces
from ..stopping import PATIENCE, REASON_MAXITER, SOR_PATIENCE, make_rule
from . import kernels2d, kernels3d

METHOD_FLAGS = {"jacobi": 0, "gauss-seidel": 1, "sor": 1, "red-black": 2}


def optimal_omega(problem: GridProblem) -> float:
    """Optimal SOR factor ``2/(1 + sin(pi h))`` of the constant-coefficient
    Dirichlet box."""
    return 2.0 / (1.0 + math.sin(math.pi * problem.h))


def jacobi(problem: GridProblem, *, atol: float | None = None,
           rtol: float | None = None, tol: float | None = None, stop: str = "residual",
           maxiter: int | None = None, x0: np.ndarray | None = None,
           remove_mean: bool = False, parallel: bool | None = None) -> SolveResult:
    """Classical Jacobi: ``u_ij <- (sum of neighbours - h^2 f_ij)/4`` (k = 1).

    Parameters
    ----------
    problem : GridProblem
    atol, rtol, tol, stop, maxiter
        The stopping rule (``stopping.make_rule``); ``maxiter`` counts sweeps.
    x0 : ndarray, optional
        Initial guess on the full grid.
    remove_mean : bool
        Subtract a non-zero source mean of a singular problem.
    parallel : bool, optional
        None: parallel sweeps from ``operators.PARALLEL_MIN_POINTS`` points.

    Returns
    -------
    SolveResult
        ``info`` records ``omega`` (1.0) and ``parallel``.
    """
    rule = make_rule(stop, tol, atol=atol, rtol=rtol, maxiter=maxiter)
    return _relax("jacobi", problem, rule, x0, 1.0, remove_mean, parallel)


def gauss_seidel(problem: GridProblem, *, atol: float | None = None,
                 rtol: float | None = None, tol: float | None = None,
                 stop: str = "residual", maxiter: int | None = None,
                 x0: np.ndarray | None = None, remove_mean: bool = False,
                 parallel: bool | None = None) -> SolveResult:
    """Classical lexicographic Gauss-Seidel (updated values used at once).

    Parameters and returns as :func:`jacobi` (the sweep itself is serial).
    """
    rule = make_rule(stop, tol, atol=atol, rtol=rtol, maxiter=maxiter)
    return _relax("gauss-seidel", problem, rule, x0, 1.0, remove_mean, parallel)


def red_black(problem: GridProblem, *, atol: float | None = None,
              rtol: float | None = None, tol: float | None = None,
              stop: str = "residual", maxiter: int | None = None,
              x0: np.ndarray | None = None, remove_mean: bool = False,
              parallel: bool | None = None, omega: float = 1.0) -> SolveResult:
    """Gauss-Seidel in red-black order (``omega`` != 1 gives red-black SOR).

    Parameters and returns as :func:`jacobi`, and ``omega`` in (0, 2). A
    periodic grid needs an even ``n``.
    """
    rule = make_rule(stop, tol, atol=atol, rtol=rtol, maxiter=maxiter)
    return _relax("red-black", problem, rule, x0, omega, remove_mean, parallel)


def sor(problem: GridProblem, *, atol: float | None = None, rtol: float | None = None,
        tol: float | None = None, stop: str = "residual", maxiter: int | None = None,
        x0: np.ndarray | None = None, remove_mean: bool = False,
        parallel: bool | None = None, omega: float | None = None) -> SolveResult:
    """Lexicographic SOR with ``omega`` given or optimal (:func:`optimal_omega`).

    Parameters and returns as :func:`jacobi`, and ``omega`` in (0, 2).
    """
    rule = make_rule(stop, tol, atol=atol, rtol=rtol, maxiter=maxiter)
    if omega is None:
        omega = optimal_omega(problem)
    return _relax("sor", problem, rule, x0, omega, remove_mean, parallel)


def check_relaxation(name: str, problem: GridProblem, omega: float) -> None:
    """Refuse what a relaxation method cannot do, before any work.

    Raises
    ------
    ValueError
        ``omega`` outside (0, 2), red-black on an odd periodic grid, or a
        general-stencil problem (the sweeps take 5-/7-point operators).
    """
    if isinstance(omega, bool) or not (isinstance(omega, (int, float, np.floating))
                                       and 0.0 < omega < 2.0):
        raise ValueError(f"omega must lie in (0, 2), got {omega!r}")
    if name == "red-black" and problem.bc == "periodic" and problem.n % 2:
        raise ValueError("red-black ordering on a periodic grid needs an even n "
                         f"(got n = {problem.n}: neighbours across the seam share a "
                         "colour)")
    if problem.stencil is not None:
        raise ValueError(f"{name} sweeps take 5-/7-point operators (k); this problem has "
                         "a general stencil: use cg, multigrid, mg-cg or direct")


def _relax(name, problem, rule, x0, omega, remove_mean, parallel):
    check_relaxation(name, problem, omega)
    parallel = check_parallel(parallel)
    t0 = time.perf_counter()
    u, f, info = prepare(problem, x0, remove_mean)
    kf, has_k = kernel_faces(problem)
    bnorm = source_norm(problem)
    mon = rule.monitor(per_decade(name, problem, omega), bnorm,
                       residual_norm(problem, u, f),
                       patience=SOR_PATIENCE if omega > 1.0 else PATIENCE)
    rule = mon.rule
    thr = rule.threshold(bnorm) if rule.kind == "residual" else 0.0
    par = (problem.f.size >= PARALLEL_MIN_POINTS) if parallel is None else parallel
    work = u.copy() if name == "jacobi" else u[:1].copy()
    hist = np.zeros(rule.maxiter + 1)
    kernels = kernels2d if problem.dim == 2 else kernels3d
    loop = kernels.relax_loop if par else kernels.relax_loop_serial
    it, code, in_work = loop(METHOD_FLAGS[name], u, work, f, kf, has_k,
                             problem.bc_code, problem.h, float(omega), rule.code,
                             rule.atol, thr, rule.maxiter, hist, par, *mon.kernel_args())
    if in_work:
        u = work
    converged = code == 1
    status, reason = ("converged", rule.reason_met()) if converged else \
        ("maxiter", REASON_MAXITER)
    if code >= 10:
        status = mon.status(code - 10)
        reason = mon.reason(code - 10)
    info.update(omega=float(omega), parallel=par)
    return finish(problem, u, f, name, it, hist[:it], converged, reason, t0, info,
                  status=status, monitor=mon)
