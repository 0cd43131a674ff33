"""The one SPH run path: every command that runs an SPH scene goes through here.

``run``, ``report``, ``converge``, ``work-precision`` and ``contact`` all call
:func:`run_scene`. It assembles only the physics the problem requires (see
``AVAILABLE_PHYSICS``), warms the compiled loops up first so that JIT time
is measured apart from the run, ends a blow-up with a named status instead
of a crash, and keeps what was computed: the final state is finalised and
returned whatever the status.

With ``probe=True`` the run stops at each time of ``problem.probe_plan()``
(``SPHSimulation.run`` lands on it exactly) and records the scalars of
``problem.probe``; at snapshot times it finalises the state (densities at the
kicked state) and keeps a copy of the particle fields. The wall time counts
set-up, stepping and finalising, never the probes nor the warm-up.
"""

from __future__ import annotations

import copy
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from reports.scoring import conservation
from solvers.sph.scheme import SchemeConfig
from solvers.sph.simulation import OK, SPHSimulation
from solvers.sph.state import ParticleSet

# Physics modules this runner can assemble: "viscosity" switches the
# artificial viscosity on, "gravity" builds a uniform external field from the
# problem's ``gravity`` vector. Nothing else is ever built.
AVAILABLE_PHYSICS = frozenset({"hydro", "viscosity", "gravity"})

SHORT_RUN_SECONDS = 1.0
MAX_REPEATS = 3
"""With ``repeat_short``, a run shorter than SHORT_RUN_SECONDS is repeated up to
MAX_REPEATS times in all and the least disturbed (minimum) wall time kept."""


@dataclass
class SceneRun:
    """What one run of a scene produced.

    ``times``, ``series`` and ``snapshots`` are filled by probed runs only
    (``series[name][i]`` is recorded at ``times[i]``; ``snapshots[label]``
    holds the particle fields, ``label = "t=<time>"``).
    """

    sim: SPHSimulation
    particles: ParticleSet
    scheme: SchemeConfig
    status: str
    conservation: dict
    wall_seconds: float
    compile_seconds: float = 0.0
    repeats: int = 1
    times: list = field(default_factory=list)
    series: dict = field(default_factory=dict)
    snapshots: dict = field(default_factory=dict)

    @property
    def message(self) -> str:
        """Where and why a failed run stopped ("" when it is ``ok``)."""
        if self.status == OK:
            return ""
        return f"stopped at t = {self.sim.time:.4g} after {self.sim.steps} steps: {self.status}"


def scheme_for(problem, formulation: str, kernel: str, **overrides) -> SchemeConfig:
    """The scheme a problem requires: viscosity only where it asks for it.

    ``formulation`` and ``kernel`` are validated here, by ``SchemeConfig``.
    """
    missing = set(problem.requires) - AVAILABLE_PHYSICS
    if missing:
        raise ValueError(f"problem {problem.name!r} requires physics not available in "
                         f"this runner: {', '.join(sorted(missing))}")
    options = {"viscosity": "viscosity" in problem.requires}
    options.update(overrides)
    return SchemeConfig(formulation=formulation, kernel=kernel, **options)


def simulation_class(scheme: SchemeConfig) -> type:
    """The stepper of a scheme: global steps, or block steps when it asks for them."""
    if scheme.block_steps is None:
        return SPHSimulation
    from solvers.sph.block_steps import BlockStepSimulation

    return BlockStepSimulation


def build_simulation(problem, particles: ParticleSet, scheme: SchemeConfig) -> SPHSimulation:
    """The simulation of a scene, with only the modules the problem requires."""
    gravity = None
    if "gravity" in problem.requires:
        gravity = problem.gravity
        if gravity is None:
            raise ValueError(f"problem {problem.name!r} requires gravity but defines no "
                             "gravity vector")
    return simulation_class(scheme)(particles, scheme, problem.gamma, gravity=gravity)


def warm_up(scheme: SchemeConfig, dim: int, gamma: float) -> float:
    """Compile (or load from cache) every loop on a small periodic lattice.

    The lattice is large enough for any kernel and eta (the box holds two
    pair-list radii with a margin).

    All formulations, kernels and dimensions share one compiled
    specialisation, so this costs compile time once per process.
    Returns the seconds spent.
    """
    t0 = time.perf_counter()
    # The period must exceed twice the list radius, also after the solver
    # widens the list once (1.5x): wide kernels at large eta need more sites.
    reach = (1.0 + scheme.skin) * scheme.kernel_spec.support * scheme.resolved_eta(dim)
    side = max({1: 24, 2: 10, 3: 8}[dim], int(np.ceil(3.2 * reach)))
    grid = (np.indices((side,) * dim).reshape(dim, -1).T + 0.5) / side
    rng = np.random.default_rng(0)
    n = grid.shape[0]
    particles = ParticleSet(
        positions=grid, velocities=0.01 * rng.standard_normal((n, dim)),
        masses=np.full(n, 1.0 / n), internal_energy=np.ones(n),
        h=np.full(n, scheme.resolved_eta(dim) / side),  # the lattice's own h: no growth
        box_lo=np.zeros(dim), box_hi=np.ones(dim),
        periodic=np.ones(dim, dtype=bool), boundary=np.zeros(n, dtype=bool))
    sim = SPHSimulation(particles, scheme, gamma)
    sim.run(t_end=2.0 * sim.dt if sim.initialise() == OK and sim.dt > 0 else 1e-3,
            max_steps=2)
    sim.rebuild_pair_list()  # a rebuild's one-scan build (runs rebuild within steps)
    sim.finalise()
    if scheme.block_steps is not None:  # the block-step loops too
        block = simulation_class(scheme)(particles, scheme, gamma)
        block.run(t_end=1e-3, max_steps=2)
    return time.perf_counter() - t0


