"""Manufactured solutions for ``div(K grad u) = f`` on the unit box.

Each class declares its parameters (unknown ones are rejected), returns
``u`` at points with ``__call__(*x)``, its Hessian with ``hessian(*x)``
(``H[a][b] = d^2 u / dx_a dx_b``) and the matching source with
``source(*x, K=None)``: ``f = sum_ab K_ab H_ab`` for a constant symmetric
tensor ``K`` (a ``dim x dim`` array), default the class's ``kdiag`` (1 for
most). Non-degenerate solutions (many modes, not eigenvectors of the discrete
operator, so that Krylov methods see the whole spectrum):

* ``ExpSine``: ``u = prod_a sin(pi x_a) exp(c_a x_a)``, zero on the
  boundary; its sine coefficients decay only like ``m^-3``.
* ``PeriodicExp``: ``u = exp(sum_a sin(2 pi x_a + phi_a)) - I_0(1)^dim`` on the
  unit torus (zero mean); every Fourier mode is present.
* ``NeumannBubble``: ``u = prod_a x_a^2 (1 - x_a)^2 (1 + x_a)``: zero normal
  derivative on every wall, not symmetric about the centre.

The earlier solutions stay, in their own catalogue entries (``SineProduct`` and
``PeriodicTrig`` are single-mode eigenvectors of the discrete operator, on
which CG converges in one step; ``PolynomialBubble`` and ``HarmonicExp`` are
not):

* ``SineProduct``: ``u = prod_a sin(m_a pi x_a)``, zero on the boundary;
  ``f = -pi^2 sum_a K_a m_a^2 u``.
* ``PolynomialBubble``: ``u = prod_a (x_a (1 - x_a))^2``, zero on the
  boundary; quartic, so the 5-/7-point error is O(h^2) and not zero.
* ``HarmonicExp``: ``u = exp(c x) prod_{a>0} sin(pi x_a)/exp(c)``, ``c = pi
  sqrt(dim - 1)``; harmonic (``f = 0``) with inhomogeneous Dirichlet data on
  ``x = 1``.
* ``PeriodicTrig``: ``u = sin(2 pi m_0 x) prod_{a>0} cos(2 pi m_a x_a)`` on
  the unit torus, zero mean; ``f = -4 pi^2 sum_a m_a^2 u``.
"""

from __future__ import annotations

import math

import numpy as np


class _Manufactured:
    _defaults: dict = {}
    kdiag: tuple | None = None

    def __init__(self, dim: int = 2, **params):
        if dim not in (2, 3):
            raise ValueError(f"dim must be 2 or 3, got {dim!r}")
        unknown = set(params) - set(self._defaults)
        if unknown:
            raise ValueError(f"{type(self).__name__} takes {sorted(self._defaults)}, "
                             f"not {sorted(unknown)}")
        self.dim = dim
        for key, default in self._defaults.items():
            setattr(self, key, params.get(key, default))
        self._check()

    def _check(self):
        pass

    def params(self) -> dict:
        out = {"dim": self.dim}
        for key in self._defaults:
            val = getattr(self, key)
            out[key] = list(val) if isinstance(val, tuple) else val
        return out

    def _coords(self, x):
        if len(x) != self.dim:
            raise ValueError(f"expected {self.dim} coordinate arrays, got {len(x)}")
        return np.broadcast_arrays(*[np.asarray(c, dtype=float) for c in x])

    def hessian(self, *x) -> list:
        """``H[a][b] = d^2 u / dx_a dx_b`` at the points (lists of arrays)."""
        x = self._coords(x)
        g, d1, d2 = self._factors(x)
        dim = self.dim
        H = [[None] * dim for _ in range(dim)]
        for a in range(dim):
            for b in range(dim):
                term = np.ones(x[0].shape)
                for c in range(dim):
                    if a == b == c:
                        term = term * d2[c]
                    elif c in (a, b):
                        term = term * d1[c]
                    else:
                        term = term * g[c]
                H[a][b] = term
        return H

    def source(self, *x, K=None) -> np.ndarray:
        """``f = sum_ab K_ab d^2u/dx_a dx_b`` (default ``K = diag(kdiag)`` or 1)."""
        if K is None:
            K = np.diag(self.kdiag if self.kdiag is not None else (1.0,) * self.dim)
        K = np.asarray(K, dtype=float)
        if K.shape != (self.dim, self.dim) or not np.allclose(K, K.T):
            raise ValueError(f"K must be a symmetric {self.dim}x{self.dim} tensor")
        H = self.hessian(*x)
        f = np.zeros(np.broadcast(*self._coords(x)).shape)
        for a in range(self.dim):
            for b in range(self.dim):
                if K[a, b] != 0.0:
                    f = f + K[a, b] * H[a][b]
        return f

    def _factors(self, x):
        """(g_a, g_a', g_a'') of a product solution ``u = prod_a g_a(x_a)``."""
        raise NotImplementedError

    def _tuple(self, name, value, positive=True):
        value = (value,) * self.dim if np.isscalar(value) else tuple(value)
        if len(value) != self.dim or not all(math.isfinite(v) for v in value):
            raise ValueError(f"{name} needs {self.dim} finite entries, got {value!r}")
        if positive and any(v <= 0 for v in value):
            raise ValueError(f"{name} entries must be > 0, got {value!r}")
        return tuple(float(v) for v in value)


