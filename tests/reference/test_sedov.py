"""The Sedov-Taylor solution, checked by properties that do not share its formulas.

* the energy integral of the profile at a time t equals E (quadrature in r);
* the Euler equations hold in the interior (finite-difference residuals);
* the state just behind the shock obeys the Rankine-Hugoniot conditions for
  the shock speed dR/dt (taken by finite differences of R(t));
* the shock-radius constant matches Kamm & Timmes (2007, table 3) and Sedov.
"""

import math

import numpy as np
import pytest

from reference.sedov import SIGMA, SedovSolution

CASES = [(2, 5.0 / 3.0), (3, 5.0 / 3.0), (2, 1.4), (3, 1.4), (1, 1.4)]


@pytest.mark.parametrize("dim,gamma", CASES)
def test_energy_integral_equals_energy(dim, gamma):
    """Composite Gauss-Legendre in r over [0, R] (the profile is smooth inside)."""
    sol = SedovSolution(dim, gamma, energy=2.5, rho0=0.7)
    t = 0.3
    radius = sol.shock_radius(t)
    x, w = np.polynomial.legendre.leggauss(20)
    edges = np.linspace(0.0, radius, 101)
    half = 0.5 * np.diff(edges)[:, None]
    r = (0.5 * (edges[1:] + edges[:-1])[:, None] + half * x).ravel()
    f = sol.radial(r, t)
    density = (0.5 * f.density * f.velocity ** 2 + f.pressure / (gamma - 1.0)) * r ** (dim - 1)
    energy = SIGMA[dim] * float(np.sum((half * w).ravel() * density))
    assert energy == pytest.approx(2.5, rel=1e-9)


@pytest.mark.parametrize("dim,gamma", CASES)
def test_euler_equations_hold_inside(dim, gamma):
    sol = SedovSolution(dim, gamma)
    t = 0.2
    radius = sol.shock_radius(t)

    def fields(r, tt):
        f = sol.radial(np.array([r]), tt)
        return f.density[0], f.velocity[0], f.pressure[0]

    for lam in (0.4, 0.6, 0.8, 0.95):
        r, dr, dt = lam * radius, 1e-5 * radius, 1e-5 * t
        rho, u, p = fields(r, t)
        (rp, up, pp), (rm, um, pm) = fields(r + dr, t), fields(r - dr, t)
        (rt, ut, pt), (rtm, utm, ptm) = fields(r, t + dt), fields(r, t - dt)
        d_rho_dt, d_flux_dr = (rt - rtm) / (2 * dt), (rp * up - rm * um) / (2 * dr)
        mass = d_rho_dt + d_flux_dr + (dim - 1) * rho * u / r
        assert abs(mass) < 1e-6 * (abs(d_rho_dt) + abs(d_flux_dr))
        du_dt, du_dr, dp_dr = (ut - utm) / (2 * dt), (up - um) / (2 * dr), (pp - pm) / (2 * dr)
        momentum = du_dt + u * du_dr + dp_dr / rho
        assert abs(momentum) < 1e-6 * (abs(du_dt) + abs(dp_dr / rho))
        s = [math.log(pk / rk ** gamma) for rk, pk in ((rt, pt), (rtm, ptm), (rp, pp), (rm, pm))]
        ds_dt, ds_dr = (s[0] - s[1]) / (2 * dt), (s[2] - s[3]) / (2 * dr)
        assert abs(ds_dt + u * ds_dr) < 1e-6 * abs(ds_dt)


@pytest.mark.parametrize("dim,gamma", CASES)
def test_rankine_hugoniot_at_the_shock(dim, gamma):
    sol = SedovSolution(dim, gamma, energy=1.3, rho0=2.0)
    t, dt = 0.1, 1e-6
    speed = (sol.shock_radius(t + dt) - sol.shock_radius(t - dt)) / (2 * dt)
    behind = sol.radial(np.array([sol.shock_radius(t) * (1 - 1e-12)]), t)
    rho, u, p = behind.density[0], behind.velocity[0], behind.pressure[0]
    rho0 = 2.0  # cold gas at rest ahead; fluxes in the shock frame
    w0, w1 = -speed, u - speed
    assert rho * w1 == pytest.approx(rho0 * w0, rel=1e-8)
    assert rho * w1 ** 2 + p == pytest.approx(rho0 * w0 ** 2, rel=1e-8)
    h1 = gamma * p / ((gamma - 1.0) * rho)
    assert h1 + 0.5 * w1 ** 2 == pytest.approx(0.5 * w0 ** 2, rel=1e-8)
    assert rho == pytest.approx(rho0 * (gamma + 1) / (gamma - 1), rel=1e-9)


@pytest.mark.parametrize("dim,gamma,alpha", [
    (3, 1.4, 0.851072), (2, 1.4, 0.984074), (3, 5.0 / 3.0, 0.493590),
    (2, 5.0 / 3.0, 0.564283)])
def test_energy_constant_matches_published_values(dim, gamma, alpha):
    # Kamm & Timmes (2007): alpha for the standard cases; Sedov's xi0 = 1.033 (3-d, 1.4),
    # 1.15167 (3-d, 5/3).
    assert SedovSolution(dim, gamma).alpha == pytest.approx(alpha, abs=2e-6)


def test_profile_limits_and_ambient():
    sol = SedovSolution(3, 5.0 / 3.0, p_ambient=1e-6)
    t = 0.05
    radius = sol.shock_radius(t)
    f = sol.radial(np.array([0.0, 1e-3 * radius, 1.5 * radius]), t)
    assert f.density[0] == 0.0 and f.velocity[0] == 0.0
    assert f.pressure[0] == pytest.approx(f.pressure[1], rel=1e-6)  # finite central pressure
    assert f.density[1] < 1e-10
    assert (f.density[2], f.velocity[2], f.pressure[2]) == (1.0, 0.0, 1e-6)
    r = np.linspace(0.0, radius * 0.999, 500)
    rho = sol.radial(r, t).density
    assert np.all(np.diff(rho) >= 0.0)  # density rises monotonically to the shock


@pytest.mark.parametrize("kwargs,match", [
    ({"dim": 4}, "dim"), ({"dim": 3, "gamma": 1.0}, "gamma"), ({"dim": 3, "gamma": 2.0}, "gamma"),
    ({"dim": 3, "energy": 0.0}, "energy"), ({"dim": 3, "energy": -1.0}, "energy"),
    ({"dim": 3, "rho0": float("nan")}, "rho0"), ({"dim": 2, "p_ambient": -1.0}, "p_ambient")])
def test_invalid_parameters_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        SedovSolution(**kwargs)


def test_t_zero_is_refused():
    with pytest.raises(ValueError, match="t = 0"):
        SedovSolution(2).radial(np.array([0.1]), 0.0)