def _fields(sim: SPHSimulation) -> dict:
    return {"time": float(sim.time), "positions": sim.positions().copy(),
            "velocities": sim.velocities().copy(), "density": sim.rho.copy(),
            "pressure": sim.pressure.copy(), "h": sim.h.copy(), "masses": sim.mass.copy()}


def _is_snapshot(t: float, snapshot_times) -> bool:
    return any(abs(t - s) <= 1e-12 * max(1.0, s) for s in snapshot_times)


def simulate(problem, particles: ParticleSet, scheme: SchemeConfig,
             probe: bool = False, max_steps: int | None = None) -> SceneRun:
    """Run a scene to the problem's end time and finalise it (module notes).

    ``max_steps`` (default: the stepper's) ends a run that needs more steps
    with the status ``max-steps`` instead of letting it run on.
    """
    if probe and scheme.block_steps is not None:
        raise ValueError("block time steps run to t_end only; probed (time-series) runs "
                         "use the global step")
    limit = {} if max_steps is None else {"max_steps": int(max_steps)}
    clock = time.perf_counter()
    sim = build_simulation(problem, particles, scheme)
    status = sim.initialise()
    live = ~particles.boundary
    start = sim.totals(live)
    run = SceneRun(sim, particles, scheme, status, {}, 0.0)
    if not probe:
        if status == OK:
            status = sim.run(problem.t_end, **limit).status
        final = sim.finalise()
        status = final if status == OK else status
        wall = time.perf_counter() - clock
    else:
        wall = time.perf_counter() - clock
        times, snapshot_times = problem.probe_plan()
        for t in times:
            if status != OK:
                break
            if t > sim.time:
                clock = time.perf_counter()
                status = sim.run(float(t), **limit).status
                wall += time.perf_counter() - clock
            if status != OK:
                break
            run.times.append(float(sim.time))
            for name, value in problem.probe(sim, particles).items():
                run.series.setdefault(name, []).append(float(value))
            if _is_snapshot(t, snapshot_times):
                clock = time.perf_counter()
                status = sim.finalise()
                wall += time.perf_counter() - clock
                run.snapshots[f"t={t:g}"] = _fields(sim)
    run.status = status
    run.wall_seconds = wall
    run.conservation = conservation(sim, live, start, problem, particles)
    return run


def run_scene(problem, scheme: SchemeConfig, resolution: int, *, probe: bool = False,
              repeat_short: bool = False, max_steps: int | None = None,
              particles: ParticleSet | None = None) -> SceneRun:
    """Warm up, build the initial state at ``resolution`` and run it (module notes).

    ``particles``: a prebuilt initial state (e.g. the scene on a relaxed
    glass, :mod:`reports.contact.arrangements`) instead of
    ``problem.initial_state(resolution)``; a repeat re-runs a copy of it.
    """
    given = particles
    particles = problem.initial_state(resolution) if given is None else copy.deepcopy(given)
    compile_seconds = warm_up(scheme, particles.dim, problem.gamma)
    run = simulate(problem, particles, scheme, probe=probe, max_steps=max_steps)
    walls = [run.wall_seconds]
    while repeat_short and min(walls) < SHORT_RUN_SECONDS and len(walls) < MAX_REPEATS:
        again = problem.initial_state(resolution) if given is None else copy.deepcopy(given)
        walls.append(simulate(problem, again, scheme, probe=probe,
                              max_steps=max_steps).wall_seconds)
    run.wall_seconds = min(walls)
    run.repeats = len(walls)
    run.compile_seconds = compile_seconds
    return run


@dataclass
class RunResult:
    """Everything ``hydroverify run`` reports (``as_json`` gives its JSON object)."""

    problem: str
    formulation: str
    kernel: str
    resolution: int
    n_particles: int
    steps: int
    wall_seconds: float
    compile_seconds: float
    status: str
    errors: dict
    conservation: dict
    t_end: float
    time_reached: float
    h_failures: int
    list_rebuilds: int
    scheme: dict = field(default_factory=dict)
    probes: dict = field(default_factory=dict)
    snapshot: str | None = None
    force_evaluations: int = 0
    acceptance: dict = field(default_factory=dict)
    verdict: str = ""

    def as_json(self) -> dict:
        """A JSON-serialisable dict of every field."""
        return asdict(self)


