"""The artificial-conductivity switch of Price (2008).

With ``SchemeConfig(conductivity=True, conductivity_switch=True)`` every
particle carries its own conductivity strength alpha_u,i in [0, alpha_u],
evolved as

    d alpha_u,i/dt = S_i - alpha_u,i / tau_i,
    S_i   = h_i |lap u|_i / sqrt(u_i),
    tau_i = h_i / (DECAY v_sig,i),

(Price 2008, J. Comput. Phys. 227, 10040, sec. 4; alpha_min = 0), with the
SPH Laplacian

    lap u_i = 2 sum_j (m_j / rho_j) (u_i - u_j) (dW_ij(h_i)/dr) / r_ij

and v_sig,i the particle's largest pair signal velocity of the force loop.
The source is large only where u has a kink on the kernel scale (a contact
that has not been smoothed yet); where u is smooth, alpha_u decays in a few
sound-crossing times of h. Each step integrates this implicitly over dt
(stable for any dt/tau) and clips to [0, alpha_u]. At initialisation alpha_u
starts at its steady value min(alpha_u, S tau) for the initial state.

The force loop uses the pair strength (alpha_u,i + alpha_u,j)/2, symmetric,
so conduction still conserves energy exactly. With
``conductivity_switch=False`` every particle keeps the constant alpha_u.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from solvers.sph.density import ROWS_PER_CHUNK
from solvers.sph.kernels import inverse_power, kernel_support, kernel_table
from solvers.sph.neighbours import half_periods, longest_row, wrap
from solvers.sph.parallel import over_ranges

DECAY = 0.1
"""Decay constant C of tau = h / (C v_sig) (Price 2008; Morris & Monaghan 1997)."""


def laplacian_u(pos, mass, rho, h, u_spec, active, offsets, neigh, kid, dim, box_lo,
                box_hi, periodic, lap) -> None:
    """SPH Laplacian of u at every active particle (module notes); 0 elsewhere.

    Rows in the passes of the density loop: the neighbours inside the
    support compacted without a branch, the kernel derivative at all of
    them in one vectorised call, then the sum.
    """
    n_chunks = (pos.shape[0] + ROWS_PER_CHUNK - 1) // ROWS_PER_CHUNK
    over_ranges(_laplacian_u, n_chunks, pos, mass, rho, h, u_spec, active, offsets, neigh,
                kid, dim, box_lo, box_hi, periodic, lap)


@njit(cache=True, nogil=True, error_model="numpy")
def _laplacian_u(pos, mass, rho, h, u_spec, active, offsets, neigh, kid, dim, box_lo,
                 box_hi, periodic, lap, c_start, c_stop) -> None:
    """:func:`laplacian_u` on the row chunks ``c_start .. c_stop - 1``."""
    n = pos.shape[0]
    box_len = box_hi - box_lo
    lx, ly, lz = box_len[0], box_len[1], box_len[2]
    half_x, half_y, half_z = half_periods(box_len, periodic)
    support = kernel_support(kid)
    width = longest_row(offsets)
    for c in range(c_start, c_stop):
        sj = np.empty(width, dtype=np.uint64)  # unsigned: no wrap-around test
        sq, sr = np.empty(width), np.empty(width)
        sw, sdw, sd2w = np.empty(width), np.empty(width), np.empty(width)
        for i in range(c * ROWS_PER_CHUNK, min(n, (c + 1) * ROWS_PER_CHUNK)):
            acc = 0.0
            if active[i]:
                hinv = 1.0 / h[i]
                g0 = inverse_power(hinv, dim) * hinv
                rmax2 = (support * h[i]) ** 2
                xi, yi, zi = pos[i, 0], pos[i, 1], pos[i, 2]
                inside = np.int64(0)  # as in density._model_sums
                for k in range(offsets[i], offsets[i + 1]):
                    j = np.uint64(neigh[k])
                    dx = wrap(xi - pos[j, 0], lx, half_x)
                    dy = wrap(yi - pos[j, 1], ly, half_y)
                    dz = wrap(zi - pos[j, 2], lz, half_z)
                    r2 = dx * dx + dy * dy + dz * dz
                    r = np.sqrt(r2)
                    sj[inside] = j
                    sr[inside] = r
                    sq[inside] = r * hinv
                    inside += r2 < rmax2 and r2 != 0.0
                kernel_table(kid, dim, sq, inside, sw, sdw, sd2w)
                u_i = u_spec[i]
                for m in range(inside):
                    j = sj[m]
                    acc += mass[j] / rho[j] * (u_i - u_spec[j]) * sdw[m] * g0 / sr[m]
            lap[i] = 2.0 * acc


def update_alpha_u(dt, alpha_max, decay, lap, u_spec, h, vsig, active, alpha_u) -> None:
    """One implicit step of the switch over ``dt`` (dt = 0: the steady value)."""
    over_ranges(_update_alpha_u, alpha_u.shape[0], dt, alpha_max, decay, lap, u_spec, h,
                vsig, active, alpha_u)


@njit(cache=True, nogil=True)
def _update_alpha_u(dt, alpha_max, decay, lap, u_spec, h, vsig, active, alpha_u, start,
                    stop) -> None:
    for i in range(start, stop):
        if not active[i]:
            continue
        source = h[i] * abs(lap[i]) / np.sqrt(max(u_spec[i], 1e-300))
        rate = decay * vsig[i] / h[i]  # 1 / tau
        if dt > 0.0:
            a = (alpha_u[i] + dt * source) / (1.0 + dt * rate)
        else:
            a = source / rate if rate > 0.0 else alpha_max
        alpha_u[i] = min(max(a, 0.0), alpha_max)
