"""The Laplace box: exact continuous and exact discrete Fourier series.

Unit square, ``u = 1`` on ``y = 1`` and ``u = 0`` on the other three sides.

Continuous solution::

    u(x, y) = sum_{k odd} 4/(k pi) sin(k pi x) sinh(k pi y)/sinh(k pi)

evaluated in the overflow-free form ``sinh(a y)/sinh(a) =
exp(-a (1-y)) (1 - exp(-2 a y))/(1 - exp(-2 a))``. Since
``sinh(a y)/sinh(a) <= exp(-a (1-y))``, the tail after the last odd term
``K`` is bounded by ``4/(pi (K+2)) q^(K+2)/(1 - q^2)`` with
``q = exp(-pi (1-y))``; each point gets the smallest ``K`` that makes this
bound ``<= tol``. On ``y = 1`` the boundary value 1 is returned, corners
included (the grid problem sets ``u[:, -1] = 1``; the corners do not enter the
5-point stencil, and the data are discontinuous there).

Discrete solution of the 5-point scheme with ``n`` points per side
(``h = 1/(n-1)``)::

    u_ij = sum_{p=1}^{n-2} a_p sin(p pi x_i) sinh(mu_p y_j)/sinh(mu_p),
    cosh(mu_p h) = 2 - cos(p pi h),  a_p = (2/(n-1)) sum_i sin(p pi x_i),

exact up to round-off; an independent check of the direct solvers.
"""

from __future__ import annotations

import math

import numpy as np

DEFAULT_TOL = 1e-14
_CHUNK = 1 << 20  # points x terms per block, bounds the temporary memory
MAX_TERMS = 1 << 24
"""Most odd terms the series sums at one point: 1 - y of about 4.3e-7 at the
default tolerance. Closer to the top edge the series is refused rather than
summed for hours (or allocated beyond memory)."""


def _sinh_ratio(a, y):
    """sinh(a y)/sinh(a) for a > 0, 0 <= y <= 1, without overflow."""
    return np.exp(-a * (1.0 - y)) * (-np.expm1(-2.0 * a * y)) / (-np.expm1(-2.0 * a))


class LaplaceBoxSeries:
    """Exact continuous solution of the Laplace box.

    Parameters
    ----------
    tol : float
        Bound on the truncation error of the series at every point.
    """

    def __init__(self, tol: float = DEFAULT_TOL):
        if not (math.isfinite(tol) and tol > 0):
            raise ValueError(f"tol must be a positive finite number, got {tol!r}")
        self.tol = float(tol)

    def params(self) -> dict:
        return {"tol": self.tol}

    def terms_needed(self, y) -> np.ndarray:
        """Last odd wavenumber K needed at height(s) y (0 <= y < 1)."""
        d = np.pi * (1.0 - np.asarray(y, dtype=float))
        q2 = np.exp(-2.0 * d)
        # need 4/(pi K') q^K'/(1-q^2) <= tol with K' = K + 2; solve for K' via
        # the exponential factor (the 1/K' factor only helps).
        kp = np.log(4.0 / (np.pi * self.tol * (1.0 - q2))) / d
        k = np.maximum(1, np.ceil(kp).astype(np.int64) - 2)
        return k + (1 - k % 2)  # odd

    def tail_bound(self, y, K) -> np.ndarray:
        """The stated bound on the truncation error after odd term K."""
        q = np.exp(-np.pi * (1.0 - np.asarray(y, dtype=float)))
        return 4.0 / (np.pi * (K + 2)) * q ** (K + 2) / (1.0 - q * q)

    def __call__(self, x, y) -> np.ndarray:
        """u(x, y) for points in the closed unit square (broadcast)."""
        x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        if np.any((x < 0) | (x > 1) | (y < 0) | (y > 1)):
            raise ValueError("points must lie in the closed unit square")
        out = np.zeros(x.shape)
        top = y == 1.0
        out[top] = 1.0
        inside = ~top & (y > 0) & (x > 0) & (x < 1)
        xs, ys = x[inside], y[inside]
        kmax = self.terms_needed(ys) if ys.size else np.zeros(0, np.int64)
        if kmax.size and kmax.max() > 2 * MAX_TERMS:
            worst = float(1.0 - ys[np.argmax(kmax)])
            raise ValueError(
                f"a point lies 1 - y = {worst:.3g} below the top edge: the series "
                f"would need {int(kmax.max()) // 2 + 1} terms there (at most {MAX_TERMS}); "
                "use y = 1 exactly for the edge")
        vals = np.zeros(xs.size)
        order = np.argsort(kmax)
        start = 0
        while start < order.size:
            # a block of points sharing a term count (rounded up to a power of 2)
            K = int(kmax[order[start]])
            K = 1 << max(0, (K - 1).bit_length())
            K += 1 - K % 2
            stop = np.searchsorted(kmax[order], K, side="right")
            stop = max(stop, start + 1)
            idx = order[start:stop]
            ks = np.arange(1, K + 1, 2, dtype=float)
            step = max(1, _CHUNK // ks.size)
            for s in range(0, idx.size, step):
                sub = idx[s:s + step]
                a = np.pi * ks[None, :]
                terms = (4.0 / a) * np.sin(a * xs[sub, None]) * _sinh_ratio(a, ys[sub, None])
                vals[sub] = terms.sum(axis=1)
            start = stop
        out[inside] = vals
        return out


def laplace_box_discrete(n: int) -> np.ndarray:
    """Exact solution of the 5-point Laplace box with n points per side."""
    if n < 3:
        raise ValueError(f"n must be >= 3, got {n}")
    h = 1.0 / (n - 1)
    i = np.arange(n)
    p = np.arange(1, n - 1)
    s = np.sin(np.pi * np.outer(p, i) * h)  # (p, i)
    a = (2.0 / (n - 1)) * s[:, 1:-1].sum(axis=1)
    mu = np.arccosh(2.0 - np.cos(np.pi * p * h)) / h
    g = _sinh_ratio(mu[:, None], (i * h)[None, :])  # (p, j)
    u = np.einsum("p,pi,pj->ij", a, s, g)
    u[0, :] = u[-1, :] = 0.0
    u[:, 0] = 0.0
    u[:, -1] = 1.0
    return u
