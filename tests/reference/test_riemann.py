"""Exact Riemann solver: published star values and physical properties.

Nothing here compares the solver with its own earlier output. The checks are
Toro's Table 4.2, the Rankine-Hugoniot jump conditions, isentropy and the
Riemann invariants inside fans, integral conservation (piecewise Gauss-Legendre
quadrature between the wave edges, exact to round-off for these smooth pieces),
mirror symmetry, the t -> 0+ limit, the vacuum region and input validation.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from problems.riemann_states import (
    GADGET2_SOD_LEFT,
    GADGET2_SOD_MACH,
    GADGET2_SOD_RIGHT,
    SOD,
    TORO_TESTS,
)
from reference.riemann import ExactRiemann

# Toro (3rd ed.) Table 4.2 prints p* and u* (in TORO_TESTS) and the star
# densities below; DECIMALS is the number of decimals printed for (p*, u*).
TORO_RHO_STAR = {1: (0.42632, 0.26557), 2: (0.02185, 0.02185), 3: (0.57506, 5.99924),
                 4: (5.99242, 0.57511), 5: (14.2823, 31.0426)}
TORO_RHO_DECIMALS = {1: 5, 2: 5, 3: 5, 4: 5, 5: 4}
TORO_DECIMALS = {1: (5, 5), 2: (5, 5), 3: (3, 4), 4: (4, 5), 5: (2, 5)}

RH_RTOL = 1e-10           # Rankine-Hugoniot fluxes (the brief's target)
FAN_RTOL = 1e-12          # entropy and Riemann invariant inside a fan
CONSERVATION_RTOL = 1e-12  # piecewise Gauss-Legendre: round-off level
EDGE_ULPS = 64  # rounding allowed in each wave-edge position, in ulps of the speeds
FRAME_ULPS = 16  # rounding allowed in the shock-frame velocity u - S, in ulps of |u| + |S|
GAUSS_NODES = 24

# Problems with every wave pattern: shocks, fans, near vacuum, vacuum, cold gas.
CASES = {
    **{f"toro{k}": (d.left, d.right, d.gamma) for k, d in TORO_TESTS.items()},
    "sod": (SOD.left, SOD.right, SOD.gamma),
    "gadget_g14": (GADGET2_SOD_LEFT, GADGET2_SOD_RIGHT, 1.4),
    "gadget_g53": (GADGET2_SOD_LEFT, GADGET2_SOD_RIGHT, 5.0 / 3.0),
    "moving_g13": ((2.0, 1.5, 3.0), (0.3, -0.7, 0.02), 1.3),
    "moving_g125": ((2.0, 1.5, 3.0), (0.3, -0.7, 0.02), 1.25),
    "cold_right": ((1.0, 0.0, 1.0), (0.5, 0.0, 0.0), 1.4),
    "vacuum": ((1.0, -5.0, 0.4), (0.5, 6.0, 0.2), 1.4),
    "vacuum_g53": ((1.0, -3.0, 1.0), (2.0, 3.0, 1.0), 5.0 / 3.0),
    "strong_ratio": ((1e3, 0.0, 1e5), (1e-3, 0.0, 1e-5), 1.4),
}


def fluxes(rho, u, p, gamma, frame=0.0):
    """Euler fluxes (mass, momentum, energy) in a frame moving at ``frame``."""
    v = u - frame
    total_energy = p / (gamma - 1.0) + 0.5 * rho * v * v
    return np.array([rho * v, rho * v * v + p, v * (total_energy + p)])


def conserved(rho, u, p, gamma):
    return np.array([rho, rho * u, p / (gamma - 1.0) + 0.5 * rho * u * u])


def wave_edges(solver):
    """All distinct, finite wave-edge speeds, sorted."""
    speeds = [solver.left_wave.head_speed, solver.left_wave.tail_speed,
              solver.right_wave.tail_speed, solver.right_wave.head_speed]
    if not solver.vacuum:
        speeds.append(solver.contact_speed)
    return np.unique(np.array(speeds))


def shock_sides(solver, wave, t=1.0):
    """States sampled just outside (pre-shock) and inside (post-shock) a shock."""
    gap = abs(solver.u_star - wave.speed)
    delta = 1e-3 * gap
    x = solver.x0 + t * np.array([wave.speed - delta, wave.speed + delta])
    sol = solver(x, t)
    states = [(sol.density[i], sol.velocity[i], sol.pressure[i]) for i in range(2)]
    return (states[0], states[1]) if wave.side == "left" else (states[1], states[0])


def frame_floor(solver, wave, post):
    """Flux error from representing v = u - S in doubles (lab-frame rounding).

    u and S carry absolute rounding ~ eps (|u| + |S|); when that is large
    against |u - S| (a slow shock in a fast-moving frame) no double-precision
    solution meets a purely relative bound. dF/dv times FRAME_ULPS such ulps.
    """
    rho, u, p = post
    v, g = u - wave.speed, solver.gamma
    dflux_dv = np.abs([rho, 2.0 * rho * v, g * p / (g - 1.0) + 1.5 * rho * v * v])
    return FRAME_ULPS * np.finfo(float).eps * (abs(u) + abs(wave.speed)) * dflux_dv


def check_rankine_hugoniot(solver, worst=None):
    """Assert mass, momentum and energy fluxes match in every shock's frame.

    Appends each shock's largest relative flux mismatch to ``worst`` if given.
    """
    worst = [] if worst is None else worst
    n_checked = 0
    for wave in (solver.left_wave, solver.right_wave):
        if wave.kind != "shock":
            continue
        pre, post = shock_sides(solver, wave)
        f_pre = fluxes(*pre, solver.gamma, frame=wave.speed)
        f_post = fluxes(*post, solver.gamma, frame=wave.speed)
        scale = np.abs(f_pre) + np.abs(f_post) + pre[2] + post[2]
        error = np.abs(f_pre - f_post)
        assert np.all(error <= RH_RTOL * scale + frame_floor(solver, wave, post)), (f_pre, f_post)
        worst.append(np.max(error / scale))
        # Entropy (Lax) condition: compression, pre-shock gas overtaken supersonically.
        # (a zero-strength "shock" may round either way by an ulp or two)
        assert post[2] >= pre[2] * (1 - 1e-15) and post[0] >= pre[0] * (1 - 1e-15)
        n_checked += 1
    return n_checked


def integrate_sampled(solver, t, a, b):
    """Integrals of (rho, rho u, E) over [a, b], piecewise Gauss-Legendre.

    Between wave edges the solution is constant or a fan in which rho, rho u
    and E are polynomials in x of degree <= k + 2 when gamma = 1 + 2/k (k a
    positive integer); Gauss-Legendre with n nodes is exact to degree 2n - 1,
    so the quadrature is exact up to round-off for those gammas only.
    """
    k = 2.0 / (solver.gamma - 1.0)
    if abs(k - round(k)) > 1e-9:
        raise ValueError(f"exact quadrature needs gamma = 1 + 2/k, k integer; got {solver.gamma}")
    nodes, weights = np.polynomial.legendre.leggauss(max(GAUSS_NODES, round(k) // 2 + 4))
    breaks = np.concatenate(([a], solver.x0 + t * wave_edges(solver), [b]))
    lo, hi = breaks[:-1], breaks[1:]
    x = 0.5 * (lo + hi)[:, None] + 0.5 * (hi - lo)[:, None] * nodes[None, :]
    sol = solver(x, t)
    q = conserved(sol.density, sol.velocity, sol.pressure, solver.gamma)
    w = weights * 0.5 * (hi - lo)[:, None]
    return np.sum(q * w, axis=(1, 2)), np.sum(np.abs(q) * w, axis=(1, 2))


def check_conservation(solver, t):
    edges = solver.x0 + t * wave_edges(solver)
    a, b = edges.min() - 1.0 - 0.1 * np.ptp(edges), edges.max() + 1.0 + 0.1 * np.ptp(edges)
    q_left = conserved(*solver.left, solver.gamma)
    q_right = conserved(*solver.right, solver.gamma)
    initial = q_left * (solver.x0 - a) + q_right * (b - solver.x0)
    f_left, f_right = fluxes(*solver.left, solver.gamma), fluxes(*solver.right, solver.gamma)
    boundary = t * (f_left - f_right)
    total, total_abs = integrate_sampled(solver, t, a, b)
    change = total - initial
    # V: the size of the velocities combined into u* and the wave speeds, which
    # therefore carry absolute rounding ~ eps V.
    speed_scale = abs(solver.left[1]) + abs(solver.right[1]) + np.max(np.abs(wave_edges(solver)))
    # Size of what is summed (round-off floor): |q| at t = 0 and t, boundary
    # fluxes, and velocity rounding in the momentum (V int rho) and energy (V int |rho u|).
    scale = (total_abs + (b - a) * (np.abs(q_left) + np.abs(q_right))
             + t * (np.abs(f_left) + np.abs(f_right))
             + speed_scale * np.array([0.0, total_abs[0], total_abs[1]]))
    # Rounding in the wave speeds moves each edge by ~ eps t V, changing the
    # integral by |jump q| eps t V.
    delta = 1e-9 * (1.0 + np.abs(edges)) + 1e-6 * np.min(np.diff(edges), initial=np.inf)
    outer, inner = solver(edges - delta, t), solver(edges + delta, t)
    jumps = np.abs(conserved(outer.density, outer.velocity, outer.pressure, solver.gamma)
                   - conserved(inner.density, inner.velocity, inner.pressure, solver.gamma))
    edge_error = EDGE_ULPS * np.finfo(float).eps * t * speed_scale * np.sum(jumps, axis=1)
    error = np.abs(change - boundary)
    assert np.all(error <= CONSERVATION_RTOL * scale + edge_error), (error, scale, edge_error)


def within_half_unit(value, published, decimals):
    return abs(value - published) <= 0.5 * 10.0 ** (-decimals) * (1 + 1e-9)


@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_toro_table_star_values(k):
    d = TORO_TESTS[k]
    solver = ExactRiemann(d.left, d.right, d.gamma, x0=d.x0)
    dp, du = TORO_DECIMALS[k]
    assert within_half_unit(solver.p_star, d.p_star_published, dp), solver.p_star
    assert within_half_unit(solver.u_star, d.u_star_published, du), solver.u_star
    for rho, published in zip((solver.rho_star_left, solver.rho_star_right), TORO_RHO_STAR[k]):
        assert within_half_unit(rho, published, TORO_RHO_DECIMALS[k]), rho


def test_toro_test5_from_unrounded_states_of_tests_3_and_4():
    """Table 4.2's test-5 values come from the unrounded star states of tests 3/4."""
    t3 = ExactRiemann(TORO_TESTS[3].left, TORO_TESTS[3].right, 1.4)
    t4 = ExactRiemann(TORO_TESTS[4].left, TORO_TESTS[4].right, 1.4)
    solver = ExactRiemann((t3.rho_star_right, t3.u_star, t3.p_star),
                          (t4.rho_star_left, t4.u_star, t4.p_star), 1.4)
    d, (dp, du) = TORO_TESTS[5], TORO_DECIMALS[5]
    assert within_half_unit(solver.p_star, d.p_star_published, dp), solver.p_star
    assert within_half_unit(solver.u_star, d.u_star_published, du), solver.u_star
    for rho, published in zip((solver.rho_star_left, solver.rho_star_right), TORO_RHO_STAR[5]):
        assert within_half_unit(rho, published, TORO_RHO_DECIMALS[5]), rho


