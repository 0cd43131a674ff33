"""The Riemann-problem family: Sod (1/2/3-d), GADGET-2's 3-d Sod, Toro tests 1-5.

Every problem is a frozen :class:`RiemannProblem`; its fields are the single
definition of its parameters, read by the initial conditions and the reference.

Initial conditions (see :mod:`problems.riemann_tube` for the geometry)
---------------------------------------------------------------------
* Equal-mass particles on lattices whose spacing follows the density ratio
  (cubic by default; ``lattice="bcc"`` in 2-d/3-d); the density is exact on
  both sides. Slabs (2-d/3-d) are periodic in y (and z) and open along x.
* The discontinuity is sharp by default. ``smoothing_width = w > 0`` smooths
  the pressure and the x velocity as 1/2 [1 + tanh((x - x0)/w)] between the
  states; the density (set by the equal-mass lattices) stays sharp, and the
  internal energy is p / ((gamma - 1) rho) from the smoothed p. The reference
  remains the sharp Riemann solution.
* Fixed-state boundary particles fill bands beyond each end of the live region
  (``riemann_tube.BAND_REACH_SPACINGS`` * spacing + |u_end| t_end wide); they are
  excluded from the scores by :meth:`RiemannProblem.score_mask`.
* ``h`` starts at ``h_factor`` (1.2) times the local mean spacing.

Resolution rules
----------------
* ``"left-half"`` (sod, sod-2d, sod-3d, gadget2-sod): N particle layers along x
  in the left half [domain_lo, x0). In 1-d the right half must then hold a
  whole number of particles, N rho_R / rho_L (N/8 for Sod: N a multiple of 8).
  With the bcc lattice (two layers per cell) N must be even.
* ``"densest-per-length"`` (toro-1 ... toro-5, the custom ``riemann`` problem
  and the extreme states): N particles per unit length in the densest initial
  state (in 2-d/3-d slabs: particle layers of spacing 1/N on the denser side).

Refused set-ups
---------------
* A side whose live region (domain part) holds no particle layer at the
  resolution asked for (``check_resolution`` names the smallest N).
* An end time at which a wave has left the domain (the boundary bands hold
  the end states and the scores compare with the infinite tube): the error
  names the time the first wave reaches a domain end.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from problems.base import (
    Problem,
    finite,
    is_int,
    positive,
    resolution_int,
    validate_gamma,
    validate_seed,
    validate_state,
)
from problems.contact.common import output_times
from problems.diagnostics import pressure_blip
from problems.lattices import layers_per_cell, validate_kind
from problems.riemann_states import (
    GADGET2_SOD_LEFT,
    GADGET2_SOD_MACH,
    GADGET2_SOD_RIGHT,
    GADGET2_SOD_T_END,
    SOD,
    TORO_TESTS,
)
from problems.riemann_tube import BAND_REACH_SPACINGS, TubeLayout, build_particles, tube_layout
from reference.riemann import ExactRiemann
from solvers.sph.state import ParticleSet

RESOLUTION_RULES = ("left-half", "densest-per-length")
METRICS = ("L1-density", "L1-velocity", "L1-pressure", "L1-internal_energy")
SHOCK_PHYSICS = frozenset({"hydro", "viscosity"})
H_FACTOR = 1.2
"""Initial smoothing-length guess in units of the local mean spacing."""

GADGET2_SOD_GAMMA = 1.4
"""The gamma at which the exact solver reproduces GADGET-2's Mach 1.48 shock
(M = 1.4809 at gamma = 1.4; gamma = 5/3 would give M = 1.4421)."""

CONTACT_OUTPUT_STEP = 0.025
"""Probe cadence of the contact study (the pressure blip at the Sod contact)."""

SMOOTHING_MAX_FRACTION = 0.05
"""smoothing_width may be at most this fraction of the distance from x0 to the
nearer domain end, so that tanh has saturated (to rounding) at the ends."""


@dataclass(frozen=True)
class RiemannProblem(Problem):
    """A 1-d Riemann problem set up in 1, 2 or 3 dimensions (see module notes).

    Attributes
    ----------
    name, dim, gamma, t_end, description
        As in the catalogue.
    left, right : tuple (rho, u, p)
        Initial states for x < x0 and x >= x0.
    x0 : float
        Interface position.
    domain : (float, float)
        The scored x range; the tube extends beyond it with boundary bands.
    resolution_rule : {"left-half", "densest-per-length"}
    lattice : {"cubic", "bcc"}
    transverse_cells : int
        Slabs only: lattice cells across the periodic width on the sparser side.
    smoothing_width : float
        0 for a sharp interface, else the tanh width (module notes).
    h_factor : float
        Initial h in units of the local mean spacing.
    source : str
        Where the data come from.
    requires : frozenset of str
    metrics : tuple of str
    """

    name: str
    dim: int
    left: tuple
    right: tuple
    gamma: float
    x0: float
    domain: tuple
    t_end: float
    resolution_rule: str
    description: str
    source: str = ""
    lattice: str = "cubic"
    transverse_cells: int = 16
    smoothing_width: float = 0.0
    h_factor: float = H_FACTOR
    requires: frozenset = field(default=SHOCK_PHYSICS)
    metrics: tuple = METRICS

    def __post_init__(self):
        if self.dim not in (1, 2, 3) or isinstance(self.dim, bool):
            raise ValueError(f"{self.name}: dim must be 1, 2 or 3; got {self.dim!r}")
        def _set(name, value):  # frozen: normalise fields once, at construction
            object.__setattr__(self, name, value)

        _set("left", validate_state(self.left, "left"))
        _set("right", validate_state(self.right, "right"))
        _set("gamma", validate_gamma(self.gamma))
        lo, hi = (finite(v, "domain") for v in self.domain)
        _set("domain", (lo, hi))
        _set("x0", finite(self.x0, "x0"))
        if not lo < self.x0 < hi:
            raise ValueError(f"{self.name}: x0 = {self.x0} must lie strictly inside the "
                             f"domain ({lo}, {hi})")
        _set("t_end", positive(self.t_end, "t_end"))
        validate_kind(self.lattice, self.dim)
        if self.resolution_rule not in RESOLUTION_RULES:
            raise ValueError(f"unknown resolution rule {self.resolution_rule!r}; known: "
                             f"{', '.join(RESOLUTION_RULES)}")
        if not is_int(self.transverse_cells) or self.transverse_cells < 1:
            raise ValueError(f"transverse_cells must be an integer >= 1; got "
                             f"{self.transverse_cells!r}")
        width = finite(self.smoothing_width, "smoothing_width")
        limit = SMOOTHING_MAX_FRACTION * min(self.x0 - lo, hi - self.x0)
        if not 0.0 <= width <= limit:
            raise ValueError(f"smoothing_width must be in [0, {limit:g}] (at most "
                             f"{SMOOTHING_MAX_FRACTION} of the distance from x0 to the "
                             f"nearer domain end); got {width}")
        _set("smoothing_width", width)
        _set("h_factor", positive(self.h_factor, "h_factor"))
        exit_time = self.wave_exit_time()
        if self.t_end > exit_time:
            raise ValueError(f"{self.name}: a wave leaves the domain {self.domain} at "
                             f"t = {exit_time:.6g}, before t_end = {self.t_end:g}; shorten "
                             "t_end or widen the domain")

    # -- catalogue interface ------------------------------------------------------

    @property
    def boundaries(self) -> dict:
        """Boundary kind per axis."""
        kinds = {"x": "fixed-state boundary particles beyond each end (open axis)"}
        for axis in "yz"[: self.dim - 1]:
            kinds[axis] = "periodic"
        return kinds

    def params(self) -> dict:
        """Every parameter, JSON-serialisable."""
        return {
            "left": {"rho": self.left[0], "u": self.left[1], "p": self.left[2]},
            "right": {"rho": self.right[0], "u": self.right[1], "p": self.right[2]},
            "gamma": self.gamma,
            "x0": self.x0,
            "domain": list(self.domain),
            "t_end": self.t_end,
            "resolution_rule": self.resolution_rule,
            "lattice": self.lattice,
            "transverse_cells": self.transverse_cells if self.dim > 1 else None,
            "smoothing_width": self.smoothing_width,
            "h_factor": self.h_factor,
            "band_reach_spacings": BAND_REACH_SPACINGS,
            "boundaries": self.boundaries,
            "source": self.source,
        }

    # -- initial conditions ---------------------------------------------------------

    def layout(self, resolution: int) -> TubeLayout:
        """The :class:`~problems.riemann_tube.TubeLayout` at ``resolution``."""
        n = resolution_int(resolution)
        lo, hi = self.domain
        if self.resolution_rule == "left-half":
            if self.dim > 1 and n % layers_per_cell(self.lattice, self.dim):
                raise ValueError(f"{self.name}: resolution must be even with the bcc "
                                 f"lattice (two particle layers per cell); got {n}")
            dx_left = (self.x0 - lo) / n
        else:  # layers of spacing 1/N on the denser side
            ratio = max(self.left[0], self.right[0]) / self.left[0]
            dx_left = ratio ** (1.0 / self.dim) / n
        layout = tube_layout(dim=self.dim, left=self.left, right=self.right, x0=self.x0,
                             domain=self.domain, t_end=self.t_end, dx_left=dx_left,
                             kind=self.lattice, transverse_cells=self.transverse_cells)
        if self.resolution_rule == "left-half" and self.dim == 1:
            right_count = (hi - self.x0) / layout.right.cell[0]
            if abs(right_count - round(right_count)) > 1e-9 * right_count:
                per = self.right[0] / self.left[0]
                raise ValueError(
                    f"{self.name}: resolution {n} puts {right_count:g} particles in the "
                    f"right half; it must be a whole number, i.e. N * {per:g} an integer "
                    f"(N a multiple of {round(1 / per)} when that is whole)")
        for side, width in ((layout.left, self.x0 - lo), (layout.right, hi - self.x0)):
            layer = side.cell[0] / layers_per_cell(self.lattice, self.dim)
            if width < layer:
                which = "left" if side is layout.left else "right"
                raise ValueError(
                    f"{self.name}: the {which} side holds no whole particle layer at "
                    f"resolution {n} (layer spacing {layer:.3g} > its domain width "
                    f"{width:.3g}); "
                    f"use N >= {math.ceil(n * layer / width)}")
        return layout

    def check_resolution(self, resolution) -> int:
        """The resolution if the tube can be laid out at it (see :meth:`layout`)."""
        self.layout(resolution)
        return int(resolution)

    def initial_state(self, resolution: int, seed: int = 0) -> ParticleSet:
        """The initial :class:`~solvers.sph.state.ParticleSet` (validated).

        ``seed`` is accepted for the catalogue interface; lattice initial
        conditions are deterministic and do not use it.
        """
        validate_seed(seed)
        return build_particles(self.layout(resolution), gamma=self.gamma,
                               smoothing_width=self.smoothing_width, h_factor=self.h_factor)

    # -- reference and scoring ------------------------------------------------------

    def exact_solver(self) -> ExactRiemann:
        """The exact Riemann solver of this problem's data."""
        return ExactRiemann(left=self.left, right=self.right, gamma=self.gamma, x0=self.x0)

    def reference(self) -> RiemannReference:
        """``ref(x, t)`` with fields density, velocity (x), pressure, internal_energy."""
        return RiemannReference(self.exact_solver())

    def exact_profile(self, t: float, points: int) -> tuple:
        """The exact solution at ``points`` evenly spaced x in the domain."""
        x = np.linspace(self.domain[0], self.domain[1], points)
        return "x", x, self.reference()(x, t)

    def score_mask(self, positions, boundary, t: float | None = None) -> np.ndarray:
        """True for the particles that are scored: live particles inside the domain.

        ``positions`` is (N, dim) or (N,) (x only); ``t`` is not needed (the
        domain is fixed in space) and is accepted for a uniform interface.
        """
        pos = np.asarray(positions, dtype=float)
        x = pos[:, 0] if pos.ndim == 2 else pos
        boundary = np.asarray(boundary, dtype=bool)
        if boundary.shape != x.shape:
            raise ValueError(f"boundary mask has shape {boundary.shape}, expected {x.shape}")
        lo, hi = self.domain
        return (~boundary) & (x >= lo) & (x < hi)

    def wave_exit_time(self) -> float:
        """When the first wave head reaches a domain end (inf if none moves out)."""
        solver = _exact_solver(self)
        lo, hi = self.domain
        times = [math.inf]
        for wave, state, room, sign in ((solver.left_wave, self.left, self.x0 - lo, -1.0),
                                        (solver.right_wave, self.right, hi - self.x0, 1.0)):
            if not solver.vacuum and abs(solver.p_star - state[2]) <= 1e-12 * state[2]:
                continue  # a wave of zero strength (e.g. a contact in pressure balance)
            outward = sign * wave.head_speed
            if outward > 0.0:
                times.append(room / outward)
        return min(times)

    def waves_inside_domain(self, t: float | None = None) -> bool:
        """Whether no wave has left the domain by ``t`` (default t_end)."""
        t = self.t_end if t is None else positive(t, "t")
        solver = self.exact_solver()
        lo, hi = self.domain
        return (self.x0 + solver.left_wave.head_speed * t >= lo
                and self.x0 + solver.right_wave.head_speed * t <= hi)


    def boundary_work(self, particles, t: float) -> tuple[np.ndarray, float]:
        """Exact change of momentum and energy of the live particles by time t.

        The live particles form a Lagrangian slab whose ends stay in the uniform
        end states while no wave reaches them, so d(momentum)/dt = (p_L - p_R) A
        and dE/dt = (p_L u_L - p_R u_R) A with A the cross-section.
        """
        (_, ul, pl), (_, ur, pr) = self.left, self.right
        widths = (particles.box_hi - particles.box_lo)[1:]
        area = float(np.prod(widths)) if widths.size else 1.0
        dp = np.zeros(particles.dim)
        dp[0] = (pl - pr) * area * t
        return dp, (pl * ul - pr * ur) * area * t

    # -- contact study: the pressure blip at the contact ------------------------------

    def probe_plan(self) -> tuple[np.ndarray, list]:
        t = output_times(self.t_end, CONTACT_OUTPUT_STEP)
        return t, [0.0, float(t[-1])]

    def probe(self, sim, initial) -> dict:
        """max |P - P*|/P* within 3 h of the exact contact (NaN before t > 0)."""
        solver = _exact_solver(self)
        x = sim.positions()[:, 0]
        live = self.score_mask(x, initial.boundary, sim.time)
        x_c = self.x0 + solver.u_star * sim.time
        if sim.time == 0.0:
            return {"blip": math.nan, "contact": x_c}
        return {"blip": pressure_blip(x[live], sim.pressure[live], sim.h[live], x_c,
                                      solver.p_star), "contact": x_c}

    def probe_scores(self, times, series, snapshots, kernel, resolution, completed) -> dict:
        """The blip at t_end, and the largest once the waves have left the contact.

        Before t_end/2 the star region is only a few smoothing lengths wide.
        """
        t = np.asarray(times, dtype=float)
        values = np.asarray(series.get("blip", np.full(t.size, np.nan)), dtype=float)
        late = np.where(t >= 0.5 * self.t_end, values, np.nan)
        return {"blip_end": float(values[-1]) if values.size else math.nan,
                "blip_max": float(np.nanmax(late)) if np.isfinite(late).any() else math.nan}


