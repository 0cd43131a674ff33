"""End-to-end SPH runs on the Riemann problems, scored against the exact solver.

Bounds were measured first (see the comments) and then fixed with margin;
they are not tuned to pass.
"""

import numpy as np
import pytest

from problems.catalogue import get_problem
from reports.runners.sph import run_case, scheme_for
from solvers.sph.formulations import FORMULATIONS

# Measured at N = 160, t = 0.2, M4 (eta 1.2): L1(rho) = 0.00668 (density-energy),
# 0.00666 (density-entropy), 0.00655 (pressure-entropy), 0.00742 (pressure-energy).
SOD160_L1_DENSITY_BOUND = 0.009
# Measured flux-corrected drifts at N = 160: momentum 1.4e-5 .. 4.8e-5, energy
# 1.1e-5 .. 5.7e-5 (pressure-entropy the largest). They fall with resolution
# (about 4.5e-6 and 6e-6 .. 3.4e-5 at N = 320).
MOMENTUM_DRIFT_BOUND = 1e-4
# Pressure-entropy takes its initial A = P / rho_true^g from the problem's true
# density (issue 9): its end states then carry the kernel's 1-d lattice density
# bias (rho_sph / rho = 1.0015, M4 eta 1.2) as P_sph = P (rho_sph / rho)^g
# (1.0025 P measured), and the live slab's momentum departs from the exact
# boundary impulse by 6.8e-4 (1.6e-5 with A from the smoothed density, which
# hides the bias). Not a conservation failure: the pair forces are antisymmetric
# (tests/sph/test_conservation.py checks that to round-off).
PRESSURE_ENTROPY_MOMENTUM_BOUND = 1e-3
ENERGY_DRIFT_BOUND = 1.5e-4


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_sod_low_resolution(formulation):
    result = run_case(get_problem("sod"), formulation, 160)
    assert result.status == "ok"
    assert result.time_reached == pytest.approx(0.2, rel=1e-12)
    assert result.errors["density"] < SOD160_L1_DENSITY_BOUND
    # Every scored field is finite and the error is not trivially zero.
    for name, value in result.errors.items():
        assert np.isfinite(value) and value > 0, name
    assert result.conservation["mass"] == 0.0
    bound = (PRESSURE_ENTROPY_MOMENTUM_BOUND if formulation == "pressure-entropy"
             else MOMENTUM_DRIFT_BOUND)
    assert result.conservation["momentum"] < bound
    assert result.conservation["energy"] < ENERGY_DRIFT_BOUND
    assert result.h_failures == 0


def test_pressure_entropy_end_state_carries_the_lattice_bias():
    """The cause of pressure-entropy's larger boundary-impulse mismatch, measured:
    at t = 0 its uniform end pressure is P (rho_sph / rho)^g, density-energy's P rho_sph / rho."""
    from solvers.sph.simulation import SPHSimulation

    sod = get_problem("sod")
    ps = sod.initial_state(160)
    left = ~ps.boundary & (ps.positions[:, 0] < -0.3)
    for formulation, power in (("pressure-entropy", sod.gamma), ("density-energy", 1.0)):
        sim = SPHSimulation(ps, scheme_for(sod, formulation, "cubic-spline"), sod.gamma)
        assert sim.initialise() == "ok"
        bias = sim.rho[left] / 1.0
        assert 1.0005 < bias.mean() < 1.003  # the 1-d M4 lattice bias
        assert sim.pressure[left] == pytest.approx(bias**power, rel=2e-4)


def test_error_falls_with_resolution():
    errors = [run_case(get_problem("sod"), "density-entropy", n).errors["density"]
              for n in (40, 80)]
    assert errors[1] < 0.75 * errors[0]


def test_scene_builds_no_viscosity_when_not_required():
    problem = get_problem("sod").with_options(requires=frozenset({"hydro"}))
    scheme = scheme_for(problem, "density-energy", "cubic-spline")
    assert not scheme.viscosity
    sim_result = run_case(problem, "density-energy", 40, t_end=0.01)
    assert sim_result.scheme["viscosity"] is False


def test_missing_physics_is_named():
    problem = get_problem("sod").with_options(requires=frozenset({"hydro", "radiation"}))
    with pytest.raises(ValueError, match="radiation"):
        run_case(problem, "density-energy", 40)


def test_gravity_required_but_undefined_is_named():
    problem = get_problem("sod").with_options(requires=frozenset({"hydro", "gravity"}))
    with pytest.raises(ValueError, match="gravity"):
        run_case(problem, "density-energy", 40)


@pytest.mark.parametrize("name", ["sod-2d", "toro-2", "toro-3"])
def test_other_riemann_problems_run(name):
    resolution = {"sod-2d": 24, "toro-2": 100, "toro-3": 100}[name]
    result = run_case(get_problem(name), "pressure-energy", resolution)
    assert result.status == "ok"
    assert all(np.isfinite(v) for v in result.errors.values())


# -------------------------------------------------------------------- slow

SWEEP = (80, 160, 320, 640)  # spans 8x


def fitted_order(resolutions, errors):
    """Least-squares slope of -log(error) against log(resolution)."""
    return -np.polyfit(np.log(resolutions), np.log(errors), 1)[0]


@pytest.mark.slow
@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_sod_convergence_order(formulation):
    """L1(rho) converges at order >= 0.8 over an 8x resolution span.

    Uses the quintic M6 kernel (eta = 1): its lattice density sum is exact
    in 1-d. With M4 at eta = 1.2 the 1-d lattice density is biased by
    1.8e-3 (tests/sph/test_kernels.py), which floors L1(rho) near 6e-4 and
    drops the fitted order to 0.80-0.83 over the same sweep (measured).
    """
    problem = get_problem("sod")
    errors = [run_case(problem, formulation, n, kernel="quintic").errors["density"]
              for n in SWEEP]
    assert fitted_order(SWEEP, errors) >= 0.8
    successive = np.log(np.array(errors[:-1]) / np.array(errors[1:])) / np.log(2.0)
    assert np.all(successive > 0.6)


@pytest.mark.slow
def test_sod_640_meets_peer_accuracy():
    """The issue's target: L1(rho) <= 0.0028 at N = 640, t = 0.15, defaults."""
    result = run_case(get_problem("sod"), "density-energy", 640, t_end=0.15)
    assert result.status == "ok"
    assert result.errors["density"] <= 0.0028
