"""The Sedov-Taylor point blast: exact self-similar solution in 1, 2 and 3 dimensions.

A energy ``E`` released at a point at t = 0 in a uniform, cold (p = 0) ideal gas
of density ``rho0`` drives a strong shock at

    R(t) = xi0 (E t^2 / rho0)^(1/(j+2)),    xi0 = alpha^(-1/(j+2)),

with j = 1, 2, 3 the planar, cylindrical and spherical geometries (Sedov 1959,
ch. IV). Behind the shock the flow is self-similar in lambda = r / R(t).

Method
------
The self-similar equations have the energy integral
Z = gamma (gamma - 1) V^2 (1 - V) / (2 (gamma V - 1)) and reduce to
quadratures that Sedov solved in closed form. In the notation of Kamm &
Timmes (2007, "On efficient generation of numerically robust Sedov
solutions", LA-UR-07-2849), standard case (uniform ambient density, no
singular exponent), the closed form is parametric in the similarity velocity
V from V0 = 2/((j+2) gamma) (the centre) to V2 = 4/((j+2)(gamma+1)) (the shock):

    x1 = a V,  x2 = b (c V - 1),  x3 = d (1 - e V),  x4 = b (1 - c V / gamma)
    lambda = x1^-a0 x2^-a2 x3^-a1                       r / R
    f      = x1 lambda                                  u / u2
    g      = x2^a3 x3^a4 x4^a5                          rho / rho2
    h      = x1^(a0 j) x3^(a4 - 2 a1) x4^(1 + a5)       p / p2

with u2, rho2, p2 the strong-shock (Rankine-Hugoniot) state behind the shock.
Here the whole solution is our own computation from these functions:

* the parameter is s = ln x2 in (-inf, 0] (s = 0 at the shock), so that the
  centre, where V - V0 shrinks like lambda^((2(gamma-1)+j)/(gamma-1)), is
  resolved without cancellation;
* lambda(s) is inverted at each requested radius by bisection and Newton
  polishing (no table, no interpolation);
* the shock-radius constant alpha = xi0^-(j+2) follows from the energy
  integral, E = sigma_j R^j rho0 U^2 2/(gamma^2 - 1) int_0^1 (g f^2 + h)
  lambda^(j-1) d lambda with U = dR/dt and sigma_j = 2, 2 pi, 4 pi, evaluated
  by adaptive quadrature in s (relative accuracy ~1e-12).

The tests check the result by properties that do not share these formulas:
the Euler equations hold in the interior (finite-difference residuals), the
energy integral over the profile at any t equals E, the jump at the shock
obeys Rankine-Hugoniot for the shock speed dR/dt, and alpha matches the
values tabulated by Kamm & Timmes.

The ambient gas is cold in the exact solution; ``p_ambient`` only fills the
region ahead of the shock (a simulation needs some pressure there). The
singular cases gamma = 2 (an exponent denominator vanishes) and gamma >= 3
are refused.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from reference.checks import positive

SIGMA = {1: 2.0, 2: 2.0 * math.pi, 3: 4.0 * math.pi}
"""Surface factor of the volume element sigma_j r^(j-1) dr (planar: both sides)."""

GAMMA_RANGE = (1.0, 2.0)
"""Open interval of adiabatic indices accepted (gamma = 2 is a singular case)."""


@dataclass(frozen=True)
class RadialSolution:
    """Fields at radii ``r`` and time ``t``; ``velocity`` is the radial velocity."""

    r: np.ndarray
    t: float
    density: np.ndarray
    velocity: np.ndarray
    pressure: np.ndarray
    internal_energy: np.ndarray


class SedovSolution:
    """Exact Sedov-Taylor blast wave (see module notes).

    Parameters
    ----------
    dim : {1, 2, 3}
        Geometry j: planar, cylindrical, spherical.
    gamma : float
        Adiabatic index, 1 < gamma < 2.
    energy : float
        Blast energy E > 0 (per unit area in 1-d, counting both sides; per unit
        length in 2-d).
    rho0 : float
        Ambient density > 0.
    p_ambient : float
        Pressure reported ahead of the shock (>= 0; the solution itself
        assumes a cold ambient).

    Raises
    ------
    ValueError
        For a dimension other than 1, 2, 3, gamma outside (1, 2), energy or
        rho0 not finite and > 0, or a negative ambient pressure.
    """

    def __init__(self, dim: int, gamma: float = 5.0 / 3.0, energy: float = 1.0,
                 rho0: float = 1.0, p_ambient: float = 0.0) -> None:
        if dim not in (1, 2, 3) or isinstance(dim, bool):
            raise ValueError(f"dim must be 1, 2 or 3; got {dim!r}")
        g = float(gamma) if isinstance(gamma, (int, float)) else math.nan
        if not (math.isfinite(g) and GAMMA_RANGE[0] < g < GAMMA_RANGE[1]):
            raise ValueError(f"gamma must be a number in (1, 2) for the Sedov solution "
                             f"(gamma = 2 is singular); got {gamma!r}")
        self.dim, self.gamma = int(dim), g
        self.energy = positive(energy, "energy")
        self.rho0 = positive(rho0, "rho0")
        pa = float(p_ambient)
        if not (math.isfinite(pa) and pa >= 0.0):
            raise ValueError(f"p_ambient must be a finite number >= 0; got {p_ambient!r}")
        self.p_ambient = pa
        j = self.dim
        self.a = 0.25 * (j + 2) * (g + 1.0)
        self.b = (g + 1.0) / (g - 1.0)
        self.c = 0.5 * (j + 2) * g
        self.d = (j + 2) * (g + 1.0) / ((j + 2) * (g + 1.0) - 2.0 * (2.0 + j * (g - 1.0)))
        self.e = 0.5 * (2.0 + j * (g - 1.0))
        self.a0 = 2.0 / (j + 2)
        self.a2 = -(g - 1.0) / (2.0 * (g - 1.0) + j)
        self.a1 = ((j + 2) * g / (2.0 + j * (g - 1.0))
                   * (2.0 * j * (2.0 - g) / (g * (j + 2) ** 2) - self.a2))
        self.a3 = j / (2.0 * (g - 1.0) + j)
        self.a4 = (j + 2) * self.a1 / (2.0 - g)
        self.a5 = -2.0 / (2.0 - g)
        self.v_centre = 2.0 / ((j + 2) * g)
        self.v_shock = 4.0 / ((j + 2) * (g + 1.0))
        grid = np.linspace(-60.0 / (-self.a2), 0.0, 2001)  # B(s) = ln lambda + a2 s
        self._b_max = float(np.max(self._log_lambda(grid) + self.a2 * grid)) + 1.0
        self.alpha = self._energy_constant()
        self.xi0 = self.alpha ** (-1.0 / (j + 2))

    # -- the parametric solution in s = ln x2 ---------------------------------------

    def _terms(self, s):
        """(ln x1, ln x3, ln x4, x2) at s = ln x2 (arrays)."""
        x2 = np.exp(s)
        v = (1.0 + x2 / self.b) / self.c
        return np.log(self.a * v), np.log(self.d * (1.0 - self.e * v)), \
            np.log(self.b * (1.0 - self.c * v / self.gamma)), x2, v

    def _log_lambda(self, s):
        l1, l3, _, _, _ = self._terms(s)
        return -self.a0 * l1 - self.a2 * s - self.a1 * l3

    def _dlog_lambda(self, s):
        """d ln(lambda) / ds (> 0: lambda grows from the centre to the shock)."""
        _, _, _, x2, v = self._terms(s)
        dv = x2 / (self.b * self.c)
        return (-self.a0 / v + self.a1 * self.e / (1.0 - self.e * v)) * dv - self.a2

    def _fgh(self, s):
        """(f, g, h) = (u/u2, rho/rho2, p/p2) at s."""
        l1, l3, l4, _, _ = self._terms(s)
        log_lam = -self.a0 * l1 - self.a2 * s - self.a1 * l3
        f = np.exp(l1 + log_lam)
        g = np.exp(self.a3 * s + self.a4 * l3 + self.a5 * l4)
        h = np.exp(self.a0 * self.dim * l1 + (self.a4 - 2.0 * self.a1) * l3
                   + (1.0 + self.a5) * l4)
        return f, g, h

    def _energy_constant(self) -> float:
        """alpha from the energy integral (module notes), Gauss-Legendre in s."""
        j, g = self.dim, self.gamma
        s = self._quadrature_nodes()
        f, gg, h = self._fgh(s[0])
        lam_j = np.exp(j * self._log_lambda(s[0]))
        total = float(np.sum(s[1] * (gg * f * f + h) * lam_j * self._dlog_lambda(s[0])))
        return 8.0 * SIGMA[j] * total / ((j + 2) ** 2 * (g * g - 1.0))

    def _quadrature_nodes(self, panels: int = 400, order: int = 16) -> tuple:
        """Nodes and weights on [s_min, 0]: the integrand is smooth in s and decays like
        lambda^j ~ exp(-a2 j s) towards the centre (below 2e-22 at s_min)."""
        s_min = -50.0 / (-self.a2 * self.dim)
        x, w = np.polynomial.legendre.leggauss(order)
        edges = np.linspace(s_min, 0.0, panels + 1)
        half = 0.5 * np.diff(edges)[:, None]
        mid = 0.5 * (edges[1:] + edges[:-1])[:, None]
        return (mid + half * x).ravel(), (half * w).ravel()

    def _invert(self, lam: np.ndarray) -> np.ndarray:
        """s with lambda(s) = lam, for 0 < lam <= 1: Newton inside a kept bracket.

        ln lambda(s) = -a2 s + B(s) with B bounded, so s_lo = (ln lam - max B)/(-a2)
        starts below the root and s = 0 (the shock) above it.
        """
        target = np.log(lam)
        lo = (target - self._b_max) / (-self.a2)
        hi = np.zeros_like(target)
        s = np.minimum(target / (-self.a2), 0.0)
        s = np.where((s > lo) & (s < hi), s, 0.5 * (lo + hi))
        todo = np.arange(s.size)
        for _ in range(200):  # iterate on the points not yet converged only
            st, tt, lt, ht = s[todo], target[todo], lo[todo], hi[todo]
            f = self._log_lambda(st) - tt
            lt = np.where(f < 0.0, st, lt)
            ht = np.where(f >= 0.0, st, ht)
            new = st - f / self._dlog_lambda(st)
            new = np.where((new > lt) & (new < ht), new, 0.5 * (lt + ht))
            s[todo], lo[todo], hi[todo] = new, lt, ht
            todo = todo[np.abs(new - st) > 1e-13 * np.maximum(1.0, np.abs(st))]
            if todo.size == 0:
                break
        # Newton converges quadratically: polish once more from the converged point.
        return np.clip(s - (self._log_lambda(s) - target) / self._dlog_lambda(s), lo, 0.0)

    # -- public interface --------------------------------------------------------------

    def shock_radius(self, t: float) -> float:
        """R(t) = xi0 (E t^2 / rho0)^(1/(j+2))."""
        t = _check_time(t)
        return self.xi0 * (self.energy * t * t / self.rho0) ** (1.0 / (self.dim + 2))

    def shock_speed(self, t: float) -> float:
        """dR/dt = 2 R / ((j + 2) t)."""
        t = _check_time(t)
        return 2.0 * self.shock_radius(t) / ((self.dim + 2) * t) if t > 0 else math.inf

    def post_shock(self, t: float) -> tuple[float, float, float]:
        """(rho2, u2, p2): the strong-shock state just behind the shock at time t."""
        g = self.gamma
        speed = self.shock_speed(t)
        return (self.rho0 * (g + 1.0) / (g - 1.0), 2.0 * speed / (g + 1.0),
                2.0 * self.rho0 * speed * speed / (g + 1.0))

    def radial(self, r, t: float) -> RadialSolution:
        """The solution at radii ``r`` (>= 0) and time ``t`` > 0."""
        r = np.asarray(r, dtype=float)
        if not np.all(np.isfinite(r)) or np.any(r < 0.0):
            raise ValueError("radii must be finite and >= 0")
        t = _check_time(t)
        if t == 0.0:
            raise ValueError("the Sedov solution is singular at t = 0; ask for t > 0")
        g = self.gamma
        big_r = self.shock_radius(t)
        rho2, u2, p2 = self.post_shock(t)
        lam = r / big_r
        inside = (lam < 1.0) & (lam > 0.0)
        rho = np.full(r.shape, self.rho0)
        u = np.zeros(r.shape)
        p = np.full(r.shape, self.p_ambient)
        if np.any(inside):
            f, gg, h = self._fgh(self._invert(lam[inside]))
            rho[inside], u[inside], p[inside] = rho2 * gg, u2 * f, p2 * h
        centre = lam == 0.0  # limits: rho -> 0, u -> 0, p -> p2 h(V0)
        if np.any(centre):
            rho[centre], u[centre] = 0.0, 0.0
            p[centre] = p2 * self.central_pressure_ratio()
        with np.errstate(divide="ignore", invalid="ignore"):
            e = np.where(rho > 0.0, p / ((g - 1.0) * rho), np.inf)
        return RadialSolution(r, t, rho, u, p, e)

    def central_pressure_ratio(self) -> float:
        """p(0) / p2: the finite pressure at the centre over the post-shock pressure."""
        v0 = self.v_centre
        x1, x3 = self.a * v0, self.d * (1.0 - self.e * v0)
        x4 = self.b * (1.0 - self.c * v0 / self.gamma)
        return float(x1 ** (self.a0 * self.dim) * x3 ** (self.a4 - 2.0 * self.a1)
                     * x4 ** (1.0 + self.a5))

    def __call__(self, x, t: float, centre=None) -> RadialSolution:
        """The solution at points ``x`` (N, dim) or radii (N,), velocity radial."""
        x = np.asarray(x, dtype=float)
        if x.ndim == 2:
            c = np.zeros(x.shape[1]) if centre is None else np.asarray(centre, dtype=float)
            r = np.linalg.norm(x - c, axis=1)
        else:
            r = np.abs(x)
        return self.radial(r, t)

    def __repr__(self) -> str:
        return (f"SedovSolution(dim={self.dim}, gamma={self.gamma}, energy={self.energy}, "
                f"rho0={self.rho0}; alpha={self.alpha:.6g}, xi0={self.xi0:.6g})")


def _check_time(t) -> float:
    try:
        v = float(t)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"t must be a finite number >= 0; got {t!r}") from exc
    if not (math.isfinite(v) and v >= 0.0):
        raise ValueError(f"t must be a finite number >= 0; got {t!r}")
    return v
