"""Single-mode Rayleigh-Taylor in uniform gravity, inviscid and viscous.

* ``rayleigh-taylor`` -- x in [0, 1/2) periodic, live y in [0, 1],
  rho = 1 + 1/(1 + exp(-(y - 1/2)/0.025)), g = -0.5 along y, gamma = 1.4,
  P(1/2) = 2.5 (as in Athena's RT test; sound speed 1.3 in the heavy and 1.9
  in the light fluid at the interface), hydrostatic P(y) = 2.5 + g int rho
  (closed form), t_end = 3. Equal-mass rows continue into fixed-state
  boundary bands (``BAND_SPACINGS`` light-fluid spacings thick) below 0 and
  above 1, with their exact hydrostatic state. It requires hydro and
  gravity only: no artificial viscosity (the inviscid run, scored against
  inviscid linear theory). ``rayleigh-taylor-viscous`` is the same scene
  with the artificial viscosity of the shock scenes.
* The seed is divergence-free and a purely growing mode: the stream function
  psi = -(A/k) sin(k x) f(y) gives v_y = A cos(k x) f(y) and
  v_x = -(A/k) sin(k x) f'(y) (div v = 0 exactly), with
  f(y) = sinh(k (r(1/2) - r(s))) / sinh(k r(1/2)), s = y - 1/2,
  r(s) = sqrt(s^2 + L^2) - L (the sharp-interface eigenfunction between
  walls at y = 0 and 1, its kink at the interface rounded over the
  interface width L). Every particle is displaced by xi = v / sigma
  (sigma the compressible linear rate), so that displacement and velocity
  start in the ratio of the growing mode (a velocity alone would excite the
  decaying mode as much, and ln M would not be straight for a while); a
  displaced particle keeps the density and entropy of where it came from.
  A = 0.01.
* Its growth is fitted on the signed projection of v_y on cos(k x)
  (:func:`~problems.diagnostics.mode_projection`), after t = 0.3 and below
  0.1 (where k xi = 1): a stable oscillation changes sign and is never
  taken for growth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from problems.base import positive, validate_common, validate_seed
from problems.contact.common import H_FACTOR, particle_set
from problems.contact.profiles import StratifiedProfile, equal_mass_rows
from problems.contact.seeded import SeededMode, check_fit_parameters, linear_rate
from problems.diagnostics import penetration
from reference.linear_growth import (
    GrowthResult,
    compressible_growth,
    grid_nodes,
    incompressible_rt,
    sharp_rt_rate,
)
from solvers.sph.state import ParticleSet

BAND_SPACINGS = 6
"""RT boundary-band thickness in light-fluid spacings (> 2 kernel supports at eta 1.2)."""
LINEAR_THEORY_CELLS = 1024
GRAVITY_PHYSICS = frozenset({"hydro", "gravity"})
VISCOUS_GRAVITY_PHYSICS = frozenset({"hydro", "viscosity", "gravity"})


@dataclass(frozen=True)
class RayleighTaylorProblem(SeededMode):
    """Single-mode RT in uniform gravity with boundary bands (module notes)."""

    name: str = "rayleigh-taylor"
    dim: int = 2
    gamma: float = 1.4
    t_end: float = 3.0
    width: float = 0.5
    profile: StratifiedProfile = StratifiedProfile()
    seed_amplitude: float = 0.01
    fit_start: float = 0.3
    linear_limit: float = 0.1
    default_resolution: int = 48
    output_step = 0.1  # probe cadence (a class attribute, not a parameter)
    seed_phase = "cos"
    fit_series = "projection"
    source: str = "Abel (2011), Hopkins (2015) style single-mode RT; P(1/2) = 2.5 as Athena's test"
    requires: frozenset = field(default=GRAVITY_PHYSICS)
    metrics: tuple = ("mode-amplitude", "growth-rate", "interface-penetration")
    description: str = ("Rayleigh-Taylor: x in [0, 1/2) periodic, y in [0, 1] between "
                        "fixed boundary bands, rho = 1 + 1/(1 + exp(-(y-1/2)/0.025)), "
                        "g = -0.5, gamma 1.4, hydrostatic with P(1/2) = 2.5, divergence-free "
                        "growing-mode seed vy = 0.01 cos(4 pi x) f(y), t 3; inviscid.")

    def __post_init__(self):
        validate_common(self)
        positive(self.width, "width")
        positive(self.seed_amplitude, "seed_amplitude", allow_zero=True)
        check_fit_parameters(self)
        if self.profile.g >= 0 or self.profile.rho_hi <= self.profile.rho_lo:
            raise ValueError("rayleigh-taylor needs heavy over light fluid (rho_hi > rho_lo) "
                             "and gravity pointing down (g < 0)")

    def snapshot_times(self, times) -> list:
        """Every whole time unit and the end."""
        return [float(s) for s in times if abs(s - round(s)) < 1e-9] + [float(times[-1])]

    def probe(self, sim, initial) -> dict:
        """The mode probes plus how far heavy fluid fell and light fluid rose."""
        out = super().probe(sim, initial)
        live = ~initial.boundary
        out.update(penetration(sim.positions()[live, 1], initial.positions[live, 1],
                               self.profile.y0))
        return out

    def probe_scores(self, times, series, snapshots, kernel, resolution, completed) -> dict:
        out = super().probe_scores(times, series, snapshots, kernel, resolution, completed)
        for name in ("spike_depth", "bubble_height"):
            values = series.get(name, [])
            out[f"{name}_end"] = float(values[-1]) if len(values) else math.nan
        return out

    @property
    def gravity(self) -> tuple:
        return (0.0, float(self.profile.g))

    @property
    def wavenumber(self) -> float:
        return 2.0 * math.pi / self.width

    @property
    def interfaces(self) -> tuple:
        return (self.profile.y0,)

    @property
    def boundaries(self) -> dict:
        return {"x": "periodic", "y": "fixed-state boundary bands below 0 and above 1"}

    def params(self) -> dict:
        p = self.profile
        return {"gamma": self.gamma, "width": self.width, "rho_lo": p.rho_lo, "rho_hi": p.rho_hi,
                "y0": p.y0, "smoothing": p.smoothing, "g": p.g, "p0": p.p0,
                "seed_amplitude": self.seed_amplitude, "wavenumber": self.wavenumber,
                "fit_start": self.fit_start, "linear_limit": self.linear_limit,
                "band_spacings": BAND_SPACINGS, "t_end": self.t_end, "h_factor": H_FACTOR,
                "viscosity": "viscosity" in self.requires, "source": self.source}

    def lattice_positions(self, resolution: int) -> tuple[np.ndarray, float]:
        """Equal-mass rows through the live region and both bands, and their mass."""
        n = self.check_resolution(resolution)
        p = self.profile
        band = BAND_SPACINGS / n
        pos, mass, _ = equal_mass_rows(p.cumulative_mass, p.density, -band, 1.0 + band,
                                       self.width, p.rho_lo / n**2, periodic_y=False)
        return pos, mass

    def seed_field(self, positions) -> tuple[np.ndarray, np.ndarray]:
        """(velocity, displacement) of the divergence-free growing-mode seed (notes)."""
        x, y = np.asarray(positions, dtype=float).T
        k, w = self.wavenumber, self.profile.smoothing
        s = y - self.profile.y0
        r = np.sqrt(s * s + w * w) - w
        reach = math.sqrt(0.25 + w * w) - w  # r at the walls, |s| = 1/2
        inside = np.abs(s) < 0.5
        f = np.where(inside, np.sinh(k * (reach - r)) / math.sinh(k * reach), 0.0)
        df = np.where(inside, -k * np.cosh(k * (reach - r)) / math.sinh(k * reach)
                      * s / (r + w), 0.0)
        a = self.seed_amplitude
        vel = np.column_stack((-(a / k) * np.sin(k * x) * df, a * np.cos(k * x) * f))
        sigma = linear_rate(self) if a > 0 else 1.0
        return vel, vel / sigma

    def initial_state(self, resolution: int, seed: int = 0,
                      positions: np.ndarray | None = None) -> ParticleSet:
        """Rows (or given live ``positions`` with the band rows), seeded (module notes)."""
        validate_seed(seed)
        pos, mass = self.lattice_positions(resolution)
        boundary = (pos[:, 1] < 0.0) | (pos[:, 1] > 1.0)
        if positions is not None:
            positions = np.asarray(positions, dtype=float)
            if positions.shape != pos.shape:
                raise ValueError(f"positions must have shape {pos.shape}; got "
                                 f"{positions.shape}")
            if not np.array_equal(positions[boundary], pos[boundary]):
                raise ValueError("the boundary bands must keep their rows")
            pos = positions
        p = self.profile
        y = pos[:, 1]
        rho, u = p.density(y), p.pressure(y) / ((self.gamma - 1.0) * p.density(y))
        vel, xi = self.seed_field(pos)
        vel[boundary], xi[boundary] = 0.0, 0.0
        moved = pos + xi
        moved[:, 0] %= self.width
        band = BAND_SPACINGS / self.check_resolution(resolution)
        return particle_set(moved, vel, mass, u, rho, box_lo=(0.0, -band),
                            box_hi=(self.width, 1.0 + band), periodic=(True, False),
                            boundary=boundary)

    def relaxation_start(self, resolution: int, seed: int = 0) -> tuple:
        """(random live start between the band rows, target density) for a glass."""
        from problems.arrangements.glass import random_start

        pos, mass = self.lattice_positions(resolution)
        boundary = (pos[:, 1] < 0.0) | (pos[:, 1] > 1.0)
        p = self.profile
        grid = np.linspace(0.0, 1.0, 20001)
        cum = p.cumulative_mass(grid) - p.cumulative_mass(0.0)
        live = random_start(int(np.sum(~boundary)), (0.0, 0.0), (self.width, 1.0),
                            lambda q: np.interp(q * cum[-1], cum, grid), axis=1, seed=seed)
        start = pos.copy()
        start[~boundary] = live
        rows = self.with_options(seed_amplitude=0.0).initial_state(resolution)
        return replace(rows, positions=start), lambda x: p.density(np.asarray(x)[:, 1])

    def reference(self) -> None:
        """No pointwise reference (unstable); the unseeded state is exactly hydrostatic."""
        return None

    def linear_growth(self, compressible: bool = True,
                      cells: int = LINEAR_THEORY_CELLS) -> GrowthResult:
        """Linear growth of the seeded mode between rigid walls at y = 0 and 1."""
        p, k = self.profile, self.wavenumber
        inc = incompressible_rt(p.density, p.g, k, grid_nodes(cells, (0.0, 1.0), "walls"))
        if not compressible:
            return inc
        return compressible_growth(p.density, p.velocity, p.pressure, self.gamma, p.g, k,
                                   cells, (0.0, 1.0), "walls", guess=inc.omega)

    def sharp_rate(self) -> float:
        p = self.profile
        return sharp_rt_rate(self.wavenumber, p.g, p.rho_lo, p.rho_hi)


def rt_catalogue() -> list:
    """The inviscid scene and its viscous twin."""
    viscous = RayleighTaylorProblem(
        name="rayleigh-taylor-viscous", requires=VISCOUS_GRAVITY_PHYSICS,
        description=RayleighTaylorProblem.description.replace(
            "inviscid.", "with the artificial viscosity (Balsara switch) of the shock "
            "scenes."))
    return [RayleighTaylorProblem(), viscous]
