"""The Sedov-Taylor blast in 2-d and 3-d (``sedov-2d``, ``sedov-3d``).

Set-up
------
* A cubic lattice of N cells per unit length fills the periodic box
  [-1/2, 1/2]^dim (N even, so the lattice tiles the period and the origin is
  a cell corner: the blast centre is equidistant from its 2^dim nearest
  particles). Density ``rho0``, at rest; h starts at ``h_factor``/N.
* The energy ``E`` is deposited in a kernel-smoothed point: particle i gets
  E w_i / m_i on top of the ambient specific energy, with w_i the M4 cubic
  spline W(r_i, h_dep) normalised to sum 1 over the particles and
  h_dep = ``deposit_width`` / N, so the deposited energy is E exactly.
* The ambient specific energy is u_c / (``contrast`` - 1) with u_c the
  deposited specific energy of the central particles: ``contrast`` is the
  ratio of the hottest to the ambient specific internal energy (the
  stiffness a time-step scheme faces). The exact solution assumes a cold
  ambient; :meth:`SedovProblem.shock_mach` gives the Mach number the finite
  ambient temperature leaves at a time t.
* The shock stays well inside the box at t_end (R = 0.365 in 2-d at t = 0.1,
  0.347 in 3-d at t = 0.05 for the defaults), so the periodic images never
  interact.

Scores (:meth:`SedovProblem.scores`, on the radial profile binned at half a
lattice spacing)
---------------------------------------------------------------------------
* ``shock_radius`` -- (R_measured - R_exact)/R_exact, R_measured from
  :func:`problems.stability.common.locate_shock`; NaN when the profile has
  no locatable shock.
* ``peak_density`` -- (max binned rho - rho_max)/rho_max with the
  strong-shock compression rho_max = rho0 (gamma+1)/(gamma-1).
* The field errors (``scoring.sph_errors``) compare every particle inside
  1.25 R_exact (the blast region, :meth:`SedovProblem.score_mask`) with the
  exact solution at its radius; the velocity is the radial velocity.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from problems.base import Problem, positive, resolution_int, validate_gamma, validate_seed
from problems.riemann import SHOCK_PHYSICS
from problems.stability.common import (
    BIN_FRACTION,
    RadialReference,
    centred_lattice,
    deposit_weights,
    locate_shock,
    radial_profile,
    radial_velocity,
)
from reference.sedov import GAMMA_RANGE, SedovSolution
from solvers.sph.state import ParticleSet

SCORED_RADIUS = 1.25
"""Field errors are taken over the particles inside this multiple of R_exact."""
ACCEPTANCE = {"shock_radius": 0.05, "peak_density": 0.5, "energy_drift": 0.01}
"""Stated bounds of a correct run: shock within 5 % of R_exact; peak within a
factor 2 of the strong-shock compression (SPH smooths the thin shell); total
energy conserved to 1 %."""


@dataclass(frozen=True)
class SedovProblem(Problem):
    """A Sedov-Taylor point blast in a periodic box (module notes).

    Attributes
    ----------
    name, dim, t_end, description
        As in the catalogue.
    gamma : float
        Adiabatic index, in (1, 2) (the exact solution's range).
    energy, rho0 : float
        Blast energy and ambient density, > 0.
    contrast : float
        Hottest over ambient specific internal energy, > 1.
    deposit_width : float
        h of the deposition kernel in lattice spacings, > 0.
    h_factor : float
        Initial h in lattice spacings.
    """

    name: str
    dim: int
    t_end: float
    description: str
    gamma: float = 5.0 / 3.0
    energy: float = 1.0
    rho0: float = 1.0
    contrast: float = 1e6
    deposit_width: float = 1.2
    h_factor: float = 1.2
    requires: frozenset = field(default=SHOCK_PHYSICS)

    default_resolution = 32

    def __post_init__(self):
        if self.dim not in (2, 3) or isinstance(self.dim, bool):
            raise ValueError(f"{self.name}: dim must be 2 or 3; got {self.dim!r}")
        g = validate_gamma(self.gamma)
        if not GAMMA_RANGE[0] < g < GAMMA_RANGE[1]:
            raise ValueError(f"{self.name}: gamma must be in (1, 2) for the exact Sedov "
                             f"solution (gamma = 2 is singular); got {g}")
        object.__setattr__(self, "gamma", g)
        object.__setattr__(self, "t_end", positive(self.t_end, "t_end"))
        object.__setattr__(self, "energy", positive(self.energy, "energy"))
        object.__setattr__(self, "rho0", positive(self.rho0, "rho0"))
        c = positive(self.contrast, "contrast")
        if not c > 1.0:
            raise ValueError(f"contrast must be > 1 (hottest over ambient specific energy); "
                             f"got {c}")
        object.__setattr__(self, "contrast", c)
        object.__setattr__(self, "deposit_width", positive(self.deposit_width,
                                                           "deposit_width"))
        object.__setattr__(self, "h_factor", positive(self.h_factor, "h_factor"))
        radius = self.solution().shock_radius(self.t_end)
        if SCORED_RADIUS * radius >= 0.5:
            raise ValueError(f"{self.name}: the shock reaches R = {radius:.3g} by t_end = "
                             f"{self.t_end:g}; it must stay inside {0.5 / SCORED_RADIUS:.3g} "
                             "(the box half-width over the scored 1.25 R)")

    # -- catalogue interface --------------------------------------------------------

    def params(self) -> dict:
        """Every parameter, JSON-serialisable."""
        sol = self.solution()
        return {"energy": self.energy, "rho0": self.rho0, "gamma": self.gamma,
                "contrast": self.contrast, "t_end": self.t_end, "box": [-0.5, 0.5],
                "deposit_width": self.deposit_width, "h_factor": self.h_factor,
                "alpha": sol.alpha, "xi0": sol.xi0,
                "shock_radius_t_end": sol.shock_radius(self.t_end),
                "boundaries": {a: "periodic" for a in "xyz"[: self.dim]},
                "source": "Sedov (1959); Kamm & Timmes (2007) closed form"}

    def check_resolution(self, resolution) -> int:
        """N: cells per unit length, even and >= 8."""
        n = resolution_int(resolution, minimum=8, multiple=2)
        if self.deposit_width * 2.0 >= 0.5 * n:
            raise ValueError(f"{self.name}: deposit_width {self.deposit_width} spacings does "
                             f"not fit the box at N = {n}")
        return n

    def solution(self) -> SedovSolution:
        """The exact solution of this problem's data (cold ambient)."""
        return SedovSolution(self.dim, self.gamma, self.energy, self.rho0)

    def reference(self) -> RadialReference:
        """``ref(x, t)``: the exact fields at the particles' radii, velocity radial."""
        return RadialReference(self.solution())

    def exact_profile(self, t: float, points: int) -> tuple:
        """The exact solution at ``points`` radii from 0 to 0.5 (the box half-width)."""
        r = np.linspace(0.0, 0.5, points)
        return "r", r, self.solution().radial(r, t)

    def velocity_component(self, positions, velocities) -> np.ndarray:
        """The radial velocity."""
        return radial_velocity(positions, velocities)

    # -- initial conditions -----------------------------------------------------------

    def ambient_energy(self, resolution: int) -> float:
        """The ambient specific internal energy at resolution N."""
        n = self.check_resolution(resolution)
        pos = centred_lattice(n, self.dim, 0.5, "box")
        w = deposit_weights(np.linalg.norm(pos, axis=1), self.deposit_width / n, self.dim)
        mass = self.rho0 / n ** self.dim
        return float(self.energy * w.max() / mass / (self.contrast - 1.0))

    def shock_mach(self, resolution: int, t: float | None = None) -> float:
        """Mach number of the exact shock against the ambient sound speed at time t."""
        t = self.t_end if t is None else positive(t, "t")
        u_amb = self.ambient_energy(resolution)
        c_amb = math.sqrt(self.gamma * (self.gamma - 1.0) * u_amb)
        return self.solution().shock_speed(t) / c_amb

    def initial_state(self, resolution: int, seed: int = 0) -> ParticleSet:
        """The lattice with the deposited blast (module notes); ``seed`` is unused."""
        validate_seed(seed)
        n = self.check_resolution(resolution)
        pos = centred_lattice(n, self.dim, 0.5, "box")
        count = pos.shape[0]
        mass = self.rho0 / n ** self.dim
        w = deposit_weights(np.linalg.norm(pos, axis=1), self.deposit_width / n, self.dim)
        u_amb = self.energy * w.max() / mass / (self.contrast - 1.0)
        particles = ParticleSet(
            positions=pos, velocities=np.zeros_like(pos), masses=np.full(count, mass),
            internal_energy=u_amb + self.energy * w / mass,
            h=np.full(count, self.h_factor / n), box_lo=np.full(self.dim, -0.5),
            box_hi=np.full(self.dim, 0.5), periodic=np.ones(self.dim, dtype=bool),
            boundary=np.zeros(count, dtype=bool), density=np.full(count, self.rho0))
        particles.validate()
        return particles

    # -- scoring ------------------------------------------------------------------------

    def score_mask(self, positions, boundary, t: float | None = None) -> np.ndarray:
        """Live particles inside 1.25 R_exact(t) (the blast region)."""
        pos = np.asarray(positions, dtype=float)
        t = self.t_end if t is None else t
        radius = SCORED_RADIUS * self.solution().shock_radius(t)
        return ~np.asarray(boundary, dtype=bool) & (np.linalg.norm(pos, axis=1) < radius)

    def scores(self, state: dict, boundary, t: float) -> dict:
        """``shock_radius`` and ``peak_density`` (signed relative errors; module notes)."""
        sol = self.solution()
        r = np.linalg.norm(np.asarray(state["positions"], dtype=float), axis=1)
        live = ~np.asarray(boundary, dtype=bool)
        n_est = (r.size / 1.0) ** (1.0 / self.dim)  # cells per unit length (box side 1)
        edges = np.arange(0.0, 0.5, BIN_FRACTION / n_est)
        centres, profile, _ = radial_profile(r[live], np.asarray(state["density"])[live],
                                             edges)
        rho_max = self.rho0 * (self.gamma + 1.0) / (self.gamma - 1.0)
        radius, peak = locate_shock(centres, profile, self.rho0, rho_max - self.rho0)
        exact = sol.shock_radius(t)
        return {"shock_radius": (radius - exact) / exact,
                "peak_density": (peak - rho_max) / rho_max}

    def acceptance(self) -> dict:
        """The stated bounds (``ACCEPTANCE``)."""
        return dict(ACCEPTANCE)


def _catalogue() -> dict[str, SedovProblem]:
    text = ("Sedov-Taylor point blast, E = 1 deposited in a kernel-smoothed point in "
            "uniform gas rho0 = 1, gamma 5/3 (1.4 as an option), hottest/ambient specific "
            "energy 1e6; periodic box [-1/2, 1/2]^{d}, N lattice cells per unit length "
            "(even); exact self-similar solution (Sedov 1959, Kamm & Timmes 2007); t = {t}, "
            "shock at R = {r:.3f}.")
    out = {}
    for dim, t_end in ((2, 0.1), (3, 0.05)):
        p = SedovProblem(f"sedov-{dim}d", dim, t_end, description="")
        r = p.solution().shock_radius(t_end)
        out[p.name] = SedovProblem(p.name, dim, t_end, description=text.format(
            d=dim, t=t_end, r=r))
    return out


PROBLEMS: dict[str, SedovProblem] = _catalogue()
