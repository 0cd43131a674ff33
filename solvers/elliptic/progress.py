"""The compiled core of honest stopping (``stopping.Monitor``; module notes there).

Public API
----------
progress(ring, state, it, rnorm, window, lag, div_limit, threshold, maxiter, watch,
         min_reduction) -> int
    Stagnation and divergence test after one iteration; called by
    ``stopping.Monitor`` and from the numba loops of the relaxation sweeps.
CONTINUE, STAGNATED, DIVERGED, OUT_OF_REACH
    Its return codes (0, 1, 2, 3).
"""

from __future__ import annotations

import math

from numba import njit

CONTINUE, STAGNATED, DIVERGED, OUT_OF_REACH = 0, 1, 2, 3


@njit(cache=True)
def progress(ring, state, it, rnorm, window, lag, div_limit, threshold, maxiter, watch,
             min_reduction) -> int:
    """Stagnation and divergence test after iteration ``it`` (module notes).

    ``state[0]`` is the smallest residual so far (start at inf), ``state[1]``
    the last one passed, ``state[2]`` the factor of the last projection; ``ring``
    (shape ``(2, window)``, start at inf) holds the running minimum (row 0)
    and the residual itself (row 1) of the last ``window`` iterations; call
    once with ``it = 0`` and the initial residual.
    ``threshold`` > 0 enables the out-of-reach projection against ``maxiter``,
    from the factor measured over the last ``lag`` (<= ``window``) iterations:
    the faster of the running minimum's and the residual's own, so that a
    transient growth (red-black and SOR sweeps raise the residual in their
    first iterations, and the running minimum then stands still while the
    residual falls) is not taken for a hopeless run; the first projection is
    made after iteration ``lag + 1``, so that it never measures from the
    initial residual (a first sweep may raise it).
    ``watch`` = 0 tests divergence only. Returns ``CONTINUE`` (0),
    ``STAGNATED`` (1), ``DIVERGED`` (2) or ``OUT_OF_REACH`` (3).
    """
    state[1] = rnorm
    if not rnorm <= div_limit:  # also catches NaN
        return 2
    if rnorm < state[0]:
        state[0] = rnorm
    best = state[0]
    if watch == 0 or window <= 0:
        return 0
    slot = it % window
    back_slot = (it - lag) % window if lag < window else slot
    old = ring[0, slot]
    back = ring[0, back_slot]
    raw_back = ring[1, back_slot]
    ring[0, slot] = best
    ring[1, slot] = rnorm
    if best == 0.0:
        return 0
    if it >= window and best > (1.0 - min_reduction) * old:
        return 1
    if it > lag and threshold > 0.0 and best > threshold:  # never from r_0 itself
        rate = 1.0
        if back > best:
            rate = (best / back) ** (1.0 / lag)
        if raw_back > rnorm:
            rate = min(rate, (rnorm / raw_back) ** (1.0 / lag))
        state[2] = rate
        if rate >= 1.0:  # no reduction at all over the lag: out of reach
            return 3
        need = math.log(threshold / best) / math.log(rate)
        if it + need > maxiter:
            return 3
    return 0


__all__ = ["CONTINUE", "DIVERGED", "OUT_OF_REACH", "STAGNATED", "progress"]
