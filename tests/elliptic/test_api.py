"""The public elliptic API: package exports, the one signature, the options registry."""

import inspect
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from problems.elliptic import PROBLEMS, laplace_box
from solvers.elliptic import (
    DIRECT_METHODS,
    ITERATIVE,
    METHOD_OPTIONS,
    METHODS,
    GridProblem,
    SolveResult,
    peers,
    solve,
)
from solvers.elliptic import methods as registry
from solvers.elliptic.common import COMMON_OPTIONS
from tests.elliptic.helpers import installed

ITER = sorted(ITERATIVE)

# One value per method-specific option that the method accepts on the test grids.
SPECIFIC = {"omega": 1.5, "cycle": "W", "pre": 1, "post": 1, "fmg": False, "workers": 1,
            "coarsening": "galerkin", "smoother": "jacobi", "accel": "none"}


def _usable(method):
    """Skip a peer method where its library is not installed."""
    if not installed(method):
        pytest.skip(f"{method}: {peers.MISSING}")


def _grid(method):
    """A grid every method can solve: the periodic box for fft, else the Laplace box."""
    return PROBLEMS["periodic-2d"].build(16) if method == "fft" else laplace_box(17)


def test_package_exports():
    assert solve is registry.solve and METHODS is registry.METHODS
    assert METHOD_OPTIONS is registry.METHOD_OPTIONS
    from solvers.elliptic.grid import GridProblem as G
    from solvers.elliptic.grid import SolveResult as S
    assert GridProblem is G and SolveResult is S
    r = solve(laplace_box(9), "cg", rtol=1e-10)
    assert isinstance(r, SolveResult) and r.converged


def test_package_import_is_light():
    code = ("import sys, solvers.elliptic; "
            "print(int('numba' in sys.modules), int('scipy' in sys.modules))")
    root = Path(__file__).resolve().parents[2]
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=root).stdout.split()
    assert out == ["0", "0"]


def test_unknown_package_attribute():
    import solvers.elliptic as pkg
    with pytest.raises(AttributeError):
        pkg.no_such_name  # noqa: B018


@pytest.mark.parametrize("method", ITER)
def test_tol_is_the_residual_rules_rtol(method):
    _usable(method)
    p = laplace_box(17)
    a = solve(p, method, tol=1e-8)
    b = solve(p, method, rtol=1e-8)
    assert a.iterations == b.iterations and a.stop_reason == b.stop_reason
    assert np.array_equal(a.u, b.u)
    assert np.array_equal(a.residual_history, b.residual_history)


@pytest.mark.parametrize("method", ITER)
def test_tol_is_the_step_rules_atol(method):
    _usable(method)
    p = laplace_box(17)
    a = solve(p, method, stop="step", tol=1e-6)
    b = solve(p, method, stop="step", atol=1e-6)
    assert a.iterations == b.iterations and a.stop_reason == b.stop_reason
    assert np.array_equal(a.u, b.u)
    assert np.array_equal(a.residual_history, b.residual_history)


def test_cg_rtol_and_tol_identical_iterates():
    p = PROBLEMS["poisson-2d"].build(33)
    a = solve(p, "cg", rtol=1e-8)
    b = solve(p, "cg", tol=1e-8)
    assert a.iterations == b.iterations and np.array_equal(a.u, b.u)


@pytest.mark.parametrize("method", ["cg", "sor", "multigrid"])
def test_residual_rule_takes_both_tolerances(method):
    """``||r|| < max(rtol ||f||, atol)``: the looser of the two stops."""
    p = laplace_box(17)
    loose_atol = solve(p, method, rtol=1e-12, atol=1e-3)
    assert loose_atol.iterations == solve(p, method, atol=1e-3).iterations
    loose_rtol = solve(p, method, rtol=1e-4, atol=1e-14)
    assert loose_rtol.iterations == solve(p, method, rtol=1e-4).iterations
    same = solve(p, method, tol=1e-4, atol=1e-14)  # tol is rtol, combined with atol
    assert np.array_equal(same.u, loose_rtol.u)


@pytest.mark.parametrize("kw", [dict(stop="step", tol=1e-6, atol=1e-6),
                                dict(stop="residual", tol=1e-6, rtol=1e-6),
                                dict(stop="step", atol=1e-6, rtol=1e-6)])
@pytest.mark.parametrize("method", ["cg", "jacobi", "multigrid"])
def test_ambiguous_tolerances_refused(method, kw):
    with pytest.raises(ValueError, match="tol"):
        solve(laplace_box(9), method, **kw)


@pytest.mark.parametrize("method", sorted(METHODS))
def test_every_method_accepts_the_common_options(method):
    _usable(method)
    p = _grid(method)
    x0 = np.zeros(p.f.shape)
    common = dict(atol=1e-12, rtol=1e-9, stop="residual", maxiter=20_000, x0=x0,
                  remove_mean=True, parallel=False)
    r = solve(p, method, **common)
    assert r.converged, r.stop_reason
    r2 = solve(p, method, tol=1e-9, stop="residual", maxiter=20_000, x0=x0,
               remove_mean=False, parallel=None)
    assert r2.converged, r2.stop_reason
    r3 = solve(p, method, stop="iterations", maxiter=2)
    assert r3.converged
    assert set(inspect.signature(METHODS[method]).parameters) >= COMMON_OPTIONS


@pytest.mark.parametrize("method", sorted(DIRECT_METHODS))
def test_direct_methods_ignore_the_iteration_options(method):
    p = _grid(method)
    plain = solve(p, method)
    other = solve(p, method, stop="step", atol=1.0, maxiter=1, x0=np.ones(p.f.shape),
                  parallel=True)
    assert np.array_equal(plain.u, other.u) and other.iterations == 0
    with pytest.raises(ValueError, match="stopping rule"):
        solve(p, method, stop="nope")
    with pytest.raises(ValueError, match="atol"):
        solve(p, method, atol=-1.0)


@pytest.mark.parametrize("method", sorted(METHODS))
def test_method_options_match_the_signatures(method):
    params = inspect.signature(METHODS[method]).parameters
    names = set(params) - {"problem"}
    assert names == COMMON_OPTIONS | METHOD_OPTIONS[method]
    assert all(params[n].kind is inspect.Parameter.KEYWORD_ONLY for n in names)
    assert set(METHOD_OPTIONS) == set(METHODS)


@pytest.mark.parametrize("method", sorted(METHODS))
def test_declared_options_are_accepted_and_others_refused(method):
    _usable(method)
    p = _grid(method)
    for name in METHOD_OPTIONS[method]:
        kw = {name: SPECIFIC[name]}
        if method == "mg-cg" and name in ("pre", "post"):
            kw = dict(pre=1, post=1)
        solve(p, method, rtol=1e-8, **kw)
    foreign = set(SPECIFIC) - METHOD_OPTIONS[method]
    for name in foreign:
        with pytest.raises(ValueError, match="does not take option.*it takes: .*atol"):
            solve(p, method, rtol=1e-8, **{name: SPECIFIC[name]})


def test_options_registry_tells_which_methods_take_omega():
    takes_omega = {m for m, opts in METHOD_OPTIONS.items() if "omega" in opts}
    assert takes_omega == {"sor", "red-black"}


def test_grid_problem_from_package():
    n = 9
    z = np.zeros((n, n))
    p = GridProblem(f=z.copy(), h=1 / (n - 1), boundary=z)
    assert solve(p, "direct").u.shape == (n, n)
