"""Long stability runs (slow): Sedov with the time-step schemes, Noh, Gresho, extreme states.

The numbers quoted are the measured ones (density-energy, M4, 2 cores); the
assertions are the stated bounds of the problems, not the measured values.
"""

import numpy as np
import pytest

from problems import get_problem
from reports.runners.sph import run_scene, scheme_for
from reports.scoring import acceptance, l1_only, problem_scores, sph_errors, verdict
from reports.stability.study import step_variants
from solvers.sph.block_steps import force_evaluations
from solvers.sph.status import STATUSES

pytestmark = pytest.mark.slow


def _run(name, n, formulation="density-energy", steps="global", kernel="cubic-spline"):
    problem = get_problem(name)
    scheme = scheme_for(problem, formulation, kernel, block_steps=step_variants()[steps])
    run = run_scene(problem, scheme, n, max_steps=200_000)
    errors = l1_only(sph_errors(problem, run.sim, run.particles.boundary))
    errors.update(problem_scores(problem, run.sim, run.particles.boundary))
    check = acceptance(problem, errors, run.conservation)
    return run, errors, check, verdict(run.status, check)


def test_sedov_block_steps_need_the_limiter_and_the_wakeup(one_numba_thread):
    """Measured at N = 64: global 1.40e6 force evaluations, shock +2.8 %, peak -22 %;
    block+limiter 2.64e5 with the same scores; without limiter energy drift 29 (no
    shock located), limiter without wake-up drift 21, shock -46 %."""
    glob, e_glob, _, v_glob = _run("sedov-2d", 64)
    assert v_glob == "ok"
    lim, e_lim, _, v_lim = _run("sedov-2d", 64, steps="block+limiter")
    assert v_lim == "ok"
    assert abs(e_lim["shock_radius"] - e_glob["shock_radius"]) < 0.01
    assert force_evaluations(lim.sim) < 0.5 * force_evaluations(glob.sim)
    for steps in ("block", "block+limiter-no-wakeup"):
        run, _, check, v = _run("sedov-2d", 64, steps=steps)
        assert run.status == "ok" and v == "inaccurate", (steps, check)


def test_noh_2d_meets_its_bounds_and_shows_wall_heating(one_numba_thread):
    """Measured at N = 32: shock +9.7 %, post-shock rho -10 %, wall-heating dip 0.64."""
    run, errors, check, v = _run("noh-2d", 32)
    assert v == "ok", check
    assert errors["wall_heating_dip"] > 0.3  # SPH without conduction heats the wall


@pytest.mark.parametrize("formulation", ["density-energy", "pressure-energy"])
def test_gresho_converges(formulation, one_numba_thread):
    """L1 of v_phi falls with N (measured density-energy: 0.167, 0.123 at N = 16, 32)."""
    l1 = [_run("gresho", n, formulation)[1]["velocity"] for n in (16, 32, 64)]
    orders = np.log2(np.array(l1[:-1]) / np.array(l1[1:]))
    assert np.all(orders > 0.2), l1


@pytest.mark.parametrize("name", ["strong-shock-1e6", "strong-shock-1e10", "near-vacuum",
                                  "vacuum-u20", "cold-collision", "contact-1e3"])
@pytest.mark.parametrize("formulation", ["density-energy", "density-entropy",
                                         "pressure-entropy", "pressure-energy"])
def test_extreme_states_end_ok_within_bounds_or_named(name, formulation, one_numba_thread):
    n = 128 if name == "contact-1e3" else 400
    run, errors, check, v = _run(name, n, formulation)
    assert run.status in STATUSES
    if run.status == "ok":
        assert all(np.isfinite(list(errors.values())))
        assert v in ("ok", "inaccurate")
    if name.startswith("strong-shock") or name == "cold-collision":
        assert v == "ok", (check, run.message)
