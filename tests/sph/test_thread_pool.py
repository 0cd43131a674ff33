"""The thread pool of the SPH loops (``solvers.sph.parallel``) and the
reductions its callers form across ranges."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from solvers.sph.integrator import (
    HEALTH_NEGATIVE_ENERGY,
    HEALTH_NONFINITE,
    HEALTH_OK,
    health_and_timestep,
)
from solvers.sph.parallel import over_ranges
from tests.threads import numba_threads

pytestmark = pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2,
                                reason="needs at least 2 numba threads")


@pytest.fixture
def two_threads():
    with numba_threads(2):
        yield


def _mark(out, start, stop):
    out[start:stop] += 1
    return start, stop


@pytest.mark.parametrize("n", [0, 1, 2, 7, 1000])
def test_ranges_cover_every_item_once_in_order(n, two_threads):
    out = np.zeros(n, dtype=np.int64)
    parts = over_ranges(_mark, n, out)
    assert np.all(out == 1)
    assert len(parts) == min(2, max(n, 1))
    assert parts[0][0] == 0 and parts[-1][1] == n
    assert all(a[1] == b[0] for a, b in zip(parts, parts[1:]))


def test_one_thread_is_one_call():
    with numba_threads(1):
        assert over_ranges(_mark, 10, np.zeros(10, dtype=np.int64)) == [(0, 10)]


def _fail_late(start, stop):
    if start > 0:
        raise ValueError("the second range failed")
    return start


def test_an_error_in_a_worker_thread_reaches_the_caller(two_threads):
    with pytest.raises(ValueError, match="second range"):
        over_ranges(_fail_late, 10)


def _state(n):
    rng = np.random.default_rng(5)
    active = np.ones(n, dtype=bool)
    vsig = 1.0 + rng.random(n)
    h = 0.01 + 0.01 * rng.random(n)
    acc = rng.standard_normal((n, 3))
    e = 1.0 + rng.random(n)
    return active, vsig, h, acc, e, e.copy()


@pytest.mark.parametrize("threads", [1, 2])
def test_health_and_timestep_reduces_across_ranges(threads):
    with numba_threads(threads):
        n = 101
        active, vsig, h, acc, e, p = _state(n)
        dt, code = health_and_timestep(active, vsig, h, acc, e, p, 0.3)
        a = np.sqrt(np.sqrt(np.sum(acc ** 2, axis=1)))
        expect = 0.3 * np.min(np.minimum(h / vsig, np.sqrt(h) / a))
        assert code == HEALTH_OK and dt == pytest.approx(expect, rel=1e-15)
        e[3] = -1.0  # first range: a negative energy
        assert health_and_timestep(active, vsig, h, acc, e, p, 0.3)[1] == HEALTH_NEGATIVE_ENERGY
        p[n - 2] = np.nan  # last range: a non-finite state outranks it
        assert health_and_timestep(active, vsig, h, acc, e, p, 0.3)[1] == HEALTH_NONFINITE