def test_toro_test5_printed_data_consistent_with_published_star_state():
    """With Table 4.1's 6-digit data the published p*, u* lie within the range
    spanned by the data's rounding (half a unit in the last printed digit)."""
    d = TORO_TESTS[5]
    half = [5e-6, 5e-5, 5e-4, 5e-6, 5e-6, 5e-5]  # rho_L u_L p_L rho_R u_R p_R
    centre = list(d.left) + list(d.right)
    p_values, u_values = [], []
    for signs in itertools.product((-1.0, 1.0), repeat=6):
        w = [c + s * h for c, s, h in zip(centre, signs, half)]
        solver = ExactRiemann(w[:3], w[3:], d.gamma)
        p_values.append(solver.p_star)
        u_values.append(solver.u_star)
    assert min(p_values) - 0.005 <= d.p_star_published <= max(p_values) + 0.005
    assert min(u_values) - 5e-6 <= d.u_star_published <= max(u_values) + 5e-6


@pytest.mark.parametrize("name", sorted(CASES))
def test_rankine_hugoniot_across_shocks(name):
    left, right, gamma = CASES[name]
    n_shocks = check_rankine_hugoniot(ExactRiemann(left, right, gamma))
    expected = {"toro1": 1, "toro2": 0, "toro3": 1, "toro4": 1, "toro5": 2, "vacuum": 0}
    if name in expected:
        assert n_shocks == expected[name]


