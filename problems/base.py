"""The ``Problem`` protocol every catalogue entry follows, and its shared validation.

Every problem is a frozen dataclass deriving from :class:`Problem`. The
protocol has two parts:

* **Required** (each family defines them): ``name``, ``dim``, ``gamma``
  (None for elliptic problems), ``t_end`` (None for elliptic problems),
  ``requires`` (a frozenset of physics names such as ``{"hydro",
  "viscosity"}`` or ``{"elliptic"}``), ``description``, ``params()`` (a
  JSON-serialisable dict) and the way to build a discrete instance:
  ``initial_state(resolution, seed=0)`` for particle problems,
  ``build(n)`` for grid problems.
* **Optional capabilities**, methods and attributes with defaults here, so
  that callers ask the problem instead of probing it with ``getattr``:
  ``default_resolution``, ``check_resolution()``, ``gravity``, ``reference()``,
  ``exact_profile()``,
  ``score_mask()``, ``velocity_component()`` (the scored velocity: x by
  default, radial or azimuthal for the radial scenes), ``scores()``
  (problem-specific scalar errors such as a shock radius), ``acceptance()``
  (the stated error bounds of a stability case),
  ``boundary_work()`` (exact momentum/energy input through the boundaries),
  ``linear_growth()``, the contact-study hooks ``probe_plan()``,
  ``probe()`` and ``probe_scores()``, and for grid problems
  ``constant_coefficient`` (grid problems also carry a ``solve_options``
  field: options every solve needs, e.g. ``remove_mean``).

Shared validation (one definition each): :func:`resolution_int`,
:func:`finite`, :func:`positive`, :func:`validate_seed`,
:func:`validate_common` (t_end and gamma), :func:`replace_options`.
Primitive states (rho, u, p) and gamma are validated by
``reference.riemann_star`` (the exact solver needs the same checks), re-exported
here as :func:`validate_state` and :func:`validate_gamma`.
"""

from __future__ import annotations

import dataclasses
import math
from numbers import Integral, Real

import numpy as np

from reference.riemann_star import validate_gamma, validate_state

__all__ = ["Problem", "resolution_int", "finite", "positive", "validate_seed",
           "validate_common", "replace_options", "validate_state", "validate_gamma",
           "is_int"]


def is_int(value) -> bool:
    """Whether ``value`` is an integer (bool excluded)."""
    return isinstance(value, Integral) and not isinstance(value, bool)


def resolution_int(resolution, minimum: int = 1, multiple: int = 1) -> int:
    """``resolution`` as an int >= ``minimum`` and a multiple of ``multiple``.

    Raises
    ------
    ValueError
        Naming what is allowed.
    """
    if not is_int(resolution) or resolution < minimum or resolution % multiple:
        extra = f" and a multiple of {multiple}" if multiple > 1 else ""
        raise ValueError(f"resolution must be an integer >= {minimum}{extra}; "
                         f"got {resolution!r}")
    return int(resolution)


def finite(value, what: str) -> float:
    """``value`` as a finite float, else ValueError naming ``what``."""
    if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(value):
        raise ValueError(f"{what} must be a finite real number; got {value!r}")
    return float(value)


def positive(value, what: str, allow_zero: bool = False) -> float:
    """``value`` as a finite float > 0 (>= 0 with ``allow_zero``), else ValueError."""
    ok = isinstance(value, Real) and not isinstance(value, bool) and math.isfinite(value)
    if not ok or value < 0 or (value == 0 and not allow_zero):
        raise ValueError(f"{what} must be a finite number {'>=' if allow_zero else '>'} 0; "
                         f"got {value!r}")
    return float(value)


def validate_seed(seed) -> None:
    """A random seed must be an integer."""
    if not is_int(seed):
        raise ValueError(f"seed must be an integer; got {seed!r}")


def validate_common(problem) -> None:
    """t_end > 0 and gamma > 1, or ValueError naming the problem."""
    positive(problem.t_end, f"{problem.name}: t_end")
    if not (isinstance(problem.gamma, Real) and problem.gamma > 1.0):
        raise ValueError(f"{problem.name}: gamma must be > 1; got {problem.gamma!r}")


def replace_options(problem, changes: dict) -> Problem:
    """A validated copy with some fields changed; unknown names are refused."""
    known = {f.name for f in dataclasses.fields(problem)}
    unknown = sorted(set(changes) - known)
    if unknown:
        raise ValueError(f"unknown option(s) {unknown} for {problem.name}; known: "
                         f"{', '.join(sorted(known))}")
    return dataclasses.replace(problem, **changes)


