"""Honest stopping: stagnation and divergence, the default budget, the round-off floor."""

import math

import numpy as np
import pytest

from problems.elliptic import PROBLEMS, exact_discrete, laplace_box
from solvers.elliptic import budget, solve
from solvers.elliptic.grid import GridProblem
from solvers.elliptic.methods import ITERATIVE, PEERS
from solvers.elliptic.operators import residual_floor, residual_norm, source_norm
from solvers.elliptic.peers import available
from solvers.elliptic.stopping import (
    MAXITER_CAP,
    MAXITER_SAFETY,
    STAGNATION_REDUCTION,
    make_rule,
    progress,
)

ITER = sorted(m for m in ITERATIVE if m not in PEERS or available())


def test_progress_core():
    """The compiled test on synthetic histories: stagnation, divergence, reach."""
    def run(seq, window=5, threshold=0.0, maxiter=10**6, watch=1, lag=None):
        ring, state = np.full((2, window), np.inf), np.array([np.inf, np.nan, np.nan])
        for it, r in enumerate(seq):
            code = progress(ring, state, it, r, window, lag or window, 1e4 * seq[0],
                            threshold, maxiter, watch, STAGNATION_REDUCTION)
            if code:
                return it, code
        return None, 0
    assert run([1.0] * 20) == (5, 1)                     # flat: stagnated after a window
    assert run([0.5 ** k for k in range(40)]) == (None, 0)
    assert run([1.0, 2.0, 3e4])[1] == 2                   # growth beyond 1e4: diverged
    assert run([1.0, float("nan")])[1] == 2
    slow = [0.99 ** k for k in range(100)]                 # 1%/iteration: fine per window
    assert run(slow) == (None, 0)
    # ... but 1e-12 needs ~2750 iterations at that rate: out of reach of maxiter 100
    assert run(slow, threshold=1e-12, maxiter=100) == (6, 3)
    # the projection over a shorter trailing lag decides sooner (never from r_0)
    assert run(slow, window=20, threshold=1e-12, maxiter=100, lag=4) == (5, 3)
    assert run([1.0] * 20, watch=0) == (None, 0)           # iteration rule: no stagnation
    # a transient growth (as of SOR or red-black sweeps): the running minimum stands
    # still at r_0 while the residual falls back; the residual's own factor decides
    bump = [1.0] + [2.0 * 0.9 ** k for k in range(60)]
    assert run(bump, window=20, threshold=1e-6, maxiter=1000, lag=4) == (None, 0)
    assert run([1.0] + [2.0] * 30, window=20, threshold=1e-6, maxiter=1000, lag=4) == (5, 3)


@pytest.mark.parametrize("method", ITER)
def test_default_maxiter_follows_the_expected_work(method):
    p = laplace_box(33)
    r = solve(p, method, rtol=1e-8)
    assert r.converged and r.info["maxiter_default"]
    per = budget.per_decade(method, p, r.info.get("omega"))
    expected = math.log10(max(residual_norm(p, p.initial_guess()), source_norm(p))
                          / (1e-8 * source_norm(p))) * max(per, 1.0)
    assert r.info["expected_iterations"] == pytest.approx(expected, rel=1e-9)
    assert r.info["maxiter"] == min(MAXITER_CAP, max(20, math.ceil(MAXITER_SAFETY * expected)))
    # the model estimate is honest on the model problem: within 3x of the measurement
    assert r.iterations <= 3 * expected + 10


def test_jacobi_on_a_periodic_grid_stagnates():
    """The checkerboard mode has eigenvalue -1: from an initial guess that holds
    it, Jacobi cannot converge (a smooth source alone never excites it)."""
    p = PROBLEMS["periodic-2d"].build(16)
    x0 = np.random.default_rng(0).standard_normal(p.f.shape)
    r = solve(p, "jacobi", rtol=1e-8, x0=x0)
    assert r.status == "stagnated" and not r.converged
    assert r.iterations < r.info["maxiter"]


def test_hopeless_relaxation_stops_early_with_the_measured_factor():
    """Jacobi on a 1e6 inclusion: the factor measured over a short trailing window
    (0.9995) cannot reach the tolerance in the budget, so the run ends after 35
    sweeps, not after maxiter (28622)."""
    p = PROBLEMS["high-contrast"].build(33)
    r = solve(p, "jacobi", rtol=1e-6)
    assert r.status == "stagnated" and "beyond maxiter" in r.stop_reason
    assert r.iterations < r.info["maxiter"] / 100 and r.factor > 0.99


