"""Contact scenes: catalogue entries, initial states, physics assembled, rest tests."""

import math

import numpy as np
import pytest

from problems.catalogue import get_problem
from problems.contact import BAND_SPACINGS
from problems.diagnostics import mode_amplitude
from reports.runners.sph import build_simulation, scheme_for

NAMES = ("kelvin-helmholtz", "rayleigh-taylor", "square", "square-moving")


@pytest.mark.parametrize("name", NAMES)
def test_equal_masses_exact_density_and_valid_state(name):
    p = get_problem(name)
    ps = p.initial_state(16)
    assert np.ptp(ps.masses) == 0.0
    assert ps.density is not None and ps.dim == 2
    assert p.reference() is None or p.reference()(ps.positions, 0.0).density.shape == (ps.n,)


def test_physics_each_scene_requires():
    assert get_problem("square").requires == frozenset({"hydro"})
    assert scheme_for(get_problem("square"), "pressure-energy", "cubic-spline").viscosity is False
    assert "gravity" in get_problem("rayleigh-taylor").requires
    for name in ("kelvin-helmholtz", "square", "square-moving"):
        assert "gravity" not in get_problem(name).requires
    p = get_problem("kelvin-helmholtz")
    sim = build_simulation(p, p.initial_state(16), scheme_for(p, "density-energy", "cubic-spline"))
    assert np.size(sim.gravity) == 0  # nothing of gravity is built


def test_kh_rows_realise_the_smooth_density():
    """Mass per row over the row's cumulative-mass span equals the profile density."""
    p = get_problem("kelvin-helmholtz")
    ps = p.initial_state(32)
    y = np.unique(ps.positions[:, 1])
    counts = np.array([np.sum(ps.positions[:, 1] == v) for v in y])
    mass_per_row = counts * ps.masses[0]
    gaps = np.diff(np.concatenate((y, [y[0] + 1.0])))
    spans = 0.5 * (gaps + np.roll(gaps, 1))
    rel = mass_per_row / spans / p.profile.density(y) - 1.0
    assert np.max(np.abs(rel)) < 0.05  # rounding of particles per row, row spacing
    assert np.sum(ps.masses) == pytest.approx(1.5, rel=1e-12)
    assert set(counts) <= {32, 33, 34, 35, 36, 37, 38, 39, 40, 41, 42, 43, 44, 45, 46}


def test_kh_mode_diagnostic_returns_the_seeded_amplitude_at_t0():
    p = get_problem("kelvin-helmholtz")
    for n in (16, 32):
        ps = p.initial_state(n)
        vol = ps.masses / ps.density
        amp = mode_amplitude(ps.positions, ps.velocities[:, 1], vol, p.wavenumber, p.interfaces)
        assert amp == pytest.approx(p.seed_amplitude, rel=1e-10)


def test_kh_mode_diagnostic_with_sph_densities(one_numba_thread):
    p = get_problem("kelvin-helmholtz")
    ps = p.initial_state(32)
    sim = build_simulation(p, ps, scheme_for(p, "density-energy", "cubic-spline"))
    assert sim.initialise() == "ok"
    amp = mode_amplitude(sim.positions(), sim.velocities()[:, 1], sim.mass / sim.rho,
                         p.wavenumber, p.interfaces)
    assert amp == pytest.approx(p.seed_amplitude, rel=0.01)


def test_rt_hydrostatic_profile_and_bands():
    p = get_problem("rayleigh-taylor")
    prof = p.profile
    y = np.linspace(-0.1, 1.1, 2001)
    dpdy = np.gradient(prof.pressure(y), y)
    assert np.max(np.abs(dpdy - prof.density(y) * prof.g)[5:-5]) < 1e-5
    assert prof.pressure(0.5) == 2.5
    ps = p.initial_state(16)
    by = ps.positions[ps.boundary, 1]
    assert by.min() < -0.9 * BAND_SPACINGS / 16 and by.max() > 1 + 0.9 * BAND_SPACINGS / 16
    assert np.all(ps.velocities[ps.boundary] == 0.0)
    assert p.gravity == (0.0, -0.5)


