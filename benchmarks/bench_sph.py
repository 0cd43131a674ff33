"""SPH speed benchmarks (run on demand: pytest benchmarks/bench_sph.py --benchmark-only).

Targets (issue 10), serial on a quiet 2-core machine: <= 40 ns per neighbour
per step, as a mean over steps including pair-list rebuilds, in 2-d and 3-d,
with the cubic spline (about 20 / 60 neighbours) and Wendland C6 at eta = 2;
cost per particle flat within 1.5x from 4k to 1M particles; >= 1.8x on two
threads at >= 64k particles. JIT compilation is excluded (warm-up before
timing) and reported in ``extra_info``.

``extra_info`` carries the fields of :class:`reports.performance.StepCost`,
so ``hydroverify report --performance <benchmark JSON>`` plots these runs.
``HYDROVERIFY_BENCH_1M=1`` adds the 1M-particle sizes (minutes each).
"""

import os
import time

import numba
import numpy as np
import pytest

from problems.catalogue import get_problem
from reports import performance as perf
from reports.runners.sph import run_case
from solvers.sph import SPHSimulation

SIDES = {2: [64, 256], 3: [16, 40]}
if os.environ.get("HYDROVERIFY_BENCH_1M"):
    SIDES = {2: [64, 256, 1024], 3: [16, 40, 100]}


@pytest.fixture(params=[1, 2], ids=["serial", "threads2"])
def threads(request):
    if request.param > numba.config.NUMBA_NUM_THREADS:
        pytest.skip("needs two numba threads")
    return request.param


CASES = [(dim, side, kernel, eta) for dim in (2, 3) for side in SIDES[dim]
         for kernel, eta in (("cubic-spline", 1.2), ("wendland-c6", 2.0))]


@pytest.mark.parametrize("dim, side, kernel, eta", CASES)
def test_step_cost(benchmark, threads, dim, side, kernel, eta):
    compile_s = perf.warm(dim)
    before = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        sim = SPHSimulation(perf.lattice_scene(dim, side), perf.benchmark_scheme(kernel, eta),
                            perf.GAMMA)
        sim.serial_below = 0
        sim.thread_choice = "threads"
        sim.initialise()
        sim.step()
        rebuilds, t0, c0 = sim.list_rebuilds, time.perf_counter(), time.thread_time()
        benchmark.pedantic(sim.step, rounds=10, iterations=1)
        wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
    finally:
        numba.set_num_threads(before)
    stats = benchmark.stats.stats
    ngb = float(np.mean(sim._nngb))
    us_wall = stats.mean / sim.n * 1e6  # the mean includes the rebuilding steps
    us_cpu = cpu / stats.rounds / sim.n * 1e6
    benchmark.extra_info.update(perf.StepCost(
        dim, kernel, eta, sim.n, threads, stats.rounds, us_cpu, us_wall, ngb,
        1e3 * us_cpu / ngb, 1e3 * us_wall / ngb, sim.list_rebuilds - rebuilds,
        sim.neigh.size / sim.n, float(np.mean(sim._h_iterations)),
        float(os.getloadavg()[0])).as_dict())
    benchmark.extra_info.update({"compile_or_cache_load_seconds": compile_s,
                                 "wall_seconds": wall})


@pytest.mark.parametrize("formulation", ["density-energy", "density-entropy",
                                         "pressure-entropy", "pressure-energy"])
def test_sod_640(benchmark, threads, formulation):
    before = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        result = benchmark.pedantic(run_case, args=(get_problem("sod"), formulation, 640),
                                    kwargs={"t_end": 0.15}, rounds=3, iterations=1)
    finally:
        numba.set_num_threads(before)
    benchmark.extra_info.update({
        "threads": threads, "L1_density": result.errors["density"],
        "steps": result.steps, "run_wall_seconds": result.wall_seconds,
        "compile_seconds": result.compile_seconds, "status": result.status,
    })


@pytest.mark.parametrize("build", ["one-scan", "two-scans"])
@pytest.mark.parametrize("dim, side", [(2, 256), (3, 32)])
def test_pair_list_build(benchmark, threads, dim, side, build):
    """A rebuild's pair list: one scan (told the last list's length) against the
    counting and filling scans (told nothing); ``extra_info`` has ns per
    particle. Both give the same list (checked here as well)."""
    from solvers.sph.neighbours import build_pair_list

    perf.warm(dim)
    before = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        sim = SPHSimulation(perf.lattice_scene(dim, side),
                            perf.benchmark_scheme("cubic-spline", 1.2), perf.GAMMA)
        sim.initialise()
        sim.step()
        radius = sim.list_radius
        args = (sim._pos, radius, sim.box_lo, sim.box_hi, sim.periodic)
        reference = build_pair_list(*args)  # two scans, at the current positions
        expected = reference[1].size if build == "one-scan" else 0
        built = benchmark.pedantic(build_pair_list, args=(*args, expected), rounds=5,
                                   iterations=1, warmup_rounds=1)
    finally:
        numba.set_num_threads(before)
    for got, want in zip(built[:3], reference[:3]):
        assert np.array_equal(got, want)
    benchmark.extra_info.update({"n": sim.n, "threads": threads,
                                 "ns_per_particle": benchmark.stats.stats.min / sim.n * 1e9,
                                 "entries_per_particle": sim.neigh.size / sim.n})
