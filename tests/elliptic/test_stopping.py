"""Stopping rules, maxiter, result bookkeeping."""

import numpy as np
import pytest

from problems.elliptic import laplace_box
from solvers.elliptic import peers
from solvers.elliptic.methods import ITERATIVE, PEERS, solve
from solvers.elliptic.operators import residual_norm, source_norm
from solvers.elliptic.stopping import REASON_MAXITER, make_rule

ITER = sorted(m for m in ITERATIVE if m not in PEERS or peers.available())


@pytest.mark.parametrize("method", ITER)
def test_maxiter_is_never_converged(method):
    p = laplace_box(17)
    r = solve(p, method, tol=1e-14, stop="residual", maxiter=2)
    assert r.converged is False and r.stop_reason == REASON_MAXITER
    assert r.iterations == 2 and r.residual_history.size == 3


@pytest.mark.parametrize("method", ITER)
def test_iteration_count_rule(method):
    p = laplace_box(17)
    r = solve(p, method, stop="iterations", maxiter=3)
    assert r.iterations == 3 and r.converged
    h = r.residual_history
    assert h[0] == pytest.approx(source_norm(p), rel=1e-12)
    assert h[-1] == pytest.approx(residual_norm(p, r.u), rel=1e-9)


@pytest.mark.parametrize("method", ITER)
def test_residual_rule_is_met_when_reported(method):
    p = laplace_box(17)
    r = solve(p, method, tol=1e-9, stop="residual")
    assert r.converged and "rtol" in r.stop_reason
    assert residual_norm(p, r.u) < 1e-9 * source_norm(p) * 1.0001


@pytest.mark.parametrize("method", ITER)
def test_absolute_residual_rule(method):
    p = laplace_box(17)
    r = solve(p, method, stop="residual", atol=1e-6)
    assert r.converged and residual_norm(p, r.u) < 1e-6 * 1.0001


@pytest.mark.parametrize("method", ["jacobi", "gauss-seidel", "red-black", "sor", "cg"])
def test_step_rule_means_small_last_step(method):
    p = laplace_box(17)
    r = solve(p, method, tol=1e-6, stop="step")
    assert r.converged
    one_more = solve(p, method, stop="iterations", maxiter=r.iterations - 1)
    step = np.max(np.abs(r.u - one_more.u))
    assert step < 1e-6


def test_rule_object():
    rule = make_rule("residual", 1e-6, atol=1e-3)
    assert rule.threshold(10.0) == pytest.approx(1e-3)
    # tol is rtol, combined with atol
    assert rule.threshold(1e4) == pytest.approx(1e-2)
    assert make_rule("residual", rtol=1e-6, atol=1e-3) == rule
    assert make_rule("step", 1e-4) == make_rule("step", atol=1e-4)
    assert make_rule("residual", 1e-4) == make_rule("residual", rtol=1e-4)
    count = make_rule("iterations", maxiter=3)
    assert make_rule("iterations", 1e-4, maxiter=3) == count
    assert rule.check(1, rnorm=1e-4, bnorm=10.0)[:2] == (True, True)
    step = make_rule("step", atol=1e-3, maxiter=5)
    assert step.check(5, step=1.0) == (True, False, REASON_MAXITER)
    assert make_rule("iterations", maxiter=4).check(4)[:2] == (True, True)


def test_x0_is_used_and_not_modified():
    p = laplace_box(9)
    exact = solve(p, "direct").u
    x0 = exact.copy()
    r = solve(p, "gauss-seidel", tol=1e-10, stop="residual", x0=x0)
    assert r.iterations == 0 and np.array_equal(x0, exact)