class SineProduct(_Manufactured):
    """``u = prod sin(m_a pi x_a)`` with ``div(K grad u) = f``, ``K = diag(kdiag)``."""

    _defaults = {"modes": 1, "kdiag": 1.0}

    def _check(self):
        self.modes = self._tuple("modes", self.modes)
        self.kdiag = self._tuple("kdiag", self.kdiag)

    def __call__(self, *x):
        x = self._coords(x)
        u = np.ones(x[0].shape)
        for m, c in zip(self.modes, x):
            u = u * np.sin(m * np.pi * c)
        return u

    def _factors(self, x):
        w = [m * np.pi for m in self.modes]
        g = [np.sin(k * c) for k, c in zip(w, x)]
        return g, [k * np.cos(k * c) for k, c in zip(w, x)], [-k * k * v for k, v in zip(w, g)]


class PolynomialBubble(_Manufactured):
    """``u = prod (x_a (1 - x_a))^2`` with ``div(grad u) = f``."""

    _defaults = {}

    def __call__(self, *x):
        x = self._coords(x)
        u = np.ones(x[0].shape)
        for c in x:
            u = u * (c * (1.0 - c)) ** 2
        return u

    def _factors(self, x):
        g = [(c * (1.0 - c)) ** 2 for c in x]
        d1 = [2.0 * c * (1.0 - c) * (1.0 - 2.0 * c) for c in x]
        d2 = [2.0 - 12.0 * c + 12.0 * c * c for c in x]
        return g, d1, d2


class HarmonicExp(_Manufactured):
    """Harmonic ``u = exp(c (x - 1)) prod_{a>0} sin(pi x_a)``, ``c = pi sqrt(dim-1)``."""

    _defaults = {}

    def __call__(self, *x):
        x = self._coords(x)
        c = np.pi * math.sqrt(self.dim - 1)
        u = np.exp(c * (x[0] - 1.0))
        for xa in x[1:]:
            u = u * np.sin(np.pi * xa)
        return u

    def _factors(self, x):
        c = np.pi * math.sqrt(self.dim - 1)
        g = [np.exp(c * (x[0] - 1.0))] + [np.sin(np.pi * xa) for xa in x[1:]]
        d1 = [c * g[0]] + [np.pi * np.cos(np.pi * xa) for xa in x[1:]]
        d2 = [c * c * g[0]] + [-np.pi ** 2 * v for v in g[1:]]
        return g, d1, d2


