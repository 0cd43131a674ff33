"""Kelvin-Helmholtz (McNally, Lyra & Passy 2012) and its null test.

``resolution`` N is the number of particles per unit length in the light
fluid (its row spacing is 1/N); the dense fluid has proportionally more
particles per row.

* ``kelvin-helmholtz`` -- periodic unit box, P = 2.5, gamma = 5/3, the
  smoothed double shear layer of :class:`~problems.contact.profiles.ShearProfile`
  (rho 1 | 2, vx +0.5 | -0.5, L = 0.025), seed vy = 0.01 sin(4 pi x),
  t_end = 2. The smooth density is realised by equal-mass rows
  (:func:`~problems.contact.profiles.equal_mass_rows`): N particles per row
  in the light fluid, round(sqrt(2) N) in the dense one, row heights from
  the cumulative mass, alternate rows offset by half a spacing; or by a
  relaxed glass (``positions`` from :mod:`problems.arrangements.glass`).
  Its growth is fitted on the mode amplitude after t = 0.3 and below 0.1.
* ``kelvin-helmholtz-null`` -- the null test of the lattice: the same box,
  seed and arrangement rules with a uniform fluid at rest (rho 1, no shear).
  The seed v_y = A sin(4 pi x) is divergence-free and has no shear to feed
  on, so it is an exact steady state: the mode amplitude must stay within
  ``null_tolerance`` (10 %) of A up to t = 2. A particle arrangement that
  resists or amplifies transverse displacements makes it oscillate (the
  cubic spline at eta 1.2 on these rows: 0.01 |cos 2.43 t|) or grow.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from problems.base import positive, validate_common, validate_seed
from problems.contact.common import H_FACTOR, Fields, particle_set
from problems.contact.profiles import ShearProfile, equal_mass_rows
from problems.contact.seeded import SeededMode, check_fit_parameters
from reference.linear_growth import (
    GrowthResult,
    compressible_growth,
    grid_nodes,
    incompressible_kh,
    sharp_kh_rate,
)
from solvers.sph.state import ParticleSet

LINEAR_THEORY_CELLS = 1024
"""Grid of the linear-theory reference (self-converged to ~1e-4 relative; see tests)."""
SHEAR_PHYSICS = frozenset({"hydro", "viscosity"})
NULL_TOLERANCE = 0.1
"""Largest allowed |M(t)/M(0) - 1| of the null test over its run."""


@dataclass(frozen=True)
class KelvinHelmholtzProblem(SeededMode):
    """The McNally et al. (2012) KH test (module notes)."""

    name: str = "kelvin-helmholtz"
    dim: int = 2
    gamma: float = 5.0 / 3.0
    t_end: float = 2.0
    pressure: float = 2.5
    profile: ShearProfile = ShearProfile()
    seed_amplitude: float = 0.01
    mode: int = 2  # seed sin(2 pi mode x): 4 pi x
    interfaces: tuple = (0.25, 0.75)
    fit_start: float = 0.3
    linear_limit: float = 0.1
    default_resolution: int = 48
    output_step = 0.05  # probe cadence (a class attribute, not a parameter)
    seed_phase = "sin"
    fit_series = "amplitude"
    source: str = "McNally, Lyra & Passy (2012), ApJS 201, 18"
    requires: frozenset = field(default=SHEAR_PHYSICS)
    metrics: tuple = ("mode-amplitude", "growth-rate", "self-convergence")
    description: str = ("Kelvin-Helmholtz, McNally et al. (2012): periodic unit box, P 2.5, "
                        "gamma 5/3, rho 1|2, vx +0.5|-0.5 smoothed over L 0.025 at y 1/4, "
                        "3/4, seed vy 0.01 sin(4 pi x), t 2. Equal-mass rows; N particles "
                        "per unit length in the light fluid.")

    def __post_init__(self):
        validate_common(self)
        positive(self.seed_amplitude, "seed_amplitude", allow_zero=True)
        check_fit_parameters(self)

    def snapshot_times(self, times) -> list:
        """t = 0, 1.5 and 2 (when reached) and the end."""
        return [0.0] + [s for s in (1.5, 2.0) if s <= self.t_end] + [float(times[-1])]

    @property
    def wavenumber(self) -> float:
        return 2.0 * math.pi * self.mode

    @property
    def boundaries(self) -> dict:
        return {"x": "periodic", "y": "periodic"}

    def params(self) -> dict:
        p = self.profile
        return {"gamma": self.gamma, "pressure": self.pressure, "rho1": p.rho1, "rho2": p.rho2,
                "u1": p.u1, "u2": p.u2, "smoothing": p.smoothing,
                "seed_amplitude": self.seed_amplitude, "wavenumber": self.wavenumber,
                "interfaces": list(self.interfaces), "fit_start": self.fit_start,
                "linear_limit": self.linear_limit, "t_end": self.t_end, "h_factor": H_FACTOR,
                "source": self.source}

    def lattice_positions(self, resolution: int) -> tuple[np.ndarray, float]:
        """The equal-mass rows and their particle mass."""
        n = self.check_resolution(resolution)
        p = self.profile
        pos, mass, _ = equal_mass_rows(p.cumulative_mass, p.density, 0.0, 1.0, 1.0,
                                       p.rho1 / n**2, periodic_y=True)
        return pos, mass

    def initial_state(self, resolution: int, seed: int = 0,
                      positions: np.ndarray | None = None) -> ParticleSet:
        """Equal-mass rows, or the given equal-mass ``positions`` (e.g. a glass).

        The rows are deterministic (``seed`` is accepted for the interface).
        ``positions`` must hold as many particles as the rows.
        """
        validate_seed(seed)
        pos, mass = self.lattice_positions(resolution)
        if positions is not None:
            positions = np.asarray(positions, dtype=float)
            if positions.shape != pos.shape:
                raise ValueError(f"positions must have shape {pos.shape}; got "
                                 f"{positions.shape}")
            pos = positions
        p = self.profile
        rho = p.density(pos[:, 1])
        vel = np.column_stack((p.velocity(pos[:, 1]),
                               self.seed_amplitude * np.sin(self.wavenumber * pos[:, 0])))
        return particle_set(pos, vel, mass, self.pressure / ((self.gamma - 1.0) * rho), rho,
                            box_lo=(0.0, 0.0), box_hi=(1.0, 1.0), periodic=(True, True),
                            boundary=np.zeros(len(pos), dtype=bool))

    def relaxation_start(self, resolution: int, seed: int = 0) -> tuple:
        """(random equal-mass start, target density) for a glass of this scene."""
        from problems.arrangements.glass import random_start

        rows = self.initial_state(resolution)
        p = self.profile
        grid = np.linspace(0.0, 1.0, 20001)
        cum = p.cumulative_mass(grid)
        pos = random_start(rows.n, (0.0, 0.0), (1.0, 1.0),
                           lambda q: np.interp(q * cum[-1], cum, grid), axis=1, seed=seed)
        pos[:, 1] %= 1.0
        return replace(rows, positions=pos), lambda x: p.density(np.asarray(x)[:, 1])

    def reference(self) -> None:
        """No pointwise reference (the flow is unstable); see :meth:`linear_growth`."""
        return None

    def linear_growth(self, compressible: bool = True,
                      cells: int = LINEAR_THEORY_CELLS) -> GrowthResult:
        """Linear growth of the seeded mode for this exact profile (periodic y)."""
        p, k = self.profile, self.wavenumber
        y = grid_nodes(cells, (0.0, 1.0), "periodic")
        inc = incompressible_kh(p.density, p.velocity, k, y, "periodic")
        if not compressible:
            return inc
        return compressible_growth(p.density, p.velocity,
                                   lambda yy: np.full_like(yy, self.pressure), self.gamma,
                                   0.0, k, cells, (0.0, 1.0), "periodic", guess=inc.omega)

    def sharp_rate(self) -> float:
        p = self.profile
        return sharp_kh_rate(self.wavenumber, p.u1 - p.u2, p.rho1, p.rho2)


@dataclass(frozen=True)
class KelvinHelmholtzNullProblem(KelvinHelmholtzProblem):
    """The KH seed in a uniform fluid at rest: an exact steady state (module notes)."""

    name: str = "kelvin-helmholtz-null"
    profile: ShearProfile = ShearProfile(rho1=1.0, rho2=1.0, u1=0.0, u2=0.0)
    null_tolerance: float = NULL_TOLERANCE
    metrics: tuple = ("mode-amplitude", "null-test")
    description: str = ("Null test of the KH lattice: periodic unit box, uniform rho 1, P "
                        "2.5, gamma 5/3, at rest but for the KH seed vy 0.01 sin(4 pi x), "
                        "an exact steady state; the mode amplitude must stay within 10 % "
                        "of 0.01 up to t 2. Equal-mass rows, N per unit length.")

    def __post_init__(self):
        super().__post_init__()
        positive(self.null_tolerance, "null_tolerance")
        p = self.profile
        if p.rho1 != p.rho2 or p.u1 != 0.0 or p.u2 != 0.0:
            raise ValueError("the null test needs a uniform fluid at rest (rho1 = rho2, "
                             "u1 = u2 = 0)")

    def params(self) -> dict:
        return {**super().params(), "null_tolerance": self.null_tolerance}

    def reference(self) -> NullReference:
        return NullReference(self)

    def linear_growth(self, compressible: bool = True, cells: int = 0) -> None:
        """None: nothing grows in a uniform fluid at rest."""
        return None

    def sharp_rate(self) -> float:
        return 0.0

    def probe_scores(self, times, series, snapshots, kernel, resolution, completed) -> dict:
        """Largest |M(t)/M(0) - 1| and whether it is within ``null_tolerance``."""
        amp = np.asarray(series.get("amplitude", []), dtype=float)
        if amp.size == 0 or not amp[0] > 0:
            return {"null_test_max_deviation": math.nan, "null_test": "no series",
                    "amplitude_end": math.nan}
        dev = float(np.nanmax(np.abs(amp / amp[0] - 1.0)))
        passed = completed and dev <= self.null_tolerance
        return {"null_test_max_deviation": dev, "null_test": "pass" if passed else "fail",
                "amplitude_end": float(amp[-1])}


class NullReference:
    """``ref(x, t)`` of the null test: the initial uniform state (x velocity 0)."""

    def __init__(self, problem: KelvinHelmholtzNullProblem):
        self.problem = problem

    def __call__(self, x, t: float):
        p = self.problem
        n = len(np.asarray(x))
        rho = np.full(n, p.profile.rho1)
        return Fields(density=rho, velocity=np.zeros(n), pressure=np.full(n, p.pressure),
                       internal_energy=p.pressure / ((p.gamma - 1.0) * rho))
