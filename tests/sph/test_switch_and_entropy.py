"""The conductivity switch (Price 2008) and the pressure-entropy fixes of issue 9.

* The switch: alpha_u starts at its steady value, is 0 where u is uniform
  (no source), rises where u has a kink, never leaves [0, alpha_u], and
  decays once the kink is gone; constant alpha_u stays as an option.
* Pressure-entropy: the initial A is P / rho_true^gamma (the problem's own
  density, not the smoothed one), and dA/dt uses rho_bar = y / A^(1/gamma),
  so that (gamma - 1)^-1 rho_bar^(gamma-1) dA/dt is exactly the dissipative
  du/dt of its own u = A rho_bar^(gamma-1)/(gamma-1).
"""

import numpy as np
import pytest

from problems import get_problem
from reports.runners.sph import build_simulation, scheme_for
from solvers.sph.scheme import SchemeConfig
from solvers.sph.simulation import SPHSimulation
from tests.sph.helpers import lattice, make_particle_set

pytestmark = pytest.mark.usefixtures("one_numba_thread")


def _slab(u, n=32):
    """A periodic 1-d lattice of unit density with the given u(x)."""
    pos = lattice((n,), (0.0,), (1.0,))
    return make_particle_set(pos, np.zeros_like(pos), np.full(n, 1.0 / n), u(pos[:, 0]),
                             np.full(n, 1.2 / n), (0.0,), (1.0,), (True,))


def test_switch_is_off_for_uniform_u_and_on_at_a_kink():
    scheme = SchemeConfig("density-energy", viscosity=False, conductivity=True)
    flat = SPHSimulation(_slab(lambda x: np.full_like(x, 2.0)), scheme, 5.0 / 3.0)
    assert flat.initialise() == "ok"
    assert np.all(flat.alpha_u == 0.0)  # no source where u has no Laplacian
    step = SPHSimulation(_slab(lambda x: np.where(np.abs(x - 0.5) < 0.25, 1.0, 4.0)),
                         scheme, 5.0 / 3.0)
    assert step.initialise() == "ok"
    x = step.positions()[:, 0]
    near = np.min(np.abs(np.abs(x - 0.5) - 0.25)) + 1e-9 >= np.abs(np.abs(x - 0.5) - 0.25)
    assert np.all(step.alpha_u[near] > 0.5) and step.alpha_u.max() <= 1.0
    far = np.abs(np.abs(x - 0.5) - 0.25) > 0.1
    assert np.all(step.alpha_u[far] < 0.05 * step.alpha_u.max())


def test_switch_decays_without_a_source_and_grows_with_one():
    """One implicit step: alpha / (1 + dt/tau) without a source; towards S tau with one."""
    from solvers.sph.conductivity import DECAY, update_alpha_u

    n = 4
    h, vsig, u = np.full(n, 0.1), np.full(n, 2.0), np.full(n, 1.0)
    active = np.ones(n, dtype=bool)
    alpha = np.full(n, 0.8)
    update_alpha_u(0.01, 1.0, DECAY, np.zeros(n), u, h, vsig, active, alpha)
    tau = h[0] / (DECAY * vsig[0])
    assert np.allclose(alpha, 0.8 / (1.0 + 0.01 / tau), rtol=1e-14)
    lap = np.array([0.0, 1.0, 10.0, 1e6])  # source S = h |lap u| / sqrt(u)
    alpha[:] = 0.0
    update_alpha_u(0.0, 1.0, DECAY, lap, u, h, vsig, active, alpha)  # steady value
    assert np.allclose(alpha, np.minimum(1.0, h * lap * tau), rtol=1e-14)
    assert alpha[-1] == 1.0  # clipped at alpha_u


