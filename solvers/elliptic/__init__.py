"""Elliptic solvers for ``div(k grad u) = f`` on vertex-centred grids.

Public API
----------
solve(problem, method="cg", *, atol=None, rtol=None, tol=None, stop="residual",
      maxiter=None, x0=None, reference=None, **options) -> SolveResult
    The one entry point (``solvers.elliptic.methods``).
METHODS, METHOD_OPTIONS, DIRECT_METHODS, ITERATIVE
    The registry of methods and the options each takes.
GridProblem, SolveResult
    The grid problem and the result every method returns (``grid``).

Layout
------
grid, operators, stencil
    Problems and results, the discrete operator and residuals, the private
    numba stencil building blocks.
stopping, common, methods, budget
    Stopping rules and the honest-stopping monitor, the bookkeeping every
    method shares, the registry (and ``check_call``, the checks before any
    work), the expected work and memory of each method.
relaxation/
    Jacobi, Gauss-Seidel, red-black, SOR.
krylov
    CG and preconditioned CG.
multigrid/
    Geometric and black-box (Galerkin) multigrid, MG-preconditioned CG.
spectral, direct
    Sine/FFT transform solves, sparse direct (SuperLU).
peers
    PyAMG (Ruge-Stueben, smoothed aggregation) as optional peers.

The registry (and with it numba and scipy) is imported on first use of
``solve`` or ``METHODS``, so ``import solvers.elliptic`` stays light.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .grid import GridProblem, SolveResult

if TYPE_CHECKING:
    from .methods import DIRECT_METHODS, ITERATIVE, METHOD_OPTIONS, METHODS, solve

_FROM_METHODS = frozenset({"solve", "METHODS", "METHOD_OPTIONS", "DIRECT_METHODS",
                           "ITERATIVE"})

__all__ = ["solve", "METHODS", "METHOD_OPTIONS", "DIRECT_METHODS", "ITERATIVE",
           "GridProblem", "SolveResult"]


def __getattr__(name: str) -> Any:
    if name in _FROM_METHODS:
        from . import methods

        return getattr(methods, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | _FROM_METHODS)