class Problem:
    """Defaults of the optional capabilities (module notes); no fields of its own."""

    # Plain class attributes, not annotations: a dataclass would take an
    # annotated base attribute as a default for the subclass field.
    default_resolution = None  # the resolution ``run`` uses when none is given

    @property
    def gravity(self) -> tuple | None:
        """A uniform external acceleration (length ``dim``), or None."""
        return None

    @property
    def is_particle_problem(self) -> bool:
        """Whether the problem is run by SPH (it requires ``hydro``)."""
        return "hydro" in self.requires

    @property
    def is_grid_problem(self) -> bool:
        """Whether the problem is solved on a grid (it requires ``elliptic``)."""
        return "elliptic" in self.requires

    def check_resolution(self, resolution) -> int:
        """The resolution as an int if this problem can be set up at it, else ValueError.

        Cheap (no particles are built); ``initial_state`` applies the same rule.
        """
        return resolution_int(resolution)

    def reference(self) -> object | None:
        """The exact solution ``ref(x, t)`` (or ``ref(*x)`` on grids), or None."""
        return None

    def with_options(self, **changes) -> Problem:
        """A validated copy with some fields changed."""
        return replace_options(self, changes)

    def with_t_end(self, t_end: float) -> Problem:
        """A copy with another end time (> 0, finite)."""
        return self.with_options(t_end=positive(t_end, "t_end"))

    def score_mask(self, positions, boundary, t: float | None = None) -> np.ndarray:
        """True for the particles that are scored (default: all but boundary ones)."""
        return ~np.asarray(boundary, dtype=bool)

    def velocity_component(self, positions, velocities) -> np.ndarray:
        """The scored velocity of each particle: its x component by default.

        ``positions`` and ``velocities`` are (N, dim); radial scenes return the
        radial (or azimuthal) component that their ``reference()`` gives.
        """
        return np.asarray(velocities, dtype=float)[:, 0]

    def scores(self, state: dict, boundary, t: float) -> dict:
        """Problem-specific scalar errors of a final state (default: none).

        ``state`` holds ``positions``, ``velocities`` (N, dim), ``density``,
        ``pressure``, ``internal_energy``, ``h`` and ``masses``; the result maps
        a score name (e.g. ``shock_radius``, a signed relative error) to a
        float (NaN when the measured thing is absent).
        """
        return {}

    def acceptance(self) -> dict:
        """Stated error bounds ``{score: bound}`` a correct run must meet (default: none).

        A score is an ``errors`` entry of the run: a field name (its L1
        error) or a :meth:`scores` name; the bound applies to its absolute
        value.
        """
        return {}

    def boundary_work(self, particles, t: float) -> tuple[np.ndarray, float]:
        """Exact (momentum, energy) put into the live particles by time ``t``.

        Zero by default: a closed or periodic scene conserves both.
        """
        return np.zeros(particles.dim), 0.0

    def exact_profile(self, t: float, points: int) -> tuple | None:
        """(axis name, coordinates, fields) of the exact solution along one coordinate.

        None by default (no reference, or one that depends on more than one
        coordinate). The axis is ``"x"`` for the tubes and ``"r"`` for the
        radial scenes (whose velocity is then the radial or azimuthal
        component). ``fields`` has arrays ``density``, ``velocity``,
        ``pressure``, ``internal_energy``.
        """
        return None

    def linear_growth(self, compressible: bool = True) -> object | None:
        """Linear-theory growth of a seeded mode, or None (no instability)."""
        return None

    # -- contact-study hooks: time series recorded during a run ------------------

    def probe_plan(self) -> tuple[np.ndarray, list]:
        """(output times, snapshot times) of a time-series run.

        Default: the end time only, with a snapshot at t = 0 and at the end.
        """
        return np.array([0.0, float(self.t_end)]), [0.0, float(self.t_end)]

    def probe(self, sim, initial) -> dict:
        """Scalars recorded at an output time from a running simulation.

        ``sim`` is a :class:`solvers.sph.SPHSimulation`, ``initial`` the
        initial :class:`~solvers.sph.ParticleSet`. Default: none.
        """
        return {}

    def probe_scores(self, times, series: dict, snapshots: dict, kernel: str,
                     resolution: int, completed: bool) -> dict:
        """Scores of one time-series run from its records. Default: none."""
        return {}

    # -- grid problems ------------------------------------------------------------

    @property
    def constant_coefficient(self) -> bool:
        """Whether the operator is the plain Laplacian (k = 1)."""
        return True