def test_velocity_signal_conducts_only_where_particles_approach_or_recede():
    """At rest, a u step (a pressure step at uniform density) conducts with the
    pressure signal sqrt(|dP|/rho) and not with the velocity one |v_ij . r_ij|/r;
    a compressive flow switches the velocity signal on, with the same energy
    bookkeeping (the conduction terms sum to zero)."""
    step = _slab(lambda x: np.where(np.abs(x - 0.5) < 0.25, 1.0, 4.0))
    rates = {}
    for signal in ("pressure", "velocity"):
        scheme = SchemeConfig("density-energy", viscosity=False, conductivity=True,
                              conductivity_switch=False, conductivity_signal=signal)
        sim = SPHSimulation(step, scheme, 5.0 / 3.0)
        assert sim.initialise() == "ok"
        rates[signal] = sim.mass * sim.rates()["du_visc_dt"]
    assert np.abs(rates["pressure"]).max() > 0.0
    assert np.all(rates["velocity"] == 0.0)
    moving = make_particle_set(step.positions, 0.1 * np.sin(2 * np.pi * step.positions),
                               step.masses, step.internal_energy, step.h, (0.0,), (1.0,),
                               (True,))
    scheme = SchemeConfig("density-energy", viscosity=False, conductivity=True,
                          conductivity_switch=False, conductivity_signal="velocity")
    sim = SPHSimulation(moving, scheme, 5.0 / 3.0)
    assert sim.initialise() == "ok"
    cond = sim.mass * sim.rates()["du_visc_dt"]
    assert np.abs(cond).max() > 0.0
    assert abs(cond.sum()) <= 1e-12 * np.abs(cond).sum()


def test_unknown_conductivity_signal_is_refused():
    with pytest.raises(ValueError, match="unknown conductivity_signal 'sound'"):
        SchemeConfig("density-energy", conductivity=True, conductivity_signal="sound")


def test_constant_alpha_u_is_kept_as_an_option():
    scheme = SchemeConfig("density-energy", conductivity=True, conductivity_switch=False,
                          alpha_u=0.7)
    sim = SPHSimulation(_slab(lambda x: 1.0 + x), scheme, 5.0 / 3.0)
    assert sim.initialise() == "ok"
    assert np.all(sim.alpha_u == 0.7)


def test_pressure_entropy_takes_a_from_the_true_density():
    p = get_problem("square")
    ps = p.initial_state(16)
    sim = build_simulation(p, ps, scheme_for(p, "pressure-entropy", "cubic-spline"))
    assert sim.initialise() == "ok"
    exact = p.pressure / ps.density ** p.gamma
    assert np.allclose(sim.e, exact, rtol=1e-14)
    # the smoothed density is far from the true one at the square's edges ...
    assert np.max(np.abs(sim.rho / ps.density - 1.0)) > 0.2
    # ... and A from it would put the same error into the weights: the initial
    # pressure is closer to uniform with the true density's A.
    assert np.max(np.abs(sim.pressure / p.pressure - 1.0)) < 0.5


def test_pressure_entropy_rate_of_a_uses_rho_bar():
    p = get_problem("kelvin-helmholtz")
    sim = build_simulation(p, p.initial_state(16), scheme_for(p, "pressure-entropy",
                                                              "cubic-spline"))
    rates = sim.rates()
    g = p.gamma
    rho_bar = sim.y / sim.e ** (1.0 / g)
    du_visc = rates["du_visc_dt"]
    assert np.any(du_visc > 0)
    implied = rho_bar ** (g - 1.0) * rates["de_dt"] / (g - 1.0)
    assert np.allclose(implied, du_visc, rtol=1e-12, atol=1e-14 * np.abs(du_visc).max())


def test_pressure_entropy_heats_from_a_cold_start():
    """A = 0 makes rho_bar = y / A^(1/g) a 0/0; converging cold streams must still heat
    (finite, positive A where viscosity acts) instead of turning into NaN."""
    n = 64
    pos = lattice((n,), (0.0,), (1.0,))
    x = pos[:, 0]
    vel = np.where(x < 0.5, 1.0, -1.0)[:, None] * np.sin(2 * np.pi * x)[:, None] ** 2
    ps = make_particle_set(pos, vel, np.full(n, 1.0 / n), np.zeros(n), np.full(n, 1.2 / n),
                           (0.0,), (1.0,), (True,))
    sim = SPHSimulation(ps, SchemeConfig(formulation="pressure-entropy"), 5.0 / 3.0)
    assert sim.initialise() == "ok"
    assert np.all(sim.e == 0.0)
    for _ in range(20):
        assert sim.step(dt_max=1e-3) == "ok"
    assert np.all(np.isfinite(sim.e)) and np.all(sim.e >= 0.0) and sim.e.max() > 0.0
