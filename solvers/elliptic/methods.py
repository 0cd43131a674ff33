"""The registry of elliptic methods and the one entry point ``solve``.

Public API
----------
METHODS : dict[str, callable]
    name -> ``f(problem, *, atol, rtol, tol, stop, maxiter, x0, remove_mean,
    parallel, **specific) -> SolveResult``. Names: jacobi, gauss-seidel,
    red-black, sor, cg, mg-cg, multigrid, dst, fft, direct.
COMMON_OPTIONS : frozenset
    The options every method accepts (``common.COMMON_OPTIONS``).
METHOD_OPTIONS : dict[str, frozenset]
    name -> the method-specific options it takes besides the common ones:
    ``omega`` (sor, red-black), ``cycle``, ``pre``, ``post``, ``fmg``
    (multigrid), ``pre``, ``post`` (mg-cg), ``workers`` (dst, fft).
DIRECT_METHODS : frozenset of the names that solve directly (dst, fft, direct).
ITERATIVE : frozenset of the names that iterate (the others).
solve(problem, method="cg", *, atol=None, rtol=None, tol=None, stop="residual",
      maxiter=None, x0=None, reference=None, **options) -> SolveResult
    Validates the method name and options, runs the method and, when
    ``reference`` (the exact discrete solution on the full grid) is given,
    fills ``true_error_max = max|u - reference|``.

Common options, accepted by every method
-----------------------------------------
atol, rtol : float
    Tolerances in the scipy convention. ``stop="residual"``: stop when
    ``||f - L u|| < max(rtol ||f||, atol)`` (``||f||``:
    ``operators.source_norm``); ``stop="step"``: stop when
    ``max|u_new - u_old| < atol`` (``rtol`` is refused there).
tol : float
    Shorthand kept for existing scripts: the step rule's ``atol``, the
    residual rule's ``rtol`` (so ``tol=1e-8`` and ``rtol=1e-8`` give the same
    solve). Giving it with the tolerance it stands for is an error.
stop : {"residual", "step", "iterations"}
    The stopping rule; ``"iterations"`` runs exactly ``maxiter`` iterations.
maxiter : int
    Iteration budget (default ``stopping.DEFAULT_MAXITER``).
x0 : ndarray
    Initial guess on the full grid (boundary entries are overwritten).
remove_mean : bool
    On a singular (periodic, Neumann) problem, subtract a non-zero source
    mean instead of refusing the problem; no effect on Dirichlet problems.
parallel : bool or None
    Force the parallel or serial kernels (None: the method's automatic
    choice). Every method gives the same numbers either way.

The direct methods (dst, fft, direct) validate the values of ``atol``,
``rtol``, ``tol``, ``stop`` and ``maxiter`` and do not use them, nor ``x0``;
``parallel`` has no effect on cg, fft and direct (dst uses it for its
tridiagonal solves, relaxation and multigrid for their sweeps).
"""

from __future__ import annotations

import numpy as np

from .common import COMMON_OPTIONS
from .direct import direct
from .grid import GridProblem, SolveResult
from .krylov import cg
from .multigrid import solve_mg_cg, solve_multigrid
from .relaxation import gauss_seidel, jacobi, red_black, sor
from .spectral import dst, fft

METHODS = {
    "jacobi": jacobi,
    "gauss-seidel": gauss_seidel,
    "red-black": red_black,
    "sor": sor,
    "cg": cg,
    "dst": dst,
    "fft": fft,
    "direct": direct,
    "multigrid": solve_multigrid,
    "mg-cg": solve_mg_cg,
}

METHOD_OPTIONS = {
    "jacobi": frozenset(),
    "gauss-seidel": frozenset(),
    "red-black": frozenset({"omega"}),
    "sor": frozenset({"omega"}),
    "cg": frozenset(),
    "dst": frozenset({"workers"}),
    "fft": frozenset({"workers"}),
    "direct": frozenset(),
    "multigrid": frozenset({"cycle", "pre", "post", "fmg", "coarsening", "smoother"}),
    "mg-cg": frozenset({"pre", "post", "cycle", "coarsening", "smoother"}),
}

DIRECT_METHODS = frozenset({"dst", "fft", "direct"})
ITERATIVE = frozenset(METHODS) - DIRECT_METHODS

__all__ = ["METHODS", "METHOD_OPTIONS", "COMMON_OPTIONS", "DIRECT_METHODS", "ITERATIVE",
           "solve"]


def solve(problem: GridProblem, method: str = "cg", *, atol: float | None = None,
          rtol: float | None = None, tol: float | None = None, stop: str = "residual",
          maxiter: int | None = None, x0: np.ndarray | None = None,
          reference: np.ndarray | None = None, **options) -> SolveResult:
    """Solve ``problem`` with a registered method.

    Parameters
    ----------
    problem : GridProblem
    method : str
        A key of ``METHODS``.
    atol, rtol : float, optional
        Absolute and relative tolerances (see the module docstring).
    tol : float, optional
        Shorthand: the step rule's ``atol``, the residual rule's ``rtol``.
    stop : {"residual", "step", "iterations"}
        The stopping rule.
    maxiter : int, optional
        Iteration budget (the count itself for ``"iterations"``).
    x0 : ndarray, optional
        Initial guess on the full grid (boundary entries are overwritten).
    reference : ndarray, optional
        Exact discrete solution for the true error ``true_error_max``.
    **options
        ``remove_mean``, ``parallel`` (every method) and the method's own
        options, ``METHOD_OPTIONS[method]``.

    Returns
    -------
    SolveResult

    Raises
    ------
    ValueError
        An unknown method, an option the method does not take (the message
        names the ones it does), or a bad value.
    """
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; "
                         f"known methods: {', '.join(METHODS)}")
    allowed = COMMON_OPTIONS | METHOD_OPTIONS[method]
    unknown = set(options) - allowed
    if unknown:
        raise ValueError(f"method {method!r} does not take option(s) "
                         f"{', '.join(sorted(unknown))}; it takes: "
                         f"{', '.join(sorted(allowed))}")
    result = METHODS[method](problem, atol=atol, rtol=rtol, tol=tol, stop=stop,
                             maxiter=maxiter, x0=x0, **options)
    if reference is not None:
        reference = np.asarray(reference, dtype=float)
        if reference.shape != result.u.shape:
            raise ValueError(f"reference has shape {reference.shape}; "
                             f"the grid needs {result.u.shape}")
        result.true_error_max = float(np.max(np.abs(result.u - reference)))
    result.method = method
    return result
