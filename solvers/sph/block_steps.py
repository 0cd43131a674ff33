"""Individual (block) time steps: power-of-two bins, the Saitoh & Makino limiter, wake-up.

Scheme (GADGET-2, Springel 2005 sec. 4; SWIFT)
----------------------------------------------
The run [0, t_end] is an integer timeline of 2^D ticks (D = ``max_depth``).
Each live particle steps with a power of two of ticks, the largest not above
its Courant step (the criterion of the global stepper,
``integrator.health_and_timestep``, per particle), at most t_end, and aligned:
a step of L ticks starts at a multiple of L. The system advances from one
step end to the next; at each such time

1. every particle drifts (positions with the half-step velocity; boundary
   particles ballistically) and the others' velocity, evolved variable, h and
   density are predicted to that time;
2. the particles whose step ends there (the *active* ones) solve h and their
   density sums and get new forces (``compute_forces`` with its ``active``
   mask), close their KDK step with the second half kick, and take a new step
   that begins with a first half kick.

Options (:class:`BlockSteps`)
-----------------------------
* ``limiter`` -- the Saitoh & Makino (2009) condition: a particle's step is at
  most ``limiter`` times the steps of its neighbours (pairs within the kernel
  support of either particle), applied when a step is chosen (and iterated to
  a fixed point at t = 0). None: no limiter.
* ``wakeup`` -- when an active particle takes a step more than ``limiter``
  times shorter than a sleeping neighbour's, the neighbour's step is cut to
  end at the next allowed time (Saitoh & Makino 2009; Durier & Dalla Vecchia
  2012): its first half kick, and the drift made with it, are corrected to
  the shortened step. This is what lets cold gas react when a shock arrives.
  It needs the limiter.

Without the limiter, cold gas ahead of a blast takes steps as long as the run
and sleeps through the shock: the study shows the wrong shock this makes. The
global step (the default) is cheaper whenever the steps are nearly equal.

:func:`force_evaluations` counts particle force evaluations of either stepper.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from solvers.sph.forces import compute_forces
from solvers.sph.formulations import rates_of, weight
from solvers.sph.integrator import health_and_timestep
from solvers.sph.neighbours import separation
from solvers.sph.parallel import over_ranges
from solvers.sph.simulation import SPHSimulation
from solvers.sph.status import MAX_STEPS, OK, TIMESTEP_COLLAPSE, StepReport

MAX_DEPTH_LIMIT = 52
"""Ticks stay exact integers in float arithmetic up to 2^52."""


@dataclass(frozen=True)
class BlockSteps:
    """Options of the individual power-of-two time steps (module notes).

    Parameters
    ----------
    limiter : float or None
        Largest ratio of a particle's step to a neighbour's (>= 2; Saitoh &
        Makino use 4); None switches the limiter off.
    wakeup : bool
        Shorten sleeping neighbours' steps at once (requires the limiter).
    max_depth : int
        Number of bins below t_end: the shortest step is t_end / 2^max_depth.
    """

    limiter: float | None = 4.0
    wakeup: bool = True
    max_depth: int = 40

    def __post_init__(self) -> None:
        if self.limiter is not None:
            ok = (isinstance(self.limiter, (int, float)) and not isinstance(self.limiter, bool)
                  and math.isfinite(self.limiter) and self.limiter >= 2.0)
            if not ok:
                raise ValueError(f"the block-step limiter must be a finite factor >= 2 (steps "
                                 f"are powers of two), or none; got {self.limiter!r}")
        if not isinstance(self.wakeup, bool):
            raise ValueError(f"wakeup must be true or false; got {self.wakeup!r}")
        if self.wakeup and self.limiter is None:
            raise ValueError("wake-up needs the limiter: a sleeping particle is woken when "
                             "a neighbour's step is more than 'limiter' times shorter")
        if (isinstance(self.max_depth, bool) or not isinstance(self.max_depth, int)
                or not 1 <= self.max_depth <= MAX_DEPTH_LIMIT):
            raise ValueError(f"max_depth must be an integer in 1..{MAX_DEPTH_LIMIT}; "
                             f"got {self.max_depth!r}")

    @property
    def factor(self) -> int:
        """The limiter as a power of two (steps are powers of two); 0 without limiter."""
        return 0 if self.limiter is None else 2 ** int(math.floor(math.log2(self.limiter)))

    @property
    def label(self) -> str:
        if self.limiter is None:
            return "block"
        return f"block+limiter{self.limiter:g}" + ("" if self.wakeup else "-no-wakeup")


def courant_steps(mask, vsig, h, acc, courant, out) -> None:
    """Per-particle step: the criterion of ``health_and_timestep`` before its minimum."""
    over_ranges(_courant_steps, h.shape[0], mask, vsig, h, acc, courant, out)


@njit(cache=True, nogil=True)
def _courant_steps(mask, vsig, h, acc, courant, out, start, stop) -> None:
    for i in range(start, stop):
        if not mask[i]:
            continue
        a2 = acc[i, 0] ** 2 + acc[i, 1] ** 2 + acc[i, 2] ** 2
        dt = np.inf
        if vsig[i] > 0.0:
            dt = h[i] / vsig[i]
        if a2 > 0.0:
            dt = min(dt, np.sqrt(h[i] / np.sqrt(a2)))
        out[i] = courant * dt


@njit(cache=True)
def neighbour_minimum(select, ref, pos, h, support, offsets, neigh, box_lo, box_hi,
                      periodic, out) -> None:
    """out[i] = min of ref[j] over the neighbours j of each selected i.

    Neighbours: r_ij < support * max(h_i, h_j). ``ref`` holds a huge value for
    particles that must not count (boundary, or not of the wanted kind). A
    row of the pair list holds r_ij < R_i only (``build_pair_list``), so each
    pair updates both ends; serial, because it writes to j.
    """
    box_len = box_hi - box_lo
    big = np.iinfo(np.int64).max
    for i in range(h.shape[0]):
        out[i] = big
    for i in range(h.shape[0]):
        for k in range(offsets[i], offsets[i + 1]):
            j = np.uint64(neigh[k])  # as the pair-list scan: separation compiles once
            want_i = select[i] and ref[j] < out[i]
            want_j = select[j] and ref[i] < out[j]
            if not (want_i or want_j):
                continue
            reach = support * max(h[i], h[j])
            if separation(pos, i, pos, j, box_len, periodic)[3] < reach * reach:
                if want_i:
                    out[i] = ref[j]
                if want_j:
                    out[j] = ref[i]


def drift_and_predict(dt, dim, smooth_pressure, evolve_entropy, gamma, pos, vel, acc, e,
                      de_dt, h, rho, y, drho_dt, mass, live, lag, box_lo, box_hi, periodic,
                      v_pred, e_pred, xw) -> None:
    """Drift everyone by dt; predict v, e (lag after the step midpoint), h, rho, y; weights."""
    over_ranges(_drift_and_predict, pos.shape[0], dt, dim, smooth_pressure, evolve_entropy,
                gamma, pos, vel, acc, e, de_dt, h, rho, y, drho_dt, mass, live, lag, box_lo,
                box_hi, periodic, v_pred, e_pred, xw)


@njit(cache=True, nogil=True)
def _drift_and_predict(dt, dim, smooth_pressure, evolve_entropy, gamma, pos, vel, acc, e,
                       de_dt, h, rho, y, drho_dt, mass, live, lag, box_lo, box_hi, periodic,
                       v_pred, e_pred, xw, start, stop) -> None:
    for i in range(start, stop):
        for a in range(dim):
            x = pos[i, a] + dt * vel[i, a]
            if periodic[a]:
                length = box_hi[a] - box_lo[a]
                x = box_lo[a] + (x - box_lo[a]) % length
            pos[i, a] = x
        if live[i]:
            for a in range(3):
                v_pred[i, a] = vel[i, a] + lag[i] * acc[i, a]
            e_pred[i] = e[i] + lag[i] * de_dt[i]
            rate = dt * drho_dt[i] / rho[i]
            h[i] *= np.exp(-rate / dim)
            rho[i] *= np.exp(rate)
            y[i] *= np.exp(rate)
        else:
            for a in range(3):
                v_pred[i, a] = vel[i, a]
            e_pred[i] = e[i]
        xw[i] = weight(smooth_pressure, evolve_entropy, gamma, mass[i], e_pred[i])


def close_steps(active, half, evolve_entropy, gamma, mass, rho, du_thermo, du_visc, gravity,
                acc, vel, e, de_dt, du_dt) -> None:
    """Rates, external gravity and the second half kick of the active particles."""
    over_ranges(_close_steps, mass.shape[0], active, half, evolve_entropy, gamma, mass, rho,
                du_thermo, du_visc, gravity, acc, vel, e, de_dt, du_dt)


@njit(cache=True, nogil=True)
def _close_steps(active, half, evolve_entropy, gamma, mass, rho, du_thermo, du_visc, gravity,
                 acc, vel, e, de_dt, du_dt, start, stop) -> None:
    has_gravity = gravity.shape[0] > 0
    for i in range(start, stop):
        if not active[i]:
            continue
        de, du = rates_of(evolve_entropy, gamma, mass[i], rho[i], du_thermo[i], du_visc[i])
        de_dt[i] = de
        du_dt[i] = du
        for a in range(3):
            if has_gravity:
                acc[i, a] += gravity[a]
            vel[i, a] += half[i] * acc[i, a]
        e[i] += half[i] * de


def kick(select, half, acc, de_dt, vel, e) -> None:
    """vel += half acc, e += half de_dt for the selected particles (half may be < 0)."""
    over_ranges(_kick, e.shape[0], select, half, acc, de_dt, vel, e)


@njit(cache=True, nogil=True)
def _kick(select, half, acc, de_dt, vel, e, start, stop) -> None:
    for i in range(start, stop):
        if select[i]:
            for a in range(3):
                vel[i, a] += half[i] * acc[i, a]
            e[i] += half[i] * de_dt[i]


def _bins(dt, ticks_per_time: float, top: int) -> np.ndarray:
    """Largest power of two of ticks not above dt (capped at top); 0 where dt < 1 tick."""
    ticks = np.minimum(dt * ticks_per_time, float(top))
    out = np.zeros(dt.shape, dtype=np.int64)
    ok = ticks >= 1.0
    out[ok] = np.left_shift(1, np.floor(np.log2(ticks[ok])).astype(np.int64))
    return out


class BlockStepSimulation(SPHSimulation):
    """:class:`SPHSimulation` with individual power-of-two steps (module notes).

    The scheme's ``block_steps`` holds the options. :meth:`run` integrates to
    one end time, which fixes the timeline: a second call must ask for the
    same time. ``steps`` counts system steps (times at which some particle
    closes a step); ``force_evaluations`` counts particle force evaluations.
    """

    def __init__(self, particles, scheme, gamma, gravity=None) -> None:
        if scheme.block_steps is None:
            raise ValueError("BlockStepSimulation needs a scheme with block_steps")
        if scheme.conductivity and scheme.conductivity_switch:
            raise ValueError("block time steps do not evolve the conductivity switch (its "
                             "strengths would be those of the first step); use "
                             "conductivity_switch=False (a constant alpha_u) with block_steps")
        super().__init__(particles, scheme, gamma, gravity=gravity)
        self.block = scheme.block_steps
        self.force_evaluations = 0
        self.wakeups = 0
        self._timeline = None
        self._live = self._active.copy()
        # Per-particle step state is kept in one order: no re-sort at rebuilds.
        self.reorder = False
        n = self.n
        self._t_begin = np.zeros(n, dtype=np.int64)
        self._t_end = np.zeros(n, dtype=np.int64)
        self._nominal = np.zeros(n, dtype=np.int64)
        self._opened = np.zeros(n, dtype=np.bool_)
        self._scratch = [np.zeros((n, 3)), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)]

    def initialise(self) -> str:
        status = super().initialise()
        if self._initialised:
            self.force_evaluations += int(self._live.sum())
        return status

    def step(self, dt_max: float = np.inf) -> str:
        raise ValueError("block time steps advance with run(t_end) only")

    # ------------------------------------------------------------------ helpers
    def _min_neighbour(self, select, ref) -> np.ndarray:
        out = np.empty(self.n, dtype=np.int64)
        neighbour_minimum(select, ref, self._pos, self._h, self.support, self.offsets,
                          self.neigh, self.box_lo, self.box_hi, self.periodic, out)
        return out

    def _particle_steps(self, mask) -> np.ndarray:
        out = np.full(self.n, np.inf)
        courant_steps(mask, self._vsig, self._h, self._acc, self._courant, out)
        return out

    def _limit(self, select, candidate) -> np.ndarray:
        """Apply the limiter to the candidate steps of ``select`` (others: current)."""
        factor = self.block.factor
        big = np.iinfo(np.int64).max
        ref = np.where(select, candidate, self._nominal)
        ref[~self._live] = big
        limit = self._min_neighbour(select, ref)
        capped = np.where(limit < big // factor, limit * factor, big)
        return np.where(select, np.minimum(candidate, capped), candidate)

    def _forces_active(self, active) -> None:
        acc, du_t, du_v, drho, vsig = self._scratch
        compute_forces(self._pos, self._v_pred, self._mass, self._xw, self._rho, self._h,
                       self._q_factor, self._c_corr, self._f_gradh, self._sound_speed,
                       self._balsara, active, self.offsets, self.designated_end, self.neigh,
                       self.slab_start, self.slab_members, self.n_colours, self.kid,
                       self.dim, self.box_lo, self.box_hi, self.periodic, self._alpha,
                       self._beta, self._viscosity, self._u_spec, self._pressure,
                       self._alpha_u, self._conduction, acc, du_t, du_v, drho, vsig)
        self._acc[active] = acc[active]
        self._du_thermo[active] = du_t[active]
        self._du_visc[active] = du_v[active]
        self._drho_dt[active] = drho[active]
        self._vsig[active] = vsig[active]
        self.force_evaluations += int(active.sum())

    def _new_steps(self, active, now: int, top: int, per_tick: float) -> str:
        """Steps of the particles that closed at ``now``; wake-up of their neighbours."""
        candidate = _bins(self._particle_steps(active), per_tick, top)
        if np.any(candidate[active] == 0):
            return TIMESTEP_COLLAPSE
        if now > 0:  # a step of L ticks starts at a multiple of L
            candidate = np.minimum(candidate, now & -now)
        if self.block.factor:
            candidate = self._limit(active, candidate)
        self._nominal[active] = candidate[active]
        self._t_begin[active] = now
        self._t_end[active] = now + candidate[active]
        self._opened[active] = False
        if self.block.wakeup:
            self._wake(active, now)
        return OK

    def _wake(self, active, now: int) -> None:
        factor = self.block.factor
        big = np.iinfo(np.int64).max
        sleeping = self._live & ~active
        ref = np.where(active, self._nominal, big)
        limit = self._min_neighbour(sleeping, ref)
        allowed = np.where(limit < big // factor, limit * factor, big)
        woken = sleeping & (self._nominal > allowed)
        if not np.any(woken):
            return
        self.wakeups += int(woken.sum())
        idx = np.flatnonzero(woken)
        new = np.left_shift(1, np.floor(np.log2(allowed[idx])).astype(np.int64))
        begin, old_end = self._t_begin[idx], self._t_end[idx]
        k = (now - begin) // new + 1  # the first multiple of the new step after now
        new_end = np.minimum(begin + k * new, old_end)
        tick = self._timeline / self._top
        excess = np.zeros(self.n)
        excess[idx] = 0.5 * (old_end - new_end) * tick
        kick(woken, -excess, self._acc, self._de_dt, self._vel, self._e)
        # The drift since the step began used the too-long first half kick.
        shift = excess[idx] * (now - begin) * tick
        self._pos[idx, : self.dim] -= shift[:, None] * self._acc[idx, : self.dim]
        for a in np.flatnonzero(self.periodic[: self.dim]):
            lo, length = self.box_lo[a], self.box_hi[a] - self.box_lo[a]
            self._pos[idx, a] = lo + np.mod(self._pos[idx, a] - lo, length)
        self._nominal[idx] = new
        self._t_end[idx] = new_end

    # --------------------------------------------------------------------- run
    def run(self, t_end: float, max_steps: int = 10_000_000) -> StepReport:
        """Integrate to ``t_end`` with block steps (the timeline is [0, t_end])."""
        if not (np.isfinite(t_end) and t_end > 0):
            raise ValueError(f"t_end must be a finite number > 0, got {t_end}")
        if self._timeline is not None and t_end != self._timeline:
            raise ValueError(f"the block-step timeline ends at {self._timeline}; cannot run "
                             f"to {t_end}")
        status = OK if self._initialised else self.initialise()
        if status == OK and self._timeline is None:
            status = self._start(float(t_end))
        if status != OK:
            return StepReport(status, self.steps, self.time, self.h_failures,
                              self.list_rebuilds)
        top, live = self._top, self._live
        per_tick = top / self._timeline
        now = self._now
        while status == OK and now < top:
            if self.steps >= max_steps:
                status = MAX_STEPS
                break
            opening = live & (self._t_begin == now) & ~self._opened
            if np.any(opening):
                half = 0.5 * (self._t_end - self._t_begin) / per_tick
                kick(opening, half, self._acc, self._de_dt, self._vel, self._e)
                self._opened |= opening
            nxt = int(self._t_end[live].min())
            dt = (nxt - now) / per_tick
            lag = (nxt - 0.5 * (self._t_begin + self._t_end)) / per_tick
            drift_and_predict(dt, self.dim, self.smooth_pressure, self.evolve_entropy,
                              self.gamma, self._pos, self._vel, self._acc, self._e, self._de_dt,
                              self._h, self._rho, self._y, self._drho_dt, self._mass, live, lag,
                              self.box_lo, self.box_hi, self.periodic, self._v_pred,
                              self._e_pred, self._xw)
            active = live & (self._t_end == nxt)
            status = self._density(predicted=True, extrapolate=False, skip=~active)
            if status != OK:
                break
            self._forces_active(active)
            half = 0.5 * (self._t_end - self._t_begin) / per_tick
            close_steps(active, half, self.evolve_entropy, self.gamma, self._mass,
                        self._rate_density(self._e_pred),
                        self._du_thermo, self._du_visc, self.gravity, self._acc, self._vel,
                        self._e, self._de_dt, self._du_dt)
            now = self._now = nxt
            self.time = self._timeline * now / top
            self.steps += 1
            dt_min, code = health_and_timestep(active, self._vsig, self._h, self._acc, self._e,
                                               self._pressure, self._courant)
            status = self._health_status(code, dt_min)
            if status == OK and now < top:
                status = self._new_steps(active, now, top, per_tick)
        if status == OK:
            self.time = self._timeline
        return StepReport(status, self.steps, self.time, self.h_failures, self.list_rebuilds)

    def _health_status(self, code, dt_min) -> str:
        from solvers.sph.simulation import _HEALTH

        status = _HEALTH[int(code)]
        if status == OK and not (dt_min > 1e-14 * max(1.0, self.time)):
            return TIMESTEP_COLLAPSE
        return status

    def _start(self, t_end: float) -> str:
        """Fix the timeline, give every live particle its first step and open it."""
        self._timeline = t_end
        self._top = top = 1 << self.block.max_depth
        self._now = 0
        live = self._live
        steps = _bins(self._particle_steps(live), top / t_end, top)
        if np.any(steps[live] == 0):
            return TIMESTEP_COLLAPSE
        self._nominal[:] = steps
        if self.block.factor:  # the limiter to a fixed point (it only shortens steps)
            for _ in range(self.block.max_depth + 1):
                limited = self._limit(live, self._nominal)
                if np.array_equal(limited, self._nominal):
                    break
                self._nominal[:] = limited
        self._t_begin[:] = 0
        self._t_end[:] = np.where(live, self._nominal, np.iinfo(np.int64).max)
        self._opened[:] = False
        return OK


def force_evaluations(sim) -> int:
    """Particle force evaluations of a run: counted by block steps, else live x (steps + 1)."""
    if isinstance(sim, BlockStepSimulation):
        return int(sim.force_evaluations)
    return int(np.count_nonzero(sim.active)) * (int(sim.steps) + 1)
