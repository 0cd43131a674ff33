"""Peer solvers from another library, for comparison: PyAMG (optional).

Public API
----------
pyamg_rs(problem, *, atol, rtol, tol, stop, maxiter, x0, remove_mean, parallel,
         accel="cg") -> SolveResult
    PyAMG's classical Ruge-Stueben algebraic multigrid
    (``pyamg.ruge_stuben_solver``, default settings).
pyamg_sa(problem, ..., accel="cg") -> SolveResult
    PyAMG's smoothed aggregation (``pyamg.smoothed_aggregation_solver``,
    ``symmetry="symmetric"``).
available() -> bool
    Whether PyAMG can be imported.
PeerUnavailable
    Raised (a ``RuntimeError``) by the peers when PyAMG is not installed; the
    runner reports the method as skipped. ``MISSING`` is its message.

Both build the hierarchy from the assembled matrix (``direct.assemble``; in
the symmetric form ``-W L`` with the Neumann cell weights ``W``, which is what
AMG expects: symmetric positive (semi-)definite) and run V-cycles,
accelerated by PyAMG's CG by default (``accel="none"``: stationary cycles),
which is what a user of the library would pick. The stopping rule is ours
(``stopping.Monitor`` with the multigrid family's expected work): a callback
evaluates the true residual ``||f - L u||`` of every iterate, so the history,
the stagnation and divergence tests and the tolerances mean exactly what they
mean for the other methods. The wall time includes the AMG set-up.
``parallel`` has no effect. The set-up draws its random vectors from a fixed
seed (``SETUP_SEED``), so a solve is reproducible.
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from .budget import per_decade
from .common import check_parallel, finish, floor_check, prepare
from .direct import assemble
from .grid import GridProblem, SolveResult
from .operators import residual_norm, source_norm
from .stopping import CG_DIVERGENCE_GROWTH, CG_PATIENCE, PATIENCE, make_rule

MISSING = ("PyAMG is not installed (pip install pyamg, or pip install -e '.[peers]')")
ACCELS = ("cg", "none")
SETUP_SEED = 0
"""Seed of the random start vectors of PyAMG's set-up (smoothed aggregation
estimates spectral radii with them), so that runs are reproducible; numpy's
global random state is restored afterwards."""


class PeerUnavailable(RuntimeError):
    """A peer library is not installed."""


class _Stop(Exception):
    pass


def available() -> bool:
    """Whether PyAMG can be imported."""
    try:
        import pyamg  # noqa: F401
    except ImportError:
        return False
    return True


def _pyamg(kind, problem, atol, rtol, tol, stop, maxiter, x0, remove_mean, parallel,
           accel):
    if accel not in ACCELS:
        raise ValueError(f"unknown accel {accel!r}; allowed: {', '.join(ACCELS)}")
    check_parallel(parallel)
    rule = make_rule(stop, tol, atol=atol, rtol=rtol, maxiter=maxiter)
    try:
        import pyamg
    except ImportError:
        raise PeerUnavailable(MISSING) from None
    t0 = time.perf_counter()
    u, f, info = prepare(problem, x0, remove_mean)
    A, unknowns, b = assemble(problem)
    if problem.singular:
        b = b - info.get("mean_removed", 0.0)
    w = problem.weights().ravel()[unknowns] if problem.bc == "neumann" else None
    if w is not None:  # symmetric form W L
        A = (A.T.multiply(w)).T.tocsr()
        b = w * b
    A = (-A).tocsr()
    if problem.singular:  # pin the first unknown (its equation holds by compatibility)
        import scipy.sparse as sp

        keep = np.ones(A.shape[0])
        keep[0] = 0.0
        D = sp.diags(keep)
        A = (D @ A @ D + sp.csr_matrix(([1.0], ([0], [0])), shape=A.shape)).tocsr()
        b = b.copy()
        b[0] = 0.0
    # PyAMG's spectral-radius estimates draw from numpy's legacy global generator:
    # seed it for the set-up and restore its state after.
    state_before = np.random.get_state()  # noqa: NPY002
    np.random.seed(SETUP_SEED)  # noqa: NPY002
    try:
        if kind == "rs":
            ml = pyamg.ruge_stuben_solver(A)
        else:
            ml = pyamg.smoothed_aggregation_solver(A, symmetry="symmetric")
    finally:
        np.random.set_state(state_before)  # noqa: NPY002
    bnorm = source_norm(problem)
    rnorm = residual_norm(problem, u, f)
    krylov = accel != "none"
    mon = rule.monitor(per_decade(f"pyamg-{kind}", problem), bnorm, rnorm,
                       patience=CG_PATIENCE if krylov else PATIENCE,
                       growth=CG_DIVERGENCE_GROWTH if krylov else None)
    history = [rnorm]
    state = {"it": 0, "done": False, "converged": False, "status": None, "reason": "",
             "x": u.ravel()[unknowns].copy()}
    if rule.kind == "residual":
        state["done"], state["converged"], state["reason"] = rule.check(
            0, rnorm=rnorm, bnorm=bnorm)
    elif rule.kind == "iterations" or mon.maxiter == 0:
        state["done"], state["converged"], state["reason"] = rule.check(0, step=np.inf)
    trial = u.copy()

    def callback(xk):
        xk = np.asarray(xk).ravel()
        trial.ravel()[unknowns] = xk
        state["it"] += 1
        r = residual_norm(problem, trial, f)
        history.append(r)
        step = float(np.max(np.abs(xk - state["x"]))) if rule.kind == "step" else None
        state["x"] = xk.copy()
        done, conv, status, reason = mon.check(state["it"], r, step=step)
        if not done:
            floor = floor_check(problem, trial, f, r, history[-2], rule)
            if floor:
                done, conv, status, reason = True, False, "stagnated", floor
        if done:
            state.update(done=True, converged=conv, status=status, reason=reason)
            raise _Stop

    if not state["done"]:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                ml.solve(-b, x0=state["x"], tol=1e-300, maxiter=mon.maxiter,
                         accel=None if accel == "none" else accel, callback=callback)
            except _Stop:
                pass
        if not state["done"]:  # PyAMG returned by itself
            said = "; ".join(" ".join(str(c.message).split()) for c in caught)
            if history[-1] == 0.0:
                state.update(converged=True, reason="residual is exactly zero")
            else:
                said = said or "no reason given"
                state.update(status="stagnated",
                             reason=f"stagnated: pyamg stopped by itself ({said})")
    u.ravel()[unknowns] = state["x"]
    info.update(accel=accel, amg_levels=len(ml.levels),
                operator_complexity=float(ml.operator_complexity()),
                grid_complexity=float(ml.grid_complexity()))
    return finish(problem, u, f, f"pyamg-{kind}", state["it"], history[:-1],
                  state["converged"], state["reason"], t0, info, status=state["status"],
                  monitor=mon)


def pyamg_rs(problem: GridProblem, *, atol: float | None = None,
             rtol: float | None = None, tol: float | None = None, stop: str = "residual",
             maxiter: int | None = None, x0: np.ndarray | None = None,
             remove_mean: bool = False, parallel: bool | None = None,
             accel: str = "cg") -> SolveResult:
    """PyAMG Ruge-Stueben AMG (module notes).

    Parameters
    ----------
    problem, atol, rtol, tol, stop, maxiter, x0, remove_mean, parallel
        The common options (``solvers.elliptic.methods``).
    accel : {"cg", "none"}
        Krylov acceleration of the cycles.

    Returns
    -------
    SolveResult

    Raises
    ------
    PeerUnavailable
        When PyAMG is not installed.
    """
    return _pyamg("rs", problem, atol, rtol, tol, stop, maxiter, x0, remove_mean, parallel,
                  accel)


def pyamg_sa(problem: GridProblem, *, atol: float | None = None,
             rtol: float | None = None, tol: float | None = None, stop: str = "residual",
             maxiter: int | None = None, x0: np.ndarray | None = None,
             remove_mean: bool = False, parallel: bool | None = None,
             accel: str = "cg") -> SolveResult:
    """PyAMG smoothed aggregation (module notes); arguments as :func:`pyamg_rs`."""
    return _pyamg("sa", problem, atol, rtol, tol, stop, maxiter, x0, remove_mean, parallel,
                  accel)
