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
    the last one passed, and ``ring``
    (length ``window``, start at inf) the running minimum of the last
    ``window`` iterations; call once with ``it = 0`` and the initial residual.
    ``threshold`` > 0 enables the out-of-reach projection against ``maxiter``,
    from the factor measured over the last ``lag`` (<= ``window``) iterations;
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
    old = ring[slot]
    back = ring[(it - lag) % window] if lag < window else old
    ring[slot] = best
    if best == 0.0:
        return 0
    if it >= window and best > (1.0 - min_reduction) * old:
        return 1
    if it >= lag and threshold > 0.0 and best > threshold:
        if back <= best:  # no reduction at all over the lag: out of reach
            return 3
        rate = (best / back) ** (1.0 / lag)
        need = math.log(threshold / best) / math.log(rate)
        if it + need > maxiter:
            return 3
    return 0


__all__ = ["CONTINUE", "DIVERGED", "OUT_OF_REACH", "STAGNATED", "progress"]
