"""Fixtures shared by the SPH tests."""

from __future__ import annotations

import numba
import pytest


@pytest.fixture
def one_numba_thread():
    """Run the test with one numba thread, restoring the previous count.

    On a loaded 2-core machine every loop handed to 2 threads waits for
    a descheduled worker (measured: ~0.25 s per ``rates()`` call for 36
    particles, against 0.4 ms with one thread). Serial and parallel results
    are compared in ``test_parallel.py``.
    """
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        yield
    finally:
        numba.set_num_threads(before)
