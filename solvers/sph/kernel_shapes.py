"""Unnormalised SPH kernel shapes: (f, df/dq, d^2f/dq^2) at q = r / h >= 0.

The formulas of :mod:`solvers.sph.kernels` (which multiplies them by the
normalisation ``sigma_dim`` and holds the registry). Each shape is branch-free:
the pieces are clamped at zero (``max(c - q, 0)``), so a piece beyond its
breakpoint adds an exact zero and every form is exactly 0 at and beyond its
support; the values equal those of the piecewise if-forms bit for bit, and
loops over them vectorise (:func:`solvers.sph.kernels.kernel_table`).
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, error_model="numpy")
def m4_shape(q):
    """M4 cubic spline: (2-q)^3/4 - (1-q)^3 (support 2)."""
    a = max(2.0 - q, 0.0)
    b = max(1.0 - q, 0.0)
    return (0.25 * a * a * a - b * b * b, -0.75 * a * a + 3.0 * b * b,
            1.5 * a - 6.0 * b)


@njit(cache=True, error_model="numpy")
def m5_shape(q):
    """M5 quartic: (5/2-q)^4 - 5 (3/2-q)^4 + 10 (1/2-q)^4 (support 5/2)."""
    a = max(2.5 - q, 0.0)
    b = max(1.5 - q, 0.0)
    c = max(0.5 - q, 0.0)
    return (a * a * a * a - 5.0 * b * b * b * b + 10.0 * c * c * c * c,
            -4.0 * a * a * a + 20.0 * b * b * b - 40.0 * c * c * c,
            12.0 * a * a - 60.0 * b * b + 120.0 * c * c)


@njit(cache=True, error_model="numpy")
def m6_shape(q):
    """M6 quintic: (3-q)^5 - 6 (2-q)^5 + 15 (1-q)^5 (support 3)."""
    a = max(3.0 - q, 0.0)
    b = max(2.0 - q, 0.0)
    c = max(1.0 - q, 0.0)
    a4 = a * a * a * a
    b4 = b * b * b * b
    c4 = c * c * c * c
    return (a4 * a - 6.0 * b4 * b + 15.0 * c4 * c, -5.0 * a4 + 30.0 * b4 - 75.0 * c4,
            20.0 * a * a * a - 120.0 * b * b * b + 300.0 * c * c * c)


# Wendland kernels in Dehnen & Aly's x = q/2 on [0, 1] (d/dq = d/dx / 2,
# d^2/dq^2 = d^2/dx^2 / 4); ``*_line`` is the 1-d form, the others 2-d and 3-d.
@njit(cache=True, error_model="numpy")
def wendland_c2_line(q):
    """Wendland C2, 1-d: (1-x)^3 (1+3x)."""
    x = 0.5 * q
    u = max(1.0 - x, 0.0)
    u2 = u * u
    return u2 * u * (1.0 + 3.0 * x), 0.5 * (-12.0 * x * u2), 3.0 * u * (3.0 * x - 1.0)


@njit(cache=True, error_model="numpy")
def wendland_c4_line(q):
    """Wendland C4, 1-d: (1-x)^5 (1+5x+8x^2)."""
    x = 0.5 * q
    u = max(1.0 - x, 0.0)
    u2 = u * u
    u4 = u2 * u2
    return (u4 * u * (1.0 + x * (5.0 + 8.0 * x)),
            0.5 * (-14.0 * x * (1.0 + 4.0 * x) * u4),
            3.5 * u2 * u * (x * (24.0 * x - 3.0) - 1.0))


@njit(cache=True, error_model="numpy")
def wendland_c6_line(q):
    """Wendland C6, 1-d: (1-x)^7 (1+7x+19x^2+21x^3)."""
    x = 0.5 * q
    u = max(1.0 - x, 0.0)
    u2 = u * u
    u6 = u2 * u2 * u2
    return (u6 * u * (1.0 + x * (7.0 + x * (19.0 + 21.0 * x))),
            0.5 * (-6.0 * x * (3.0 + x * (18.0 + 35.0 * x)) * u6),
            4.5 * u2 * u2 * u * (x * (x * (105.0 * x + 13.0) - 5.0) - 1.0))


@njit(cache=True, error_model="numpy")
def wendland_c2(q):
    """Wendland C2, 2-d and 3-d: (1-x)^4 (1+4x)."""
    x = 0.5 * q
    u = max(1.0 - x, 0.0)
    u2 = u * u
    u3 = u2 * u
    return u3 * u * (1.0 + 4.0 * x), 0.5 * (-20.0 * x * u3), 5.0 * u2 * (4.0 * x - 1.0)


@njit(cache=True, error_model="numpy")
def wendland_c4(q):
    """Wendland C4, 2-d and 3-d: (1-x)^6 (1+6x+35/3 x^2)."""
    x = 0.5 * q
    u = max(1.0 - x, 0.0)
    u2 = u * u
    u5 = u2 * u2 * u
    return (u5 * u * (1.0 + x * (6.0 + (35.0 / 3.0) * x)),
            0.5 * (-(56.0 / 3.0) * x * (1.0 + 5.0 * x) * u5),
            (14.0 / 3.0) * u2 * u2 * (x * (35.0 * x - 4.0) - 1.0))


@njit(cache=True, error_model="numpy")
def wendland_c6(q):
    """Wendland C6, 2-d and 3-d: (1-x)^8 (1+8x+25x^2+32x^3)."""
    x = 0.5 * q
    u = max(1.0 - x, 0.0)
    u2 = u * u
    u7 = u2 * u2 * u2 * u
    return (u7 * u * (1.0 + x * (8.0 + x * (25.0 + 32.0 * x))),
            0.5 * (-22.0 * x * (1.0 + x * (7.0 + 16.0 * x)) * u7),
            5.5 * u2 * u2 * u2 * (x * (x * (160.0 * x + 15.0) - 6.0) - 1.0))


@njit(cache=True, error_model="numpy")
def gaussian_shape(q):
    """Gaussian exp(-q^2) (no cut: the caller truncates it at q = 3)."""
    f = math.exp(-q * q)
    return f, -2.0 * q * f, (4.0 * q * q - 2.0) * f