@pytest.mark.parametrize("name", sorted(CASES))
def test_rarefaction_fans_are_isentropic_with_constant_invariant(name):
    left, right, gamma = CASES[name]
    solver = ExactRiemann(left, right, gamma, x0=0.3)
    t, theta = 0.7, np.linspace(0.0, 1.0, 401)[1:-1]
    n_fans = 0
    for wave, state, sign in ((solver.left_wave, solver.left, 1.0),
                              (solver.right_wave, solver.right, -1.0)):
        if wave.kind != "rarefaction" or wave.head_speed == wave.tail_speed:
            continue
        n_fans += 1
        s = wave.head_speed + theta * (wave.tail_speed - wave.head_speed)
        sol = solver(0.3 + t * s, t)
        rho, u, p = sol.density, sol.velocity, sol.pressure
        c = np.sqrt(gamma * p / rho)
        entropy_k = state[2] / state[0] ** gamma
        np.testing.assert_allclose(p / rho ** gamma, entropy_k, rtol=FAN_RTOL)
        c_k = math.sqrt(gamma * state[2] / state[0])
        invariant_k = state[1] + sign * 2.0 * c_k / (gamma - 1.0)
        np.testing.assert_allclose(u + sign * 2.0 * c / (gamma - 1.0), invariant_k,
                                   rtol=FAN_RTOL, atol=FAN_RTOL * (abs(state[1]) + c_k))
        # Centred fan: each point rides its characteristic, s = u - c (left), u + c (right).
        np.testing.assert_allclose(u - sign * c, s, rtol=FAN_RTOL,
                                   atol=FAN_RTOL * (abs(state[1]) + c_k))
        # Expansion: p and rho fall monotonically from the head to the tail.
        assert np.all(np.diff(p) < 0) and np.all(np.diff(rho) < 0)
    expected = {"toro1": 1, "toro2": 2, "toro3": 1, "toro4": 1, "toro5": 0, "vacuum": 2}
    if name in expected:
        assert n_fans == expected[name]


