"""The O(N^2) reference pair list the tests hold the cell-list search to."""

from __future__ import annotations

import numpy as np
from numba import njit

from solvers.sph.neighbours import separation


@njit(cache=True)
def _brute_row(i, pos, radius, box_len, periodic, out, start):
    """All j != i with r_ij < max(radius_i, radius_j); written when start >= 0."""
    count = 0
    for j in range(pos.shape[0]):
        if i != j:
            rr = max(radius[i], radius[j])
            if separation(pos, i, pos, j, box_len, periodic)[3] < rr * rr:
                if start >= 0:
                    out[start + count] = j
                count += 1
    return count


@njit(cache=True)
def brute_force_pair_list(pos, radius, box_lo, box_hi, periodic) -> tuple[np.ndarray, np.ndarray]:
    """O(N^2) symmetric list ``r_ij < max(R_i, R_j)`` (tests only).

    The union of a row of :func:`solvers.sph.neighbours.build_pair_list` and
    the entries that name ``i`` in other rows is this row.
    """
    n = pos.shape[0]
    box_len = box_hi - box_lo
    none = np.empty(0, dtype=np.int32)
    offsets = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        offsets[i + 1] = offsets[i] + _brute_row(i, pos, radius, box_len, periodic, none,
                                                 np.int64(-1))
    neighbours = np.empty(offsets[n], dtype=np.int32)
    for i in range(n):
        _brute_row(i, pos, radius, box_len, periodic, neighbours, offsets[i])
    return offsets, neighbours
