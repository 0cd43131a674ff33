"""Arrangements and their diagnostics: the static mode test, glasses, the pairing map."""

import math

import numpy as np
import pytest

from problems import get_problem
from problems.arrangements.glass import density_noise, min_pair_distance, random_start, relax
from problems.arrangements.modes import mode_omega2
from problems.arrangements.pairing import PAIRED_BELOW, pairing_cell
from problems.lattices import lattice_density_error
from reports.runners.sph import scheme_for

pytestmark = pytest.mark.usefixtures("one_numba_thread")


def test_static_test_of_the_rows_reproduces_the_issue():
    """The KH null arrangement (uniform rows), cubic spline at eta 1.2: omega^2 = 5.97,
    5.90, 5.89 at N = 32, 64, 128 (issue 9), 6.16 at N = 16; the odd part makes it
    independent of the displacement amplitude."""
    null = get_problem("kelvin-helmholtz-null")
    ps = null.initial_state(16)
    scheme = scheme_for(null, "density-energy", "cubic-spline", eta=1.2)
    w2 = [mode_omega2(ps, scheme, null.gamma, null.wavenumber, amplitude=a)
          for a in (1e-3, 1e-2)]
    assert w2[0] == pytest.approx(6.16, abs=0.01)
    assert w2[1] == pytest.approx(w2[0], rel=1e-3)


def test_static_test_of_a_longitudinal_mode_is_the_sound_speed():
    """Displacement along the wave: omega^2 -> c_T^2 k^2 at long wavelength, with the
    isothermal c_T^2 = P/rho (the static test holds u fixed). Measured: 3.7 % above."""
    null = get_problem("kelvin-helmholtz-null")
    ps = null.initial_state(32)
    scheme = scheme_for(null, "density-energy", "wendland-c6", eta=2.4)
    k = 2.0 * math.pi
    c2 = null.pressure / null.profile.rho1
    w2 = mode_omega2(ps, scheme, null.gamma, k, axis=0, polarisation=0)
    assert w2 == pytest.approx(c2 * k * k, rel=0.05)


def test_glass_relaxes_below_the_noise_tolerance_and_is_cached(tmp_path):
    """One relaxation: equal masses, noise < 1e-3 from a random start, cached per config."""
    from reports.contact.arrangements import glass_config, glass_key, glass_positions

    sq = get_problem("square")
    scheme = scheme_for(sq, "density-energy", "wendland-c6", eta=2.4)
    first, info = glass_positions(sq, 24, scheme, cache_dir=tmp_path)
    assert info["converged"] and info["noise"] < 1e-3 and not info["cached"]
    assert min_pair_distance(first, (0, 0), (1, 1), (True, True)) * 24 > 0.5
    again, info2 = glass_positions(sq, 24, scheme, cache_dir=tmp_path)
    assert info2["cached"] and np.array_equal(first, again)
    assert len(list(tmp_path.glob("*.h5"))) == 1
    other = scheme_for(sq, "density-energy", "wendland-c6", eta=2.6)
    assert glass_key(glass_config(sq, 24, other)) != info["key"]
    state = sq.initial_state(24, positions=first)
    assert np.ptp(state.masses) == 0.0
    assert state.n == 24**2 + int(np.sum(~sq.inside(first)))


def test_density_noise_ignores_a_uniform_offset():
    rho = np.array([1.0, 1.01, 0.99])
    assert density_noise(1.5 * rho, np.ones(3)) == pytest.approx(density_noise(rho, 1.0))


def test_random_start_is_stratified_by_cumulative_mass():
    pos = random_start(1000, (0, 0), (1, 1), lambda q: q**2, axis=1, seed=3)
    assert np.all(np.diff(pos[:, 1]) > 0)
    assert np.all((pos >= 0) & (pos <= 1))


def test_lattice_density_bias():
    """M6 at eta 1 is a partition of unity on a 1-d lattice; M4 at 1.2 is off by 1.8e-3."""
    assert abs(lattice_density_error("quintic", 1.0, 1)) < 1e-14
    assert lattice_density_error("cubic-spline", 1.2, 1) == pytest.approx(1.76e-3, rel=0.01)


@pytest.mark.parametrize("kernel,paired", [("cubic-spline", True), ("wendland-c6", False)])
def test_b_splines_pair_and_wendland_kernels_do_not(kernel, paired):
    """Dehnen & Aly (2012): M4 pairs at eta 2.5 in 2-d; Wendland C6 does not."""
    r = pairing_cell(kernel, 2.5, 2)
    assert r.relax_status == "ok"
    assert r.paired is paired
    assert (r.min_pair < PAIRED_BELOW) is paired


def test_relax_keeps_boundary_particles_in_place():
    rt = get_problem("rayleigh-taylor")
    start, target = rt.relaxation_start(24)
    scheme = scheme_for(rt, "density-energy", "cubic-spline", eta=1.2)
    out = relax(start, target, scheme, max_steps=20)
    band = start.boundary
    assert np.array_equal(out.positions[band], start.positions[band])
    assert not np.array_equal(out.positions[~band], start.positions[~band])
    state = rt.initial_state(24, positions=out.positions)
    assert np.array_equal(state.boundary, band)
    with pytest.raises(ValueError, match="bands"):
        moved = out.positions.copy()
        moved[band] += 1e-3
        rt.initial_state(24, positions=moved)
