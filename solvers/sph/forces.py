"""The generalised SPH force loop (see ``formulations`` for the equations).

One pass over the symmetric pair list gives, for every active particle,
the acceleration, the thermal-energy rate of the formulation, the viscous
heating, the continuity rate d rho/dt, and the largest signal velocity.

Artificial viscosity is the signal-velocity form of GADGET-2 (eq. 9-10,
Monaghan 1997), applied to approaching pairs only:

    w_ij   = v_ij . r_ij / |r_ij|   (w_ij < 0)
    v_sig  = c_i + c_j - beta w_ij
    Pi_ij  = -(alpha/2) v_sig w_ij / rho_bar_ij * (B_i + B_j)/2
    a_i   -= sum_j m_j Pi_ij grad_i Wbar_ij
    dU_i  += m_i/2 sum_j m_j Pi_ij v_ij . grad_i Wbar_ij   (>= 0)

with B the Balsara factor (1 where the switch is off) and Wbar the mean of
W(h_i) and W(h_j).

Artificial conductivity (Price 2008), for the density formulations, with
the pressure-difference signal velocity v_sig,u = sqrt(|P_i - P_j| / rho_bar_ij)
(``use_conductivity = 1``) or the velocity one |v_ij . r_ij| / r_ij (``2``;
``SchemeConfig.conductivity_signal``):

    dU_i  += m_i sum_j m_j alpha_u,ij v_sig,u (u_i - u_j) / rho_bar_ij * dWbar_ij/dr

with alpha_u,ij = (alpha_u,i + alpha_u,j)/2 from the per-particle strengths
(constant, or the Price 2008 switch of :mod:`~solvers.sph.conductivity`)
(dWbar/dr < 0, so heat flows from the hotter particle; the pair terms are
antisymmetric and conserve energy exactly).

The loop is symmetric: each pair is evaluated once, from the one row that
designates it (``solvers.sph.neighbours``), and its terms are added to both
particles (a_j gets the opposite force, the thermal and continuity terms of
j use h_j, the viscous heating is shared, conduction is antisymmetric).
Rows are visited slab by slab, one colour of slabs at a time
(``solvers.sph.cells.slab_layout``): the slabs of one colour write disjoint
particles, so they run in parallel without races, and the sums are formed in
the same order whatever the number of threads (bit-identical results).
"""

from __future__ import annotations

import numba
import numpy as np
from numba import njit

from solvers.sph.kernels import inverse_power, kernel_support, kernel_table
from solvers.sph.neighbours import half_periods, longest_row, wrap
from solvers.sph.parallel import over_ranges


def compute_forces(pos, vel, mass, xw, rho, h, q_factor, c_corr, f_gradh,
                   sound_speed, balsara, active, offsets, designated_end, neigh,
                   slab_start, slab_members, n_colours, kid, dim,
                   box_lo, box_hi, periodic, alpha, beta, use_viscosity,
                   u_spec, pressure, alpha_u, use_conductivity,
                   acc, du_thermo, du_visc, drho_dt, vsig_max) -> None:
    """Accelerations and energy rates of the active particles.

    Parameters
    ----------
    pos, vel : ndarray, shape (N, 3)
    mass, xw, rho, h, q_factor, c_corr, f_gradh, sound_speed, balsara : ndarray
        Per-particle state from :mod:`density` and :mod:`formulations`.
    active : ndarray of bool
        Particles whose rates are computed (boundary particles are not:
        their outputs are zero and their signal velocity 2 c).
    offsets, designated_end, neigh : ndarray
        The pair list (:func:`solvers.sph.neighbours.build_pair_list`).
    slab_start, slab_members, n_colours
        Its force slabs.
    alpha, beta : float
        Viscosity strength and signal-velocity coefficient.
    use_viscosity : bool
        When False, no viscous term is evaluated at all.
    u_spec, pressure : ndarray
        Specific internal energy and pressure (used by the conductivity only).
    alpha_u : ndarray
        Per-particle conductivity strength (read only with ``use_conductivity``;
        may be empty otherwise).
    use_conductivity : int
        0: no conduction term is evaluated at all; 1: the pressure signal
        velocity; 2: the velocity one (module notes).
    acc : ndarray, shape (N, 3)
        Output acceleration.
    du_thermo, du_visc : ndarray
        Output dU/dt of the formulation (reversible part) and the dissipative
        part (viscous heating plus conduction).
    drho_dt : ndarray
        Output continuity rate f_i sum_j m_j v_ij . grad W(h_i).
    vsig_max : ndarray
        Output largest pair signal velocity of each particle.
    """
    n = pos.shape[0]
    pair_args = (pos, vel, mass, xw, rho, h, q_factor, c_corr, f_gradh, sound_speed,
                 balsara, active, offsets, designated_end, neigh, slab_start, slab_members,
                 n_colours, kid, dim, box_lo, box_hi, periodic, alpha, beta, use_viscosity,
                 u_spec, pressure, alpha_u, use_conductivity, acc, du_thermo, du_visc,
                 drho_dt, vsig_max)
    if numba.get_num_threads() == 1:  # one compiled call (each call costs ~10 us)
        _slab_forces(*pair_args, -1, 0, True, 0, 0)
        return
    over_ranges(_clear, n, sound_speed, acc, du_thermo, du_visc, drho_dt, vsig_max)
    n_slabs = slab_start.shape[0] - 1
    width = longest_row(offsets)  # once, not in every call of every colour
    for colour in range(n_colours):  # the slabs of one colour write disjoint particles
        over_ranges(_slab_forces, (n_slabs - colour + n_colours - 1) // n_colours,
                    *pair_args, width, colour, False)
    over_ranges(_finish, n, mass, f_gradh, sound_speed, active, acc, du_thermo, du_visc,
                drho_dt, vsig_max)


