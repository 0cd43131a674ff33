"""Textbook values of the Laplace box, for every registered method."""

import numpy as np
import pytest

from problems.elliptic import laplace_box
from reference.laplace_series import LaplaceBoxSeries, laplace_box_discrete
from solvers.elliptic.methods import DIRECT_METHODS, METHODS, solve
from tests.elliptic.helpers import method_params

BOX_METHODS = method_params(m for m in METHODS if m != "fft")  # fft: periodic boxes


def _solve_tight(p, method):
    if method in DIRECT_METHODS:
        return solve(p, method)
    return solve(p, method, tol=1e-13, stop="residual", maxiter=20000)


@pytest.mark.parametrize("method", BOX_METHODS)
def test_four_by_four_box(method):
    """The 4-unknown system: interior values (1/8, 1/8, 3/8, 3/8)."""
    p = laplace_box(4)
    try:
        r = _solve_tight(p, method)
    except ValueError as exc:  # multigrid may refuse a grid it cannot coarsen
        pytest.skip(f"{method} refuses n = 4: {exc}")
    assert r.converged
    np.testing.assert_allclose(r.u[1:-1, 1:-1], [[1 / 8, 3 / 8], [1 / 8, 3 / 8]],
                               rtol=0, atol=1e-12)
    assert np.all(r.u[:, -1] == 1.0) and np.all(r.u[:, 0] == 0.0)


@pytest.mark.parametrize("method", BOX_METHODS)
@pytest.mark.parametrize("n", [5, 9, 33])
def test_odd_box_centre_is_quarter(method, n):
    """By symmetry (four rotated boxes sum to 1) the centre value is 1/4."""
    r = _solve_tight(laplace_box(n), method)
    assert r.converged
    assert abs(r.u[n // 2, n // 2] - 0.25) < 1e-10


@pytest.mark.parametrize("n", [4, 7, 20, 65])
def test_discrete_series_matches_direct(n):
    """Two independent exact discrete solutions: Fourier series vs sparse LU."""
    u = solve(laplace_box(n), "direct").u
    np.testing.assert_allclose(u, laplace_box_discrete(n), rtol=0, atol=1e-12)


def test_series_truncation_bound_holds():
    """The stated bound: a tight (1e-15) and a loose (tol) series differ <= tol."""
    y = np.concatenate([np.linspace(0.0, 0.99, 50), 1 - np.logspace(-2, -4, 20)])
    x = np.linspace(0.01, 0.99, y.size)
    tight = LaplaceBoxSeries(1e-15)(x, y)
    for tol in (1e-4, 1e-8):
        loose = LaplaceBoxSeries(tol)(x, y)
        assert np.max(np.abs(tight - loose)) <= tol
    assert np.all(np.isfinite(tight))
    assert np.all((tight >= -1e-15) & (tight <= 1 + 1e-15))


def test_series_is_stable_near_top_and_matches_symmetry():
    """No sinh overflow near y = 1, values in (0, 1), and centre value 1/4."""
    s = LaplaceBoxSeries()
    y = 1 - np.array([1e-3, 1e-5])
    v = s(np.full(2, 0.5), y)
    assert np.all(np.isfinite(v)) and np.all((v > 0.9) & (v < 1.0))
    assert abs(s(0.5, 0.5) - 0.25) < 1e-14
    assert s(0.3, 1.0) == 1.0 and s(0.0, 0.5) == 0.0


def test_discrete_converges_to_series_away_from_corners():
    """The discrete solution approaches the series at O(h^2) at a fixed interior
    point."""
    errs = []
    for n in (17, 33, 65):
        p = laplace_box(n)
        u = solve(p, "dst").u
        i, j = (n - 1) // 2, (n - 1) // 4  # the point (1/2, 1/4)
        errs.append(abs(u[i, j] - p.exact[i, j]))
    order = np.log2(errs[0] / errs[1]), np.log2(errs[1] / errs[2])
    assert all(abs(o - 2.0) < 0.1 for o in order), order


@pytest.mark.parametrize("n", [50, 99, 100, 1000])
def test_laplace_box_builds_at_sizes_whose_wall_rounds(n):
    """``arange(n) * (1 / (n - 1))`` ends at 1 - 1.1e-16 for n = 50 and 99: the wall
    node must be the wall (y = 1 exactly), or the series is asked for ~1e16 terms."""
    from problems.elliptic.boxes import grid_coords

    (x, _), _ = grid_coords(n, 2, "dirichlet")
    assert x[-1, 0] == 1.0
    p = laplace_box(n)
    assert np.all(p.exact[:, -1] == 1.0) or np.all(p.exact[-1, :] == 1.0)


def test_series_refuses_a_point_at_rounding_distance_from_the_top():
    s = LaplaceBoxSeries()
    with pytest.raises(ValueError, match="below the top edge"):
        s(np.array([0.5]), np.array([1.0 - 1e-15]))
