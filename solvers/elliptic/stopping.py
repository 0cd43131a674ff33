"""Stopping rules and honest stopping, shared by every iterative elliptic method.

Public API
----------
STOP_RULES = ("step", "residual", "iterations")
STATUSES = ("converged", "maxiter", "stagnated", "diverged")
make_rule(stop="residual", tol=None, *, atol=None, rtol=None, maxiter=None)
    -> StoppingRule
    ``step``: converged when ``max|u_new - u_old| < atol``.
    ``residual``: converged when ``||r|| < max(rtol * ||f||, atol)`` (the
    scipy convention; either tolerance may be left out, not both). ``||f||``
    is ``operators.source_norm`` (Dirichlet data lifted into the source).
    ``iterations``: exactly ``maxiter`` iterations (required); this counts as
    converged (reason ``"iteration count reached"``); tolerances are not used.
    ``tol`` is a shorthand kept for existing scripts: it is the step rule's
    ``atol`` and the residual rule's ``rtol``; giving it together with the
    tolerance it stands for is an error. ``maxiter = 0`` runs no iteration:
    the result is the initial guess, converged only if it already meets the
    rule.
check_arguments(stop="residual", tol=None, *, atol=None, rtol=None, maxiter=None)
    -> int | None (``maxiter``)
    Validate the values alone (the methods that solve directly accept the
    common options and ignore them, but a bad value is still refused).
StoppingRule.monitor(per_decade, bnorm, r0) -> Monitor
    Start watching a run: resolves the default ``maxiter`` from the method's
    expected work and detects stagnation and divergence (below).
Monitor.check(iteration, rnorm, step=None) -> (done, converged, status, reason)
    Call after each iteration (sweep, cycle, CG step).
progress(ring, state, it, rnorm, window, lag, div_limit, threshold, maxiter, watch,
         min_reduction) -> int
    The compiled core of ``Monitor`` (defined in ``solvers.elliptic.progress``),
    also called from the numba loops.

Honest stopping
---------------
Every method passes ``per_decade``, its expected iterations per decade of
residual reduction on the model problem (the constant-coefficient box of the
same size; e.g. ``ln 10 / -ln cos(pi h)`` for Jacobi, one cycle for
multigrid). From it:

* **default maxiter** = ``MAXITER_SAFETY`` x the expected iterations for the
  tolerance (``-log10`` of the residual reduction asked for; ``STEP_DECADES``
  for the step rule), at least ``MIN_MAXITER``, at most ``MAXITER_CAP``;
* **window** ``W = max(MIN_WINDOW, ceil(PATIENCE * per_decade))`` iterations, in
  which a method running at its expected rate reduces the residual about
  threefold (``CG_PATIENCE`` for the conjugate-gradient family and
  ``SOR_PATIENCE`` for over-relaxed sweeps, whose residuals are not
  monotone).

A run ends with status

* ``converged``: the rule was met;
* ``maxiter``: the budget ran out (reason ``"maxiter reached"``);
* ``stagnated``: the smallest residual so far fell by less than
  ``STAGNATION_REDUCTION`` (1 %) over the last ``W`` iterations, or (residual
  rule) at the factor measured over a trailing window (``REACH_FRACTION``;
  the faster of the running minimum's and the residual's own factor) the
  tolerance would need more iterations than ``maxiter`` leaves, so the
  remaining budget is not spent on a run that cannot converge;
* ``diverged``: the residual is not finite or exceeds ``DIVERGENCE_GROWTH``
  times ``max(||r_0||, ||f||)`` (``CG_DIVERGENCE_GROWTH`` for the
  conjugate-gradient family, whose residual may legitimately grow).

Stagnation is not tested under the iteration-count rule (it asks for exactly
``maxiter`` iterations); divergence is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .progress import CONTINUE, DIVERGED, OUT_OF_REACH, STAGNATED, progress  # noqa: F401

STOP_RULES = ("step", "residual", "iterations")
STATUSES = ("converged", "maxiter", "stagnated", "diverged")
REASON_MAXITER = "maxiter reached"
REASON_COUNT = "iteration count reached"

MAXITER_SAFETY = 10
"""Default maxiter: this many times the expected iterations (module notes)."""
MIN_MAXITER = 20
MAXITER_CAP = 1_000_000
"""The default maxiter never exceeds this (the history holds one float per iteration)."""
STEP_DECADES = 16.0
"""Decades of reduction the step rule is assumed to need (to round-off)."""
MIN_WINDOW = 10
STAGNATION_REDUCTION = 0.01
"""A window in which the best residual falls by less than this fraction is stagnation."""
DIVERGENCE_GROWTH = 1e4
PATIENCE = 0.5
"""Stagnation window in units of the expected iterations per decade."""
REACH_FRACTION = 0.1
"""The out-of-reach projection measures the factor over this fraction of the
window (at least ``MIN_WINDOW`` iterations): relaxation and multigrid only
slow down as a run goes on, so a short trailing window never projects too
pessimistically, and a hopeless run ends well before a full window. The
conjugate-gradient family, which can speed up (superlinear convergence),
projects over the whole window."""
CG_DIVERGENCE_GROWTH = 1e12
"""CG does not diverge in exact arithmetic (its error falls in the energy norm),
but its residual may grow by orders of magnitude on stiff problems (1.2e4 x at a
coefficient jump of 1e8, 100^2): only a growth beyond this (or a non-finite
residual) counts as divergence there."""
CG_PATIENCE = 2.0
"""The CG residual is not monotone: on the model problem with a smooth source it
first grows (6x at 65^2, 18x at 257^2) and falls back below ``||r_0||`` only
after ~0.9 x the expected iterations per decade, so CG's window is longer."""
SOR_PATIENCE = 3.0
"""Over-relaxed sweeps (``omega > 1``) are not monotone either: at the optimal
omega the residual of the many-mode Poisson problem first grows (2.2x, 3.0x,
4.2x at 129^2, 257^2, 513^2) and falls back below ``||r_0||`` after 0.63,
0.82, 1.06 x the expected iterations per decade (29, 77, 199 sweeps); the
window is three of those."""

