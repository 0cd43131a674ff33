"""Extreme states: strong shocks, near vacuum, a cold collision, a 1e3 contact; custom states.

Every case is scored against its exact solution and carries a stated error
bound (:meth:`acceptance`): a run either ends ``ok`` within it, ends ``ok``
above it (the stability study calls that ``inaccurate``), or stops with a
named status (``nan``, ``negative-energy``, ``negative-pressure``,
``timestep-collapse``, ``smoothing-length-failure``, ``max-steps``).

Shock tubes (:class:`ExtremeRiemann`, 1-d, x in [0, 1], interface 0.5, gamma
1.4, N particles per unit length in the densest state, equal masses; see
:mod:`problems.riemann`):

* ``strong-shock-1e6`` / ``strong-shock-1e10`` -- rho, P = 1, 1 | 1, 1e-6
  (1e-10) at rest: Mach 629 (62853) shocks into cold gas, t = 0.25.
* ``near-vacuum`` -- Toro test 2 (rho, u, P = 1, -2, 0.4 | 1, 2, 0.4, the
  "123" problem, p* = 0.00189), t = 0.15: ``toro-2`` with the stated bound.
* ``vacuum-u20`` -- the same states ten times faster (u = -+20): the data
  generate vacuum (2 (c_L + c_R)/(gamma - 1) = 7.5 < 40), t = 0.02.
* ``cold-collision`` -- rho, u, P = 1, 1, 0 | 1, -1, 0: pressureless streams
  collide (the planar Noh problem: two shocks at -+1/5, density 6 between),
  t = 0.3.

Score: ``density_L1_rel`` = mean |rho - rho_exact| / mean rho_exact over the
scored particles; bound ``TUBE_TOLERANCE``.

``contact-1e3`` (:class:`StaticContact`): a 1-d periodic box [0, 2) with a
slab of density 1 for 0.5 <= x < 1.5 in gas of density 1e-3, pressure 1
everywhere, at rest: the exact solution is the initial state. Particles are
evenly spaced (N per unit length) with masses following the density; equal
masses would need 1000 times more dense particles per length. Score:
``pressure_L1_rel`` = mean |P - 1| (the spurious pressure blip the contact
makes); bound ``CONTACT_TOLERANCE``. t = 0.05 (two sound crossings of the
dilute slab).

``riemann`` (:class:`CustomRiemann`): any states from the command line
(``hydroverify run riemann --left RHO,U,P --right RHO,U,P --gamma G --dim
D``); x in [0, 1], interface 0.5; without ``t_end`` it ends at
``AUTO_T_END_FRACTION`` of the time the first wave needs to reach a domain
end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from problems.base import Problem, positive, resolution_int, validate_seed
from problems.riemann import SHOCK_PHYSICS, RiemannProblem
from problems.riemann_states import SOD
from reference.riemann import RiemannSolution
from reference.riemann_star import validate_gamma, validate_state
from solvers.sph.state import ParticleSet

TUBE_TOLERANCE = 0.1
"""Stated bound on density_L1_rel for the extreme shock tubes (10 %)."""
CONTACT_TOLERANCE = 0.1
"""Stated bound on pressure_L1_rel for the 1e3 contact (10 % of P)."""
AUTO_T_END_FRACTION = 0.8


@dataclass(frozen=True)
class ExtremeRiemann(RiemannProblem):
    """A Riemann problem of the stability catalogue, with its stated bound."""

    tolerance: float = TUBE_TOLERANCE

    default_resolution = 200

    def scores(self, state: dict, boundary, t: float) -> dict:
        """``density_L1_rel``: L1(rho) over the mean exact density (scored particles)."""
        x = np.asarray(state["positions"], dtype=float)[:, 0]
        mask = self.score_mask(x, boundary, t)
        if not np.any(mask):
            return {"density_L1_rel": math.nan}
        exact = self.reference()(x[mask], t).density
        rho = np.asarray(state["density"], dtype=float)[mask]
        return {"density_L1_rel": float(np.mean(np.abs(rho - exact)) / np.mean(exact))}

    def acceptance(self) -> dict:
        return {"density_L1_rel": self.tolerance}


@dataclass(frozen=True)
class CustomRiemann(RiemannProblem):
    """The ``riemann`` entry: states given by the user (module notes)."""

    @property
    def default_resolution(self) -> int:
        return {1: 200, 2: 32, 3: 16}[self.dim]

    def with_states(self, left=None, right=None, gamma=None, dim=None,
                    t_end: float | None = None) -> CustomRiemann:
        """A copy with new states; ``t_end`` None ends before the waves leave the domain."""
        changes = {"left": self.left if left is None else validate_state(left, "left"),
                   "right": self.right if right is None else validate_state(right, "right"),
                   "gamma": self.gamma if gamma is None else validate_gamma(gamma)}
        if dim is not None:
            if dim not in (1, 2, 3) or isinstance(dim, bool):
                raise ValueError(f"dim must be 1, 2 or 3; got {dim!r}")
            changes["dim"] = int(dim)
        if t_end is None:
            probe = self.with_options(**changes, t_end=1e-12)
            exit_time = probe.wave_exit_time()
            t_end = AUTO_T_END_FRACTION * exit_time if math.isfinite(exit_time) else self.t_end
        return self.with_options(**changes, t_end=positive(t_end, "t_end"))


@dataclass(frozen=True)
class StaticContact(Problem):
    """A periodic 1-d slab in pressure equilibrium with a 1e3 density contrast."""

    name: str
    description: str
    rho_slab: float = 1.0
    rho_out: float = 1e-3
    pressure: float = 1.0
    gamma: float = 1.4
    t_end: float = 0.05
    h_factor: float = 1.2
    tolerance: float = CONTACT_TOLERANCE
    dim: int = 1
    requires: frozenset = field(default=SHOCK_PHYSICS)

    default_resolution = 64

    def __post_init__(self):
        validate_state((self.rho_slab, 0.0, self.pressure), "slab")
        validate_state((self.rho_out, 0.0, self.pressure), "surrounding")
        if self.pressure <= 0.0:
            raise ValueError(f"pressure must be > 0; got {self.pressure}")
        object.__setattr__(self, "gamma", validate_gamma(self.gamma))
        for name in ("t_end", "h_factor", "tolerance"):
            object.__setattr__(self, name, positive(getattr(self, name), name))

    def params(self) -> dict:
        return {"rho_slab": self.rho_slab, "rho_out": self.rho_out,
                "density_ratio": self.rho_slab / self.rho_out, "pressure": self.pressure,
                "gamma": self.gamma, "t_end": self.t_end, "box": [0.0, 2.0],
                "slab": [0.5, 1.5], "h_factor": self.h_factor, "tolerance": self.tolerance,
                "boundaries": {"x": "periodic"},
                "particles": "evenly spaced, masses follow the density"}

    def check_resolution(self, resolution) -> int:
        """N: particles per unit length, even and >= 16."""
        return resolution_int(resolution, minimum=16, multiple=2)

    def _state(self, x) -> tuple[np.ndarray, np.ndarray]:
        x = np.asarray(x, dtype=float)
        inside = (x >= 0.5) & (x < 1.5)
        return inside, np.where(inside, self.rho_slab, self.rho_out)

    def reference(self) -> StaticReference:
        return StaticReference(self)

    def exact_profile(self, t: float, points: int) -> tuple:
        x = np.linspace(0.0, 2.0, points, endpoint=False)
        return "x", x, self.reference()(x, t)

    def initial_state(self, resolution: int, seed: int = 0) -> ParticleSet:
        validate_seed(seed)
        n = self.check_resolution(resolution)
        x = (np.arange(2 * n) + 0.5) / n
        _, rho = self._state(x)
        count = x.size
        particles = ParticleSet(
            positions=x[:, None], velocities=np.zeros((count, 1)), masses=rho / n,
            internal_energy=self.pressure / ((self.gamma - 1.0) * rho),
            h=np.full(count, self.h_factor / n), box_lo=np.zeros(1), box_hi=np.full(1, 2.0),
            periodic=np.ones(1, dtype=bool), boundary=np.zeros(count, dtype=bool),
            density=rho)
        particles.validate()
        return particles

    def scores(self, state: dict, boundary, t: float) -> dict:
        """``pressure_L1_rel``: mean |P - P0| / P0 over every particle."""
        p = np.asarray(state["pressure"], dtype=float)
        return {"pressure_L1_rel": float(np.mean(np.abs(p - self.pressure)) / self.pressure)}

    def acceptance(self) -> dict:
        return {"pressure_L1_rel": self.tolerance}


class StaticReference:
    """``ref(x, t)`` of the static contact: the initial state at any t."""

    def __init__(self, problem: StaticContact) -> None:
        self.problem = problem

    def __call__(self, x, t: float) -> RiemannSolution:
        x = np.asarray(x, dtype=float)
        if x.ndim == 2:
            x = x[:, 0]
        _, rho = self.problem._state(x)
        p = np.full(x.shape, self.problem.pressure)
        return RiemannSolution(x, float(t), rho, np.zeros(x.shape), p,
                               p / ((self.problem.gamma - 1.0) * rho))


def _tube(name, left, right, t_end, text) -> ExtremeRiemann:
    return ExtremeRiemann(name, 1, left=left, right=right, gamma=1.4, x0=0.5,
                          domain=(0.0, 1.0), t_end=t_end, resolution_rule="densest-per-length",
                          description=text + " x in [0, 1], interface 0.5, gamma 1.4; N = "
                          "particles per unit length in the densest state.",
                          source="hydroverify stability catalogue")


def _catalogue() -> dict[str, Problem]:
    problems = [
        _tube("strong-shock-1e6", (1.0, 0.0, 1.0), (1.0, 0.0, 1e-6), 0.25,
              "Pressure ratio 1e6 (Mach 629 shock into cold gas), t = 0.25."),
        _tube("strong-shock-1e10", (1.0, 0.0, 1.0), (1.0, 0.0, 1e-10), 0.25,
              "Pressure ratio 1e10 (Mach 62853 shock), t = 0.25."),
        _tube("near-vacuum", (1.0, -2.0, 0.4), (1.0, 2.0, 0.4), 0.15,
              "Toro test 2 (the 123 problem: near vacuum, p* = 0.00189) with the stated "
              "bound of the stability catalogue, t = 0.15."),
        _tube("vacuum-u20", (1.0, -20.0, 0.4), (1.0, 20.0, 0.4), 0.02,
              "Toro 2's states at u = -+20: the expansion generates vacuum, t = 0.02."),
        _tube("cold-collision", (1.0, 1.0, 0.0), (1.0, -1.0, 0.0), 0.3,
              "Cold pressureless streams collide at u = +-1 (planar Noh: density 6 "
              "between two shocks at speed 1/5), t = 0.3."),
        StaticContact("contact-1e3", description=(
            "Static contact, density ratio 1e3 (1 | 1e-3) at P = 1, gamma 1.4: periodic "
            "x in [0, 2), dense slab 0.5 <= x < 1.5, evenly spaced particles (masses follow "
            "the density), N per unit length; exact solution = initial state; t = 0.05.")),
        CustomRiemann("riemann", 1, left=SOD.left, right=SOD.right, gamma=1.4, x0=0.5,
                      domain=(0.0, 1.0), t_end=0.2, resolution_rule="densest-per-length",
                      source="user states (hydroverify run riemann --left ... --right ...)",
                      description=(
                          "Custom Riemann problem (Sod's states by default): run riemann "
                          "--left RHO,U,P --right RHO,U,P --gamma G [--dim D]; x in [0, 1], "
                          "interface 0.5; N = particles per unit length in the densest "
                          "state; t_end 0.8 of the first wave's exit time unless given.")),
    ]
    return {p.name: p for p in problems}


PROBLEMS: dict[str, Problem] = _catalogue()
