"""The one-evaluation smoothing-length solve that steps use (``extrapolate=True``).

After a few KDK steps most particles are accepted from the second-order
extrapolation of their first evaluation (``h_iterations == 1``). Their
state is checked against brute-force numpy sums *at the returned h*:

* the condition ``G = rho h^d / (m eta^d) - 1`` within the Newton bound of
  ``test_smoothing_length`` (the extrapolated root is closer than that);
* rho and y to ``RHO_RTOL``; d rho/dh and d y/dh to ``DRHO_ATOL`` of their
  largest magnitude; the neighbour count exactly (no neighbour crosses the
  support edge between the predicted and the returned h);
* div v and |curl v| (Balsara switch) to ``VEL_ATOL`` of their scale.

The extrapolation is accepted where |Delta h| <= sqrt(tol) h, so the
neglected terms are O(tol^1.5) in rho and O(tol) in its derivatives.
Measured worst cases over these scenes (tolerance 1e-6, 81-99 % of the
particles extrapolated): rho and y 1.6e-9, d rho/dh and d y/dh 8.5e-6,
div v and |curl v| 1.6e-6 (relative, as above). For scale, the exact solve
stops with h within tol of the root, which moves rho by ~1e-7 and
d rho/dh by ~1e-4 against their values at the root. The bounds below leave
about a factor of ten.
"""

from __future__ import annotations

import numpy as np
import pytest

from solvers.sph.kernels import kernel_values
from solvers.sph.simulation import OK, SPHSimulation
from tests.sph.helpers import Scene, brute_smoothed, pair_separations

pytestmark = pytest.mark.usefixtures("one_numba_thread")

RHO_RTOL = 2e-8
DRHO_ATOL = 1e-4
VEL_ATOL = 2e-5


def _velocity_sums(kernel, pos, vel, mass, h, rho, box_lo, box_hi, periodic):
    """Brute-force SPH div v and |curl v| (the solver's estimates) at h."""
    dim = pos.shape[1]
    d = pair_separations(pos, box_lo, box_hi, periodic)  # r_i - r_j
    r = np.linalg.norm(d, axis=2)
    _, dwdr = kernel_values(kernel, r, np.broadcast_to(h[:, None], r.shape), dim)
    with np.errstate(invalid="ignore", divide="ignore"):
        g = np.where(r > 0, mass[None, :] * dwdr / r, 0.0)
    v = vel[:, None, :] - vel[None, :, :]
    div = -np.sum(g * np.sum(v * d, axis=2), axis=1) / rho
    v3 = np.zeros(v.shape[:2] + (3,))
    d3 = np.zeros(d.shape[:2] + (3,))
    v3[..., :dim] = v
    d3[..., :dim] = d
    curl = np.linalg.norm(np.sum(g[..., None] * np.cross(v3, d3), axis=1), axis=1) / rho
    return div, curl


@pytest.mark.parametrize("formulation", ["density-energy", "pressure-entropy"])
@pytest.mark.parametrize("kernel", ["cubic-spline", "wendland-c6"])
@pytest.mark.parametrize("dim", [2, 3])
def test_extrapolated_steps_match_exact_sums(formulation, kernel, dim):
    scene = Scene(dim=dim, periodic=(True,) * dim, kernel=kernel, seed=11 + dim,
                  jitter=0.2, v_amp=0.3)
    pset = scene.build()
    sim = SPHSimulation(pset, scene.scheme(formulation, viscosity=True), scene.gamma)
    assert sim.initialise() == OK
    for _ in range(3):
        assert sim.step() == OK
    extrapolated = sim.h_iterations == 1
    assert extrapolated.mean() > 0.5, extrapolated.mean()
    pos = sim.positions()
    geo = (sim.h, pset.box_lo, pset.box_hi, pset.periodic)
    rho, drho, count = brute_smoothed(kernel, pos, sim.mass, *geo)
    y, dy, _ = brute_smoothed(kernel, pos, sim.xw, *geo)
    np.testing.assert_allclose(sim.rho, rho, rtol=RHO_RTOL)
    np.testing.assert_allclose(sim.y, y, rtol=RHO_RTOL)
    np.testing.assert_allclose(sim.drho_dh, drho, rtol=0,
                               atol=DRHO_ATOL * np.max(np.abs(drho)))
    np.testing.assert_allclose(sim.dy_dh, dy, rtol=0, atol=DRHO_ATOL * np.max(np.abs(dy)))
    np.testing.assert_array_equal(sim.nngb, count)
    # The condition holds within the Newton bound (test_smoothing_length).
    target = sim.mass * sim.eta**dim
    g = rho * sim.h**dim / target - 1.0
    bound = sim.scheme.h_tolerance * (dim + sim.h * sim.h**dim * drho / target)
    assert np.all(np.abs(g) <= bound + 1e-13)
    # div v and |curl v| from the predicted velocities the step used.
    v_pred = sim._original(sim._v_pred)[:, :dim]
    div, curl = _velocity_sums(kernel, pos, v_pred, sim.mass, sim.h, sim.rho,
                               pset.box_lo, pset.box_hi, pset.periodic)
    scale = np.max(np.abs(div)) + np.max(curl)
    np.testing.assert_allclose(sim.divv, div, rtol=0, atol=VEL_ATOL * scale)
    np.testing.assert_allclose(sim.curlv, curl, rtol=0, atol=VEL_ATOL * scale)


def test_extrapolated_steps_are_as_accurate_as_exact_ones():
    """Against a run solved to tol 1e-11, the extrapolated run (tol 1e-6) is no
    further off than the exact run at the same tolerance (measured: 0.26-0.42x
    the exact run's error in velocity, h and rho after five steps)."""
    scene = Scene(dim=2, periodic=(True, True), kernel="cubic-spline", seed=5,
                  jitter=0.2, v_amp=0.3)
    runs = []
    for extrapolate, tol in ((True, 1e-6), (False, 1e-6), (False, 1e-11)):
        sim = SPHSimulation(scene.build(), scene.scheme("pressure-entropy", viscosity=True,
                                                        h_tolerance=tol), scene.gamma)
        sim.extrapolate_h = extrapolate
        sim.initialise()
        for _ in range(5):
            assert sim.step() == OK
        runs.append(sim)
    extrapolated, exact, reference = runs
    assert np.mean(extrapolated.h_iterations) < 1.2 < np.mean(exact.h_iterations)
    for field in ("velocities", "h", "rho"):
        ref = np.asarray(getattr(reference, field)() if field == "velocities"
                         else getattr(reference, field))
        err = [np.max(np.abs(np.asarray(getattr(s, field)() if field == "velocities"
                                        else getattr(s, field)) - ref))
               for s in (extrapolated, exact)]
        assert err[0] <= err[1], (field, err)