class PeriodicTrig(_Manufactured):
    """``u = sin(2 pi m_0 x) prod_{a>0} cos(2 pi m_a x_a)`` on the unit torus."""

    _defaults = {"modes": (1, 2, 1)}

    def _check(self):
        modes = tuple(self.modes)[: self.dim]
        if len(modes) != self.dim or any(int(m) != m or m < 1 for m in modes):
            raise ValueError(f"modes need {self.dim} positive integers, got {self.modes!r}")
        self.modes = tuple(int(m) for m in modes)

    def __call__(self, *x):
        x = self._coords(x)
        u = np.sin(2 * np.pi * self.modes[0] * x[0])
        for m, c in zip(self.modes[1:], x[1:]):
            u = u * np.cos(2 * np.pi * m * c)
        return u

    def _factors(self, x):
        w = [2 * np.pi * m for m in self.modes]
        g = [np.sin(w[0] * x[0])] + [np.cos(k * c) for k, c in zip(w[1:], x[1:])]
        d1 = ([w[0] * np.cos(w[0] * x[0])]
              + [-k * np.sin(k * c) for k, c in zip(w[1:], x[1:])])
        return g, d1, [-k * k * v for k, v in zip(w, g)]


class ExpSine(_Manufactured):
    """``u = prod_a sin(pi x_a) exp(c_a x_a)`` (module notes); ``rates`` = c."""

    _defaults = {"rates": (1.0, 0.5, 0.25)}

    def _check(self):
        rates = tuple(self.rates)[: self.dim]
        self.rates = self._tuple("rates", rates, positive=False)

    def __call__(self, *x):
        g, _, _ = self._factors(self._coords(x))
        return np.prod(g, axis=0)

    def _factors(self, x):
        g, d1, d2 = [], [], []
        for c, xa in zip(self.rates, x):
            s, co, e = np.sin(np.pi * xa), np.cos(np.pi * xa), np.exp(c * xa)
            g.append(s * e)
            d1.append((np.pi * co + c * s) * e)
            d2.append(((c * c - np.pi ** 2) * s + 2 * np.pi * c * co) * e)
        return g, d1, d2


_I0_ONE = 1.2660658777520082  # modified Bessel I_0(1): the mean of exp(sin t)


class PeriodicExp(_Manufactured):
    """``u = exp(sum_a sin(2 pi x_a + phase_a)) - I_0(1)^dim`` on the unit torus."""

    _defaults = {"phases": (0.0, 1.5707963267948966, 1.0)}

    def _check(self):
        self.phases = self._tuple("phases", tuple(self.phases)[: self.dim], positive=False)

    def __call__(self, *x):
        x = self._coords(x)
        return np.exp(sum(self._arg(x, a) for a in range(self.dim))) - _I0_ONE ** self.dim

    def _arg(self, x, a):
        return np.sin(2 * np.pi * x[a] + self.phases[a])

    def hessian(self, *x) -> list:
        x = self._coords(x)
        e = np.exp(sum(self._arg(x, a) for a in range(self.dim)))
        w = 2 * np.pi
        d1 = [w * np.cos(w * x[a] + self.phases[a]) for a in range(self.dim)]
        d2 = [-w * w * self._arg(x, a) for a in range(self.dim)]
        return [[(d2[a] + d1[a] * d1[a]) * e if a == b else d1[a] * d1[b] * e
                 for b in range(self.dim)] for a in range(self.dim)]


class NeumannBubble(_Manufactured):
    """``u = prod_a x_a^2 (1 - x_a)^2 (1 + x_a)``: zero normal derivative on the walls."""

    _defaults = {}

    def __call__(self, *x):
        g, _, _ = self._factors(self._coords(x))
        return np.prod(g, axis=0)

    def _factors(self, x):
        # q = x^2 (1-x)^2 (1+x) = x^2 - x^3 - x^4 + x^5
        g = [c**2 - c**3 - c**4 + c**5 for c in x]
        d1 = [2 * c - 3 * c**2 - 4 * c**3 + 5 * c**4 for c in x]
        d2 = [2 - 6 * c - 12 * c**2 + 20 * c**3 for c in x]
        return g, d1, d2
