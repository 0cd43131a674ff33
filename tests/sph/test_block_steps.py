"""Block time steps: options, the per-particle criterion, and the Sedov behaviour they fix."""

import numpy as np
import pytest

from problems import get_problem
from reports.runners.sph import run_scene, scheme_for
from reports.scoring import problem_scores
from solvers.sph.block_steps import (
    BlockSteps,
    BlockStepSimulation,
    courant_steps,
    force_evaluations,
)
from solvers.sph.integrator import health_and_timestep

SHORT = 0.05  # sedov-2d: shock at R = 0.26, 8 lattice spacings at N = 32


@pytest.mark.parametrize("kwargs,match", [
    ({"limiter": 1.0}, "limiter"), ({"limiter": float("nan")}, "limiter"),
    ({"limiter": True}, "limiter"), ({"limiter": None}, "wake-up needs the limiter"),
    ({"max_depth": 0}, "max_depth"), ({"max_depth": 60}, "max_depth"),
    ({"max_depth": 2.5}, "max_depth"), ({"wakeup": "yes"}, "wakeup")])
def test_nonsensical_options_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        BlockSteps(**kwargs)


def test_limiter_factor_is_a_power_of_two():
    assert BlockSteps(limiter=4.0).factor == 4
    assert BlockSteps(limiter=6.0).factor == 4
    assert BlockSteps(limiter=None, wakeup=False).factor == 0


def test_particle_steps_match_the_global_criterion(one_numba_thread):
    problem = get_problem("sedov-2d")
    scheme = scheme_for(problem, "density-energy", "cubic-spline",
                        block_steps=BlockSteps())
    sim = BlockStepSimulation(problem.initial_state(16), scheme, problem.gamma)
    assert sim.initialise() == "ok"
    out = np.full(sim.n, np.inf)
    # Writable copies of the read-only accessors: the loops are then called with
    # the array types the stepper uses, and no extra specialisation is compiled.
    active, vsig, h, acc, e, pressure = (np.array(a) for a in (
        sim.active, sim.vsig, sim.h, sim.acc, sim.e, sim.pressure))
    courant_steps(active, vsig, h, acc, 0.3, out)
    dt, code = health_and_timestep(active, vsig, h, acc, e, pressure, 0.3)
    assert code == 0 and out.min() == dt
    assert out.max() / out.min() > 100.0  # the contrast the block steps exploit


def _sedov(steps):
    problem = get_problem("sedov-2d").with_t_end(SHORT)
    scheme = scheme_for(problem, "density-energy", "cubic-spline", block_steps=steps)
    run = run_scene(problem, scheme, 32)
    return run, problem_scores(problem, run.sim, run.particles.boundary)


def test_block_steps_with_the_limiter_reproduce_the_global_blast(one_numba_thread):
    glob, s_glob = _sedov(None)
    block, s_block = _sedov(BlockSteps())
    assert glob.status == block.status == "ok"
    assert block.sim.time == pytest.approx(SHORT, rel=1e-15)
    assert abs(s_block["shock_radius"] - s_glob["shock_radius"]) < 0.03
    assert abs(s_block["peak_density"] - s_glob["peak_density"]) < 0.05
    assert block.conservation["energy"] < 0.01
    assert force_evaluations(block.sim) < 0.7 * force_evaluations(glob.sim)
    assert block.sim.wakeups > 0


def test_block_steps_without_the_limiter_miss_the_shock(one_numba_thread):
    run, scores = _sedov(BlockSteps(limiter=None, wakeup=False))
    assert run.status == "ok"  # it runs: only the scores show what went wrong
    assert run.conservation["energy"] > 0.1 or not scores["shock_radius"] < 0.05
