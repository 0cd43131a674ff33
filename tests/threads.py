"""A numba thread count for the length of a ``with`` block (tests only)."""

from __future__ import annotations

from contextlib import contextmanager

import numba


@contextmanager
def numba_threads(count: int):
    """Run the block on ``count`` numba threads, restoring the previous count."""
    before = numba.get_num_threads()
    numba.set_num_threads(count)
    try:
        yield
    finally:
        numba.set_num_threads(before)
