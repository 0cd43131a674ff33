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
