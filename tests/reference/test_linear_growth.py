"""Linear-theory growth rates: sharp-interface limits, self-convergence, limits between solvers."""

import math

import numpy as np
import pytest

from reference.linear_growth import (
    compressible_growth,
    grid_nodes,
    incompressible_kh,
    incompressible_rt,
    sharp_kh_rate,
    sharp_rt_rate,
)

K = 4.0 * math.pi
THIN = 1e-4  # interface width: k L = 1.3e-3, the finite-width correction is ~0.2 %


def _tanh_step(lo, hi, width):
    return lambda y: lo + (hi - lo) * 0.5 * (1.0 + np.tanh(y / width))


def test_kh_sharp_interface_limit_within_one_percent():
    y = grid_nodes(400, (-1.0, 1.0), "walls", stretch=9.0)
    got = incompressible_kh(_tanh_step(1.0, 2.0, THIN), _tanh_step(0.5, -0.5, THIN), K, y, "walls")
    exact = sharp_kh_rate(K, 1.0, 1.0, 2.0)
    assert got.rate == pytest.approx(exact, rel=0.01)
    # the phase speed of a vortex sheet is the density-weighted mean velocity
    assert got.omega.real / K == pytest.approx((1.0 * 0.5 - 2.0 * 0.5) / 3.0, rel=0.01)


def test_rt_sharp_interface_limit_within_one_percent():
    y = grid_nodes(400, (-1.0, 1.0), "walls", stretch=9.0)
    got = incompressible_rt(_tanh_step(1.0, 2.0, THIN), -0.5, K, y, "walls")
    assert got.rate == pytest.approx(sharp_rt_rate(K, -0.5, 1.0, 2.0), rel=0.01)


def test_light_over_heavy_is_stable():
    y = grid_nodes(200, (-1.0, 1.0), "walls", stretch=4.0)
    got = incompressible_rt(_tanh_step(2.0, 1.0, 0.02), -0.5, K, y, "walls")
    assert got.rate == 0.0


def _orders(values):
    d = np.abs(np.diff(values))
    return np.log2(d[:-1] / d[1:])


def test_kh_smooth_profile_converges_at_second_order():
    from problems.contact.profiles import ShearProfile

    p = ShearProfile()
    rates = [incompressible_kh(p.density, p.velocity, K, grid_nodes(n, (0, 1), "periodic")).rate
             for n in (256, 512, 1024)]
    # measured: 3.01725, 3.02381, 3.02544 (orders 2.0)
    assert np.all(_orders(rates) > 1.7)
    assert rates[-1] == pytest.approx(3.0259, abs=2e-3)


def test_compressible_kh_converges_and_tends_to_incompressible():
    from problems.contact.profiles import ShearProfile

    p = ShearProfile()
    const = lambda value: (lambda y: np.full_like(y, value))  # noqa: E731
    rates = [compressible_growth(p.density, p.velocity, const(2.5), 5 / 3, 0.0, K, n).rate
             for n in (256, 512, 1024)]
    assert np.all(_orders(rates) > 1.7)  # measured 2.0
    inc = incompressible_kh(p.density, p.velocity, K, grid_nodes(512, (0, 1), "periodic")).rate
    # compressibility (Mach ~0.5) lowers the rate: measured 2.830 vs 3.025
    assert rates[-1] < 0.96 * inc
    stiff = compressible_growth(p.density, p.velocity, const(2.5e4), 5 / 3, 0.0, K, 512).rate
    assert stiff == pytest.approx(inc, rel=5e-3)  # measured 0.17 %


def test_compressible_rt_tends_to_incompressible_when_stiff():
    from problems.contact.profiles import StratifiedProfile

    p = StratifiedProfile(p0=1e4)
    inc = incompressible_rt(p.density, p.g, K, grid_nodes(512, (0, 1), "walls")).rate
    comp = compressible_growth(p.density, p.velocity, p.pressure, 1.4, p.g, K, 512,
                               (0, 1), "walls").rate
    assert comp == pytest.approx(inc, rel=5e-3)


def test_dense_and_iterative_solves_agree():
    from problems.contact.profiles import ShearProfile

    p = ShearProfile()
    y = grid_nodes(128, (0, 1), "periodic")
    a = incompressible_kh(p.density, p.velocity, K, y)
    b = incompressible_kh(p.density, p.velocity, K, y, dense=True)
    assert a.omega == pytest.approx(b.omega, rel=1e-8)
    y = grid_nodes(128, (0, 1), "walls")
    rho = _tanh_step(1.0, 2.0, 0.03)
    shifted = lambda yy: rho(yy - 0.5)  # noqa: E731
    assert incompressible_rt(shifted, -0.5, K, y).rate == pytest.approx(
        incompressible_rt(shifted, -0.5, K, y, dense=True).rate, rel=1e-8)


@pytest.mark.parametrize("call", [
    lambda: grid_nodes(4),
    lambda: grid_nodes(64, boundary="slab"),
    lambda: grid_nodes(64, (1.0, 0.0)),
    lambda: sharp_kh_rate(-1.0, 1.0, 1.0, 2.0),
    lambda: incompressible_kh(lambda y: -np.ones_like(y), lambda y: y, K, grid_nodes(64)),
    lambda: compressible_growth(np.ones_like, np.zeros_like, np.ones_like, 1.0, 0.0, K, 64),
])
def test_bad_input_raises_value_error(call):
    with pytest.raises(ValueError):
        call()