RT_REST_TIME = 0.5
RT_REST_TOLERANCE = 0.1
"""Largest particle speed allowed in the unseeded RT by t = 0.5 at N = 16, as a fraction
of the interface sound speed of the heavy fluid (1.32). Measured: max speed 0.023
(pressure-energy), 0.053 (density-energy) -- lattice relaxation under gravity."""


@pytest.mark.parametrize("formulation", ["pressure-energy", "density-energy"])
def test_rt_without_seed_stays_at_rest(formulation, one_numba_thread):
    p = get_problem("rayleigh-taylor").with_options(seed_amplitude=0.0, t_end=RT_REST_TIME)
    ps = p.initial_state(16)
    sim = build_simulation(p, ps, scheme_for(p, formulation, "cubic-spline"))
    assert np.allclose(sim.gravity[:2], p.gravity)
    report = sim.run(RT_REST_TIME)
    assert report.status == "ok"
    c_heavy = math.sqrt(p.gamma * p.profile.p0 / p.profile.rho_hi)
    speed = np.linalg.norm(sim.velocities(), axis=1)
    assert np.max(speed[~ps.boundary]) < RT_REST_TOLERANCE * c_heavy
    # boundary particles are frozen in place
    assert np.array_equal(sim.positions()[ps.boundary], ps.positions[ps.boundary])
    # gravity and the pressure gradient balance on average: no net vertical drift
    assert abs(np.mean(sim.velocities()[~ps.boundary, 1])) < 0.01


SQUARE_L1_BOUND = 0.25
"""L1(rho) bound of the square under pressure-energy at N = 16 up to t = 0.5. Measured:
0.161 at t = 0 (the kernel-smoothing floor at the edges), 0.171-0.189 over t in (0, 0.5];
density-energy reaches 0.396 (the surface-tension rounding)."""


def test_square_pressure_energy_stays_near_the_initial_state(one_numba_thread):
    p = get_problem("square").with_t_end(0.5)
    ps = p.initial_state(16)
    sim = build_simulation(p, ps, scheme_for(p, "pressure-energy", "cubic-spline"))
    assert sim.scheme.viscosity is False
    worst = 0.0
    for t in (0.1, 0.2, 0.3, 0.4, 0.5):
        assert sim.run(t).status == "ok"
        exact = p.reference()(sim.positions(), sim.time).density
        worst = max(worst, float(np.mean(np.abs(sim.rho - exact))))
    assert worst < SQUARE_L1_BOUND


def test_square_moving_is_the_advected_square():
    p = get_problem("square-moving")
    ps = p.initial_state(16)
    assert np.all(ps.velocities == np.array(p.bulk_velocity))
    ref = p.reference()
    shifted = ps.positions + 0.3 * np.array(p.bulk_velocity)
    assert np.array_equal(ref(shifted, 0.3).density, ps.density)


@pytest.mark.parametrize("name,bad", [("square", 18), ("kelvin-helmholtz", 4),
                                      ("rayleigh-taylor", 2.5)])
def test_bad_resolution_raises(name, bad):
    with pytest.raises(ValueError):
        get_problem(name).initial_state(bad)


def test_unknown_option_raises():
    with pytest.raises(ValueError, match="unknown option"):
        get_problem("kelvin-helmholtz").with_options(colour="red")


