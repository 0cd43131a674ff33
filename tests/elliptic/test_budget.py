"""Memory estimates (before any work) against the measured peak allocation."""

import tracemalloc

import pytest

from problems.elliptic import PROBLEMS
from reports.resources import BASE_BYTES, check_elliptic_memory, elliptic_bytes
from solvers.elliptic import budget, solve


def peak_bytes(fn):
    """Peak bytes allocated through Python/numpy while ``fn()`` runs."""
    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


CASES = [("poisson-2d", 129, "jacobi"), ("poisson-2d", 129, "cg"),
         ("poisson-2d", 129, "multigrid"), ("poisson-2d", 100, "multigrid"),
         ("poisson-2d", 129, "mg-cg"), ("high-contrast", 129, "multigrid"),
         ("high-contrast", 100, "mg-cg"), ("anisotropic", 129, "mg-cg"),
         ("rotated-anisotropic", 65, "multigrid"), ("poisson-3d", 33, "multigrid"),
         ("poisson-3d", 30, "mg-cg"), ("poisson-2d", 129, "dst")]


@pytest.mark.parametrize("name,n,method", CASES)
def test_solver_estimate_bounds_the_measured_peak(name, n, method):
    prob = PROBLEMS[name]
    grid = prob.build(n)
    kw = {} if method == "dst" else {"stop": "iterations", "maxiter": 2}
    solve(grid, method, **kw)  # compile, and cache the face coefficients
    measured = peak_bytes(lambda: solve(grid, method, **kw))
    est = budget.memory_bytes(method, prob.dim, n, prob.operator, bc=prob.bc,
                              anisotropic=prob.coefficient in ("anisotropic", "rotated"))
    assert measured <= est <= 8 * measured, (measured, est)


@pytest.mark.parametrize("method", ["multigrid", "mg-cg"])
def test_line_smoother_estimate_bounds_the_measured_peak(method):
    """Lines asked for on a variable k: a factor row per line on every level."""
    prob = PROBLEMS["high-contrast"]
    grid = prob.build(129)
    kw = dict(stop="iterations", maxiter=2, coarsening="geometric", smoother="line")
    solve(grid, method, **kw)
    measured = peak_bytes(lambda: solve(grid, method, **kw))
    est = budget.memory_bytes(method, 2, 129, prob.operator, "geometric", prob.bc,
                              smoother="line")
    assert measured <= est <= 8 * measured, (measured, est)
    if method == "multigrid":  # without the smoother's arrays the estimate falls short
        plain = budget.memory_bytes(method, 2, 129, prob.operator, "geometric", prob.bc)
        assert plain < measured


@pytest.mark.parametrize("name,n", [("poisson-2d", 129), ("high-contrast", 100),
                                    ("rotated-anisotropic", 65), ("poisson-3d", 33),
                                    ("laplace-box", 129)])
def test_problem_estimate_bounds_the_build(name, n):
    prob = PROBLEMS[name]
    measured = peak_bytes(lambda: prob.build(n))
    # the series of the Laplace box evaluates in blocks of a fixed size (48 MiB)
    assert measured <= prob.memory_bytes(n) <= 8 * measured + 64 * 2 ** 20


def test_refusal_names_the_estimate():
    prob = PROBLEMS["poisson-2d"]
    est = elliptic_bytes(prob, 4097, "multigrid")
    assert est["base"] == BASE_BYTES
    assert est["total"] == est["base"] + est["problem"] + est["solver"] + est["reference"]
    with pytest.raises(ValueError, match=r"needs about .* GiB .* 512 MiB is available here"):
        check_elliptic_memory(prob, 4097, "multigrid", available=2 ** 29)
    assert check_elliptic_memory(prob, 4097, "multigrid", available=2 ** 40) == est


def test_a_sweep_case_is_checked_with_its_method_and_variant(monkeypatch):
    """``check_spec`` (before a sweep starts) uses the same estimate, for variants too."""
    import reports.resources as resources
    from reports.store.cases import CaseSpec

    monkeypatch.setattr(resources, "available_bytes", lambda: 2.0 ** 31)  # 1.2 GiB fit
    resources.check_spec(CaseSpec("elliptic", "anisotropic@eps=1e-4", "mg-cg", 1025,
                                  tol=1e-8))
    with pytest.raises(ValueError, match="anisotropic@eps=1e-4 on 4097\\^2 points with mg-cg"):
        resources.check_spec(CaseSpec("elliptic", "anisotropic@eps=1e-4", "mg-cg", 4097,  # 13 GiB
                                      tol=1e-8))
