"""Conservation properties of the SPH rates, for every formulation.

Over random jittered-lattice particle sets (unequal masses, non-uniform u,
random velocities; periodic, open and mixed boxes; 1-, 2- and 3-d; every
kernel) the instantaneous rates of ``SPHSimulation.rates()`` must conserve

* linear momentum:  |sum m_i a_i| <= 1e-12 sum |m_i a_i|;
* angular momentum (open boxes, 2-/3-d):
  |sum m_i r_i x a_i| <= 1e-12 sum |m_i r_i x a_i|;
* total energy:     |sum m_i (v_i . a_i + du_i/dt)|
                    <= 1e-12 (sum |m_i v_i . a_i| + sum |m_i du_i/dt|),

with and without artificial viscosity (du/dt includes viscous heating).
Viscous heating is >= 0 for every particle, entropy never decreases, and
entropy is exactly constant without viscosity.

Energy conservation above is a pairwise identity of the force loop: it holds
for any grad-h coefficients, so on its own it cannot tell a wrong grad-h
term. :func:`test_du_dt_is_the_time_derivative_of_u` therefore checks every
particle's du/dt (and d rho/dt) against a finite-difference time derivative of
its own u (and rho) along the motion, with the smoothing lengths re-solved
at the displaced positions: that is the check that catches a wrong grad-h
term. Measured over 40 random sets x 4 formulations: the rates agree with
the differences to <= 1.7e-8 of the largest |du/dt| (tolerance 1e-6), while
the same prediction without the grad-h correction misses by 2.3e-2 to 0.6
(median 0.22). Artificial conductivity and uniform gravity are checked for
the same conservation laws. Finally a uniform lattice at rest has zero
acceleration to round-off (measured 2e-15 of P / (rho h); tolerance 1e-12).

Measured worst residuals over 150 random sets x 4 formulations x viscosity
on/off: momentum 2.2e-15, energy 3.2e-16, angular momentum 1.9e-16.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from solvers.sph.formulations import FORMULATIONS
from solvers.sph.kernels import KERNELS
from solvers.sph.scheme import SchemeConfig
from solvers.sph.simulation import SPHSimulation
from tests.sph.helpers import (
    SMOOTH_KERNEL_NAMES,
    brute_smoothed,
    lattice,
    lattice_h_table,
    make_particle_set,
    relative_residual,
    scenes,
    simulate,
    translated,
)

pytestmark = pytest.mark.usefixtures("one_numba_thread")

FORMS = sorted(FORMULATIONS)
MOMENTUM_RTOL = 1e-12
ANGULAR_RTOL = 1e-12
ENERGY_RTOL = 1e-12
# Finite-difference time derivative against the rates (see the module doc).
FD_RTOL = 1e-6
# Lattice at rest: |a_i| relative to the pressure-force scale P / (rho h).
LATTICE_RTOL = 1e-12


def _momentum_residual(sim, acc):
    f = sim.mass[:, None] * acc
    return relative_residual(f.sum(axis=0), np.linalg.norm(f, axis=1))


def _torques(sim, acc):
    x = sim.positions()
    f = sim.mass[:, None] * acc
    if sim.dim == 2:
        return (x[:, 0] * f[:, 1] - x[:, 1] * f[:, 0])[:, None]
    return np.cross(x, f)


def _energy_residual(sim, rates):
    power = sim.mass * np.sum(sim.velocities() * rates["acceleration"], axis=1)
    heat = sim.mass * rates["du_dt"]
    total = power.sum() + heat.sum()
    return relative_residual(np.array([total]), np.abs(power) + np.abs(heat))


@pytest.mark.parametrize("viscosity", [False, True], ids=["inviscid", "viscous"])
@pytest.mark.parametrize("formulation", FORMS)
@given(scene=scenes())
def test_momentum_and_energy_conserved(formulation, viscosity, scene):
    sim, r = simulate(scene.build(), scene.scheme(formulation, viscosity=viscosity),
                      scene.gamma)
    acc = r["acceleration"]
    assert np.all(np.isfinite(acc)) and np.all(np.isfinite(r["du_dt"]))
    assert np.any(acc != 0.0)  # a non-trivial force field
    assert _momentum_residual(sim, acc) <= MOMENTUM_RTOL
    assert _energy_residual(sim, r) <= ENERGY_RTOL


@pytest.mark.parametrize("viscosity", [False, True], ids=["inviscid", "viscous"])
@pytest.mark.parametrize("formulation", FORMS)
@given(scene=scenes(dims=(2, 3), periodic=False))
def test_angular_momentum_conserved_in_open_boxes(formulation, viscosity, scene):
    sim, r = simulate(scene.build(), scene.scheme(formulation, viscosity=viscosity),
                      scene.gamma)
    tq = _torques(sim, r["acceleration"])
    assert relative_residual(tq.sum(axis=0), np.linalg.norm(tq, axis=1)) <= ANGULAR_RTOL


@pytest.mark.parametrize("formulation", FORMS)
@given(scene=scenes())
def test_viscous_heating_nonnegative_and_entropy_nondecreasing(formulation, scene):
    sim, r = simulate(scene.build(), scene.scheme(formulation, viscosity=True),
                      scene.gamma)
    heat = r["du_visc_dt"]
    assert np.all(heat >= 0.0)
    # Random velocities always contain approaching pairs: heating is not vacuous.
    assert heat.sum() > 0.0
    if FORMULATIONS[formulation].evolves_entropy:
        assert np.all(r["de_dt"] >= 0.0)
    else:
        # Energy formulations evolve u: de/dt is du/dt (reversible + viscous).
        np.testing.assert_array_equal(r["de_dt"], r["du_dt"])


@pytest.mark.parametrize("formulation", FORMS)
@given(scene=scenes())
def test_inviscid_rates_have_no_dissipation(formulation, scene):
    sim, r = simulate(scene.build(), scene.scheme(formulation, viscosity=False),
                      scene.gamma)
    np.testing.assert_array_equal(r["du_visc_dt"], 0.0)
    if FORMULATIONS[formulation].evolves_entropy:
        np.testing.assert_array_equal(r["de_dt"], 0.0)


DENSITY_FORMS = [f for f in FORMS if FORMULATIONS[f].density_based]


@pytest.mark.parametrize("switch,signal", [(True, "pressure"), (False, "pressure"),
                                           (True, "velocity")],
                         ids=["switch", "constant", "velocity-signal"])
@pytest.mark.parametrize("viscosity", [False, True], ids=["inviscid", "viscous"])
@pytest.mark.parametrize("formulation", DENSITY_FORMS)
@given(scene=scenes(u_spread=(1.5, 3.0)))
def test_conduction_conserves_energy_and_produces_entropy(formulation, viscosity, switch,
                                                          signal, scene):
    """Artificial conductivity moves heat between particles: it conserves
    momentum and energy to round-off, and, with K_ij <= 0 the pair
    coefficient, sum_i dU_i / u_i = -sum_pairs K_ij (u_i - u_j)^2 / (u_i u_j)
    >= 0 (entropy production; T is proportional to u). With the Price (2008)
    switch the per-particle strengths lie in [0, alpha_u]."""
    sim, r = simulate(scene.build(), scene.scheme(formulation, viscosity=viscosity,
                                                  conductivity=True,
                                                  conductivity_switch=switch,
                                                  conductivity_signal=signal), scene.gamma)
    assert np.all((sim.alpha_u >= 0.0) & (sim.alpha_u <= sim.scheme.alpha_u))
    assert _momentum_residual(sim, r["acceleration"]) <= MOMENTUM_RTOL
    assert _energy_residual(sim, r) <= ENERGY_RTOL
    if not viscosity:
        cond = sim.mass * r["du_visc_dt"]  # the dissipative part is conduction alone
        assert np.any(cond != 0.0)
        assert relative_residual(np.array([cond.sum()]), np.abs(cond)) <= ENERGY_RTOL
        ds = cond / sim.internal_energy()
        assert ds.sum() >= -ENERGY_RTOL * np.abs(ds).sum()


@given(scene=scenes(), data=st.data())
def test_uniform_gravity_adds_g_and_conserves_total_energy(scene, data):
    g = np.array(data.draw(st.lists(st.floats(-3.0, 3.0), min_size=scene.dim,
                                    max_size=scene.dim)))
    pset = scene.build()
    scheme = scene.scheme("density-energy")
    sim0, r0 = simulate(pset, scheme, scene.gamma)
    sim = SPHSimulation(pset, scheme, scene.gamma, gravity=g)
    r = sim.rates()
    np.testing.assert_array_equal(r["acceleration"], r0["acceleration"] + g)
    np.testing.assert_array_equal(r["du_dt"], r0["du_dt"])
    # d/dt (kinetic + thermal - sum m g.x) = sum m v.(a - g) + sum m du/dt = 0
    power = sim.mass * np.sum(sim.velocities() * r["acceleration"], axis=1)
    work_g = sim.mass * (sim.velocities() @ g)
    heat = sim.mass * r["du_dt"]
    total = power.sum() - work_g.sum() + heat.sum()
    assert abs(total) <= ENERGY_RTOL * (np.abs(power) + np.abs(work_g) + np.abs(heat)).sum()
    potential = -np.sum(sim.mass * (sim.positions() @ g))
    assert sim.totals()["energy"] == pytest.approx(sim0.totals()["energy"] + potential,
                                                   rel=1e-13, abs=1e-13)


# ---------------------------------------------------------------------------
# du/dt and d rho/dt against finite differences along the motion.


def _state_at(scene, pset, positions, weights):
    """rho and the smoothed y at displaced positions, h re-solved (tight tol)."""
    moved = translated(pset, positions - pset.positions)
    scheme = SchemeConfig(formulation="density-energy", kernel=scene.kernel,
                          viscosity=False, h_tolerance=1e-12)
    sim = SPHSimulation(moved, scheme, scene.gamma)
    sim.initialise()
    assert np.all(sim.hstatus == 0)
    rho, _, _ = brute_smoothed(scene.kernel, moved.positions, sim.mass, sim.h,
                               moved.box_lo, moved.box_hi, moved.periodic)
    y, _, _ = brute_smoothed(scene.kernel, moved.positions, weights, sim.h,
                             moved.box_lo, moved.box_hi, moved.periodic)
    return rho, y


def fd_rates(scene, pset, sim):
    """Fourth-order central differences of rho and y along x(t) = x + t v."""
    v = pset.velocities
    dt = 1e-3 * sim.h.min() / np.abs(v).max()
    vals = {}
    for k in (-2, -1, 1, 2):
        vals[k] = _state_at(scene, pset, pset.positions + k * dt * v, sim.xw)
    out = []
    for q in (0, 1):
        out.append((8.0 * (vals[1][q] - vals[-1][q]) - (vals[2][q] - vals[-2][q]))
                   / (12.0 * dt))
    return out  # d rho/dt, dy/dt


@pytest.mark.parametrize("formulation", FORMS)
@settings(max_examples=8)
@given(scene=scenes(kernels=SMOOTH_KERNEL_NAMES))
def test_du_dt_is_the_time_derivative_of_u(formulation, scene):
    """du_i/dt = (gamma - 1) u_i (dy_i/dt) / y_i with the weights x held fixed.

    This is each formulation's reversible energy equation: P dV work with
    the volume element x/y (y = rho for the density forms; u = A rho^(g-1)
    or A^(1/g) y^(g-1) / (g-1) for the entropy forms).
    """
    pset = scene.build()
    scheme = scene.scheme(formulation, viscosity=False, h_tolerance=1e-12)
    sim, r = simulate(pset, scheme, scene.gamma)
    drho_fd, dy_fd = fd_rates(scene, pset, sim)
    u = sim.internal_energy()
    du_fd = (scene.gamma - 1.0) * u * dy_fd / sim.y
    scale = np.abs(du_fd).max()
    np.testing.assert_allclose(r["du_dt"], du_fd, rtol=0, atol=FD_RTOL * scale)
    np.testing.assert_allclose(r["drho_dt"], drho_fd, rtol=0,
                               atol=FD_RTOL * np.abs(drho_fd).max())


# ---------------------------------------------------------------------------
# Uniform lattice at rest.


def _rest_lattice(kernel, dim):
    h_bulk = lattice_h_table(kernel, dim, 0, 1)[()]
    radius = 1.25 * KERNELS[kernel].support * h_bulk
    side = int(np.ceil(2.1 * radius))
    n_side = [side] * dim
    pos = lattice(n_side, np.zeros(dim), np.array(n_side, dtype=float))
    n = pos.shape[0]
    return make_particle_set(pos, np.zeros((n, dim)), np.ones(n), np.ones(n),
                             np.full(n, h_bulk), np.zeros(dim),
                             np.array(n_side, dtype=float), np.ones(dim, dtype=bool))


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("kernel", sorted(KERNELS))
@pytest.mark.parametrize("formulation", FORMS)
def test_uniform_lattice_at_rest_has_no_acceleration(formulation, kernel, dim):
    sim, r = simulate(_rest_lattice(kernel, dim),
                      SchemeConfig(formulation=formulation, kernel=kernel), 5.0 / 3.0)
    scale = sim.pressure / (sim.rho * sim.h)
    amag = np.linalg.norm(r["acceleration"], axis=1)
    assert np.all(amag <= LATTICE_RTOL * scale), (amag / scale).max()
    np.testing.assert_array_equal(r["du_dt"], 0.0)
    np.testing.assert_array_equal(r["du_visc_dt"], 0.0)
