"""The Gresho-Chan vortex (``gresho``): a steady 2-d rotating flow with an exact solution.

Set-up: a cubic lattice of N x N cells fills the periodic box [-1/2, 1/2]^2
(N even), density 1, gamma 5/3, the azimuthal velocity and pressure of
:mod:`reference.gresho` (peak speed 1 at r = 0.2, central pressure 5), u from
p / ((gamma - 1) rho); h starts at ``h_factor``/N. The state should not change:
the exact solution at t_end = 1 (0.8 turns of the peak) is the initial state.

Scores: the field errors (``scoring.sph_errors``) over every particle, the
velocity being the azimuthal component about the centre. Its L1 error
against N, with the observed order, is the vortex's convergence study: SPH
with an artificial viscosity (even with the Balsara switch) dissipates the
shear, and zeroth-order errors of the pressure gradient leave noise
(Springel 2010; Dehnen & Aly 2012; Read & Hayfield 2012).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from problems.base import Problem, positive, resolution_int, validate_gamma, validate_seed
from problems.stability.common import RadialReference, azimuthal_velocity, centred_lattice
from reference.gresho import GreshoSolution
from solvers.sph.state import ParticleSet

PHYSICS = frozenset({"hydro", "viscosity"})


@dataclass(frozen=True)
class GreshoProblem(Problem):
    """The Gresho-Chan vortex (module notes).

    Attributes
    ----------
    name, dim, t_end, description
    gamma : float
    rho0, p0, v_max : float
        Density, central pressure (units rho0 v_max^2), peak azimuthal speed.
    h_factor : float
    """

    name: str
    t_end: float
    description: str
    gamma: float = 5.0 / 3.0
    rho0: float = 1.0
    p0: float = 5.0
    v_max: float = 1.0
    h_factor: float = 1.2
    dim: int = 2
    requires: frozenset = field(default=PHYSICS)

    default_resolution = 32

    def __post_init__(self):
        if self.dim != 2:
            raise ValueError(f"{self.name}: the Gresho vortex is 2-d; got dim {self.dim!r}")
        object.__setattr__(self, "gamma", validate_gamma(self.gamma))
        for name in ("t_end", "rho0", "p0", "v_max", "h_factor"):
            object.__setattr__(self, name, positive(getattr(self, name), name))

    def params(self) -> dict:
        return {"rho0": self.rho0, "p0": self.p0, "v_max": self.v_max, "gamma": self.gamma,
                "t_end": self.t_end, "box": [-0.5, 0.5], "h_factor": self.h_factor,
                "boundaries": {"x": "periodic", "y": "periodic"},
                "source": "Gresho & Chan (1990); Liska & Wendroff (2003)"}

    def check_resolution(self, resolution) -> int:
        """N: cells per unit length, even and >= 8."""
        return resolution_int(resolution, minimum=8, multiple=2)

    def solution(self) -> GreshoSolution:
        return GreshoSolution(self.gamma, self.rho0, self.p0, self.v_max)

    def reference(self) -> RadialReference:
        return RadialReference(self.solution())

    def exact_profile(self, t: float, points: int) -> tuple:
        """The (steady) exact solution at ``points`` radii from 0 to 0.5."""
        r = np.linspace(0.0, 0.5, points)
        return "r", r, self.solution().radial(r, t)

    def velocity_component(self, positions, velocities) -> np.ndarray:
        """The azimuthal velocity."""
        return azimuthal_velocity(positions, velocities)

    def initial_state(self, resolution: int, seed: int = 0) -> ParticleSet:
        """The vortex on the lattice (module notes); ``seed`` is unused."""
        validate_seed(seed)
        n = self.check_resolution(resolution)
        pos = centred_lattice(n, 2, 0.5, "box")
        r = np.linalg.norm(pos, axis=1)
        sol = self.solution()
        v_phi = sol.azimuthal_velocity(r)
        vel = np.stack([-v_phi * pos[:, 1] / r, v_phi * pos[:, 0] / r], axis=1)
        count = pos.shape[0]
        particles = ParticleSet(
            positions=pos, velocities=vel, masses=np.full(count, self.rho0 / n ** 2),
            internal_energy=sol.pressure(r) / ((self.gamma - 1.0) * self.rho0),
            h=np.full(count, self.h_factor / n), box_lo=np.full(2, -0.5),
            box_hi=np.full(2, 0.5), periodic=np.ones(2, dtype=bool),
            boundary=np.zeros(count, dtype=bool), density=np.full(count, self.rho0))
        particles.validate()
        return particles


PROBLEMS: dict[str, GreshoProblem] = {"gresho": GreshoProblem(
    "gresho", 1.0, description=(
        "Gresho-Chan vortex: steady rotation in pressure balance (peak v_phi = 1 at "
        "r = 0.2, central pressure 5), density 1, gamma 5/3, periodic box [-1/2, 1/2]^2, "
        "N x N lattice (N even); exact solution = initial state; t = 1; scored on the "
        "azimuthal velocity."))}
