"""The Noh (1987) implosion in 2-d and 3-d (``noh-2d``, ``noh-3d``).

Set-up
------
* A cubic lattice of N cells per unit length (a cell corner on the origin)
  fills the ball |x| < ``radius`` + band. Density ``rho0``, velocity
  -``u0`` r_hat, internal energy from ``cold_pressure`` (1e-6 rho0 u0^2: the
  exact solution is cold; a zero pressure would leave the pressure-smoothing
  formulations with zero weights). h starts at ``h_factor``/N.
* Fixed-state boundary particles fill the shell radius <= |x| < radius +
  band (band = ``BAND_REACH_SPACINGS`` spacings, as in the shock tubes). The
  cold inflow is ballistic, so the boundary particles, which move with their
  initial velocity, follow the exact pre-shock flow: the outer edge of the
  live gas never feels a free surface.
* The live gas that reaches the shock by t_end = 0.6 started inside
  (u0 + D) t_end = 0.8 < radius = 1.

Scores (:meth:`NohProblem.scores`, binned at half a lattice spacing)
-------------------------------------------------------------------
* Field errors over the live particles outside the wall-heating zone,
  r >= ``wall_zone`` R_shock(t) (:meth:`NohProblem.score_mask`); the exact
  density is rho0 (1 + u0 t / r)^(dim-1) ahead of the shock and
  rho0 ((gamma+1)/(gamma-1))^dim behind it (16 in 2-d, 64 in 3-d).
* ``shock_radius`` -- (R_measured - t u0 (gamma-1)/2)/R_exact (R = t/3 for
  gamma = 5/3), located on the binned density as for Sedov with the exact
  density just ahead of the shock as the outer level.
* ``post_shock_density`` -- mean density of the live particles with
  ``wall_zone`` R < r < 0.8 R over the exact post-shock density, minus 1.
* ``wall_heating_dip`` -- 1 - (lowest binned density inside 0.8 R)/rho_post:
  the density deficit that wall heating leaves at the centre (reported, not
  bounded: every SPH scheme without an explicit conduction term shows it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from problems.base import Problem, positive, resolution_int, validate_gamma, validate_seed
from problems.riemann import SHOCK_PHYSICS
from problems.riemann_tube import BAND_REACH_SPACINGS
from problems.stability.common import (
    BIN_FRACTION,
    RadialReference,
    centred_lattice,
    locate_shock,
    radial_profile,
    radial_velocity,
)
from reference.noh import NohSolution
from solvers.sph.state import ParticleSet

PLATEAU_OUTER = 0.8
"""The post-shock plateau is measured inside this fraction of R_exact."""
ACCEPTANCE = {"shock_radius": 0.1, "post_shock_density": 0.25, "energy_drift": 0.01}
"""Stated bounds of a correct run: the shock within 10 % of t/3, the post-shock
plateau (outside the wall-heating zone) within 25 % of 16 (64), and the energy
of the live gas conserved to 1 % (the cold boundary shell does no work)."""


@dataclass(frozen=True)
class NohProblem(Problem):
    """The cylindrical or spherical Noh implosion (module notes).

    Attributes
    ----------
    name, dim, t_end, description
    gamma : float
    rho0, u0 : float
        Initial density and inflow speed, > 0.
    radius : float
        Outer radius of the live gas.
    wall_zone : float
        Fraction of the shock radius excluded from the field errors, in [0, 0.8).
    cold_pressure : float
        Initial pressure in units of rho0 u0^2 (>= 0).
    h_factor : float
    """

    name: str
    dim: int
    t_end: float
    description: str
    gamma: float = 5.0 / 3.0
    rho0: float = 1.0
    u0: float = 1.0
    radius: float = 1.0
    wall_zone: float = 0.5
    cold_pressure: float = 1e-6
    h_factor: float = 1.2
    requires: frozenset = field(default=SHOCK_PHYSICS)

    default_resolution = 32

    def __post_init__(self):
        if self.dim not in (2, 3) or isinstance(self.dim, bool):
            raise ValueError(f"{self.name}: dim must be 2 or 3; got {self.dim!r}")
        object.__setattr__(self, "gamma", validate_gamma(self.gamma))
        for name in ("t_end", "rho0", "u0", "radius", "h_factor"):
            object.__setattr__(self, name, positive(getattr(self, name), name))
        object.__setattr__(self, "cold_pressure", positive(self.cold_pressure,
                                                           "cold_pressure", allow_zero=True))
        zone = positive(self.wall_zone, "wall_zone", allow_zero=True)
        if not zone < PLATEAU_OUTER:
            raise ValueError(f"wall_zone must be in [0, {PLATEAU_OUTER}); got {zone}")
        object.__setattr__(self, "wall_zone", zone)
        sol = self.solution()
        reach = (self.u0 + sol.shock_speed) * self.t_end
        if reach >= self.radius:
            raise ValueError(f"{self.name}: gas from r = {reach:.3g} reaches the shock by "
                             f"t_end = {self.t_end:g}; it must start inside radius = "
                             f"{self.radius:g}")

    def params(self) -> dict:
        sol = self.solution()
        return {"rho0": self.rho0, "u0": self.u0, "gamma": self.gamma, "t_end": self.t_end,
                "radius": self.radius, "band_reach_spacings": BAND_REACH_SPACINGS,
                "wall_zone": self.wall_zone, "cold_pressure": self.cold_pressure,
                "h_factor": self.h_factor, "post_shock_density": sol.rho_post,
                "shock_speed": sol.shock_speed,
                "boundaries": {"outer": "fixed-state boundary particles streaming inward"},
                "source": "Noh (1987)"}

    def check_resolution(self, resolution) -> int:
        """N: cells per unit length, >= 8."""
        return resolution_int(resolution, minimum=8)

    def solution(self) -> NohSolution:
        return NohSolution(self.dim, self.gamma, self.rho0, self.u0)

    def reference(self) -> RadialReference:
        return RadialReference(self.solution())

    def exact_profile(self, t: float, points: int) -> tuple:
        """The exact solution at ``points`` radii from 0 to ``radius``."""
        r = np.linspace(0.0, self.radius, points)
        return "r", r, self.solution().radial(r, t)

    def velocity_component(self, positions, velocities) -> np.ndarray:
        return radial_velocity(positions, velocities)

    def initial_state(self, resolution: int, seed: int = 0) -> ParticleSet:
        """The inflowing ball with its boundary shell (module notes)."""
        validate_seed(seed)
        n = self.check_resolution(resolution)
        outer = self.radius + BAND_REACH_SPACINGS / n
        pos = centred_lattice(n, self.dim, outer, "ball")
        r = np.linalg.norm(pos, axis=1)
        count = pos.shape[0]
        mass = self.rho0 / n ** self.dim
        u_cold = self.cold_pressure * self.u0 ** 2 / (self.gamma - 1.0)
        particles = ParticleSet(
            positions=pos, velocities=-self.u0 * pos / r[:, None],
            masses=np.full(count, mass), internal_energy=np.full(count, u_cold),
            h=np.full(count, self.h_factor / n), box_lo=np.full(self.dim, -outer),
            box_hi=np.full(self.dim, outer), periodic=np.zeros(self.dim, dtype=bool),
            boundary=r >= self.radius, density=np.full(count, self.rho0))
        particles.validate()
        return particles

    def score_mask(self, positions, boundary, t: float | None = None) -> np.ndarray:
        """Live particles outside the wall-heating zone r < wall_zone R_shock(t)."""
        t = self.t_end if t is None else t
        r = np.linalg.norm(np.asarray(positions, dtype=float), axis=1)
        return ~np.asarray(boundary, dtype=bool) & (r >= self.wall_zone
                                                   * self.solution().shock_radius(t))

    def scores(self, state: dict, boundary, t: float) -> dict:
        """``shock_radius``, ``post_shock_density``, ``wall_heating_dip`` (module notes)."""
        sol = self.solution()
        exact = sol.shock_radius(t)
        pos = np.asarray(state["positions"], dtype=float)
        rho = np.asarray(state["density"], dtype=float)
        live = ~np.asarray(boundary, dtype=bool)
        r = np.linalg.norm(pos, axis=1)
        spacing = float(np.mean(state["masses"]) / self.rho0) ** (1.0 / self.dim)
        edges = np.arange(0.0, min(3.0 * exact, self.radius), BIN_FRACTION * spacing)
        centres, profile, _ = radial_profile(r[live], rho[live], edges)
        ahead = float(sol.pre_shock_density(exact * (1.0 + 1e-12), t))
        radius, _ = locate_shock(centres, profile, ahead, sol.rho_post - ahead)
        plateau = live & (r >= self.wall_zone * exact) & (r < PLATEAU_OUTER * exact)
        post = float(np.mean(rho[plateau])) if np.any(plateau) else math.nan
        inner = np.isfinite(profile) & (centres < PLATEAU_OUTER * exact)
        low = float(np.min(profile[inner])) if np.any(inner) else math.nan
        return {"shock_radius": (radius - exact) / exact,
                "post_shock_density": post / sol.rho_post - 1.0,
                "wall_heating_dip": 1.0 - low / sol.rho_post}

    def acceptance(self) -> dict:
        return dict(ACCEPTANCE)


def _catalogue() -> dict[str, NohProblem]:
    out = {}
    for dim, rho in ((2, 16), (3, 64)):
        name = f"noh-{dim}d"
        out[name] = NohProblem(name, dim, 0.6, description=(
            f"Noh implosion ({'cylindrical' if dim == 2 else 'spherical'}): cold gas rho0 = 1 "
            f"streaming in at u0 = 1, gamma 5/3; shock at r = t/3, post-shock density {rho}; "
            "live ball of radius 1 with a streaming boundary shell; t = 0.6; N lattice cells "
            "per unit length."))
    return out


PROBLEMS: dict[str, NohProblem] = _catalogue()
