"""The square test of Saitoh & Makino (2013): a dense square in pressure equilibrium.

In the periodic unit box a square of density ``rho_in`` = 4 and side 1/2,
centred at (1/2, 1/2), sits in density ``rho_out`` = 1 at uniform pressure
2.5 (gamma = 5/3). Equal masses: cubic lattices of spacing 1/N outside and
1/(2N) inside (spacing ratio sqrt(rho_in/rho_out) = 2, exactly equal masses);
N must be a multiple of 4 so that the square's edges fall midway between
lattice planes of both lattices. ``square`` is at rest; ``square-moving``
adds the uniform velocity ``BULK_VELOCITY`` (a Galilean-invariance test:
the exact solution is the initial state advected by it). t_end = 2 by
default (about two sound crossings of the box in the light fluid and one
of the square in the dense fluid).

The scene requires only "hydro": no viscosity is built.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from problems.base import Problem, positive, resolution_int, validate_common, validate_seed
from problems.contact.common import Fields, output_times, particle_set
from problems.diagnostics import density_grid, threshold_shape
from problems.lattices import periodic_lattice
from solvers.sph.state import ParticleSet

BULK_VELOCITY = (10.0, 5.0)
"""Uniform velocity of ``square-moving`` (5-10x the sound speeds; 20 box crossings in x
by t = 2)."""
SHAPE_CELLS_PER_SPACING = 2
"""Density-grid cells per light-fluid spacing for the square's shape measure."""


