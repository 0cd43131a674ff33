"""Star region of the ideal-gas Riemann problem (Toro, 3rd ed., ch. 4).

Scalar building blocks for :mod:`reference.riemann`: input validation, the
pressure function f(p) = f_L(p) + f_R(p) + (u_R - u_L) (Toro eq. 4.5-4.7), its
derivative, and a safeguarded Newton iteration for its root p*.

Root finding
------------
f is monotone increasing and concave in p (Toro sec. 4.3.1).

* If f(p_min) > 0 with p_min = min(p_L, p_R) > 0, both waves are rarefactions
  and p* lies in (0, p_min); the closed-form two-rarefaction pressure (Toro
  eq. 4.46), exact there up to rounding, starts the iteration. This covers
  near-vacuum data whose p* may be 1e-100 or smaller.
* Otherwise p* lies in (p_min, hi], hi grown from max(p_L, p_R) until
  f(hi) >= 0, and the same formula gives the first guess.

Each Newton step that would leave the current bracket is replaced by the
Newton step from the bracket's lower end (it stays inside because f is
concave), and failing that by a bisection (geometric when the bracket spans
more than a factor 4; from a lower end of 0 the trial point is hi * 2**-32,
so tiny p* are reached in few
steps). The iteration stops when the Newton step is below ``PRESSURE_RTOL`` =
1e-14 relative, when |f(p)| is at the rounding level of its terms
(``NOISE_FACTOR`` machine epsilons of |f_L| + |f_R| + |u_R - u_L|), or when
the bracket is a few ulp wide. Newton converges quadratically, so p* is
within about an ulp of the root: |f(p*)| <~ f'(p*) ulp(p*) (measured on 20000
random states: <= 7e-14 of |f_L| + |f_R| + |u_R - u_L|).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

PRESSURE_RTOL = 1e-14
"""Relative change in p* below which the Newton iteration stops."""

MAX_ITERATIONS = 400
"""Newton/bisection iterations before the solve is declared failed."""

NOISE_FACTOR = 4.0
"""|f(p)| below this many machine epsilons of its terms counts as zero."""


def validate_state(state: Sequence[float], name: str) -> tuple[float, float, float]:
    """Check a primitive state (rho, u, p) and return it as floats.

    Parameters
    ----------
    state : sequence of 3 floats
        Density, velocity and pressure.
    name : str
        ``"left"`` or ``"right"``, used in error messages.

    Returns
    -------
    tuple of float
        ``(rho, u, p)``.

    Raises
    ------
    ValueError
        If the state is not three finite numbers with rho > 0 and p >= 0.
    """
    try:
        values = tuple(float(v) for v in state)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"{name} state must be a tuple (rho, u, p) of three real numbers; "
            f"got {state!r}") from exc
    if len(values) != 3:
        raise ValueError(
            f"{name} state must have exactly 3 entries (rho, u, p); got {len(values)}")
    rho, u, p = values
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"{name} state must be finite; got (rho, u, p) = {values}")
    if rho <= 0.0:
        raise ValueError(f"{name} density must be > 0 (initial vacuum is not "
                         f"supported); got rho = {rho}")
    if p < 0.0:
        raise ValueError(f"{name} pressure must be >= 0; got p = {p}")
    return rho, u, p


def validate_gamma(gamma: float) -> float:
    """Check the adiabatic index: a finite real number > 1."""
    try:
        g = float(gamma)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"gamma must be a real number > 1; got {gamma!r}") from exc
    if not math.isfinite(g) or g <= 1.0:
        raise ValueError(f"gamma must be finite and > 1; got gamma = {g}")
    return g


def sound_speed(rho: float, p: float, gamma: float) -> float:
    """Ideal-gas sound speed sqrt(gamma p / rho)."""
    return math.sqrt(gamma * p / rho)


def side_function(p: float, rho_k: float, p_k: float, gamma: float) -> tuple[float, float]:
    """Toro's f_K(p) and its derivative for one side (eq. 4.6-4.7, 4.37).

    A shock (Rankine-Hugoniot branch) when p > p_K, a rarefaction (isentropic
    branch) otherwise.

    Parameters
    ----------
    p : float
        Trial star pressure, >= 0.
    rho_k, p_k : float
        Density and pressure of the undisturbed state K.
    gamma : float
        Adiabatic index.

    Returns
    -------
    (f, df) : tuple of float
        f_K(p) and d f_K / d p (``inf`` at p = 0 on the rarefaction branch).
    """
    if p > p_k:
        a_k = 2.0 / ((gamma + 1.0) * rho_k)
        b_k = (gamma - 1.0) / (gamma + 1.0) * p_k
        root = math.sqrt(a_k / (p + b_k))
        f = (p - p_k) * root
        df = root * (1.0 - 0.5 * (p - p_k) / (p + b_k))
        return f, df
    if p_k == 0.0:  # cold gas and p = 0: no wave, and f_K stays 0 (c_K = 0)
        return 0.0, math.inf
    c_k = sound_speed(rho_k, p_k, gamma)
    z = (gamma - 1.0) / (2.0 * gamma)
    ratio = p / p_k
    ratio_z = ratio ** z
    # expm1 keeps f_K accurate for p ~ p_K, where ratio**z - 1 would cancel (large c_K).
    f = 2.0 * c_k / (gamma - 1.0) * (math.expm1(z * math.log(ratio)) if p > 0.0 else -1.0)
    # ratio**(z - 1) written as a quotient: float division gives inf, not OverflowError.
    df = math.inf if p == 0.0 else ratio_z / ratio / (rho_k * c_k)
    return f, df


def pressure_function(p: float, left, right, gamma: float) -> tuple[float, float]:
    """f(p) = f_L(p) + f_R(p) + u_R - u_L and its derivative (Toro eq. 4.5)."""
    f, df, _ = _pressure_function_scaled(p, left, right, gamma)
    return f, df


def _pressure_function_scaled(p, left, right, gamma):
    """f, f' and the size |f_L| + |f_R| + |du| of the terms summed in f."""
    f_l, df_l = side_function(p, left[0], left[2], gamma)
    f_r, df_r = side_function(p, right[0], right[2], gamma)
    du = right[1] - left[1]
    return f_l + f_r + du, df_l + df_r, abs(f_l) + abs(f_r) + abs(du)


