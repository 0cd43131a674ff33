"""The vectorised kernel table of the pair loops against the scalar kernel.

``kernel_table`` evaluates w, dw/dq and d^2w/dq^2 for a whole row at once; the
density and force loops depend on it giving exactly the scalar values (their
sums are bit-identical to the per-pair form). Checked for every kernel and
dimension on a grid that includes the knots, the support and points beyond it,
and d^2w against finite differences of the scalar derivative.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from solvers.sph.kernels import KERNELS, kernel_table, kernel_w_dw, kernel_w_dw_d2w
from tests.sph.test_kernels import KNOTS

CASES = list(itertools.product(sorted(KERNELS), (1, 2, 3)))
CASE_IDS = [f"{n}-{d}d" for n, d in CASES]


def _grid(name: str) -> np.ndarray:
    """q from 0 to beyond the support: a dense grid plus each knot and its neighbours."""
    support = KERNELS[name].support
    q = list(np.linspace(0.0, support + 0.5, 397))
    for knot in KNOTS[name]:
        q += [np.nextafter(knot, 0.0), knot, np.nextafter(knot, np.inf)]
    return np.array(q)


def _table(kid: int, dim: int, q: np.ndarray, n: int | None = None):
    n = q.size if n is None else n
    out = [np.full(q.size, -7.0) for _ in range(3)]
    kernel_table(kid, dim, q, n, *out)
    return out


@pytest.mark.parametrize("name,dim", CASES, ids=CASE_IDS)
def test_table_equals_the_scalar_kernel_bit_for_bit(name, dim):
    kid = KERNELS[name].kid
    q = _grid(name)
    w, dw, d2w = _table(kid, dim, q)
    scalar = np.array([kernel_w_dw_d2w(kid, dim, x) for x in q])
    first = np.array([kernel_w_dw(kid, dim, x) for x in q])
    assert np.array_equal(w, scalar[:, 0]) and np.array_equal(w, first[:, 0])
    assert np.array_equal(dw, scalar[:, 1]) and np.array_equal(dw, first[:, 1])
    assert np.array_equal(d2w, scalar[:, 2])


@pytest.mark.parametrize("name,dim", CASES, ids=CASE_IDS)
def test_table_is_zero_at_and_beyond_the_support(name, dim):
    kernel = KERNELS[name]
    q = kernel.support + np.array([0.0, 1e-12, 0.3, 10.0])
    for values in _table(kernel.kid, dim, q):
        assert np.all(values == 0.0)


@pytest.mark.parametrize("name,dim", CASES, ids=CASE_IDS)
def test_second_derivative_against_finite_differences(name, dim):
    kernel = KERNELS[name]
    step = 1e-5
    # Away from the knots, where d^2w may jump (M4) or the support cuts it.
    q = np.linspace(0.05, kernel.support - 0.05, 60)
    knots = np.array(KNOTS[name])
    q = q[np.min(np.abs(q[:, None] - knots[None, :]), axis=1) > 10 * step]
    _, _, d2w = _table(kernel.kid, dim, q)
    fd = np.array([(kernel_w_dw(kernel.kid, dim, x + step)[1]
                    - kernel_w_dw(kernel.kid, dim, x - step)[1]) / (2 * step) for x in q])
    scale = np.max(np.abs(fd))
    assert np.max(np.abs(d2w - fd)) < 1e-6 * scale


def test_table_fills_only_the_first_n_slots():
    q = np.array([0.1, 0.5, 1.5, 0.2])
    w, dw, d2w = _table(KERNELS["cubic-spline"].kid, 2, q, n=2)
    for values in (w, dw, d2w):
        assert np.all(values[2:] == -7.0)
        assert np.all(values[:2] != -7.0)


@pytest.mark.parametrize("kid,dim", [(-1, 2), (7, 2), (0, 0), (0, 4)])
def test_invalid_kernel_or_dimension_fills_nan(kid, dim):
    for values in _table(kid, dim, np.array([0.1, 0.7])):
        assert np.all(np.isnan(values))
