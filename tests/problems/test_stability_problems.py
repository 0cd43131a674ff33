"""The stability family: catalogue entries, initial states, scores on known profiles, refusals."""

import math

import numpy as np
import pytest

from problems import describe, get_problem
from problems.stability.common import locate_shock, radial_profile
from problems.stability.extreme import CustomRiemann

RADIAL = ("sedov-2d", "sedov-3d", "noh-2d", "noh-3d", "gresho")
EXTREME = ("strong-shock-1e6", "strong-shock-1e10", "near-vacuum", "vacuum-u20",
           "cold-collision", "contact-1e3", "riemann")


@pytest.mark.parametrize("name", RADIAL + EXTREME)
def test_entries_describe_their_parameters(name):
    problem = get_problem(name)
    record = describe(problem)
    assert record["requires"] == ["hydro", "viscosity"]
    assert record["t_end"] > 0 and record["gamma"] > 1
    if name.startswith("sedov"):
        assert {"energy", "rho0", "gamma"} <= set(record["parameters"])
    if name.startswith("noh"):
        assert {"rho0", "u0"} <= set(record["parameters"])


@pytest.mark.parametrize("dim", [2, 3])
def test_sedov_deposits_the_energy_in_a_smoothed_point(dim):
    problem = get_problem(f"sedov-{dim}d")
    ps = problem.initial_state(8 if dim == 3 else 16)
    u_amb = ps.internal_energy.min()
    deposited = float(np.sum(ps.masses * (ps.internal_energy - u_amb)))
    assert deposited == pytest.approx(problem.energy, rel=1e-12)
    assert ps.internal_energy.max() / u_amb == pytest.approx(problem.contrast, rel=1e-12)
    r = np.linalg.norm(ps.positions, axis=1)
    hot = ps.internal_energy > u_amb * (1 + 1e-9)
    assert r[hot].max() < 2.0 * problem.deposit_width * 2.0 / (8 if dim == 3 else 16)
    assert np.all(ps.periodic) and not np.any(ps.boundary)
    assert float(np.sum(ps.masses)) == pytest.approx(problem.rho0)  # unit box


def test_sedov_options_and_mach_number():
    problem = get_problem("sedov-3d").with_options(gamma=1.4, energy=2.0, rho0=2.0)
    assert problem.solution().alpha == pytest.approx(0.851072, abs=2e-6)
    assert problem.params()["energy"] == 2.0
    assert problem.shock_mach(16) > 10.0  # strong at the study resolution
    with pytest.raises(ValueError, match="gamma"):
        get_problem("sedov-2d").with_options(gamma=2.0)
    with pytest.raises(ValueError, match="energy"):
        get_problem("sedov-2d").with_options(energy=0.0)
    with pytest.raises(ValueError, match="energy"):
        get_problem("sedov-2d").with_options(energy=-1.0)
    with pytest.raises(ValueError, match="contrast"):
        get_problem("sedov-2d").with_options(contrast=1.0)
    with pytest.raises(ValueError, match="shock reaches"):
        get_problem("sedov-2d").with_t_end(1.0)
    with pytest.raises(ValueError, match="resolution"):
        get_problem("sedov-2d").check_resolution(15)


def test_sedov_scores_locate_the_exact_shock():
    """The scores of the exact profile on a fine particle set: shock at R, peak 4."""
    problem = get_problem("sedov-2d")
    t = problem.t_end
    sol = problem.solution()
    n = 256
    x = (np.arange(n) + 0.5) / n - 0.5
    pos = np.stack(np.meshgrid(x, x, indexing="ij"), axis=-1).reshape(-1, 2)
    exact = sol(pos, t)
    state = {"positions": pos, "density": exact.density, "masses": np.full(n * n, 1 / n ** 2)}
    scores = problem.scores(state, np.zeros(n * n, dtype=bool), t)
    assert abs(scores["shock_radius"]) < 0.5 / n / sol.shock_radius(t)  # within a bin
    assert -0.1 < scores["peak_density"] <= 0.0
    flat = dict(state, density=np.ones(n * n))  # no shock: refused, not guessed
    assert math.isnan(problem.scores(flat, np.zeros(n * n, dtype=bool), t)["shock_radius"])


def test_noh_initial_state_streams_inward_with_a_boundary_shell():
    problem = get_problem("noh-2d")
    ps = problem.initial_state(16)
    r = np.linalg.norm(ps.positions, axis=1)
    vr = np.sum(ps.positions * ps.velocities, axis=1) / r
    np.testing.assert_allclose(vr, -problem.u0)
    assert np.all(ps.boundary == (r >= problem.radius))
    assert ps.internal_energy.max() == pytest.approx(
        problem.cold_pressure / (problem.gamma - 1))
    with pytest.raises(ValueError, match="reaches the shock"):
        problem.with_t_end(0.8)
    with pytest.raises(ValueError, match="u0"):
        problem.with_options(u0=0.0)