@pytest.mark.parametrize("name", sorted(set(CASES) - {"moving_g13"}))  # gamma = 1 + 2/k
def test_integral_conservation(name):
    left, right, gamma = CASES[name]
    check_conservation(ExactRiemann(left, right, gamma, x0=-0.2), t=0.37)


@pytest.mark.parametrize("name", sorted(CASES))
def test_mirror_symmetry(name):
    (rl, ul, pl), (rr, ur, pr), gamma = CASES[name]
    solver = ExactRiemann((rl, ul, pl), (rr, ur, pr), gamma)
    mirror = ExactRiemann((rr, -ur, pr), (rl, -ul, pl), gamma)
    t = 0.5
    x = np.linspace(-7.0, 7.0, 3001) + 1.234567e-4
    edges = t * np.concatenate((wave_edges(solver), -wave_edges(mirror)))
    x = x[np.min(np.abs(x[:, None] - edges[None, :]), axis=1) > 1e-9]  # not on an edge
    a, b = solver(x, t), mirror(-x, t)
    speed_scale = np.max(np.abs(wave_edges(solver)))  # velocities carry ~eps of this
    for fa, fb, flip, atol in ((a.density, b.density, 1, 0.0),
                               (a.velocity, b.velocity, -1, 1e-13 * speed_scale),
                               (a.pressure, b.pressure, 1, 0.0),
                               (a.internal_energy, b.internal_energy, 1, 0.0)):
        np.testing.assert_allclose(fa, flip * fb, rtol=1e-12, atol=atol)
    assert math.isclose(solver.p_star, mirror.p_star, rel_tol=1e-13, abs_tol=0.0)


