"""Threads for the SPH loops, without numba parallel regions.

Every loop over particles, row chunks or force slabs is a serial compiled
function of an item range ``start, stop`` that releases the GIL
(``nogil=True``). :func:`over_ranges` splits the items into one contiguous
range per thread (the static schedule numba's ``prange`` used) and runs them
on a small pool of Python threads, the caller's thread taking the first.

Why not ``prange``: each parallel region is compiled as a separate gufunc
and cost about 1 s of compile time; the 17 regions of the SPH loops were
13.5 s of the 31 s cold compile on the 2-core AMD machine, while the step
time on two threads is the same either way (the density pass at 65k
particles in 2-d: 17.6 ms with ``prange``, 18.0 ms with this pool).

Every item is computed by the same code whatever the split, and no loop
reduces floating-point values across items (the reductions are minima and
integer counts), so serial and threaded steps stay bit-identical.

The thread count is numba's (``numba.set_num_threads``, ``NUMBA_NUM_THREADS``),
so ``hydroverify run --threads N`` and the stepper's serial choice for small
runs keep their meaning.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

import numba

# One pool per (process, thread count), made on first use: a forked worker
# must not reuse its parent's pool, whose threads it does not have.
_POOLS: dict[tuple[int, int], ThreadPoolExecutor] = {}


def _pool(threads: int) -> ThreadPoolExecutor:
    key = (os.getpid(), threads)
    pool = _POOLS.get(key)
    if pool is None:
        pool = _POOLS[key] = ThreadPoolExecutor(threads - 1,
                                                thread_name_prefix="hydroverify-sph")
    return pool


def over_ranges(kernel, n_items: int, *args) -> list:
    """Run ``kernel(*args, start, stop)`` over ``[0, n_items)`` on numba's thread count.

    Parameters
    ----------
    kernel : numba dispatcher
        A ``nogil=True`` compiled function whose last two arguments are the
        item range.
    n_items : int
        Number of items (particles, row chunks, slabs).
    *args
        The kernel's other arguments.

    Returns
    -------
    list
        The kernel's return value for each range, in range order (one entry
        when the call runs serially).
    """
    threads = min(numba.get_num_threads(), n_items)
    if threads <= 1:
        return [kernel(*args, 0, n_items)]
    bounds = [n_items * k // threads for k in range(threads + 1)]
    pool = _pool(threads)
    futures = [pool.submit(kernel, *args, bounds[k], bounds[k + 1])
               for k in range(1, threads)]
    try:
        first = kernel(*args, bounds[0], bounds[1])
    finally:  # never leave a range running on arrays the caller may free
        rest = [f.result() for f in futures]
    return [first, *rest]