def run_case(problem, formulation: str = "density-energy", resolution: int = 100,
             kernel: str = "cubic-spline", t_end: float | None = None,
             snapshot_dir: str | Path | None = None, versions: dict | None = None,
             **scheme_overrides) -> RunResult:
    """Run and score one case (the API behind ``hydroverify run``).

    Parameters
    ----------
    problem : Problem or str
        A catalogue problem (``problems.get_problem``, or its name) that
        requires ``hydro``.
    formulation, kernel : str
        Registry names.
    resolution : int
        The problem's resolution parameter.
    t_end : float or None
        Overrides the problem's end time.
    snapshot_dir : path or None
        Where to write the final HDF5 snapshot (None: no file).
    versions : dict or None
        Recorded in the snapshot.
    **scheme_overrides
        Fields of :class:`SchemeConfig` (eta, alpha, courant, ...).

    Returns
    -------
    RunResult
        ``probes`` holds the problem's own diagnostics of the final state
        (``problem.probe``: the Kelvin-Helmholtz mode amplitude).

    Raises
    ------
    ValueError
        For an unknown problem or option, a bad resolution, or a run that
        would not fit in memory (:mod:`reports.resources`), before any work.
    """
    from reports.resources import check_sph_memory
    from reports.scoring import (
        acceptance,
        l1_only,
        probe_values,
        problem_scores,
        sph_errors,
        verdict,
    )
    from solvers.sph.block_steps import force_evaluations

    problem = _problem(problem)
    _check_overrides(scheme_overrides, ("formulation", "kernel"))
    if t_end is not None:
        problem = problem.with_t_end(t_end)
    check_sph_memory(problem, resolution)  # an estimate: initial_state checks the resolution
    scheme = scheme_for(problem, formulation, kernel, **scheme_overrides)
    run = run_scene(problem, scheme, resolution)
    sim = run.sim
    errors = l1_only(sph_errors(problem, sim, run.particles.boundary))
    errors.update(problem_scores(problem, sim, run.particles.boundary))
    check = acceptance(problem, errors, run.conservation)
    result = RunResult(
        problem=problem.name, formulation=formulation, kernel=kernel,
        resolution=int(resolution), n_particles=sim.n, steps=sim.steps,
        wall_seconds=run.wall_seconds, compile_seconds=run.compile_seconds,
        status=run.status, errors=errors,
        conservation=run.conservation, t_end=float(problem.t_end),
        time_reached=float(sim.time), h_failures=sim.h_failures,
        list_rebuilds=sim.list_rebuilds, scheme=scheme.as_dict(),
        probes=probe_values(problem, sim, run.particles),
        force_evaluations=force_evaluations(sim), acceptance=check,
        verdict=verdict(run.status, check))
    if snapshot_dir is not None:
        result.snapshot = _write_snapshot(snapshot_dir, problem, run, result, versions or {})
    return result


def _write_snapshot(snapshot_dir, problem, run, result, versions) -> str:
    """Write the snapshot; if ``snapshot_dir`` fails, into a fallback folder, and say so."""
    import tempfile
    import warnings

    from reports import HydroverifyWarning
    from reports.store.snapshot import write_run_snapshot

    try:
        return write_run_snapshot(snapshot_dir, problem, run, result.as_json(), versions)
    except OSError as exc:
        fallback = Path(tempfile.gettempdir()) / "hydroverify-rescue"
        path = write_run_snapshot(fallback, problem, run, result.as_json(), versions)
        warnings.warn(f"could not write the snapshot to {snapshot_dir} "
                      f"({exc.strerror or exc}); wrote {path} instead", HydroverifyWarning,
                      stacklevel=3)
        return path


def _problem(problem):
    """A Problem from a Problem or a catalogue name (ValueError otherwise)."""
    from problems import get_problem
    from problems.base import Problem

    if isinstance(problem, str):
        problem = get_problem(problem)
    if not isinstance(problem, Problem):
        raise ValueError(f"problem must be a catalogue Problem or its name; got "
                         f"{type(problem).__name__}")
    if not problem.is_particle_problem:
        raise ValueError(f"problem {problem.name!r} is not an SPH problem (requires "
                         f"{', '.join(sorted(problem.requires))})")
    return problem


def _check_overrides(overrides: dict, taken: tuple) -> None:
    """Scheme overrides must be SchemeConfig fields not given by name already."""
    from dataclasses import fields

    allowed = sorted(f.name for f in fields(SchemeConfig) if f.name not in taken)
    unknown = sorted(set(overrides) - set(allowed))
    if unknown:
        raise ValueError(f"unknown option(s) {', '.join(unknown)} for run_case; allowed: "
                         f"problem, formulation, resolution, kernel, t_end, snapshot_dir, "
                         f"versions and the scheme options {', '.join(allowed)}")
