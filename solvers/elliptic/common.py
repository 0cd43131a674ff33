"""Bookkeeping shared by the elliptic methods: common options, set-up, result.

Public API
----------
COMMON_OPTIONS : frozenset of str
    The options every registered method accepts: ``atol``, ``rtol``, ``tol``,
    ``stop``, ``maxiter``, ``x0``, ``remove_mean`` and ``parallel`` (see
    ``solvers.elliptic.methods`` for what each means and which methods ignore
    which).
check_parallel(parallel) -> bool | None
    Validate the ``parallel`` option (None: the method's automatic choice).
prepare(problem, x0=None, remove_mean=False) -> (u, f, info)
    Fresh iterate (``x0`` or zeros, Dirichlet values imposed), the source to
    solve with (checked for compatibility on singular problems) and an info
    dict recording ``mean_removed`` when a source mean was subtracted.
floor_check(problem, u, f, rnorm, prev, rule) -> str | None
    Whether a slow step of the multigrid family has reached the round-off floor.
finish(problem, u, f, method, iterations, history, converged, reason, t0, info,
       status=None, monitor=None) -> SolveResult
    Normalises singular solutions to zero weighted mean, appends the true
    final residual to the history, stamps the wall time since ``t0``, sets
    the status and the measured convergence factor and, given the run's
    ``stopping.Monitor``, records ``maxiter``, ``expected_iterations`` and
    ``residual_floor`` (a stagnation at that floor says so in its reason, and
    the factor then measures the iterations before the floor).
convergence_factor(history) -> float | None
    ``(r_k / r_0)^(1/k)`` of a residual history.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

from .grid import GridProblem, SolveResult
from .operators import check_compatible, residual_floor, residual_norm, weighted_mean

FLOOR_MARGIN = 10.0
"""A stagnated residual within this factor of ``operators.residual_floor`` is
reported as the round-off floor."""
FLOOR_CHECK_RATIO = 0.5
"""A multigrid-family iteration that reduces the residual by less than this
factor checks whether it has reached the round-off floor (:func:`floor_check`)."""

COMMON_OPTIONS = frozenset({"atol", "rtol", "tol", "stop", "maxiter", "x0",
                            "remove_mean", "parallel"})


def check_parallel(parallel: bool | None) -> bool | None:
    """Return ``parallel`` as a bool, or None (automatic).

    Raises
    ------
    ValueError
        When ``parallel`` is neither None nor a boolean.
    """
    if parallel is None:
        return None
    if not isinstance(parallel, (bool, np.bool_)):
        raise ValueError(f"parallel must be True, False or None, got {parallel!r}")
    return bool(parallel)


def prepare(problem: GridProblem, x0: np.ndarray | None = None,
            remove_mean: bool = False) -> tuple[np.ndarray, np.ndarray, dict]:
    """Start a solve: the iterate, the source to solve with and the info dict.

    Parameters
    ----------
    problem : GridProblem
    x0 : ndarray, optional
        Initial guess on the full grid (copied; Dirichlet values imposed).
    remove_mean : bool
        Subtract a non-zero source mean of a singular problem instead of
        refusing it (see ``operators.check_compatible``).

    Returns
    -------
    u : ndarray
        A fresh full-grid iterate.
    f : ndarray
        The source (with its mean removed where asked).
    info : dict
        ``{"mean_removed": mean}`` for singular problems, else empty.
    """
    f, mean = check_compatible(problem, remove_mean)
    info = {}
    if problem.singular:
        info["mean_removed"] = mean
    return problem.initial_guess(x0), f, info


def convergence_factor(history: Sequence[float] | np.ndarray) -> float | None:
    """Mean residual reduction per iteration, ``(r_k / r_0)^(1/k)``; None when
    there is no iteration or the history is not positive and finite."""
    h = np.asarray(history, dtype=float)
    if h.size < 2 or not (np.isfinite(h[0]) and np.isfinite(h[-1])) or h[0] <= 0:
        return None
    if h[-1] <= 0:
        return 0.0
    return float((h[-1] / h[0]) ** (1.0 / (h.size - 1)))


def floor_check(problem: GridProblem, u: np.ndarray, f: np.ndarray, rnorm: float,
                prev: float, rule) -> str | None:
    """The stop reason of a residual-rule run whose slow last step (``rnorm >=
    FLOOR_CHECK_RATIO * prev``) ended at the round-off floor, else None.

    Used by the multigrid family, whose steps are slow only there, so that a
    tolerance below the floor costs one iteration instead of a stagnation
    window.
    """
    if rule.kind != "residual" or not prev > 0.0 or rnorm < FLOOR_CHECK_RATIO * prev:
        return None
    if rnorm > FLOOR_MARGIN * residual_floor(problem, u, f):
        return None
    return (f"stagnated: the last iteration reduced the residual by less than "
            f"{1 / FLOOR_CHECK_RATIO:g}x")


def finish(problem: GridProblem, u: np.ndarray, f: np.ndarray, method: str,
           iterations: int, history: Sequence[float] | np.ndarray, converged: bool,
           reason: str, t0: float, info: dict, status: str | None = None,
           monitor=None) -> SolveResult:
    """Build the ``SolveResult`` of a finished solve.

    ``history`` holds the residual norms of the iterates before the last; the
    true residual of ``u`` is appended. Singular solutions are shifted to
    zero weighted mean (in place) and the wall time runs from ``t0``
    (``time.perf_counter``). ``status`` defaults to ``"converged"`` or
    ``"maxiter"`` from ``converged``. Under the residual rule, convergence is
    confirmed with the independent residual (``operators.residual_norm``);
    a run whose own residual met the tolerance while the independent one does
    not (possible only at the round-off floor) is reported ``stagnated``.
    """
    if problem.singular and np.all(np.isfinite(u)):
        u -= weighted_mean(problem, u)
    wall = time.perf_counter() - t0
    hist = np.append(np.asarray(history, dtype=float), residual_norm(problem, u, f))
    if status is None:
        status = "converged" if converged else "maxiter"
    if converged and monitor is not None and monitor.rule.kind == "residual":
        # a claim of convergence must hold for the independent residual evaluation
        # too (a method's own kernels round differently, which matters at the floor)
        thr = monitor.rule.threshold(monitor.bnorm)
        if hist[-1] >= thr and hist[-1] > 0.0:
            converged, status = False, "stagnated"
            reason = (f"stagnated: {reason} by the method's own residual, but "
                      f"operators.residual_norm gives {hist[-1]:.3e} >= {thr:.3e}")
    if monitor is not None:
        info.update(maxiter=int(monitor.maxiter), maxiter_default=monitor.maxiter_default,
                    expected_iterations=float(monitor.expected))
    factor = convergence_factor(hist) if iterations > 0 else None
    if monitor is not None and np.all(np.isfinite(u)):
        floor = residual_floor(problem, u, f)
        info["residual_floor"] = floor
        at_floor = np.flatnonzero(hist <= FLOOR_MARGIN * floor)
        if iterations > 0 and at_floor.size and at_floor[0] > 0:
            # the factor of the iterations before the round-off floor
            factor = convergence_factor(hist[:at_floor[0] + 1])
        if status == "stagnated" and hist[-1] <= FLOOR_MARGIN * floor:
            reason += (f"; this is the round-off floor of the residual (~{floor:.1e}, "
                       "operators.residual_floor): the tolerance asks for less than "
                       "float64 allows")
    return SolveResult(u=u, iterations=int(iterations), residual_history=hist,
                       converged=bool(converged), stop_reason=reason,
                       wall_seconds=wall, method=method, info=info, status=status,
                       factor=factor)
