"""The smoothing-length solve, the density sums, and input validation.

The h solver (``solvers.sph.density.solve_density``) stops when the Newton
correction ``|F / F'| < tol * h`` for ``F(h) = rho(h) - m eta^d / h^d`` and
returns rho at that h. With ``G = rho h^d / (m eta^d) - 1 = F h^d / (m eta^d)``
this gives the bound checked here, per particle,

    |G_i| < tol * (h_i^(d+1) F'_i / (m_i eta^d))
          = tol * (d + h_i^(d+1) (d rho_i / d h_i) / (m_i eta^d))
          ~ tol * d / f_i   (to first order in G; f_i the grad-h factor),

with a round-off allowance of 1e-13. It is checked for tolerances 1e-3,
1e-5, 1e-8 and 1e-11 (the scheme default is 1e-6; loose ones put the bound
far from round-off), for every kernel but the Gaussian, with every
particle's status ``H_OK`` and the failure counter at zero. The bound is
sharp: measured max |G| / bound = 0.9997, max |G| / tol = 3.0 (3-d).
rho, y = sum_j x_j W_ij(h_i), d rho/dh, the neighbour counts and the grad-h
factors are checked against independent brute-force numpy sums, d rho/dh
also against a finite difference in h.

The truncated Gaussian kernel jumps by ~1e-4 of its peak at q = 3, so
rho(h) h^d jumps where a neighbour crosses 3h and the condition may have no
root; the solver then stops once its bracket is narrower than tol * h around
the jump and flags the particle ``H_NOT_CONVERGED``. Such a particle must sit
on a jump: a neighbour within tol of the support edge, and |G| within the
bound plus the jump m_j w(3^-) / (m_i eta^d) (checked).

Input validation (``SchemeConfig``, ``ParticleSet.validate``, gamma) is at
the end of this module.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from solvers.sph.density import H_NOT_CONVERGED, H_OK
from solvers.sph.formulations import FORMULATIONS
from solvers.sph.kernels import KERNELS, kernel_values
from solvers.sph.scheme import SchemeConfig
from solvers.sph.simulation import SPHSimulation
from tests.sph.helpers import (
    SMOOTH_KERNEL_NAMES,
    Scene,
    brute_smoothed,
    make_particle_set,
    pair_separations,
    scenes,
    simulate,
)

pytestmark = pytest.mark.usefixtures("one_numba_thread")

FORMS = sorted(FORMULATIONS)
ROUNDOFF = 1e-13
SUM_RTOL = 1e-12  # solver sums against numpy sums (different summation order)


def condition_and_bound(sim):
    """Per particle ``G`` and its bound from the Newton stopping rule."""
    d = sim.dim
    target = sim.mass * sim.eta**d
    hd = sim.h**d
    g = sim.rho * hd / target - 1.0
    bound = sim.scheme.h_tolerance * (d + sim.h * hd * sim.drho_dh / target)
    return g, bound


@pytest.mark.parametrize("formulation", FORMS)
@given(scene=scenes(kernels=SMOOTH_KERNEL_NAMES),
       tol=st.sampled_from((1e-3, 1e-5, 1e-8, 1e-11)))
def test_h_condition_met_to_the_newton_tolerance(formulation, scene, tol):
    sim, _ = simulate(scene.build(), scene.scheme(formulation, h_tolerance=tol),
                      scene.gamma)
    np.testing.assert_array_equal(sim.hstatus, H_OK)
    assert sim.h_failures == 0
    g, bound = condition_and_bound(sim)
    assert np.all(bound > 0.0)
    assert np.all(np.abs(g) <= bound + ROUNDOFF), np.max(np.abs(g) / bound)
    # The simpler first-order form of the bound, with 1% slack for the G term.
    assert np.all(np.abs(g) <= 1.01 * tol * sim.dim / sim.f_gradh + ROUNDOFF)


def jump_allowance(sim, pset, rows):
    """Jump of ``G`` at the support edge, for the particles ``rows``.

    Where W jumps at q = support (the truncated Gaussian), rho(h) h^d jumps
    by m_j w(support^-) / h^d each time h passes r_ij / support, and the
    condition can have no root. The solver then stops once its bracket is
    narrower than tol * h around the jump: ``|G|`` may exceed the Newton
    bound by the jump, but only with a neighbour within tol of the edge.
    """
    kernel = KERNELS[sim.scheme.kernel]
    w_edge, _ = kernel_values(kernel.name, kernel.support * (1.0 - 1e-12), 1.0, sim.dim)
    r = np.linalg.norm(pair_separations(pset.positions, pset.box_lo, pset.box_hi,
                                        pset.periodic, rows), axis=2)
    edge = kernel.support * sim.h[rows, None]
    on_edge = np.abs(r - edge) <= 2.0 * sim.scheme.h_tolerance * edge
    return (on_edge @ sim.mass) * float(w_edge) / (sim.mass[rows] * sim.eta**sim.dim)


@given(scene=scenes())
def test_h_condition_met_or_flagged_for_every_kernel(scene):
    """Every kernel, the Gaussian included: H_OK particles meet the Newton
    bound; any other particle is H_NOT_CONVERGED, counted, and sits on a
    kernel jump (a neighbour within tol of the support edge, |G| within the
    bound plus the jump): the condition has no root there."""
    pset = scene.build()
    sim, _ = simulate(pset, scene.scheme("density-energy"), scene.gamma)
    assert set(np.unique(sim.hstatus)) <= {H_OK, H_NOT_CONVERGED}
    assert sim.h_failures == np.count_nonzero(sim.hstatus == H_NOT_CONVERGED)
    g, bound = condition_and_bound(sim)
    ok = sim.hstatus == H_OK
    assert np.all(np.abs(g[ok]) <= bound[ok] + ROUNDOFF)
    flagged = np.flatnonzero(~ok)
    if flagged.size:
        assert scene.kernel == "gaussian", flagged
        allowance = jump_allowance(sim, pset, flagged)
        assert np.all(allowance > 0.0)
        assert np.all(np.abs(g[flagged]) <= bound[flagged] + allowance + ROUNDOFF)


def test_gaussian_condition_without_root_is_flagged_at_the_jump():
    """Particle 154 of this set has no root: G jumps from -1.69e-5 to
    +1.85e-5 where a neighbour crosses q = 3. The solver must stop at the
    jump and flag the particle (not call it converged, not iterate on)."""
    scene = Scene(dim=2, periodic=(True, True), kernel="gaussian", seed=2, jitter=0.2,
                  mass_ratio=2.0, origin=3.0)
    pset = scene.build()
    sim, _ = simulate(pset, scene.scheme("density-energy", viscosity=False), scene.gamma)
    flagged = np.flatnonzero(sim.hstatus != H_OK)
    np.testing.assert_array_equal(flagged, [154])
    assert sim.hstatus[154] == H_NOT_CONVERGED
    assert sim.h_failures == 1
    assert sim.h_iterations[154] < sim.scheme.h_max_iterations
    g, bound = condition_and_bound(sim)
    allowance = jump_allowance(sim, pset, flagged)
    assert abs(g[154]) > bound[154]  # the bound cannot be met ...
    assert allowance[0] > 0.0  # ... because a neighbour sits on the jump
    assert abs(g[154]) <= bound[154] + allowance[0] + ROUNDOFF


@pytest.mark.parametrize("formulation", FORMS)
@given(scene=scenes())
def test_sums_equal_brute_force(formulation, scene):
    """rho, y, d rho/dh, d y/dh, neighbour counts and f against numpy sums."""
    pset = scene.build()
    sim, _ = simulate(pset, scene.scheme(formulation), scene.gamma)
    geo = (sim.h, pset.box_lo, pset.box_hi, pset.periodic)
    rho, drho, count = brute_smoothed(scene.kernel, pset.positions, sim.mass, *geo)
    y, dy, _ = brute_smoothed(scene.kernel, pset.positions, sim.xw, *geo)
    np.testing.assert_allclose(sim.rho, rho, rtol=SUM_RTOL)
    np.testing.assert_allclose(sim.y, y, rtol=SUM_RTOL)
    np.testing.assert_allclose(sim.drho_dh, drho, rtol=0,
                               atol=SUM_RTOL * np.max(np.abs(drho)))
    np.testing.assert_allclose(sim.dy_dh, dy, rtol=0, atol=SUM_RTOL * np.max(np.abs(dy)))
    np.testing.assert_array_equal(sim.nngb, count)
    f = 1.0 / (1.0 + sim.h * drho / (scene.dim * rho))
    np.testing.assert_allclose(sim.f_gradh, f, rtol=1e-10)
    if FORMULATIONS[formulation].density_based:
        np.testing.assert_array_equal(sim.xw, sim.mass)


@given(scene=scenes(kernels=SMOOTH_KERNEL_NAMES))
def test_drho_dh_against_finite_difference_in_h(scene):
    pset = scene.build()
    sim, _ = simulate(pset, scene.scheme("density-energy"), scene.gamma)
    dh = 1e-5 * sim.h
    geo = (pset.box_lo, pset.box_hi, pset.periodic)
    hi, _, _ = brute_smoothed(scene.kernel, pset.positions, sim.mass, sim.h + dh, *geo)
    lo, _, _ = brute_smoothed(scene.kernel, pset.positions, sim.mass, sim.h - dh, *geo)
    fd = (hi - lo) / (2.0 * dh)
    scale = np.max(np.abs(sim.rho / sim.h))
    np.testing.assert_allclose(sim.drho_dh, fd, rtol=0, atol=1e-6 * scale)


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("kernel", sorted(KERNELS))
def test_n_neighbours_and_eta_describe_the_same_condition(kernel, dim):
    scheme = SchemeConfig(kernel=kernel, n_neighbours=[5.0, 30.0, 60.0][dim - 1])
    eta = scheme.resolved_eta(dim)
    assert scheme.neighbour_number(dim) == pytest.approx(scheme.n_neighbours, rel=1e-12)
    ball = (2.0, math.pi, 4.0 * math.pi / 3.0)[dim - 1]
    assert eta == pytest.approx((scheme.n_neighbours / ball) ** (1 / dim)
                                / KERNELS[kernel].support, rel=1e-12)
    plain = SchemeConfig(kernel=kernel)
    assert plain.resolved_eta(dim) == KERNELS[kernel].default_eta


@given(scene=scenes(dims=(2,), periodic=True, kernels=("cubic-spline",)))
def test_n_neighbours_setting_is_the_solved_condition(scene):
    scheme = SchemeConfig(kernel=scene.kernel, n_neighbours=20.0, viscosity=False)
    sim, _ = simulate(scene.build(), scheme, scene.gamma)
    assert sim.eta == scheme.resolved_eta(2)
    g, bound = condition_and_bound(sim)
    assert np.all(np.abs(g) <= bound + ROUNDOFF)


# ---------------------------------------------------------------------------
# Input validation.


def _good_set(dim=2, periodic=True):
    scene = Scene(dim=dim, periodic=(periodic,) * dim, kernel="cubic-spline", seed=1)
    return scene.build()


@pytest.mark.parametrize("kw, match", [
    ({"formulation": "sph"}, "unknown formulation"),
    ({"formulation": ""}, "unknown formulation"),
    ({"formulation": None}, "unknown formulation"),
    ({"kernel": "cubic"}, "unknown kernel"),
    ({"kernel": None}, "unknown kernel"),
    ({"eta": 1.2, "n_neighbours": 50.0}, "not both"),
    ({"eta": 0.1}, "eta"),
    ({"eta": float("nan")}, "eta"),
    ({"n_neighbours": 1.0}, "n_neighbours"),
    ({"alpha": -1.0}, "alpha"),
    ({"beta": 11.0}, "beta"),
    ({"courant": 0.0}, "courant"),
    ({"skin": 1.5}, "skin"),
    ({"h_tolerance": 0.0}, "h_tolerance"),
    ({"h_tolerance": 0.1}, "h_tolerance"),
    ({"h_max_iterations": 2}, "h_max_iterations"),
    ({"alpha_u": -0.1}, "alpha_u"),
    ({"conductivity": True, "formulation": "pressure-energy"}, "conductivity"),
    ({"conductivity": True, "formulation": "pressure-entropy"}, "conductivity"),
])
def test_scheme_config_rejects_bad_values(kw, match):
    with pytest.raises(ValueError, match=match):
        SchemeConfig(**kw)


def test_scheme_config_rejects_unhashable_names():
    with pytest.raises(ValueError, match="unknown formulation"):
        SchemeConfig(formulation=["density-energy"])
    with pytest.raises(ValueError, match="unknown kernel"):
        SchemeConfig(kernel=["cubic-spline"])


def test_scheme_errors_list_the_known_names():
    with pytest.raises(ValueError) as err:
        SchemeConfig(formulation="nope")
    assert all(name in str(err.value) for name in FORMULATIONS)
    with pytest.raises(ValueError) as err:
        SchemeConfig(kernel="nope")
    assert all(name in str(err.value) for name in KERNELS)


def test_balsara_in_1d_is_refused():
    pset = _good_set(dim=1)
    with pytest.raises(ValueError, match="Balsara"):
        SPHSimulation(pset, SchemeConfig(balsara=True), 1.4)
    # The default (None) is simply off in 1-d.
    assert not SchemeConfig().uses_balsara(1)
    assert SchemeConfig().uses_balsara(2)
    assert not SchemeConfig(viscosity=False).uses_balsara(3)


@pytest.mark.parametrize("gamma", [1.0, 0.5, -2.0, float("nan"), float("inf")])
def test_gamma_must_exceed_one(gamma):
    with pytest.raises(ValueError, match="gamma"):
        SPHSimulation(_good_set(), SchemeConfig(), gamma)


def _corrupt(field, index, value):
    pset = _good_set()
    arr = np.array(getattr(pset, field), dtype=float)
    arr[index] = value
    setattr(pset, field, arr)
    return pset


@pytest.mark.parametrize("field, index, value, match", [
    ("positions", (3, 0), np.nan, "positions contains NaN"),
    ("positions", (0, 1), np.inf, "positions contains NaN"),
    ("velocities", (2, 1), np.nan, "velocities contains NaN"),
    ("masses", 4, np.nan, "masses contains NaN"),
    ("internal_energy", 0, np.nan, "internal_energy contains NaN"),
    ("h", 1, np.nan, "h contains NaN"),
    ("masses", 5, 0.0, "masses must be > 0"),
    ("masses", 5, -1.0, "masses must be > 0"),
    ("internal_energy", 2, -0.5, "internal energy"),
    ("h", 3, 0.0, "smoothing lengths"),
    ("positions", (0, 0), -0.01, "outside the periodic box"),
    ("positions", (0, 1), 1e3, "outside the periodic box"),
])
def test_particle_set_validation(field, index, value, match):
    pset = _corrupt(field, index, value)
    with pytest.raises(ValueError, match=match):
        pset.validate()
    with pytest.raises(ValueError, match=match):
        SPHSimulation(pset, SchemeConfig(), 5.0 / 3.0)


def test_particle_on_the_upper_periodic_face_is_outside():
    pset = _good_set()
    pset.positions[0, 0] = pset.box_hi[0]
    with pytest.raises(ValueError, match="outside the periodic box"):
        pset.validate()


def test_particle_set_shape_and_box_errors():
    pset = _good_set()
    pset.masses = pset.masses[:-1]
    with pytest.raises(ValueError, match="masses has shape"):
        pset.validate()
    pset = _good_set()
    pset.box_hi = pset.box_lo.copy()
    with pytest.raises(ValueError, match="box_hi must exceed box_lo"):
        pset.validate()
    one = make_particle_set(np.zeros((1, 1)), np.zeros((1, 1)), [1.0], [1.0], [1.0],
                            [0.0], [1.0], [True])
    with pytest.raises(ValueError, match="at least 2 particles"):
        one.validate()
    four = make_particle_set(np.zeros((3, 4)), np.zeros((3, 4)), np.ones(3), np.ones(3),
                             np.ones(3), np.zeros(4), np.ones(4), np.ones(4, dtype=bool))
    with pytest.raises(ValueError, match="dimension must be 1, 2 or 3"):
        four.validate()


def test_boundary_particles_need_positive_density():
    pset = _good_set()
    pset.boundary = np.zeros(pset.n, dtype=bool)
    pset.boundary[:3] = True
    with pytest.raises(ValueError, match="exact initial density"):
        pset.validate()
    pset.density = np.ones(pset.n)
    pset.validate()
    pset.density[1] = 0.0
    with pytest.raises(ValueError, match="boundary densities must be > 0"):
        pset.validate()
    pset.density[1] = -1.0
    with pytest.raises(ValueError, match="boundary densities must be > 0"):
        pset.validate()


@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("bound", ["box_lo", "box_hi"])
def test_nan_box_bounds_are_rejected(bound, periodic):
    pset = _good_set(periodic=periodic)
    arr = np.array(getattr(pset, bound))
    arr[0] = np.nan
    setattr(pset, bound, arr)
    with pytest.raises(ValueError, match="box bounds must be finite"):
        pset.validate()


def test_particles_outside_an_open_box_are_rejected():
    pset = _good_set(periodic=False)
    pset.positions[0, 0] = pset.box_hi[0] + 10.0
    with pytest.raises(ValueError, match="outside the box bounds along an open axis"):
        pset.validate()
    pset.positions[0, 0] = pset.box_hi[0]  # the closed upper face is allowed
    pset.validate()
    pset.positions[0, 0] = np.nextafter(pset.box_lo[0], -np.inf)
    with pytest.raises(ValueError, match="outside the box bounds along an open axis"):
        pset.validate()
