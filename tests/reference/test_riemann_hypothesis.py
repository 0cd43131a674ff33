"""Exact Riemann solver on random valid states (hypothesis).

States span many decades (density 1e-4..1e4, pressure 1e-6..1e6, velocities
up to +-100, gamma in (1, 3]), so strong shocks, near-vacuum fans and vacuum
generation all occur. The pressure function is re-implemented here from
Toro's eq. 4.5-4.7 rather than imported from the solver.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from test_riemann import check_conservation, check_rankine_hugoniot, wave_edges

from reference.riemann import ExactRiemann

# Backward error of p*: |f(p*)| relative to the size of the terms summed in f.
RESIDUAL_RTOL = 1e-12
# Safeguarded Newton from a bracketed start: a slow (bisection-bound) path shows here.
MAX_NEWTON_ITERATIONS = 30
# Each example costs ~1-5 ms: more than the profile's default, still ~5 s in all.
EXAMPLES = settings(max_examples=200)


def log_uniform(lo, hi):
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: 10.0 ** e)


states = st.tuples(log_uniform(1e-4, 1e4), st.floats(-100.0, 100.0), log_uniform(1e-6, 1e6))
gammas = st.one_of(st.sampled_from([1.4, 5.0 / 3.0]), st.floats(1.01, 3.0))


def side_term(p, rho, pk, gamma):
    """Toro's f_K(p): Hugoniot branch for p > p_K, isentrope otherwise."""
    if p > pk:
        a, b = 2.0 / ((gamma + 1.0) * rho), (gamma - 1.0) / (gamma + 1.0) * pk
        return (p - pk) * math.sqrt(a / (p + b))
    c = math.sqrt(gamma * pk / rho)
    return 2.0 * c / (gamma - 1.0) * ((p / pk) ** ((gamma - 1.0) / (2.0 * gamma)) - 1.0)


def log10_two_rarefaction_pressure(left, right, gamma):
    """log10 of Toro's eq. 4.46 (computed in logs: no underflow); -inf if none."""
    c_l, c_r = (math.sqrt(gamma * s[2] / s[0]) for s in (left, right))
    z = (gamma - 1.0) / (2.0 * gamma)
    numerator = c_l + c_r - 0.5 * (gamma - 1.0) * (right[1] - left[1])
    if numerator <= 0.0:
        return -math.inf
    denominator = c_l / left[2] ** z + c_r / right[2] ** z
    return (math.log10(numerator) - math.log10(denominator)) / z


@EXAMPLES
@given(states, states, gammas)
def test_star_state_solves_both_wave_relations(left, right, gamma):
    c_l, c_r = (math.sqrt(gamma * s[2] / s[0]) for s in (left, right))
    vacuum = 2.0 * (c_l + c_r) / (gamma - 1.0) <= right[1] - left[1]
    solver = ExactRiemann(left, right, gamma)
    assert solver.vacuum == vacuum
    if vacuum:
        assert solver.p_star == 0.0 and solver.rho_star_left == solver.rho_star_right == 0.0
        return
    p = solver.p_star
    assert p > 0.0 and math.isfinite(p)
    assert solver.iterations <= MAX_NEWTON_ITERATIONS  # measured <= 14 on 20000 draws
    f_l = side_term(p, left[0], left[2], gamma)
    f_r = side_term(p, right[0], right[2], gamma)
    scale = abs(f_l) + abs(f_r) + abs(left[1]) + abs(right[1]) + 2 * (c_l + c_r) / (gamma - 1)
    assert abs(f_l + f_r + right[1] - left[1]) <= RESIDUAL_RTOL * scale
    # u* from the left wave (u_L - f_L) and from the right wave (u_R + f_R).
    assert abs(solver.u_star - (left[1] - f_l)) <= RESIDUAL_RTOL * scale
    assert abs(solver.u_star - (right[1] + f_r)) <= RESIDUAL_RTOL * scale
    # Wave types follow the pressure jump.
    assert solver.left_wave.kind == ("shock" if p > left[2] else "rarefaction")
    assert solver.right_wave.kind == ("shock" if p > right[2] else "rarefaction")


@EXAMPLES
@given(states, states, gammas)
def test_sampled_solution_finite_positive_and_mirror_symmetric(left, right, gamma):
    solver = ExactRiemann(left, right, gamma)
    mirror = ExactRiemann((right[0], -right[1], right[2]), (left[0], -left[1], left[2]), gamma)
    edges = wave_edges(solver)
    span = max(np.ptp(edges), 1e-3)
    x = np.linspace(edges.min() - 0.2 * span, edges.max() + 0.2 * span, 2001) + 1e-7 * span
    mirrored_edges = -wave_edges(mirror)
    near = np.min(np.abs(x[:, None] - np.concatenate((edges, mirrored_edges))[None, :]), axis=1)
    x = x[near > 1e-9 * (span + np.max(np.abs(edges)))]  # edge points: convention only
    sol, msol = solver(x, 1.0), mirror(-x, 1.0)
    for field in (sol.density, sol.velocity, sol.pressure, sol.internal_energy):
        assert np.all(np.isfinite(field))
    if solver.vacuum:
        gas = (x < solver.left_wave.tail_speed) | (x > solver.right_wave.tail_speed)
        assert np.all(sol.density[~gas] == 0.0) and np.all(sol.pressure[~gas] == 0.0)
    else:
        gas = np.ones_like(x, dtype=bool)
    # rho, p > 0 in gas, unless the exact values underflow double precision: next
    # to a vacuum edge, or a near-vacuum p* (gamma -> 1 gives p* ~ 1e-300 easily).
    # The star-state estimate is Toro's two-rarefaction formula, exact there.
    p_min = min(left[2], right[2])
    log_p_star = min(math.log10(p_min), log10_two_rarefaction_pressure(left, right, gamma))
    if not solver.vacuum and log_p_star - math.log10(max(left[2], right[2])) > -250:
        assert np.all(sol.density > 0.0) and np.all(sol.pressure > 0.0)
        assert np.all(sol.internal_energy > 0.0)
    in_fan = np.zeros_like(gas)
    for wave in (solver.left_wave, solver.right_wave):
        lo, hi = sorted((wave.head_speed, wave.tail_speed))
        in_fan |= (x > lo) & (x < hi)
    assert np.all(sol.density[gas & ~in_fan] > 0.0) or not solver.vacuum
    assert np.all(sol.density >= 0.0) and np.all(sol.pressure >= 0.0)
    speed_scale = np.max(np.abs(edges))  # velocities carry rounding ~ eps of this
    np.testing.assert_allclose(sol.density, msol.density, rtol=1e-11, atol=0.0)
    np.testing.assert_allclose(sol.pressure, msol.pressure, rtol=1e-11, atol=0.0)
    np.testing.assert_allclose(sol.velocity, -msol.velocity, rtol=1e-11,
                               atol=1e-12 * speed_scale)


@EXAMPLES
@given(states, states, gammas)
def test_rankine_hugoniot_across_random_shocks(left, right, gamma):
    check_rankine_hugoniot(ExactRiemann(left, right, gamma, x0=0.1))


# gamma = 1 + 2/k makes the fan profiles polynomial, so quadrature is exact.
@EXAMPLES
@given(states, states, st.integers(1, 40).map(lambda k: 1.0 + 2.0 / k))
def test_integral_conservation_random(left, right, gamma):
    check_conservation(ExactRiemann(left, right, gamma, x0=0.1), t=0.5)