@dataclass(frozen=True)
class StoppingRule:
    """A validated stopping rule; build it with ``make_rule``."""

    kind: str
    atol: float
    rtol: float
    maxiter: int | None

    def monitor(self, per_decade: float, bnorm: float, r0: float,
                patience: float = PATIENCE,
                growth: float | None = None) -> Monitor:
        """Start watching a run (module notes).

        Parameters
        ----------
        per_decade : float
            The method's expected iterations per decade of residual reduction.
        bnorm : float
            ``||f||`` (``operators.source_norm``).
        r0 : float
            Residual norm of the initial guess.
        patience : float
            The window in units of ``per_decade`` (``CG_PATIENCE`` for CG).
        growth : float, optional
            Divergence threshold relative to ``max(r0, bnorm)`` (default
            ``DIVERGENCE_GROWTH``; ``CG_DIVERGENCE_GROWTH`` for CG).
        """
        return Monitor(self, per_decade, bnorm, r0, patience, growth)

    @property
    def code(self) -> int:
        """The rule's integer flag for the numba loops (index in ``STOP_RULES``)."""
        return STOP_RULES.index(self.kind)

    def threshold(self, bnorm: float) -> float:
        """Residual-norm threshold of the residual rule for source norm ``bnorm``."""
        return max(self.rtol * bnorm, self.atol)

    def reason_met(self) -> str:
        """The stop reason recorded when the rule is met."""
        if self.kind == "step":
            return f"step < atol={self.atol:g}"
        if self.kind == "residual":
            if self.rtol > 0:
                return f"||r||/||f|| < rtol={self.rtol:g}"
            return f"||r|| < atol={self.atol:g}"
        return REASON_COUNT

    def check(self, iteration: int, step: float | None = None,
              rnorm: float | None = None,
              bnorm: float | None = None) -> tuple[bool, bool, str]:
        """Decide after ``iteration`` sweeps/cycles whether to stop.

        Returns
        -------
        (done, converged, reason) : (bool, bool, str)
        """
        if self.kind == "step":
            if step is None:
                raise ValueError("the step rule needs the step max|u_new - u_old|")
            met = step < self.atol
        elif self.kind == "residual":
            if rnorm is None or bnorm is None:
                raise ValueError("the residual rule needs rnorm and bnorm")
            met = rnorm < self.threshold(bnorm) or rnorm == 0.0
        else:
            met = iteration >= self.maxiter
        if met:
            return True, True, self.reason_met()
        if self.maxiter is not None and iteration >= self.maxiter:
            return True, False, REASON_MAXITER
        return False, False, ""