def _exact_solver(problem: RiemannProblem) -> ExactRiemann:
    return _cached_solver(problem.left, problem.right, problem.gamma, problem.x0)


@functools.lru_cache(maxsize=64)
def _cached_solver(left, right, gamma, x0) -> ExactRiemann:
    return ExactRiemann(left=left, right=right, gamma=gamma, x0=x0)


class RiemannReference:
    """The exact solution of a problem as a callable ``ref(x, t)``.

    ``x`` is an array of positions, (N,) or (N, dim) (only the x column is
    used); the result has arrays ``density``, ``velocity`` (the x component;
    the transverse components are zero), ``pressure``, ``internal_energy``.
    """

    def __init__(self, solver: ExactRiemann):
        self.solver = solver

    def __call__(self, x, t: float):
        x = np.asarray(x, dtype=float)
        if x.ndim == 2:
            x = x[:, 0]
        return self.solver(x, t)


def _catalogue() -> dict[str, RiemannProblem]:
    sod = dict(left=SOD.left, right=SOD.right, gamma=SOD.gamma, x0=SOD.x0,
               domain=SOD.domain, t_end=SOD.t_end, resolution_rule="left-half",
               source=SOD.source)
    sod_text = ("Sod shock tube, gamma 1.4, rho/P 1/1 | 0.125/0.1 at rest, x in "
                "[-0.5, 0.5], interface 0, t = 0.2. N = particle layers in the left half")
    problems = [
        RiemannProblem("sod", 1, description=sod_text + "; the right half gets N/8 "
                       "(N a multiple of 8).", **sod),
        RiemannProblem("sod-2d", 2, transverse_cells=12, description=sod_text +
                       "; 2-d slab periodic in y, cubic lattices, 12 cells across y on "
                       "the right, 34 on the left.", **sod),
        RiemannProblem("sod-3d", 3, transverse_cells=10, description=sod_text +
                       "; 3-d slab periodic in y, z, cubic lattices (spacing ratio 2, "
                       "isotropic), 10 cells across on the right, 20 on the left.", **sod),
        RiemannProblem(
            "gadget2-sod", 3, left=GADGET2_SOD_LEFT, right=GADGET2_SOD_RIGHT,
            gamma=GADGET2_SOD_GAMMA, x0=0.0, domain=(-10.0, 10.0), t_end=GADGET2_SOD_T_END,
            resolution_rule="left-half", transverse_cells=17,
            source="Springel (2005), GADGET-2 paper, sec. 6",
            description=(
                "GADGET-2 3-d Sod: rho/P 1/1 | 0.25/0.1795 at rest, x in [-10, 10], "
                "t = 5. gamma = 1.4 reproduces the paper's Mach "
                f"{GADGET2_SOD_MACH} shock (exact solver: M = 1.4809; gamma = 5/3 "
                "gives 1.4421). 3-d slab periodic in y, z, cubic lattices, 17 cells "
                "across on the right, 27 on the left (17 * 4^(1/3) = 26.99: cells "
                "within 0.1 % of cubic); N = particle layers in the left "
                "half.")),
    ]
    for k, data in TORO_TESTS.items():
        problems.append(RiemannProblem(
            f"toro-{k}", 1, left=data.left, right=data.right, gamma=data.gamma,
            x0=data.x0, domain=data.domain, t_end=data.t_end,
            resolution_rule="densest-per-length", source=data.source,
            description=(f"{data.source}: x in [0, 1], interface 0.5, t = {data.t_end}. "
                         "N = particles per unit length in the densest initial state.")))
    return {p.name: p for p in problems}


PROBLEMS: dict[str, RiemannProblem] = _catalogue()
