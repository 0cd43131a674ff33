"""Compiled pieces of the KDK leapfrog step, fused to keep Python calls few.

A step of :class:`solvers.sph.simulation.SPHSimulation` is: ``begin_step``
(kick, drift, predict, h predictor, particle weights), the pair-list check,
the density solve, ``after_density`` (boundary state, thermodynamics,
Balsara factors), the force loop, ``end_step`` (gravity, rates, kick) and
``health_and_timestep``. Each is one compiled loop over a particle range
(``solvers.sph.parallel``: one range per thread).

The loops take their arrays as separate arguments. Passing the particle
fields as one NamedTuple was measured (commit 81b5114): numbers bit-identical
and the on-disk cache kept, but each compiled call paid 15-30 us more to
type and unbox the 35-array record, so a 1-d step of 160 particles became
20-70 % slower; numba (<= 0.68) also drops writes through NamedTuple members
inside ``prange`` loops (numba issues #5872, #7135, #10338).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from solvers.sph.formulations import rates_of, specific_energy, thermo_state, weight
from solvers.sph.neighbours import max_relative_displacement
from solvers.sph.parallel import over_ranges

# Health codes returned by health_and_timestep.
HEALTH_OK = 0
HEALTH_NONFINITE = 1
HEALTH_NEGATIVE_ENERGY = 2
HEALTH_NEGATIVE_PRESSURE = 3


def begin_step(dt, dim, smooth_pressure, evolve_entropy, gamma, pos, vel, acc, e, de_dt, h,
               drho_dt, rho, mass, active, box_lo, box_hi, periodic, v_pred, e_pred, xw) -> None:
    """First half kick, drift, prediction of v and e at the new time, h predictor.

    The h predictor follows the continuity rate: dh/dt = -h/(dim rho) d rho/dt.
    Weights x_i are formed from the predicted evolved variable.
    """
    over_ranges(_begin_step, pos.shape[0], dt, dim, smooth_pressure, evolve_entropy, gamma,
                pos, vel, acc, e, de_dt, h, drho_dt, rho, mass, active, box_lo, box_hi,
                periodic, v_pred, e_pred, xw)


@njit(cache=True, nogil=True)
def _begin_step(dt, dim, smooth_pressure, evolve_entropy, gamma, pos, vel, acc, e, de_dt, h,
                drho_dt, rho, mass, active, box_lo, box_hi, periodic, v_pred, e_pred, xw,
                start, stop) -> None:
    half = 0.5 * dt
    for i in range(start, stop):
        if active[i]:
            for a in range(3):
                vel[i, a] += half * acc[i, a]
                v_pred[i, a] = vel[i, a] + half * acc[i, a]
            e[i] += half * de_dt[i]
            e_pred[i] = e[i] + half * de_dt[i]
            h[i] *= np.exp(-dt * drho_dt[i] / (dim * rho[i]))
        else:
            for a in range(3):
                v_pred[i, a] = vel[i, a]
            e_pred[i] = e[i]
        for a in range(dim):
            x = pos[i, a] + dt * vel[i, a]
            if periodic[a]:
                length = box_hi[a] - box_lo[a]
                x = box_lo[a] + (x - box_lo[a]) % length
            pos[i, a] = x
        xw[i] = weight(smooth_pressure, evolve_entropy, gamma, mass[i], e_pred[i])


def after_density(smooth_pressure, evolve_entropy, gamma, dim, mass, xw, e, h, rho, drho_dh,
                  y, dy_dh, frozen, rho_frozen, pressure, q_factor, c_corr, f_gradh,
                  sound_speed, use_balsara, divv, curlv, balsara, want_u, u_spec) -> None:
    """Boundary state, thermodynamics, Balsara factors and (optionally) u.

    Frozen boundary particles take their exact initial density with zero
    h-derivatives (``rho_frozen`` is empty when there are none) and a Balsara
    factor of 1.
    """
    over_ranges(_after_density, mass.shape[0], smooth_pressure, evolve_entropy, gamma, dim,
                mass, xw, e, h, rho, drho_dh, y, dy_dh, frozen, rho_frozen, pressure,
                q_factor, c_corr, f_gradh, sound_speed, use_balsara, divv, curlv, balsara,
                want_u, u_spec)


@njit(cache=True, nogil=True)
def _after_density(smooth_pressure, evolve_entropy, gamma, dim, mass, xw, e, h, rho, drho_dh,
                   y, dy_dh, frozen, rho_frozen, pressure, q_factor, c_corr, f_gradh,
                   sound_speed, use_balsara, divv, curlv, balsara, want_u, u_spec,
                   start, stop) -> None:
    has_frozen = rho_frozen.shape[0] > 0
    for i in range(start, stop):
        is_frozen = has_frozen and frozen[i]
        if is_frozen:
            rho[i] = rho_frozen[i]
            drho_dh[i] = 0.0
            dy_dh[i] = 0.0
            y[i] = xw[i] * rho_frozen[i] / mass[i]
        p, q, c, f, cs = thermo_state(smooth_pressure, evolve_entropy, gamma, dim, e[i],
                                      h[i], rho[i], drho_dh[i], y[i], dy_dh[i])
        pressure[i] = p
        q_factor[i] = q
        c_corr[i] = c
        f_gradh[i] = f
        sound_speed[i] = cs
        if use_balsara:
            if is_frozen:
                balsara[i] = 1.0
            else:
                div = abs(divv[i])
                balsara[i] = div / (div + curlv[i] + 1e-4 * cs / h[i] + 1e-300)
        if want_u:
            u_spec[i] = specific_energy(smooth_pressure, evolve_entropy, gamma, e[i],
                                        rho[i], y[i])


def end_step(half_dt, evolve_entropy, gamma, mass, rho, du_thermo, du_visc, de_dt, du_dt, acc,
             gravity, vel, e, active) -> None:
    """External gravity, rates of the evolved variable, and the second half kick.

    ``gravity`` is empty when the scene has none. ``half_dt = 0`` gives the
    rates only (initialisation).
    """
    over_ranges(_end_step, mass.shape[0], half_dt, evolve_entropy, gamma, mass, rho,
                du_thermo, du_visc, de_dt, du_dt, acc, gravity, vel, e, active)


@njit(cache=True, nogil=True)
def _end_step(half_dt, evolve_entropy, gamma, mass, rho, du_thermo, du_visc, de_dt, du_dt,
              acc, gravity, vel, e, active, start, stop) -> None:
    has_gravity = gravity.shape[0] > 0
    for i in range(start, stop):
        de, du = rates_of(evolve_entropy, gamma, mass[i], rho[i], du_thermo[i], du_visc[i])
        de_dt[i] = de
        du_dt[i] = du
        if active[i]:
            if has_gravity:
                for a in range(3):
                    acc[i, a] += gravity[a]
            for a in range(3):
                vel[i, a] += half_dt * acc[i, a]
            e[i] += half_dt * de


def health_and_timestep(active, vsig, h, acc, e, pressure, courant) -> tuple[float, int]:
    """Courant/acceleration time step and a health code in one pass."""
    parts = over_ranges(_health_range, h.shape[0], active, vsig, h, acc, e, pressure)
    dt = min(p[0] for p in parts)
    codes = [p[1] for p in parts]
    worst = HEALTH_NONFINITE if HEALTH_NONFINITE in codes else max(codes)
    return courant * dt, worst


@njit(cache=True, nogil=True)
def _health_range(active, vsig, h, acc, e, pressure, start, stop) -> tuple[float, int]:
    """(least step, worst health code) over particles ``start .. stop - 1``
    (a non-finite state outranks the others)."""
    dt_min = np.inf
    worst = HEALTH_OK
    nonfinite = False
    for i in range(start, stop):
        if not active[i]:
            continue
        a2 = acc[i, 0] ** 2 + acc[i, 1] ** 2 + acc[i, 2] ** 2
        if not (np.isfinite(a2) and np.isfinite(e[i]) and np.isfinite(pressure[i])
                and np.isfinite(h[i])):
            nonfinite = True
            continue
        if e[i] < 0.0:
            worst = max(worst, HEALTH_NEGATIVE_ENERGY)
        elif pressure[i] < 0.0:
            worst = max(worst, HEALTH_NEGATIVE_PRESSURE)
        dt = np.inf
        if vsig[i] > 0.0:
            dt = h[i] / vsig[i]
        if a2 > 0.0:
            dt = min(dt, np.sqrt(h[i] / np.sqrt(a2)))
        dt_min = min(dt_min, dt)
    return dt_min, HEALTH_NONFINITE if nonfinite else worst


@njit(cache=True)  # O(N): serial (see neighbours.max_relative_displacement)
def list_capacity(pos, pos_ref, list_radius, support, box_lo, box_hi, periodic, h,
                  active, h_cap) -> bool:
    """Largest h each particle may take while the pair list stays complete.

    A pair missing from the list was farther apart than the list radius of
    both particles when the list was built; its separation has since shrunk
    by at most |d_i - d_j| <= 2 dmax (``max_relative_displacement``). Returns
    whether every active h is within its capacity.
    """
    dmax = max_relative_displacement(pos, pos_ref, box_lo, box_hi, periodic)
    for i in range(h.shape[0]):
        h_cap[i] = (list_radius[i] - 2.0 * dmax) / support
    for i in range(h.shape[0]):
        if active[i] and h[i] > h_cap[i]:
            return False
    return True
