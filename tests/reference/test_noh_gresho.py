"""The Noh and Gresho references, by properties (jumps, mass, pressure balance)."""

import numpy as np
import pytest
from scipy.integrate import quad

from reference.gresho import GreshoSolution
from reference.noh import NohSolution
from reference.riemann import ExactRiemann
from reference.sedov import SIGMA


@pytest.mark.parametrize("dim,rho_post", [(1, 4.0), (2, 16.0), (3, 64.0)])
def test_noh_post_shock_state_and_jumps(dim, rho_post):
    sol = NohSolution(dim)  # gamma 5/3, rho0 = u0 = 1
    t = 0.6
    assert sol.shock_radius(t) == pytest.approx(0.2)
    f = sol.radial(np.array([0.1, 0.3]), t)
    assert f.density[0] == pytest.approx(rho_post)
    assert f.density[1] == pytest.approx((1 + 0.6 / 0.3) ** (dim - 1))
    assert f.pressure[0] == pytest.approx(rho_post / 3.0) and f.velocity[1] == -1.0
    for residual in sol.jump_residuals(t).values():
        assert residual < 1e-12


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_noh_mass_is_conserved(dim):
    """Mass inside R at time t is the initial mass inside R + u0 t."""
    sol = NohSolution(dim, gamma=1.4, rho0=2.0, u0=0.5)
    t, big_r = 0.8, 0.7
    r_s = sol.shock_radius(t)

    def dens(r):
        return float(sol.radial(np.array([r]), t).density[0]) * SIGMA[dim] * r ** (dim - 1)

    mass = quad(dens, 0.0, r_s, epsrel=1e-12)[0] + quad(dens, r_s, big_r, epsrel=1e-12)[0]
    volume = SIGMA[dim] * (big_r + 0.5 * t) ** dim / dim
    assert mass == pytest.approx(2.0 * volume, rel=1e-10)


def test_cold_riemann_collision_is_the_planar_noh_problem():
    """The exact Riemann solver with p = 0 on both sides against the 1-d Noh solution."""
    riemann = ExactRiemann((1.0, 1.0, 0.0), (1.0, -1.0, 0.0), 5.0 / 3.0, 0.0)
    noh = NohSolution(1)
    x = np.linspace(-1.0, 1.0, 401)
    a, b = riemann(x, 0.6), noh(x, 0.6)
    np.testing.assert_allclose(a.density, b.density, rtol=1e-12)
    np.testing.assert_allclose(a.pressure, b.pressure, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(a.velocity, np.sign(x) * b.velocity, atol=1e-14)


def test_gresho_pressure_balances_the_centrifugal_term():
    sol = GreshoSolution()
    r = np.concatenate([np.linspace(0.01, 0.19, 10), np.linspace(0.21, 0.39, 10),
                        np.linspace(0.41, 0.6, 5)])
    dr = 1e-6
    dp = (sol.pressure(r + dr) - sol.pressure(r - dr)) / (2 * dr)
    centrifugal = sol.rho0 * sol.azimuthal_velocity(r) ** 2 / r
    np.testing.assert_allclose(dp, centrifugal, rtol=1e-7, atol=1e-7)


def test_gresho_fields_are_continuous():
    sol = GreshoSolution(v_max=2.0, rho0=3.0)
    for edge in (0.2, 0.4):
        below, above = edge * (1 - 1e-12), edge * (1 + 1e-12)
        for f in (sol.pressure, sol.azimuthal_velocity):
            assert f(np.array([below]))[0] == pytest.approx(f(np.array([above]))[0],
                                                            rel=1e-9, abs=1e-9)
    assert sol.azimuthal_velocity(np.array([0.2]))[0] == pytest.approx(2.0)


@pytest.mark.parametrize("cls,kwargs", [
    (NohSolution, {"dim": 2, "u0": 0.0}), (NohSolution, {"dim": 2, "rho0": -1.0}),
    (NohSolution, {"dim": 2, "gamma": 1.0}), (NohSolution, {"dim": 0}),
    (GreshoSolution, {"gamma": 0.9}), (GreshoSolution, {"p0": float("inf")})])
def test_invalid_parameters_are_refused(cls, kwargs):
    with pytest.raises(ValueError):
        cls(**kwargs)
