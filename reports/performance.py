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

import dataclasses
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
# Issue 10's step-cost targets (serial on a quiet machine), read by the report's
# verdicts (``target_verdicts``); ``benchmarks/bench_sph``'s docstring states them.
TARGET_NS_PER_NEIGHBOUR = 40.0
TARGET_FLATNESS = 1.5  # largest / smallest serial cost per particle over N
TARGET_SPEEDUP = 1.8  # two threads against one ...
SPEEDUP_MIN_N = 64_000  # ... at this many particles or more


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
    cores: float = math.nan  # usable cores when measured (nan: not recorded)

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


def benchmark_scheme(kernel: str, eta: float):
    """The benchmark's scheme: ``FORMULATION`` with ``kernel`` at ``eta``."""
    from solvers.sph.scheme import SchemeConfig

    return SchemeConfig(formulation=FORMULATION, kernel=kernel, eta=eta)


def warm(dim: int = 2) -> float:
    """Compile (or load) the loops once; returns the seconds it took."""
    from reports.runners.sph import warm_up

    return warm_up(benchmark_scheme("cubic-spline", 1.2), dim, GAMMA)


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
        sim = SPHSimulation(lattice_scene(dim, side), benchmark_scheme(kernel, eta), GAMMA)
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
                    evaluations / steps, _load(), float(_cores()))


def _cores() -> int:
    import os

    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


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
    required = {k for k, f in StepCost.__dataclass_fields__.items()
                if f.default is dataclasses.MISSING}  # older files lack ``cores``
    return [StepCost(**{k: v for k, v in b["extra_info"].items() if k in names})
            for b in data.get("benchmarks", [])
            if required <= set(b.get("extra_info", {}))]


def measured_under_load(records) -> bool:
    """Whether any record was measured with more runnable work than cores."""
    return any(r.load_average > r.cores for r in records
               if math.isfinite(r.load_average) and math.isfinite(r.cores))


def target_verdicts(records) -> list[dict]:
    """Issue 10's step-cost targets against ``records``, one dict per check.

    Each has ``target``, ``measured`` (text), ``value`` and ``verdict``:
    ``met``, ``missed``, or ``not measured`` where the records lack the sizes
    or thread counts a check needs. Serial costs are wall time (one thread,
    where wall and CPU agree on a quiet machine); the speed-up compares wall
    times at the same N. A sweep measured under load (1-minute load average
    above the cores) says so in ``note``: it inflates wall times and spoils
    speed-ups.
    """
    out = []
    configs = sorted({(r.dim, r.kernel, r.eta) for r in records})
    for cfg in configs:
        label = f"{cfg[0]}-d {cfg[1]} η={cfg[2]:g}"
        serial = sorted((r for r in records if (r.dim, r.kernel, r.eta) == cfg
                         and r.threads == 1), key=lambda r: r.n)
        if serial:
            worst = max(serial, key=lambda r: r.ns_per_neighbour_wall)
            out.append(_verdict(f"{label}: <= {TARGET_NS_PER_NEIGHBOUR:g} ns per neighbour "
                                "(serial, every N)", worst.ns_per_neighbour_wall,
                                worst.ns_per_neighbour_wall <= TARGET_NS_PER_NEIGHBOUR,
                                f"{worst.ns_per_neighbour_wall:.3g} ns at N = {worst.n}"))
        if len(serial) >= 2:
            costs = [r.us_wall for r in serial]
            ratio = max(costs) / min(costs)
            out.append(_verdict(f"{label}: serial cost flat within {TARGET_FLATNESS:g}x "
                                "over N", ratio, ratio <= TARGET_FLATNESS,
                                f"{ratio:.2f}x over N = {serial[0].n}-{serial[-1].n}"))
        pairs = [(s_, t) for s_ in serial for t in records
                 if (t.dim, t.kernel, t.eta) == cfg and t.threads == 2 and t.n == s_.n
                 and s_.n >= SPEEDUP_MIN_N]
        name = (f"{label}: >= {TARGET_SPEEDUP:g}x on two threads at N >= "
                f"{SPEEDUP_MIN_N // 1000}k")
        if pairs:
            worst = min(pairs, key=lambda p: p[0].us_wall / p[1].us_wall)
            speed = worst[0].us_wall / worst[1].us_wall
            out.append(_verdict(name, speed, speed >= TARGET_SPEEDUP,
                                f"{speed:.2f}x at N = {worst[0].n}"))
        else:
            largest = max((r.n for r in records if (r.dim, r.kernel, r.eta) == cfg), default=0)
            out.append({"target": name, "measured": f"largest N here {largest}",
                        "value": math.nan, "verdict": "not measured"})
    if measured_under_load(records):
        for v in out:
            v["note"] = "measured under load"
    return out


def _verdict(target: str, value: float, ok: bool, measured: str) -> dict:
    return {"target": target, "measured": measured, "value": float(value),
            "verdict": "met" if ok else "missed"}
