"""SPH step cost: the measurement behind the benchmarks and the report's performance section.

The scene is the issue-10 benchmark: a jittered periodic lattice (jitter 5 %
of the spacing) with random velocities of 0.1 and u = 1, gamma = 5/3, the
pressure-entropy formulation with viscosity and the Balsara switch. The cost
is a mean over ``steps`` steps after one warm step, so it includes the steps
that rebuild (and re-sort) the pair list. Two clocks are kept: the calling
thread's CPU time (``time.thread_time``, little disturbed by other load on a
shared machine; meaningful for one thread) and wall time (the only one that
shows what threads gain). Compilation is never timed here: call
:func:`warm` first.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

GAMMA = 5.0 / 3.0
FORMULATION = "pressure-entropy"
# (dim, kernel, eta): the configurations the targets name.
CONFIGS = ((2, "cubic-spline", 1.2), (2, "wendland-c6", 2.0), (3, "cubic-spline", 1.2),
           (3, "wendland-c6", 2.0))
# The report's quick sweep: small and cheap (a few seconds on 2 cores).
QUICK_SIDES = {2: (64, 128, 256), 3: (16, 24, 32)}


@dataclass
class StepCost:
    """One measured configuration (``us_*`` are per particle per step)."""

    dim: int
    kernel: str
    eta: float
    n: int
    threads: int
    steps: int
    us_cpu: float
    us_wall: float
    neighbours: float
    ns_per_neighbour_cpu: float
    ns_per_neighbour_wall: float
    rebuilds: int
    list_entries: float
    h_evaluations: float
    load_average: float

    def as_dict(self) -> dict:
        """A JSON-serialisable dict of the fields."""
        return asdict(self)


def lattice_scene(dim: int, side: int, seed: int = 1):
    """The benchmark's particle set: ``side**dim`` particles in the unit box."""
    from solvers.sph.state import ParticleSet

    rng = np.random.default_rng(seed)
    grid = (np.indices((side,) * dim).reshape(dim, -1).T + 0.5) / side
    grid = (grid + 0.05 / side * rng.standard_normal(grid.shape)) % 1.0
    n = grid.shape[0]
    return ParticleSet(grid, 0.1 * rng.standard_normal((n, dim)), np.full(n, 1.0 / n),
                       np.ones(n), np.full(n, 1.2 / side), np.zeros(dim), np.ones(dim),
                       np.ones(dim, dtype=bool), np.zeros(n, dtype=bool))


def _scheme(kernel: str, eta: float):
    from solvers.sph.scheme import SchemeConfig

    return SchemeConfig(formulation=FORMULATION, kernel=kernel, eta=eta)


def warm(dim: int = 2) -> float:
    """Compile (or load) the loops once; returns the seconds it took."""
    from reports.runners.sph import warm_up

    return warm_up(_scheme("cubic-spline", 1.2), dim, GAMMA)


def measure(dim: int, side: int, kernel: str = "cubic-spline", eta: float = 1.2,
            threads: int = 1, steps: int = 10, serial_below: int | None = None) -> StepCost:
    """Mean cost of ``steps`` steps on ``threads`` numba threads.

    ``serial_below`` overrides the stepper's serial threshold (None keeps it;
    0 forces the threads on every size).
    """
    import numba

    from solvers.sph.simulation import SPHSimulation

    before = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        sim = SPHSimulation(lattice_scene(dim, side), _scheme(kernel, eta), GAMMA)
        if serial_below is not None:
            sim.serial_below = serial_below
            sim.thread_choice = "threads" if threads > 1 else "serial"
        sim.initialise()
        sim.step()
        rebuilds = sim.list_rebuilds
        c0, w0 = time.thread_time(), time.perf_counter()
        evaluations = 0.0
        for _ in range(steps):
            sim.step()
            evaluations += float(np.mean(sim._h_iterations))
        cpu, wall = time.thread_time() - c0, time.perf_counter() - w0
    finally:
        numba.set_num_threads(before)
    per = 1e6 / (steps * sim.n)
    ngb = float(np.mean(sim._nngb))
    return StepCost(dim, kernel, float(eta), sim.n, threads, steps, cpu * per, wall * per,
                    ngb, 1e3 * cpu * per / ngb, 1e3 * wall * per / ngb,
                    sim.list_rebuilds - rebuilds, sim.neigh.size / sim.n,
                    evaluations / steps, _load())


def _load() -> float:
    try:
        import os

        return float(os.getloadavg()[0])
    except (OSError, AttributeError):
        return math.nan


def sweep(sides: dict | None = None, configs=((2, "cubic-spline", 1.2), (3, "cubic-spline", 1.2)),
          threads=(1, 2), steps: int = 5, repeats: int = 1) -> list[StepCost]:
    """Cost against N for each configuration and thread count (minimum of repeats)."""
    import numba

    sides = sides or QUICK_SIDES
    out = []
    for dim, kernel, eta in configs:
        for side in sides[dim]:
            for t in threads:
                if t > numba.config.NUMBA_NUM_THREADS:
                    continue
                runs = [measure(dim, side, kernel, eta, t, steps, serial_below=0)
                        for _ in range(repeats)]
                out.append(min(runs, key=lambda r: r.us_wall))
    return out


def write_json(records: list[StepCost], path: str | Path) -> None:
    """Write the records as ``{"sph_step_cost": [...]}``."""
    Path(path).write_text(json.dumps({"sph_step_cost": [r.as_dict() for r in records]},
                                     indent=1))


def read_json(path: str | Path) -> list[StepCost]:
    """Records from :func:`write_json`'s file or a pytest-benchmark JSON of ``bench_sph``."""
    data = json.loads(Path(path).read_text())
    if "sph_step_cost" in data:
        return [StepCost(**r) for r in data["sph_step_cost"]]
    names = set(StepCost.__dataclass_fields__)
    return [StepCost(**{k: v for k, v in b["extra_info"].items() if k in names})
            for b in data.get("benchmarks", [])
            if names <= set(b.get("extra_info", {}))]