class Monitor:
    """Watches one run: the rule, the resolved maxiter, stagnation, divergence.

    Attributes
    ----------
    rule : StoppingRule
        The rule with ``maxiter`` resolved.
    expected : float
        Expected iterations on the model problem (``per_decade`` x decades).
    window : int
    maxiter_default : bool
        Whether ``maxiter`` came from the expected work.
    """

    def __init__(self, rule: StoppingRule, per_decade: float, bnorm: float, r0: float,
                 patience: float = PATIENCE, growth: float | None = None):
        per_decade = max(float(per_decade), 1.0)
        if rule.kind == "residual":
            thr = rule.threshold(bnorm)
            top = max(r0, bnorm, 1e-300)
            decades = math.log10(top / thr) if thr > 0 else STEP_DECADES
        else:
            thr = 0.0
            decades = STEP_DECADES
        self.expected = max(decades, 1.0) * per_decade
        self.maxiter_default = rule.maxiter is None
        if self.maxiter_default:
            budget = max(MIN_MAXITER, math.ceil(MAXITER_SAFETY * self.expected))
            rule = replace(rule, maxiter=min(MAXITER_CAP, budget))
        self.rule = rule
        self.bnorm = bnorm
        self.window = max(MIN_WINDOW, math.ceil(patience * per_decade))
        self.lag = self.window if patience >= CG_PATIENCE else \
            min(self.window, max(MIN_WINDOW, math.ceil(REACH_FRACTION * self.window)))
        self.growth = DIVERGENCE_GROWTH if growth is None else float(growth)
        self.div_limit = self.growth * max(r0, bnorm, 1e-300)
        self.threshold = thr
        self.watch = int(rule.kind in ("residual", "step"))
        self.ring = np.full((2, self.window), np.inf)
        self.state = np.array([np.inf, np.nan, np.nan])
        self.last_code = progress(self.ring, self.state, 0, float(r0), self.window,
                                  self.lag, self.div_limit, self.threshold, rule.maxiter,
                                  self.watch, STAGNATION_REDUCTION)

    @property
    def maxiter(self) -> int:
        """The resolved iteration budget."""
        return self.rule.maxiter

    def kernel_args(self) -> tuple:
        """``(ring, state, window, lag, div_limit, threshold, watch, min_reduction)``
        for the compiled loops, which call :func:`progress` themselves."""
        return (self.ring, self.state, self.window, self.lag, self.div_limit,
                self.threshold, self.watch, STAGNATION_REDUCTION)

    def check(self, iteration: int, rnorm: float,
              step: float | None = None) -> tuple[bool, bool, str, str]:
        """After ``iteration``: (done, converged, status, reason)."""
        if self.last_code == DIVERGED:  # the initial guess itself
            return True, False, "diverged", self.reason(DIVERGED, float(rnorm))
        done, converged, reason = self.rule.check(iteration, step=step, rnorm=rnorm,
                                                  bnorm=self.bnorm)
        if done:
            return True, converged, "converged" if converged else "maxiter", reason
        code = progress(self.ring, self.state, iteration, float(rnorm), self.window,
                        self.lag, self.div_limit, self.threshold, self.rule.maxiter,
                        self.watch, STAGNATION_REDUCTION)
        if code == CONTINUE:
            return False, False, "", ""
        return True, False, self.status(code), self.reason(code, float(rnorm))

    @staticmethod
    def status(code: int) -> str:
        """The status of a :func:`progress` code (or of a numba loop's stop)."""
        return "diverged" if code == DIVERGED else "stagnated"

    def reason(self, code: int, rnorm: float | None = None) -> str:
        """The stop reason of a :func:`progress` code, with the measured numbers
        (``rnorm``: the residual that stopped the run, default the last seen)."""
        rnorm = float(self.state[1]) if rnorm is None else rnorm
        rel = rnorm / self.bnorm if self.bnorm > 0 else rnorm
        if code == DIVERGED:
            if not math.isfinite(rnorm):
                return "diverged: the residual is not finite"
            return (f"diverged: ||r|| = {rnorm:.3g} exceeds {self.growth:g} x the "
                    "initial residual")
        if code == STAGNATED:
            return (f"stagnated: the residual fell by less than "
                    f"{STAGNATION_REDUCTION:.0%} over the last {self.window} iterations "
                    f"(||r||/||f|| = {rel:.2e})")
        best = self.state[0]
        rate = float(self.state[2])
        if not 0 < rate < 1:
            return (f"stagnated: no reduction of the residual over the last {self.lag} "
                    f"iterations (||r||/||f|| = {rel:.2e})")
        need = math.log(self.threshold / best) / math.log(rate)
        return (f"stagnated: at the factor {rate:.6g} per iteration measured over the "
                f"last {self.lag} iterations the tolerance needs ~{need:.3g} more, beyond "
                f"maxiter = {self.rule.maxiter} (||r||/||f|| = {rel:.2e})")