def vacuum_generated(left, right, gamma: float) -> bool:
    """Pressure positivity condition violated: 2(c_L + c_R)/(gamma-1) <= u_R - u_L."""
    c_l = sound_speed(left[0], left[2], gamma)
    c_r = sound_speed(right[0], right[2], gamma)
    return 2.0 * (c_l + c_r) / (gamma - 1.0) <= right[1] - left[1]


def two_rarefaction_pressure(left, right, gamma: float) -> float:
    """Toro eq. 4.46: the root of f when both waves are rarefactions (p_L, p_R > 0).

    Used as the initial Newton guess otherwise.
    """
    c_l = sound_speed(left[0], left[2], gamma)
    c_r = sound_speed(right[0], right[2], gamma)
    z = (gamma - 1.0) / (2.0 * gamma)
    numerator = c_l + c_r - 0.5 * (gamma - 1.0) * (right[1] - left[1])
    denominator = sum(c / p ** z for c, p in ((c_l, left[2]), (c_r, right[2])) if p > 0.0)
    if numerator <= 0.0 or denominator == 0.0:
        return 0.5 * (left[2] + right[2])
    log_p = (math.log(numerator) - math.log(denominator)) / z
    return math.exp(log_p) if log_p < 700.0 else math.inf  # inf: a poor guess (shocks)


def solve_star_pressure(left, right, gamma: float) -> tuple[float, int]:
    """Root p* > 0 of the pressure function (see the module notes).

    Parameters
    ----------
    left, right : tuple of float
        Validated states (rho, u, p).
    gamma : float
        Adiabatic index.

    Returns
    -------
    (p_star, iterations) : tuple
        The star pressure and the number of Newton/bisection iterations (0 when
        p* = min(p_L, p_R) or a bracket end is an exact root).

    Raises
    ------
    ValueError
        If the data generate vacuum (no positive root exists).
    RuntimeError
        If the iteration does not converge in ``MAX_ITERATIONS`` steps.
    """
    if vacuum_generated(left, right, gamma):
        raise ValueError("the data generate vacuum: 2(c_L + c_R)/(gamma - 1) <= u_R - u_L; "
                         "the star pressure is 0 (use the vacuum solution)")
    p_min, p_max = sorted((left[2], right[2]))
    guess = two_rarefaction_pressure(left, right, gamma)
    f_min, df_min = pressure_function(p_min, left, right, gamma) if p_min > 0.0 else (-1.0, 0.0)
    if f_min == 0.0:
        return p_min, 0
    if f_min > 0.0:  # two rarefactions: the guess is exact up to rounding; polish it
        lo, hi, lo_newton = 0.0, p_min, math.nan
    else:
        # Two cold states (p_L = p_R = 0) collide: start from the momentum-flux scale.
        scale = max(left[0], right[0]) * (left[1] - right[1]) ** 2
        lo, hi = p_min, max(p_max, 2.0 * p_min, guess if guess < 1e300 else 0.0, scale)
        lo_newton = _newton_step(f_min, df_min)
        f_hi, df_hi = pressure_function(hi, left, right, gamma)
        while f_hi < 0.0:  # f grows like sqrt(p): this ends long before overflow
            lo, hi, lo_newton = hi, 4.0 * hi, _newton_step(f_hi, df_hi)
            f_hi, df_hi = pressure_function(hi, left, right, gamma)
        if f_hi == 0.0:
            return hi, 0
    p = guess if lo < guess < hi else _bisect(lo, hi)
    for iteration in range(1, MAX_ITERATIONS + 1):
        f, df, scale = _pressure_function_scaled(p, left, right, gamma)
        if abs(f) <= NOISE_FACTOR * 2.0 ** -52 * scale:
            return p, iteration
        step = _newton_step(f, df)
        if f < 0.0:
            lo, lo_newton = p, step
        else:
            hi = p
        if abs(step) <= PRESSURE_RTOL * p:  # converged (the step may round to 0)
            return min(max(p - step, lo), hi), iteration
        p_new = p - step
        if not lo < p_new < hi:
            # From the right, a step of the concave f overshoots below the root;
            # the step from the left end stays in [lo, p*] (tangent above f).
            if abs(lo_newton) <= PRESSURE_RTOL * lo:
                return min(lo - lo_newton, hi), iteration
            p_new = lo - lo_newton
            if not lo < p_new < hi:
                p_new = _bisect(lo, hi)
        if hi - lo <= 4.0 * math.ulp(hi):
            return p_new, iteration
        p = p_new
    raise RuntimeError(f"star pressure did not converge in {MAX_ITERATIONS} iterations "
                       f"(bracket [{lo}, {hi}])")


def _newton_step(f: float, df: float) -> float:
    """f/f', NaN where the derivative is unusable (0 or infinite)."""
    return f / df if math.isfinite(df) and df > 0.0 else math.nan


def _bisect(lo: float, hi: float) -> float:
    """Trial point inside (lo, hi): geometric for wide brackets, else arithmetic."""
    if lo == 0.0:
        return hi * 2.0 ** -32
    if hi > 4.0 * lo:
        return math.sqrt(lo * hi)
    return 0.5 * (lo + hi)
