"""Dense direct solve of a hierarchy's coarsest level.

The matrix is assembled by applying the level's own residual kernel to probe
vectors, so it is exactly the operator the smoother sees. Every level
operator couples a node to its 3^dim neighbourhood only, so one probe is the
sum of the unit vectors of a colour (``idx mod 3`` per axis; the index itself
along a periodic axis whose length 3 does not divide): each row then meets at
most one column of a probe, and its entry is that column's coefficient, bit
for bit as with one unit vector at a time (3^dim residuals instead of one
per unknown).
"""

from __future__ import annotations

import numpy as np
from numba import njit


class CoarseSolver:
    """Dense direct solve of the coarsest level's correction equation (module
    notes). Periodic and Neumann levels are singular (constants); the
    pseudo-inverse returns the minimum-norm solution of a compatible
    right-hand side.

    Parameters
    ----------
    level : LevelInterface
        The coarsest level (``ranges``, ``u``, ``bc`` and ``residual_of``).
    """

    def __init__(self, level):
        self.level = level
        shape = level.u.shape
        grids = np.meshgrid(*[np.arange(lo, hi) for lo, hi in level.ranges],
                            indexing="ij")
        self.index = np.ravel_multi_index([g.ravel() for g in grids], shape)
        m = self.index.size
        pad = 3 - len(shape)
        shape3 = np.array(shape + (1,) * pad, dtype=np.int64)
        nodes = np.zeros((m, 3), dtype=np.int64)
        for a, g in enumerate(grids):
            nodes[:, a] = g.ravel()
        periodic = level.bc == "periodic"
        period = np.array([n if periodic and n % 3 else 3 for n in shape] + [1] * pad,
                          dtype=np.int64)
        position = np.full(level.u.size, -1, dtype=np.int64)
        position[self.index] = np.arange(m)
        mat = np.zeros((m, m))
        e, zero, r = (np.zeros(shape) for _ in range(3))
        ef, rf = e.reshape(-1), r.reshape(-1)
        for c in np.array(list(np.ndindex(*period)), dtype=np.int64):
            _set_probe(ef, self.index, nodes, period, c, 1.0)
            level.residual_of(e, zero, r)  # -L e (f = 0)
            _scatter_probe(rf, ef, self.index, nodes, shape3, period, c, periodic,
                           position, mat)
        singular = level.bc != "dirichlet"
        self.inverse = np.linalg.pinv(mat) if singular else np.linalg.inv(mat)

    def solve(self) -> None:
        """``u += L^{-1} (f - L u)`` on the coarsest level."""
        lev = self.level
        lev.residual()
        lev.u.flat[self.index] += self.inverse @ lev.r.flat[self.index]


@njit(cache=True)
def _set_probe(e, index, nodes, period, colour, value):
    for p in range(index.size):
        if (nodes[p, 0] % period[0] == colour[0] and nodes[p, 1] % period[1] == colour[1]
                and nodes[p, 2] % period[2] == colour[2]):
            e[index[p]] = value


@njit(cache=True)
def _scatter_probe(r, e, index, nodes, shape, period, colour, periodic, position, mat):
    """``mat[p, q] = -r[p]`` for each unknown row ``p`` and the one column ``q``
    of colour ``colour`` in its neighbourhood, where ``q`` is an unknown; then
    clear the probe ``e``."""
    _set_probe(e, index, nodes, period, colour, 0.0)
    for p in range(index.size):
        flat = 0
        near = True
        for a in range(3):
            node, k, n = nodes[p, a], period[a], shape[a]
            if k == 3:
                step = (colour[a] - node) % 3
                q = node + (-1 if step == 2 else step)
            elif k == 1:
                q = node
            else:
                q = colour[a]
            if periodic:
                q = q % n
                d = (q - node) % n
                near = near and (d <= 1 or d == n - 1)
            else:
                near = near and 0 <= q < n
            flat = flat * n + (q if near else 0)
        if near:
            col = position[flat]
            if col >= 0:
                mat[p, col] = -r[index[p]]