@njit(cache=True, nogil=True)
def _clear(sound_speed, acc, du_thermo, du_visc, drho_dt, vsig_max, start, stop) -> None:
    """Zero the sums of particles ``start .. stop - 1`` (the signal velocity: 2 c)."""
    for i in range(start, stop):
        for a in range(3):
            acc[i, a] = 0.0
        du_thermo[i] = 0.0
        du_visc[i] = 0.0
        drho_dt[i] = 0.0
        vsig_max[i] = 2.0 * sound_speed[i]


@njit(cache=True, nogil=True, error_model="numpy")
def _slab_forces(pos, vel, mass, xw, rho, h, q_factor, c_corr, f_gradh, sound_speed,
                 balsara, active, offsets, designated_end, neigh, slab_start, slab_members,
                 n_colours, kid, dim, box_lo, box_hi, periodic, alpha, beta, use_viscosity,
                 u_spec, pressure, alpha_u, use_conductivity, acc, du_thermo, du_visc,
                 drho_dt, vsig_max, width, colour, whole, t_start, t_stop) -> None:
    """The pair terms of the rows of slabs ``colour + t * n_colours`` for ``t`` in
    ``t_start .. t_stop - 1`` (module notes), added to both particles of each pair.

    ``width`` is the longest row of the list (< 0: found here). ``whole``: the
    entire pass instead, serially (clear, every slab in colour order, finish):
    the same operations in the same order as the threaded pass.
    """
    n = pos.shape[0]
    n_slabs = slab_start.shape[0] - 1
    if whole:
        _clear(sound_speed, acc, du_thermo, du_visc, drho_dt, vsig_max, 0, n)
    box_len = box_hi - box_lo
    support = kernel_support(kid)
    lx, ly, lz = box_len[0], box_len[1], box_len[2]
    half_x, half_y, half_z = half_periods(box_len, periodic)
    if width < 0:
        width = longest_row(offsets)
    for c in range(n_colours if whole else 1):
        col = c if whole else colour
        t_lo = 0 if whole else t_start
        t_hi = (n_slabs - col + n_colours - 1) // n_colours if whole else t_stop
        for t in range(t_lo, t_hi):
            s = col + t * n_colours
            # Row scratch: the kept pairs' geometry, then the kernel at both h.
            # Unsigned indices: numba then skips its negative-index wrap-around test.
            sj = np.empty(width, dtype=np.uint64)
            sx, sy, sz = np.empty(width), np.empty(width), np.empty(width)
            sr = np.empty(width)
            # q at h_i in [0, kept), then q at h_j in [kept, 2 kept): one kernel call.
            sq, sqj = np.empty(2 * width), np.empty(width)
            sw, sdw, sd2w = np.empty(2 * width), np.empty(2 * width), np.empty(2 * width)
            # Each row's terms are inline, not a call: a function taking this
            # many arrays paid their reference counts on every row.
            for k_row in range(slab_start[s], slab_start[s + 1]):
                i = slab_members[k_row]
                xi_, yi_, zi_ = pos[i, 0], pos[i, 1], pos[i, 2]
                hi_inv = 1.0 / h[i]
                hid = inverse_power(hi_inv, dim) * hi_inv
                ri2 = (support * h[i]) ** 2
                act_i = active[i]
                # Pass 1: the designated pairs that interact, without a
                # branch on the distance; q = support (W' = 0) outside a support.
                kept = 0
                for k in range(offsets[i], designated_end[i]):
                    j = np.uint64(neigh[k])
                    dx = wrap(xi_ - pos[j, 0], lx, half_x)
                    dy = wrap(yi_ - pos[j, 1], ly, half_y)
                    dz = wrap(zi_ - pos[j, 2], lz, half_z)
                    r2 = dx * dx + dy * dy + dz * dz
                    hj = h[j]
                    rj2 = (support * hj) ** 2
                    r = np.sqrt(r2)
                    sj[kept] = j
                    sx[kept] = dx
                    sy[kept] = dy
                    sz[kept] = dz
                    sr[kept] = r
                    sq[kept] = r * hi_inv if r2 < ri2 else support
                    sqj[kept] = r * (1.0 / hj) if r2 < rj2 else support
                    kept += ((act_i or active[j]) and (r2 < ri2 or r2 < rj2)
                             and r2 != 0.0)
                # Pass 2: the kernel derivative at h_i and h_j, vectorised.
                for m in range(kept):
                    sq[kept + m] = sqj[m]
                kernel_table(kid, dim, sq, 2 * kept, sw, sdw, sd2w)
                # Pass 3: the pair terms, added to i and (last) to j.
                vxi, vyi, vzi = vel[i, 0], vel[i, 1], vel[i, 2]
                ax = 0.0
                ay = 0.0
                az = 0.0
                dU = 0.0
                dUv = 0.0
                drho = 0.0
                vsig_i = vsig_max[i]
                xi = xw[i]
                mi = mass[i]
                qi = q_factor[i]
                ci = c_corr[i]
                cs_i = sound_speed[i]
                rho_i = rho[i]
                bal_i = balsara[i]
                p_i = pressure[i] if use_conductivity else 0.0
                u_i = u_spec[i] if use_conductivity else 0.0
                au_i = alpha_u[i] if use_conductivity else 0.0
                for m in range(kept):
                    j = sj[m]
                    dx, dy, dz = sx[m], sy[m], sz[m]
                    rinv = 1.0 / sr[m]
                    dwi = sdw[m] * hid
                    hj_inv = 1.0 / h[j]
                    dwj = sdw[kept + m] * inverse_power(hj_inv, dim) * hj_inv
                    xj = xw[j]
                    mj = mass[j]
                    xx = xi * xj
                    term_i = qi * (xx - ci * xi * mj) * dwi
                    term_j = q_factor[j] * (xx - c_corr[j] * xj * mi) * dwj
                    pair = term_i + term_j
                    vdr = ((vxi - vel[j, 0]) * dx + (vyi - vel[j, 1]) * dy
                           + (vzi - vel[j, 2]) * dz) * rinv
                    cs_j = sound_speed[j]
                    heat = 0.0
                    if vdr < 0.0:
                        vsig = cs_i + cs_j - beta * vdr
                        if use_viscosity:
                            pi_ij = (-0.5 * alpha * vsig * vdr / (0.5 * (rho_i + rho[j]))
                                     * 0.5 * (bal_i + balsara[j]))
                            visc = (mi * mj) * pi_ij * (0.5 * (dwi + dwj))
                            pair += visc
                            heat = 0.5 * visc * vdr
                    else:
                        vsig = cs_i + cs_j
                    cond = 0.0
                    if use_conductivity:
                        rho_bar = 0.5 * (rho_i + rho[j])
                        if use_conductivity == 1:
                            vsig_u = np.sqrt(abs(p_i - pressure[j]) / rho_bar)
                        else:  # the approach or recession speed
                            vsig_u = abs(vdr)
                        a_u = 0.5 * (au_i + alpha_u[j])
                        cond = ((mi * mj) * a_u * vsig_u * (u_i - u_spec[j])
                                / rho_bar * (0.5 * (dwi + dwj)))
                    f_r = pair * rinv
                    fx = f_r * dx
                    fy = f_r * dy
                    fz = f_r * dz
                    ax -= fx
                    ay -= fy
                    az -= fz
                    dU += term_i * vdr
                    drho += mj * dwi * vdr
                    dUv += heat + cond
                    if vsig > vsig_i:
                        vsig_i = vsig
                    # The scatter to j last: nothing of i is read after these stores.
                    acc[j, 0] += fx
                    acc[j, 1] += fy
                    acc[j, 2] += fz
                    du_thermo[j] += term_j * vdr
                    drho_dt[j] += mi * dwj * vdr
                    du_visc[j] += heat - cond
                    if vsig > vsig_max[j]:
                        vsig_max[j] = vsig
                acc[i, 0] += ax
                acc[i, 1] += ay
                acc[i, 2] += az
                du_thermo[i] += dU
                du_visc[i] += dUv
                drho_dt[i] += drho
                vsig_max[i] = vsig_i

    if whole:
        _finish(mass, f_gradh, sound_speed, active, acc, du_thermo, du_visc, drho_dt,
                vsig_max, 0, n)

@njit(cache=True, nogil=True)
def _finish(mass, f_gradh, sound_speed, active, acc, du_thermo, du_visc, drho_dt, vsig_max,
            start, stop) -> None:
    """Accelerations from forces, the grad-h factor of d rho/dt; inactive rows zeroed."""
    for i in range(start, stop):
        if active[i]:
            mi = mass[i]
            for a in range(3):
                acc[i, a] /= mi
            drho_dt[i] *= f_gradh[i]
        else:
            for a in range(3):
                acc[i, a] = 0.0
            du_thermo[i] = 0.0
            du_visc[i] = 0.0
            drho_dt[i] = 0.0
            vsig_max[i] = 2.0 * sound_speed[i]
