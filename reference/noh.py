"""The Noh (1987) implosion: exact solution in 1, 2 and 3 dimensions.

Cold (p = 0) gas of density ``rho0`` streams towards the origin (planar: the
plane x = 0) at speed ``u0``. A shock moves outward at D = u0 (gamma - 1)/2
(u0/3 for gamma = 5/3) and leaves the gas at rest behind it:

    r < D t :  rho = rho0 ((gamma+1)/(gamma-1))^j,  u = 0,
               p = rho u0^2 (gamma - 1)/2,            e = u0^2 / 2
    r > D t :  rho = rho0 (1 + u0 t / r)^(j-1),  u = -u0 (radial),  p = 0

with j = 1, 2, 3 (planar, cylindrical, spherical). For gamma = 5/3 the
post-shock density is 4, 16, 64 rho0. Ahead of the shock the gas streams
ballistically, which is why the convergence raises its density.

The jump conditions at the shock (mass, momentum and energy flux in the shock
frame) hold exactly; :meth:`NohSolution.jump_residuals` returns them for the
tests.
"""

from __future__ import annotations

import math

import numpy as np

from reference.checks import positive
from reference.sedov import RadialSolution


class NohSolution:
    """Exact Noh implosion (see module notes).

    Parameters
    ----------
    dim : {1, 2, 3}
    gamma : float
        Adiabatic index, finite and > 1.
    rho0, u0 : float
        Initial density and inflow speed, both > 0.
    """

    def __init__(self, dim: int, gamma: float = 5.0 / 3.0, rho0: float = 1.0,
                 u0: float = 1.0) -> None:
        if dim not in (1, 2, 3) or isinstance(dim, bool):
            raise ValueError(f"dim must be 1, 2 or 3; got {dim!r}")
        g = float(gamma) if isinstance(gamma, (int, float)) else math.nan
        if not (math.isfinite(g) and g > 1.0):
            raise ValueError(f"gamma must be finite and > 1; got {gamma!r}")
        self.dim, self.gamma = int(dim), g
        self.rho0 = positive(rho0, "rho0")
        self.u0 = positive(u0, "u0")
        self.shock_speed = 0.5 * (g - 1.0) * self.u0
        self.rho_post = self.rho0 * ((g + 1.0) / (g - 1.0)) ** self.dim
        self.p_post = 0.5 * (g - 1.0) * self.rho_post * self.u0 ** 2

    def shock_radius(self, t: float) -> float:
        """D t."""
        return self.shock_speed * _time(t)

    def pre_shock_density(self, r, t: float) -> np.ndarray:
        """rho0 (1 + u0 t / r)^(j-1) (the streaming gas; r > 0)."""
        r = np.asarray(r, dtype=float)
        with np.errstate(divide="ignore"):
            return self.rho0 * (1.0 + self.u0 * _time(t) / r) ** (self.dim - 1)

    def radial(self, r, t: float) -> RadialSolution:
        """The solution at radii ``r`` >= 0 and time ``t`` >= 0 (velocity radial)."""
        r = np.asarray(r, dtype=float)
        if not np.all(np.isfinite(r)) or np.any(r < 0.0):
            raise ValueError("radii must be finite and >= 0")
        t = _time(t)
        post = r < self.shock_radius(t)
        rho = np.where(post, self.rho_post, 0.0)
        outside = ~post
        if np.any(outside):
            with np.errstate(divide="ignore"):
                rho[outside] = self.pre_shock_density(r[outside], t) if t > 0 else self.rho0
        u = np.where(post, 0.0, -self.u0)
        p = np.where(post, self.p_post, 0.0)
        e = np.where(post, 0.5 * self.u0 ** 2, 0.0)
        return RadialSolution(r, t, rho, u, p, e)

    def __call__(self, x, t: float, centre=None) -> RadialSolution:
        """The solution at points ``x`` (N, dim) or radii (N,)."""
        x = np.asarray(x, dtype=float)
        if x.ndim == 2:
            c = np.zeros(x.shape[1]) if centre is None else np.asarray(centre, dtype=float)
            r = np.linalg.norm(x - c, axis=1)
        else:
            r = np.abs(x)
        return self.radial(r, t)

    def jump_residuals(self, t: float) -> dict:
        """Relative residuals of the mass, momentum and energy fluxes across the shock.

        In the frame of the shock (speed D) the pre-shock gas (density at the
        shock, velocity -u0, p = 0) and the post-shock gas (at rest) carry the
        same fluxes; each residual is |flux_behind - flux_ahead| / |flux_ahead|.
        """
        g, d = self.gamma, self.shock_speed
        r_s = self.shock_radius(t)
        rho1 = float(self.pre_shock_density(r_s, t)) if t > 0 else self.rho0
        w1, w2 = -self.u0 - d, -d  # velocities relative to the shock
        rho2, p2 = self.rho_post, self.p_post
        mass = (rho2 * w2, rho1 * w1)
        momentum = (rho2 * w2 ** 2 + p2, rho1 * w1 ** 2)
        h2 = g * p2 / ((g - 1.0) * rho2)  # specific enthalpy behind (0 ahead)
        energy = (h2 + 0.5 * w2 ** 2, 0.5 * w1 ** 2)
        return {name: abs(a - b) / abs(b) for name, (a, b) in
                (("mass", mass), ("momentum", momentum), ("energy", energy))}


def _time(t) -> float:
    try:
        v = float(t)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"t must be a finite number >= 0; got {t!r}") from exc
    if not (math.isfinite(v) and v >= 0.0):
        raise ValueError(f"t must be a finite number >= 0; got {t!r}")
    return v