def test_geometric_multigrid_on_a_jump_stops_within_a_few_windows():
    """The issue's 100000-cycle run: the rediscretised hierarchy on k = 1e6 now
    stops after at most a few windows of 10 cycles (measured 11)."""
    (X, Y) = np.meshgrid(*(2 * [np.arange(129) / 128]), indexing="ij")
    k = np.where((X >= 0.3) & (X <= 0.62) & (Y >= 0.3) & (Y <= 0.62), 1e6, 1.0)
    p = GridProblem(f=np.ones((129, 129)), h=1 / 128, boundary=np.zeros((129, 129)), k=k)
    r = solve(p, "multigrid", rtol=1e-8, coarsening="geometric")
    assert r.status == "stagnated" and r.iterations <= 30, (r.iterations, r.stop_reason)
    best = solve(p, "mg-cg", rtol=1e-6)
    assert best.converged
    assert r.iterations <= 50 * best.iterations  # the cost bound, in cycles


def test_divergence_is_detected():
    """An indefinite operator (positive corner couplings outweighing the centre):
    multigrid's Gauss-Seidel smoothing blows up and the run ends ``diverged``."""
    n = 33
    S = np.zeros((9, n, n))
    S[4], S[1], S[7], S[3], S[5] = -4.0, 1.0, 1.0, 1.0, 1.0
    S[0] = S[8] = S[2] = S[6] = 3.0
    p = GridProblem(f=np.ones((n, n)), h=1 / (n - 1), boundary=np.zeros((n, n)), stencil=S)
    r = solve(p, "multigrid", rtol=1e-8)
    assert r.status == "diverged" and not r.converged
    assert r.iterations < r.info["maxiter"]


def test_tolerance_below_the_round_off_floor():
    """k = 1e6: even the exact discrete solution has ||r||/||f|| ~ 1e-6 at 129^2
    (round-off), so rtol 1e-10 cannot be met. Multigrid and mg-cg say so (the
    recursive CG residual alone would have claimed convergence) and their true
    error is still at round-off."""
    p = PROBLEMS["high-contrast"].build(129)
    ref = exact_discrete(p)
    floor = residual_floor(p, ref)
    assert residual_norm(p, ref) <= floor and floor > 1e-10 * source_norm(p)
    for method in ("multigrid", "mg-cg"):
        r = solve(p, method, rtol=1e-10, reference=ref)
        assert r.status == "stagnated" and "round-off floor" in r.stop_reason, method
        assert r.residual_history[-1] > 1e-10 * source_norm(p)
        assert r.true_error_max <= 1e-8 * np.abs(ref).max()


@pytest.mark.parametrize("method", ["multigrid", "cg", "gauss-seidel"])
def test_iteration_rule_is_not_cut_by_stagnation(method):
    p = laplace_box(9)
    r = solve(p, method, stop="iterations", maxiter=60)
    assert r.iterations == 60 and r.converged and r.status == "converged"


@pytest.mark.parametrize("method", ITER)
def test_maxiter_zero_is_the_initial_guess(method):
    p = laplace_box(17)
    r = solve(p, method, rtol=1e-8, maxiter=0)
    assert r.iterations == 0 and r.status == "maxiter" and not r.converged
    assert np.array_equal(r.u, p.initial_guess()) and r.factor is None


def test_iteration_rule_needs_maxiter():
    with pytest.raises(ValueError, match="needs maxiter"):
        make_rule("iterations")


@pytest.mark.parametrize("method", ITER)
def test_factor_is_the_measured_mean_reduction(method):
    p = laplace_box(33)
    r = solve(p, method, rtol=1e-8)
    h = r.residual_history
    assert r.factor == pytest.approx((h[-1] / h[0]) ** (1 / r.iterations), rel=1e-9)


@pytest.mark.parametrize("method,n", [("sor", 129), ("sor", 257), ("red-black", 129)])
def test_non_monotone_sweeps_are_not_cut_short(method, n):
    """SOR at the optimal omega and red-black Gauss-Seidel first raise the residual
    of the many-mode Poisson problem (2.2x-3x and 1.4x) and need 29-77 and 453
    sweeps to bring it back below ||r_0||: they converge, and are not reported as
    stagnated in that transient (they were, after 10 and 95 sweeps)."""
    p = PROBLEMS["poisson-2d"].build(n)
    r = solve(p, method, rtol=1e-6)
    assert r.status == "converged", (r.iterations, r.stop_reason)
    assert r.residual_history.max() > 1.3 * r.residual_history[0]  # the transient

