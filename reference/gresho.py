"""The Gresho-Chan (1990) vortex: a steady, exact rotating solution of the 2-d Euler equations.

Uniform density ``rho0`` rotates about the centre with the azimuthal velocity

    v_phi(r) = 5 r            r < 0.2
               2 - 5 r        0.2 <= r < 0.4
               0              r >= 0.4

(peak speed 1 at r = 0.2, scaled by ``v_max``) in pressure balance with the
centrifugal term, dp/dr = rho v_phi^2 / r:

    p(r) = p0 + 12.5 r^2                                 r < 0.2
           p0 + 4 + 12.5 r^2 - 20 r + 4 ln(5 r)          0.2 <= r < 0.4
           p0 - 2 + 4 ln 2                               r >= 0.4

times rho0 v_max^2, with p0 = 5 the central pressure (Gresho & Chan 1990;
the form of Liska & Wendroff 2003). The solution does not depend on time.
"""

from __future__ import annotations

import math

import numpy as np

from reference.sedov import RadialSolution

R_PEAK = 0.2
R_EDGE = 0.4


class GreshoSolution:
    """The steady Gresho-Chan vortex (module notes); velocity is azimuthal.

    Parameters
    ----------
    gamma : float
        Adiabatic index (> 1), for the internal energy.
    rho0, p0, v_max : float
        Density, central pressure (in units of rho0 v_max^2) and peak speed, > 0.
    """

    def __init__(self, gamma: float = 5.0 / 3.0, rho0: float = 1.0, p0: float = 5.0,
                 v_max: float = 1.0) -> None:
        values = {"gamma": gamma, "rho0": rho0, "p0": p0, "v_max": v_max}
        for name, v in values.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                    or v <= 0:
                raise ValueError(f"{name} must be a finite number > 0; got {v!r}")
        if gamma <= 1.0:
            raise ValueError(f"gamma must be > 1; got {gamma!r}")
        self.gamma, self.rho0, self.p0, self.v_max = (float(gamma), float(rho0), float(p0),
                                                      float(v_max))

    def azimuthal_velocity(self, r) -> np.ndarray:
        """v_phi(r)."""
        r = np.asarray(r, dtype=float)
        v = np.where(r < R_PEAK, 5.0 * r, np.where(r < R_EDGE, 2.0 - 5.0 * r, 0.0))
        return self.v_max * v

    def pressure(self, r) -> np.ndarray:
        """p(r) (module notes)."""
        r = np.asarray(r, dtype=float)
        inner = self.p0 + 12.5 * r ** 2
        with np.errstate(divide="ignore", invalid="ignore"):
            ring = self.p0 + 4.0 + 12.5 * r ** 2 - 20.0 * r + 4.0 * np.log(5.0 * r)
        outer = self.p0 - 2.0 + 4.0 * math.log(2.0)
        p = np.where(r < R_PEAK, inner, np.where(r < R_EDGE, ring, outer))
        return self.rho0 * self.v_max ** 2 * p

    def radial(self, r, t: float = 0.0) -> RadialSolution:
        """The fields at radii ``r`` (any t: the vortex is steady)."""
        r = np.asarray(r, dtype=float)
        if not np.all(np.isfinite(r)) or np.any(r < 0.0):
            raise ValueError("radii must be finite and >= 0")
        rho = np.full(r.shape, self.rho0)
        p = self.pressure(r)
        return RadialSolution(r, float(t), rho, self.azimuthal_velocity(r), p,
                              p / ((self.gamma - 1.0) * rho))

    def __call__(self, x, t: float = 0.0, centre=None) -> RadialSolution:
        """The fields at points ``x`` (N, 2) or radii (N,); velocity is v_phi."""
        x = np.asarray(x, dtype=float)
        if x.ndim == 2:
            c = np.zeros(x.shape[1]) if centre is None else np.asarray(centre, dtype=float)
            r = np.linalg.norm(x - c, axis=1)
        else:
            r = np.abs(x)
        return self.radial(r, t)