@pytest.mark.parametrize("name", sorted(CASES))
def test_small_time_recovers_initial_states(name):
    left, right, gamma = CASES[name]
    solver = ExactRiemann(left, right, gamma, x0=0.25)
    x = np.concatenate((np.linspace(-1.0, 0.25 - 1e-6, 50), np.linspace(0.25 + 1e-6, 1.0, 50)))
    expected = np.where(x[None, :] < 0.25, np.array(left)[:, None], np.array(right)[:, None])
    for t in (1e-12, 0.0):
        sol = solver(x, t)
        np.testing.assert_array_equal(np.stack((sol.density, sol.velocity, sol.pressure)),
                                      expected)
    at_x0 = solver(np.array([0.25]), 0.0)
    assert at_x0.density[0] == right[0] and at_x0.pressure[0] == right[2]


def test_vacuum_generation_sampled_with_vacuum_region():
    left, right, gamma = CASES["vacuum"]
    solver = ExactRiemann(left, right, gamma)
    c_l, c_r = (math.sqrt(gamma * s[2] / s[0]) for s in (left, right))
    assert 2.0 * (c_l + c_r) / (gamma - 1.0) <= right[1] - left[1]
    assert solver.vacuum and solver.p_star == 0.0 and math.isnan(solver.u_star)
    tail_l, tail_r = left[1] + 2 * c_l / (gamma - 1), right[1] - 2 * c_r / (gamma - 1)
    assert math.isclose(solver.left_wave.tail_speed, tail_l, rel_tol=1e-14)
    assert math.isclose(solver.right_wave.tail_speed, tail_r, rel_tol=1e-14)
    x = np.linspace(tail_l, tail_r, 101)[1:-1]
    sol = solver(x, 1.0)
    assert np.all(sol.density == 0) and np.all(sol.pressure == 0)
    assert np.all(sol.internal_energy == 0)
    # Gas density falls continuously to zero at both fan tails.
    edge = solver(np.array([tail_l - 1e-6, tail_r + 1e-6]), 1.0)
    assert np.all(edge.density > 0) and np.all(edge.density < 1e-20)


def test_near_vacuum_123_problem_has_positive_star_state():
    d = TORO_TESTS[2]
    solver = ExactRiemann(d.left, d.right, d.gamma, x0=d.x0)
    assert not solver.vacuum and solver.p_star > 0 and solver.rho_star_left > 0
    sol = solver(np.linspace(0.0, 1.0, 1001), d.t_end)
    assert np.all(sol.density > 0) and np.all(sol.pressure > 0)
    assert np.min(sol.pressure) == pytest.approx(solver.p_star, rel=1e-14)