def check_arguments(stop: str = "residual", tol: float | None = None, *,
                    atol: float | None = None, rtol: float | None = None,
                    maxiter: int | float | None = None) -> int | None:
    """Validate the common stopping arguments without building a rule.

    Parameters
    ----------
    stop : str
        One of ``STOP_RULES``.
    tol, atol, rtol : float, optional
        Positive finite tolerances (none is required here).
    maxiter : int, optional
        A non-negative integer (an integral float is accepted).

    Returns
    -------
    int or None
        ``maxiter`` (None: the method's default from its expected work).

    Raises
    ------
    ValueError
        Naming the argument that is wrong.
    """
    if stop not in STOP_RULES:
        raise ValueError(f"unknown stopping rule {stop!r}; "
                         f"allowed: {', '.join(STOP_RULES)}")
    if maxiter is None:
        pass
    elif isinstance(maxiter, bool) or not isinstance(maxiter, int) or maxiter < 0:
        if not (isinstance(maxiter, float) and maxiter.is_integer() and maxiter >= 0):
            raise ValueError(f"maxiter must be a non-negative integer, got {maxiter!r}")
        maxiter = int(maxiter)
    for name, val in (("tol", tol), ("atol", atol), ("rtol", rtol)):
        if val is not None and not (isinstance(val, (int, float)) and math.isfinite(val)
                                    and val > 0):
            raise ValueError(f"{name} must be a positive finite number, got {val!r}")
    return maxiter


def make_rule(stop: str = "residual", tol: float | None = None, *,
              atol: float | None = None, rtol: float | None = None,
              maxiter: int | float | None = None) -> StoppingRule:
    """Validate the arguments and build a ``StoppingRule``.

    Parameters
    ----------
    stop : {"residual", "step", "iterations"}
    tol : float, optional
        Shorthand: the step rule's ``atol``, the residual rule's ``rtol``.
    atol : float, optional
        Absolute tolerance: of the step ``max|u_new - u_old|`` (step rule) or
        of the residual norm (residual rule).
    rtol : float, optional
        Relative tolerance of the residual rule (``||r|| < rtol ||f||``).
    maxiter : int, optional
        Iteration budget (default: from the method's expected work, see
        :class:`Monitor`); the count itself for the iteration rule (required).

    Returns
    -------
    StoppingRule

    Raises
    ------
    ValueError
        An unknown rule, a bad value, a missing tolerance, ``rtol`` with the
        step rule, or ``tol`` together with the tolerance it stands for.
    """
    maxiter = check_arguments(stop, tol, atol=atol, rtol=rtol, maxiter=maxiter)
    if stop == "step":
        if rtol is not None:
            raise ValueError("the step rule takes atol (or tol), not rtol")
        if tol is not None and atol is not None:
            raise ValueError("tol is the step rule's atol: give tol or atol, not both")
        a = atol if atol is not None else tol
        if a is None:
            raise ValueError("the step rule needs atol (or tol)")
        return StoppingRule("step", float(a), 0.0, maxiter)
    if stop == "residual":
        if tol is not None and rtol is not None:
            raise ValueError("tol is the residual rule's rtol: "
                             "give tol or rtol, not both")
        r = rtol if rtol is not None else tol
        if r is None and atol is None:
            raise ValueError("the residual rule needs rtol (or tol) or atol")
        return StoppingRule("residual", float(atol or 0.0), float(r or 0.0), maxiter)
    if maxiter is None:
        raise ValueError("the iteration rule needs maxiter (the iteration count)")
    return StoppingRule("iterations", 0.0, 0.0, maxiter)