@dataclass(frozen=True)
class SquareProblem(Problem):
    """A dense square in pressure equilibrium (module notes)."""

    name: str = "square"
    dim: int = 2
    gamma: float = 5.0 / 3.0
    t_end: float = 2.0
    pressure: float = 2.5
    rho_in: float = 4.0
    rho_out: float = 1.0
    side: float = 0.5
    bulk_velocity: tuple = (0.0, 0.0)
    threshold: float = 2.5
    default_resolution: int = 48
    output_step = 0.1  # probe cadence (a class attribute, not a parameter)
    source: str = "Saitoh & Makino (2013), ApJ 768, 44, sec. 4.1"
    requires: frozenset = field(default=frozenset({"hydro"}))
    metrics: tuple = ("L1-density", "area", "perimeter", "squareness", "overlap")
    description: str = ("Square test, Saitoh & Makino (2013): density-4 square of side 1/2 "
                        "in density 1, P 2.5, gamma 5/3, periodic unit box, at rest; exact "
                        "answer the initial state; no viscosity. N (a multiple of 4) "
                        "particles per unit length outside, 2N inside.")

    def __post_init__(self):
        validate_common(self)
        positive(self.pressure, "pressure")
        if not (self.rho_in / self.rho_out == 4.0):
            raise ValueError("the equal-mass lattices need rho_in/rho_out = 4 (spacing ratio 2)")
        if self.side != 0.5:
            raise ValueError("the lattice layout needs side = 0.5")
        v = tuple(float(c) for c in self.bulk_velocity)
        if len(v) != 2 or not np.all(np.isfinite(v)):
            raise ValueError("bulk_velocity must be two finite numbers; "
                             f"got {self.bulk_velocity!r}")
        object.__setattr__(self, "bulk_velocity", v)

    @property
    def boundaries(self) -> dict:
        return {"x": "periodic", "y": "periodic"}

    def params(self) -> dict:
        return {"gamma": self.gamma, "pressure": self.pressure, "rho_in": self.rho_in,
                "rho_out": self.rho_out, "side": self.side,
                "bulk_velocity": list(self.bulk_velocity), "threshold": self.threshold,
                "t_end": self.t_end, "source": self.source}

    def initial_state(self, resolution: int, seed: int = 0,
                      positions: np.ndarray | None = None) -> ParticleSet:
        """Two cubic lattices, or two copies of a uniform tile (e.g. a glass).

        ``positions``: N^2 equal-mass positions tiling the periodic unit box
        (the outer fluid keeps those outside the square; the square gets the
        whole tile scaled by 1/2 into it, spacing ratio 2, equal masses).
        The lattices are deterministic (``seed`` is accepted for the interface).
        """
        n = self.check_resolution(resolution)
        validate_seed(seed)
        lo = 0.5 - 0.5 * self.side
        if positions is None:
            tile = periodic_lattice((0.0, 0.0), (1.0, 1.0), (n, n))
        else:
            tile = np.asarray(positions, dtype=float)
            if tile.shape != (n * n, 2) or np.any(tile < 0.0) or np.any(tile >= 1.0):
                raise ValueError(f"positions must be {n * n} points in the unit box")
        outer = tile[~self.inside(tile)]
        inner = lo + self.side * tile  # spacing side/n = 1/(2n)
        pos = np.vstack((outer, inner))
        rho = np.concatenate((np.full(len(outer), self.rho_out), np.full(len(inner), self.rho_in)))
        vel = np.tile(np.array(self.bulk_velocity), (len(pos), 1))
        u = self.pressure / ((self.gamma - 1.0) * rho)
        return particle_set(pos, vel, self.rho_out / n**2, u, rho, box_lo=(0.0, 0.0),
                            box_hi=(1.0, 1.0), periodic=(True, True),
                            boundary=np.zeros(len(pos), dtype=bool))

    def relaxation_start(self, resolution: int, seed: int = 0) -> tuple:
        """(random start of the uniform N^2 tile, target density 1) for a glass."""
        from dataclasses import replace

        from problems.arrangements.glass import random_start

        n = self.check_resolution(resolution)
        tile = periodic_lattice((0.0, 0.0), (1.0, 1.0), (n, n))
        rows = particle_set(tile, np.zeros_like(tile), 1.0 / n**2, np.ones(n * n),
                            np.ones(n * n), box_lo=(0.0, 0.0), box_hi=(1.0, 1.0),
                            periodic=(True, True), boundary=np.zeros(n * n, dtype=bool))
        start = random_start(n * n, (0.0, 0.0), (1.0, 1.0), seed=seed)
        return replace(rows, positions=start), lambda x: np.ones(len(x))

    def check_resolution(self, resolution) -> int:
        """N >= 8 and a multiple of 4 (the square's edges between lattice planes)."""
        return resolution_int(resolution, minimum=8, multiple=4)

    def inside(self, positions, t: float = 0.0) -> np.ndarray:
        """Whether points lie in the (advected) square at time t."""
        x = (np.asarray(positions, dtype=float) - t * np.array(self.bulk_velocity)) % 1.0
        half = 0.5 * self.side
        return np.all(np.abs(x - 0.5) < half, axis=1)

    def reference(self) -> SquareReference:
        return SquareReference(self)

    # -- contact study --------------------------------------------------------------

    def probe_plan(self) -> tuple[np.ndarray, list]:
        t = output_times(self.t_end, self.output_step)
        return t, [0.0, float(t[-1])]

    def probe(self, sim, initial) -> dict:
        """L1 of density against the advected initial state; largest |P - P0|/P0."""
        exact = self.reference()(sim.positions(), sim.time)
        return {"L1_density": float(np.mean(np.abs(sim.rho - exact.density))),
                "max_pressure_deviation": float(np.max(np.abs(sim.pressure - self.pressure))
                                                / self.pressure)}

    def probe_scores(self, times, series, snapshots, kernel, resolution, completed) -> dict:
        """L1(rho) at t = 0, at the end, its time mean and largest value over the
        run; area, perimeter, squareness and overlap (with the exact square) of
        rho > threshold.

        The square oscillates under the spurious surface tension of the density
        formulations (density-energy at N = 64: L1 0.14 at t = 0.25, 0.39 at
        t = 1.25, 0.18 at t = 2), so one snapshot scores a phase of that
        oscillation; the time mean (trapezoidal over the probe times) and the
        largest value score the whole run. Both need a completed run.
        """
        l1 = np.asarray(series.get("L1_density", []), dtype=float)
        t = np.asarray(times, dtype=float)[:len(l1)]
        whole = completed and len(l1) > 1 and t[-1] > t[0]
        out = {"L1_density_t0": float(l1[0]) if len(l1) else math.nan,
               "L1_density_end": float(l1[-1]) if len(l1) else math.nan,
               "L1_density_mean": (float(np.trapezoid(l1, t) / (t[-1] - t[0])) if whole
                                   else math.nan),
               "L1_density_max": float(np.max(l1)) if whole else math.nan}
        shapes = {label: self.shape(snap, kernel, resolution) for label, snap in snapshots.items()}
        end = max(snapshots, key=lambda k: snapshots[k]["time"]) if shapes else None
        for key in ("area", "perimeter", "squareness", "overlap"):
            out[f"{key}_end"] = shapes[end][key] if end and completed else math.nan
        for key in ("squareness", "overlap"):
            out[f"{key}_t0"] = shapes.get("t=0", {}).get(key, math.nan)
        return out

    def shape(self, snap: dict, kernel: str, resolution: int) -> dict:
        """Area, perimeter, squareness and overlap of rho > threshold (the grid
        follows the advection, so the exact region is the square at t = 0)."""
        cells = SHAPE_CELLS_PER_SPACING * resolution
        shift = np.array(self.bulk_velocity) * snap["time"]
        rho = density_grid(snap["positions"] - shift, snap["masses"], snap["h"], kernel, cells)
        centres = (np.arange(cells) + 0.5) / cells
        gx, gy = np.meshgrid(centres, centres, indexing="ij")
        exact = self.inside(np.column_stack((gx.ravel(), gy.ravel()))).reshape(cells, cells)
        return threshold_shape(rho, self.threshold, exact)


class SquareReference:
    """``ref(x, t)``: the advected initial state (density, velocity (x), pressure, u)."""

    def __init__(self, problem: SquareProblem):
        self.problem = problem

    def __call__(self, x, t: float):
        p = self.problem
        x = np.asarray(x, dtype=float)
        inside = p.inside(x, t)
        rho = np.where(inside, p.rho_in, p.rho_out)
        return Fields(density=rho, velocity=np.full(len(x), p.bulk_velocity[0]),
                       pressure=np.full(len(x), p.pressure),
                       internal_energy=p.pressure / ((p.gamma - 1.0) * rho))


def square_catalogue() -> list:
    moving_text = (SquareProblem.description.replace("at rest", "moving with uniform velocity "
                                                    f"{BULK_VELOCITY}")
                   + " Galilean-invariance variant.")
    return [SquareProblem(), SquareProblem(name="square-moving", bulk_velocity=BULK_VELOCITY,
                                           description=moving_text)]