def test_noh_scores_on_the_exact_profile():
    problem = get_problem("noh-2d")
    t = problem.t_end
    n = 400
    x = (np.arange(-n // 2, n // 2) + 0.5) / (n / 2)
    pos = np.stack(np.meshgrid(x, x, indexing="ij"), axis=-1).reshape(-1, 2)
    pos = pos[np.linalg.norm(pos, axis=1) < 0.9]
    exact = problem.solution()(pos, t)
    state = {"positions": pos, "density": exact.density,
             "masses": np.full(pos.shape[0], (2 / n) ** 2)}
    scores = problem.scores(state, np.zeros(pos.shape[0], dtype=bool), t)
    assert abs(scores["shock_radius"]) < 0.02
    assert abs(scores["post_shock_density"]) < 1e-12
    assert abs(scores["wall_heating_dip"]) < 1e-12


def test_gresho_initial_state_is_the_exact_vortex():
    problem = get_problem("gresho")
    ps = problem.initial_state(16)
    v_phi = problem.velocity_component(ps.positions, ps.velocities)
    ref = problem.reference()(ps.positions, 0.0)
    np.testing.assert_allclose(v_phi, ref.velocity, atol=1e-14)
    radial = np.sum(ps.positions * ps.velocities, axis=1)
    np.testing.assert_allclose(radial, 0.0, atol=1e-14)
    np.testing.assert_allclose(ps.internal_energy, ref.internal_energy)


def test_locate_shock_interpolates_the_half_height():
    centres = np.arange(10) + 0.5
    profile = np.array([1, 2, 3, 4, 3, 1, 1, 1, 1, 1], dtype=float)
    radius, peak = locate_shock(centres, profile, ahead=1.0, jump=3.0)
    assert peak == 4.0
    assert radius == pytest.approx(4.75)  # level 2.5, a quarter of the way from 3 to 1
    assert math.isnan(locate_shock(centres, np.ones(10), 1.0, 3.0)[0])
    c, mean, counts = radial_profile([0.5, 0.6, 2.5], [1.0, 3.0, 5.0], [0, 1, 2, 3])
    np.testing.assert_allclose(mean[[0, 2]], [2.0, 5.0])
    assert math.isnan(mean[1]) and list(counts) == [2, 0, 1]


def test_extreme_cases_are_strong_and_exact():
    from reference.riemann import ExactRiemann

    for name, mach in (("strong-shock-1e6", 100), ("strong-shock-1e10", 1e4)):
        p = get_problem(name)
        assert ExactRiemann(p.left, p.right, p.gamma).shock_mach_number() > mach
        assert p.waves_inside_domain()
    assert get_problem("vacuum-u20").exact_solver().vacuum
    cold = get_problem("cold-collision").exact_solver()
    assert cold.rho_star_left == pytest.approx(6.0)  # (gamma+1)/(gamma-1), gamma 1.4
    ps = get_problem("contact-1e3").initial_state(32)
    pressure = 0.4 * ps.density * ps.internal_energy
    np.testing.assert_allclose(pressure, 1.0)
    assert ps.density.max() / ps.density.min() == pytest.approx(1e3)


def test_custom_riemann_states_and_automatic_end_time():
    base = get_problem("riemann")
    assert isinstance(base, CustomRiemann)
    p = base.with_states((1.0, 0.0, 1e3), (1.0, 0.0, 0.01), 1.4)
    assert p.t_end == pytest.approx(0.8 * p.wave_exit_time())
    assert p.waves_inside_domain()
    p3 = base.with_states(dim=3)
    assert p3.dim == 3 and p3.default_resolution == 16
    assert p3.initial_state(8).dim == 3
    for bad, match in (((0.0, 0.0, 1.0), "density"), ((1.0, 0.0, -1.0), "pressure"),
                       ((1.0, float("nan"), 1.0), "finite")):
        with pytest.raises(ValueError, match=match):
            base.with_states(left=bad)
    with pytest.raises(ValueError, match="gamma"):
        base.with_states(gamma=1.0)


def test_riemann_refusals():
    sod = get_problem("sod")
    with pytest.raises(ValueError, match="wave leaves the domain"):
        sod.with_t_end(0.5)
    thin = get_problem("riemann").with_states((1.0, 0.0, 1.0), (1e-3, 0.0, 1.0))
    with pytest.raises(ValueError, match="right side holds no whole particle layer"):
        thin.check_resolution(100)
    thin.check_resolution(2000)  # 2 layers per unit length on the dilute side