@pytest.mark.parametrize("gamma", [1.4, 5.0 / 3.0])
def test_shock_mach_number_matches_normal_shock_relation(gamma):
    solver = ExactRiemann(GADGET2_SOD_LEFT, GADGET2_SOD_RIGHT, gamma)
    mach = solver.shock_mach_number("right")
    assert mach == solver.shock_mach_number()
    # Normal-shock pressure ratio p2/p1 = 1 + 2 gamma (M^2 - 1)/(gamma + 1).
    ratio = solver.p_star / GADGET2_SOD_RIGHT[2]
    assert math.isclose(ratio, 1 + 2 * gamma * (mach ** 2 - 1) / (gamma + 1), rel_tol=1e-12)
    if gamma == 1.4:  # Springel (2005) quotes Mach 1.48 for this set-up
        assert round(mach, 2) == GADGET2_SOD_MACH
    with pytest.raises(ValueError, match="rarefaction"):
        solver.shock_mach_number("left")
    with pytest.raises(ValueError, match="side"):
        solver.shock_mach_number("middle")


def test_shock_into_cold_gas_has_infinite_mach_number():
    solver = ExactRiemann(*CASES["cold_right"])
    assert solver.right_wave.kind == "shock" and solver.shock_mach_number("right") == math.inf


def test_x0_and_array_shape():
    solver = ExactRiemann(*CASES["toro1"][:2], gamma=1.4, x0=0.5)
    x = np.linspace(0.0, 1.0, 12).reshape(3, 4)
    shifted = ExactRiemann(*CASES["toro1"][:2], gamma=1.4)(x, 0.2, x0=0.5)
    sol = solver(x, 0.2)
    assert sol.density.shape == (3, 4)
    np.testing.assert_array_equal(sol.density, shifted.density)
    # Fans compute e from c^2/(gamma(gamma-1)): equal to p/((gamma-1)rho) to a few ulp.
    np.testing.assert_allclose(sol.internal_energy, sol.pressure / (0.4 * sol.density),
                               rtol=1e-14)


@pytest.mark.parametrize("kwargs, match", [
    (dict(left=(0.0, 0.0, 1.0), right=(1.0, 0.0, 1.0)), "density must be > 0"),
    (dict(left=(1.0, 0.0, 1.0), right=(-1.0, 0.0, 1.0)), "density must be > 0"),
    (dict(left=(1.0, 0.0, -1e-9), right=(1.0, 0.0, 1.0)), "pressure must be >= 0"),
    (dict(left=(1.0, math.nan, 1.0), right=(1.0, 0.0, 1.0)), "finite"),
    (dict(left=(1.0, 0.0, 1.0), right=(1.0, 0.0, math.inf)), "finite"),
    (dict(left=(1.0, 0.0), right=(1.0, 0.0, 1.0)), "exactly 3"),
    (dict(left=(1.0, 0.0, 1.0, 2.0), right=(1.0, 0.0, 1.0)), "exactly 3"),
    (dict(left="abc", right=(1.0, 0.0, 1.0)), "three real numbers"),
    (dict(left=(1.0, 0.0, 1.0), right=(1.0, 0.0, 1.0), gamma=1.0), "gamma"),
    (dict(left=(1.0, 0.0, 1.0), right=(1.0, 0.0, 1.0), gamma=0.5), "gamma"),
    (dict(left=(1.0, 0.0, 1.0), right=(1.0, 0.0, 1.0), gamma=math.nan), "gamma"),
    (dict(left=(1.0, 0.0, 1.0), right=(1.0, 0.0, 1.0), x0=math.inf), "x0"),
])
def test_invalid_states_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ExactRiemann(**kwargs)


@pytest.mark.parametrize("t, x, match", [(-1e-3, [0.0], "t must be"), (math.nan, [0.0], "t"),
                                         (0.1, [0.0, math.inf], "x must be finite")])
def test_invalid_sampling_raises(t, x, match):
    with pytest.raises(ValueError, match=match):
        ExactRiemann((1.0, 0.0, 1.0), (0.125, 0.0, 0.1))(np.array(x), t)
