"""SPH smoothing kernels: a registry plus one compiled evaluator for all of them.

Convention
----------
``W(r, h) = w(q) / h**dim`` with ``q = r / h``; ``dW/dr = (dw/dq) / h**(dim + 1)``.
The dimensionless ``w(q)`` includes the normalisation ``sigma_dim`` so that
``integral W dV = 1`` in 1, 2 and 3 dimensions. Every kernel has compact
support: ``w(q) = 0`` for ``q >= support`` (``support`` is in units of h).

Kernels (``support`` in units of h, normalisation ``sigma`` for 1/2/3-d):

* ``cubic-spline`` (M4), support 2:
  ``w = sigma [(2-q)^3/4 - (1-q)^3]`` for q < 1, ``sigma (2-q)^3/4`` for
  1 <= q < 2; sigma = 2/3, 10/(7 pi), 1/pi.
* ``quartic`` (M5, Price 2012 form), support 2.5:
  ``w = sigma [(5/2-q)^4 - 5 (3/2-q)^4 + 10 (1/2-q)^4]``, each bracket
  present only where positive; sigma = 1/24, 96/(1199 pi), 1/(20 pi).
* ``quintic`` (M6), support 3:
  ``w = sigma [(3-q)^5 - 6 (2-q)^5 + 15 (1-q)^5]`` (same rule);
  sigma = 1/120, 7/(478 pi), 1/(120 pi).
* ``wendland-c2/c4/c6`` (Dehnen & Aly 2012), support 2: their forms use the
  support radius H = 2h and ``x = r/H = q/2`` in [0, 1], so here
  ``w(q) = sigma_H 2^-dim f(q/2)``. In 1-d
  C2 ``(1-x)^3 (1+3x)``, sigma_H = 5/4; C4 ``(1-x)^5 (1+5x+8x^2)``, 3/2;
  C6 ``(1-x)^7 (1+7x+19x^2+21x^3)``, 55/32. In 2-d / 3-d
  C2 ``(1-x)^4 (1+4x)``, 7/pi, 21/(2 pi); C4 ``(1-x)^6 (1+6x+35/3 x^2)``,
  9/pi, 495/(32 pi); C6 ``(1-x)^8 (1+8x+25x^2+32x^3)``, 78/(7 pi),
  1365/(64 pi).
* ``gaussian``, support 3: ``w = exp(-q^2) / C_dim`` for q < 3, renormalised
  exactly over the truncated ball: C_1 = sqrt(pi) erf(3),
  C_2 = pi (1 - e^-9), C_3 = pi^1.5 erf(3) - 6 pi e^-9. It jumps by
  ``e^-9 / C_dim`` (about 1e-4 of its peak) at q = 3: it is for comparison only.

Every constant above is checked by quadrature in ``tests/sph/test_kernels.py``.

``default_eta`` is the dynamical default eta in ``h = eta (m / rho)^(1/dim)``:
about 58 neighbours in 3-d for M4 (eta = 1.2, GADGET-like), and comparable
resolving power for the wider kernels (Price 2012; Dehnen & Aly 2012).

``lattice_eta`` is the smallest eta >= 1 on a 0.05 grid for which the density
sum at a particle of a uniform line / square / cubic lattice stays within
8e-4 of the true density in 1, 2 and 3-d for every eta in
[eta - 0.02, eta + 0.02] (so that the 1e-3 lattice test is not met by a
lattice accident). It is a measured property of the kernel, not a run
setting: M4 needs 1.85 (at 1.2 its 1-d lattice error is 1.8e-3) and the
Wendland kernels 1.8-2.25 (their density sums carry a slowly decaying
positive bias; Dehnen & Aly 2012), far more neighbours than a dynamical run
wants, and B-splines at large eta risk the pairing instability.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from solvers.sph.kernel_shapes import (
    gaussian_shape,
    m4_shape,
    m5_shape,
    m6_shape,
    wendland_c2,
    wendland_c2_line,
    wendland_c4,
    wendland_c4_line,
    wendland_c6,
    wendland_c6_line,
)

# Integer ids used by the compiled loops; names are the public keys.
KERNEL_IDS: dict[str, int] = {
    "cubic-spline": 0,
    "quartic": 1,
    "quintic": 2,
    "wendland-c2": 3,
    "wendland-c4": 4,
    "wendland-c6": 5,
    "gaussian": 6,
}

_PI = math.pi
_E9 = math.exp(-9.0)
_ERF3 = math.erf(3.0)

# _SIGMA[kid, dim - 1]: the factor multiplying the unnormalised shape f(q).
# For the Wendland kernels it is sigma_H * 2^-dim (support H = 2h form).
_SIGMA = np.array(
    [
        [2.0 / 3.0, 10.0 / (7.0 * _PI), 1.0 / _PI],
        [1.0 / 24.0, 96.0 / (1199.0 * _PI), 1.0 / (20.0 * _PI)],
        [1.0 / 120.0, 7.0 / (478.0 * _PI), 1.0 / (120.0 * _PI)],
        [5.0 / 4.0 / 2.0, 7.0 / _PI / 4.0, 21.0 / (2.0 * _PI) / 8.0],
        [3.0 / 2.0 / 2.0, 9.0 / _PI / 4.0, 495.0 / (32.0 * _PI) / 8.0],
        [55.0 / 32.0 / 2.0, 78.0 / (7.0 * _PI) / 4.0, 1365.0 / (64.0 * _PI) / 8.0],
        [
            1.0 / (math.sqrt(_PI) * _ERF3),
            1.0 / (_PI * (1.0 - _E9)),
            1.0 / (_PI**1.5 * _ERF3 - 6.0 * _PI * _E9),
        ],
    ],
    dtype=np.float64,
)
_SIGMA.setflags(write=False)

_SUPPORT = np.array([2.0, 2.5, 3.0, 2.0, 2.0, 2.0, 3.0], dtype=np.float64)
_SUPPORT.setflags(write=False)


@dataclass(frozen=True)
class Kernel:
    """Registry entry of a smoothing kernel.

    Attributes
    ----------
    name : str
        Public name (key of ``KERNELS``).
    kid : int
        Integer id passed to the compiled loops (``KERNEL_IDS[name]``).
    support : float
        Support radius in units of h: ``W = 0`` for ``r >= support * h``.
    default_eta : float
        Dynamical default eta in ``h = eta (m / rho)^(1/dim)``.
    lattice_eta : float
        Smallest eta at which the lattice density sum is within 1e-3 (measured).
    description : str
        One line on the kernel's form and origin.
    """

    name: str
    kid: int
    support: float
    default_eta: float
    lattice_eta: float
    description: str


def _entry(name: str, default_eta: float, lattice_eta: float, description: str) -> Kernel:
    kid = KERNEL_IDS[name]
    return Kernel(name, kid, float(_SUPPORT[kid]), default_eta, lattice_eta, description)


KERNELS: dict[str, Kernel] = {
    k.name: k
    for k in (
        _entry("cubic-spline", 1.2, 1.85,
               "M4 cubic B-spline, support 2h (Monaghan & Lattanzio 1985)"),
        _entry("quartic", 1.2, 1.0, "M5 quartic B-spline, support 2.5h (Price 2012 form)"),
        _entry("quintic", 1.0, 1.0, "M6 quintic B-spline, support 3h"),
        _entry("wendland-c2", 1.3, 2.25, "Wendland C2, support 2h (Dehnen & Aly 2012)"),
        _entry("wendland-c4", 1.5, 1.85, "Wendland C4, support 2h (Dehnen & Aly 2012)"),
        _entry("wendland-c6", 1.6, 1.8, "Wendland C6, support 2h (Dehnen & Aly 2012)"),
        _entry("gaussian", 1.0, 1.05, "Gaussian exp(-q^2) truncated at q = 3, renormalised"),
    )
}


def get_kernel(name: str) -> Kernel:
    """Return the registry entry of the kernel called ``name``.

    Raises
    ------
    ValueError
        If ``name`` is not a registered kernel; the message lists the valid names.
    """
    try:
        return KERNELS[name]
    except (KeyError, TypeError):
        known = ", ".join(sorted(KERNELS))
        raise ValueError(f"unknown kernel {name!r}; known kernels: {known}") from None


@njit(cache=True, error_model="numpy")
def _shape(kid, dim, q):
    """(f, df/dq, d^2f/dq^2) of kernel ``kid`` (q < support assumed)."""
    if kid == 0:
        return m4_shape(q)
    if kid == 1:
        return m5_shape(q)
    if kid == 2:
        return m6_shape(q)
    if kid == 6:
        return gaussian_shape(q)
    if dim == 1:
        if kid == 3:
            return wendland_c2_line(q)
        if kid == 4:
            return wendland_c4_line(q)
        return wendland_c6_line(q)
    if kid == 3:
        return wendland_c2(q)
    if kid == 4:
        return wendland_c4(q)
    return wendland_c6(q)


@njit(cache=True, error_model="numpy")
def kernel_w_dw(kid, dim, q) -> tuple[float, float]:
    """Normalised dimensionless kernel value and derivative.

    Parameters
    ----------
    kid : int
        Kernel id (``KERNEL_IDS``).
    dim : int
        Dimension, 1, 2 or 3.
    q : float
        ``r / h >= 0``.

    Returns
    -------
    w, dwdq : float
        ``w(q)`` and ``dw/dq``, both including ``sigma_dim``; zero for
        ``q >= support``. ``W = w / h**dim`` and ``dW/dr = dwdq / h**(dim + 1)``.

    Notes
    -----
    For speed in the pair loops this function does not raise: an invalid
    ``kid`` or ``dim`` gives NaN. Callers validate names through
    :func:`get_kernel` and dimensions through the particle set.
    """
    if kid < 0 or kid > 6 or dim < 1 or dim > 3:
        return np.nan, np.nan
    if q >= _SUPPORT[kid]:
        return 0.0, 0.0
    f, df, _ = _shape(kid, dim, q)
    s = _SIGMA[kid, dim - 1]
    return s * f, s * df


@njit(cache=True, error_model="numpy")
def kernel_w_dw_d2w(kid, dim, q) -> tuple[float, float, float]:
    """``w(q)``, ``dw/dq`` and ``d^2 w/dq^2`` (normalised; zero for q >= support).

    Like :func:`kernel_w_dw` it does not raise (NaN for an invalid id).
    """
    if kid < 0 or kid > 6 or dim < 1 or dim > 3:
        return np.nan, np.nan, np.nan
    if q >= _SUPPORT[kid]:
        return 0.0, 0.0, 0.0
    f, df, d2f = _shape(kid, dim, q)
    s = _SIGMA[kid, dim - 1]
    return s * f, s * df, s * d2f


@njit(cache=True, error_model="numpy")
def kernel_table(kid, dim, q, n, w, dw, d2w) -> None:
    """``w``, ``dw/dq`` and ``d^2 w/dq^2`` at ``q[:n]``, into the first n slots.

    The pair loops' form: they gather a row's ``q`` first, and this one
    dispatch on the kernel then runs a branch-free loop the compiler
    vectorises (one kernel test per row, not per pair). The values equal
    :func:`kernel_w_dw_d2w`'s bit for bit, zero for ``q >= support``
    included. An invalid ``kid`` or ``dim`` fills NaN.
    """
    if kid < 0 or kid > 6 or dim < 1 or dim > 3:
        for m in range(n):
            w[m] = dw[m] = d2w[m] = np.nan
        return
    s = _SIGMA[kid, dim - 1]
    # One loop per shape, so that each compiles branch-free.
    if kid == 0:
        for m in range(n):
            f, df, d2f = m4_shape(q[m])
            w[m], dw[m], d2w[m] = s * f, s * df, s * d2f
    elif kid == 1:
        for m in range(n):
            f, df, d2f = m5_shape(q[m])
            w[m], dw[m], d2w[m] = s * f, s * df, s * d2f
    elif kid == 2:
        for m in range(n):
            f, df, d2f = m6_shape(q[m])
            w[m], dw[m], d2w[m] = s * f, s * df, s * d2f
    elif kid == 6:  # the truncated Gaussian jumps at its support
        for m in range(n):
            f, df, d2f = gaussian_shape(q[m])
            inside = q[m] < _SUPPORT[6]
            w[m] = s * f if inside else 0.0
            dw[m] = s * df if inside else 0.0
            d2w[m] = s * d2f if inside else 0.0
    elif dim == 1 and kid == 3:
        for m in range(n):
            f, df, d2f = wendland_c2_line(q[m])
            w[m], dw[m], d2w[m] = s * f, s * df, s * d2f
    elif dim == 1 and kid == 4:
        for m in range(n):
            f, df, d2f = wendland_c4_line(q[m])
            w[m], dw[m], d2w[m] = s * f, s * df, s * d2f
    elif dim == 1:
        for m in range(n):
            f, df, d2f = wendland_c6_line(q[m])
            w[m], dw[m], d2w[m] = s * f, s * df, s * d2f
    elif kid == 3:
        for m in range(n):
            f, df, d2f = wendland_c2(q[m])
            w[m], dw[m], d2w[m] = s * f, s * df, s * d2f
    elif kid == 4:
        for m in range(n):
            f, df, d2f = wendland_c4(q[m])
            w[m], dw[m], d2w[m] = s * f, s * df, s * d2f
    else:
        for m in range(n):
            f, df, d2f = wendland_c6(q[m])
            w[m], dw[m], d2w[m] = s * f, s * df, s * d2f


@njit(cache=True)
def kernel_support(kid) -> float:
    """Support radius of kernel ``kid`` in units of h (``W = 0`` for q >= it)."""
    if kid < 0 or kid > 6:
        return np.nan
    return _SUPPORT[kid]


@njit(cache=True)
def inverse_power(hinv, dim) -> float:
    """``hinv ** dim`` by multiplication (a runtime integer power calls pow)."""
    if dim == 1:
        return hinv
    if dim == 2:
        return hinv * hinv
    return hinv * hinv * hinv


@njit(cache=True)
def _kernel_values_loop(kid, dim, r, h, w_out, dw_out):
    for i in range(r.size):
        hi = h[i]
        w, dw = kernel_w_dw(kid, dim, r[i] / hi)
        hd = hi**dim
        w_out[i] = w / hd
        dw_out[i] = dw / (hd * hi)


def kernel_values(name, r, h, dim) -> tuple[np.ndarray, np.ndarray]:
    """Dimensional kernel ``W(r, h)`` and ``dW/dr`` on numpy arrays.

    Parameters
    ----------
    name : str
        Kernel name (a key of ``KERNELS``).
    r : array_like
        Distances, ``r >= 0``.
    h : array_like
        Smoothing lengths, ``h > 0``; broadcast against ``r``.
    dim : int
        Dimension, 1, 2 or 3.

    Returns
    -------
    W, dWdr : ndarray
        Arrays of the broadcast shape of ``r`` and ``h``.

    Raises
    ------
    ValueError
        Unknown kernel, ``dim`` not in (1, 2, 3), negative or non-finite ``r``,
        or non-positive or non-finite ``h``.
    """
    kid = get_kernel(name).kid
    if dim not in (1, 2, 3):
        raise ValueError(f"dim must be 1, 2 or 3, got {dim!r}")
    r_b, h_b = np.broadcast_arrays(np.asarray(r, dtype=np.float64), np.asarray(h, dtype=np.float64))
    if not np.all(np.isfinite(r_b)) or np.any(r_b < 0.0):
        raise ValueError("r must be finite and >= 0")
    if not np.all(np.isfinite(h_b)) or np.any(h_b <= 0.0):
        raise ValueError("h must be finite and > 0")
    shape = r_b.shape
    # Fresh contiguous copies: broadcast views may be zero-strided and read-only.
    r_flat = np.array(r_b, dtype=np.float64, order="C").ravel()
    h_flat = np.array(h_b, dtype=np.float64, order="C").ravel()
    w = np.empty(r_flat.size)
    dw = np.empty(r_flat.size)
    _kernel_values_loop(kid, int(dim), r_flat, h_flat, w, dw)
    return w.reshape(shape), dw.reshape(shape)