def test_rt_seed_is_divergence_free_and_a_growing_mode():
    """div v = 0 (central differences of the analytic field, to truncation error) and the
    displacement is v / sigma, so that both start in the growing mode's ratio."""
    from problems.contact.seeded import linear_rate

    p = get_problem("rayleigh-taylor")
    eps = 1e-6
    x, y = np.meshgrid(np.linspace(0.01, 0.49, 37), np.linspace(0.05, 0.95, 61))
    pts = np.column_stack((x.ravel(), y.ravel()))
    dx, dy = np.array([eps, 0.0]), np.array([0.0, eps])
    div = ((p.seed_field(pts + dx)[0][:, 0] - p.seed_field(pts - dx)[0][:, 0])
           + (p.seed_field(pts + dy)[0][:, 1] - p.seed_field(pts - dy)[0][:, 1])) / (2 * eps)
    vel, xi = p.seed_field(pts)
    scale = p.wavenumber * np.abs(vel).max()
    assert np.max(np.abs(div)) < 1e-6 * scale
    assert np.allclose(xi * linear_rate(p), vel, rtol=1e-12)
    assert vel[:, 1].max() == pytest.approx(p.seed_amplitude, rel=0.02)
    # the old seed's compressive part is gone: v_x is not zero
    assert np.abs(vel[:, 0]).max() > 0.1 * p.seed_amplitude


def test_rt_scenes_inviscid_and_viscous():
    assert "viscosity" not in get_problem("rayleigh-taylor").requires
    assert "viscosity" in get_problem("rayleigh-taylor-viscous").requires
    assert scheme_for(get_problem("rayleigh-taylor"), "pressure-energy",
                      "cubic-spline").viscosity is False


def test_null_test_is_an_exact_steady_state_and_scores_its_deviation():
    p = get_problem("kelvin-helmholtz-null")
    ps = p.initial_state(16)
    assert np.all(ps.density == 1.0) and np.all(ps.velocities[:, 0] == 0.0)
    ref = p.reference()(ps.positions, 1.0)
    assert np.all(ref.density == 1.0) and np.all(ref.pressure == p.pressure)
    assert p.linear_growth() is None
    t = np.linspace(0, 2, 41)
    ok = p.probe_scores(t, {"amplitude": 0.01 * (1 - 0.05 * t / 2)}, {}, "x", 16, True)
    assert ok["null_test"] == "pass" and ok["null_test_max_deviation"] == pytest.approx(0.05)
    bad = p.probe_scores(t, {"amplitude": 0.01 * np.abs(np.cos(2.43 * t))}, {}, "x", 16, True)
    assert bad["null_test"] == "fail" and bad["null_test_max_deviation"] > 0.9
    with pytest.raises(ValueError, match="uniform fluid at rest"):
        p.with_options(profile=get_problem("kelvin-helmholtz").profile)


def test_scenes_take_given_positions_of_the_right_shape():
    kh = get_problem("kelvin-helmholtz")
    rows = kh.initial_state(16)
    again = kh.initial_state(16, positions=rows.positions)
    assert np.array_equal(again.positions, rows.positions)
    with pytest.raises(ValueError, match="shape"):
        kh.initial_state(16, positions=rows.positions[:-1])
    with pytest.raises(ValueError, match="glass"):
        get_problem("sod").relaxation_start(16)


def test_square_scores_the_whole_run_not_one_phase():
    """Time mean (trapezoidal, uneven probe times) and largest L1 over the run."""
    p = get_problem("square")
    times = [0.0, 0.5, 1.0, 2.0]
    series = {"L1_density": [0.1, 0.3, 0.2, 0.2]}
    s = p.probe_scores(times, series, {}, "cubic-spline", 16, True)
    # (0.2 * 0.5 + 0.25 * 0.5 + 0.2 * 1.0) / 2 by hand
    assert s["L1_density_mean"] == pytest.approx(0.2125, rel=1e-12)
    assert s["L1_density_max"] == 0.3 and s["L1_density_end"] == 0.2
    cut = p.probe_scores(times[:2], {"L1_density": [0.1, 0.3]}, {}, "cubic-spline", 16,
                         False)
    assert math.isnan(cut["L1_density_mean"]) and math.isnan(cut["L1_density_max"])
    assert cut["L1_density_end"] == 0.3  # the last value reached is still reported
