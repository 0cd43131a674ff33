"""The SPH stepper: state, bookkeeping and the KDK leapfrog.

The public :meth:`SPHSimulation.step` owns the bookkeeping (pair-list
validity, time step, status checks); the numerical work is done by the
compiled free functions of ``neighbours``, ``density``, ``formulations``,
``forces`` and ``integrator``. Only the fields the scheme uses are
allocated: div/curl only with the Balsara switch, u only with conductivity;
no viscous term is evaluated when viscosity is off. Nothing here depends on
which formulation runs: the compiled loops take its two flags, and
:meth:`SPHSimulation.initialise` reads ``Formulation.resmooths_at_start``.

Particles are kept in cell order, re-sorted at every pair-list rebuild
(:mod:`solvers.sph.particle_order`); every public accessor returns arrays in
the caller's order. Runs of fewer than ``SERIAL_BELOW`` particles use one
numba thread whatever the thread count (handing work to the threads of
:mod:`solvers.sph.parallel` costs more than it saves there); larger runs time
serial and threaded steps now and then and keep the faster
(:mod:`solvers.sph.threads`).
"""

from __future__ import annotations

import numpy as np

from solvers.sph import density as _density
from solvers.sph.cells import cell_order
from solvers.sph.conductivity import DECAY, laplacian_u, update_alpha_u
from solvers.sph.forces import compute_forces
from solvers.sph.formulations import (
    entropy_rate_density,
    evolved_from_internal_energy,
    particle_weights,
)
from solvers.sph.integrator import (
    HEALTH_NEGATIVE_ENERGY,
    HEALTH_NEGATIVE_PRESSURE,
    HEALTH_NONFINITE,
    HEALTH_OK,
    after_density,
    begin_step,
    end_step,
    health_and_timestep,
    list_capacity,
)
from solvers.sph.neighbours import STATUS_OK, build_pair_list
from solvers.sph.particle_order import ParticleOrder
from solvers.sph.scheme import CONDUCTIVITY_SIGNALS, SchemeConfig
from solvers.sph.state import ParticleSet
from solvers.sph.status import (  # the statuses are also this module's names
    BOX_TOO_SMALL,
    H_FAILURE,
    MAX_STEPS,
    NAN,
    NEGATIVE_ENERGY,
    NEGATIVE_PRESSURE,
    OK,
    TIMESTEP_COLLAPSE,
    StepReport,
)
from solvers.sph.threads import SERIAL_BELOW, ThreadChoice

_HEALTH = {HEALTH_OK: OK, HEALTH_NONFINITE: NAN, HEALTH_NEGATIVE_ENERGY: NEGATIVE_ENERGY,
           HEALTH_NEGATIVE_PRESSURE: NEGATIVE_PRESSURE}


class SPHSimulation(ParticleOrder, ThreadChoice):
    """An SPH scene in motion.

    Parameters
    ----------
    particles : ParticleSet
        Initial data (validated).
    scheme : SchemeConfig
        A validated scheme; its registry entries are used as given.
    gamma : float
        Adiabatic index, > 1.
    gravity : array_like or None
        A uniform external acceleration (length dim). Only a scene that
        requires gravity passes it; otherwise nothing of it is built.
    """

    def __init__(self, particles: ParticleSet, scheme: SchemeConfig, gamma: float,
                 gravity=None) -> None:
        particles.validate()
        if not (np.isfinite(gamma) and gamma > 1.0):
            raise ValueError(f"gamma must be a finite number > 1, got {gamma}")
        self.scheme = scheme
        self.gamma = float(gamma)
        self.formulation = scheme.formulation_spec
        self.smooth_pressure, self.evolve_entropy = self.formulation.flags
        kernel = scheme.kernel_spec
        self.kid = int(kernel.kid)
        self.support = kernel.support
        self.dim = particles.dim
        self.eta = float(scheme.resolved_eta(self.dim))
        self.use_balsara = bool(scheme.uses_balsara(self.dim))
        # The loops are typed by their arguments: cast once, so that alpha=1
        # (an int) does not compile a second specialisation of the force loop.
        self._alpha, self._beta = float(scheme.alpha), float(scheme.beta)
        self._alpha_u_max, self._courant = float(scheme.alpha_u), float(scheme.courant)
        self._h_tolerance = float(scheme.h_tolerance)
        self._h_max_iterations = int(scheme.h_max_iterations)
        self._viscosity, self._conductivity = bool(scheme.viscosity), bool(scheme.conductivity)
        self._switch = self._conductivity and bool(scheme.conductivity_switch)
        # The force loop's conduction code: 0 none, 1 pressure signal, 2 velocity signal.
        self._conduction = (0 if not self._conductivity
                            else 1 + CONDUCTIVITY_SIGNALS.index(scheme.conductivity_signal))
        self.n = n = particles.n
        self._pos = np.zeros((n, 3))  # (N, 3) whatever dim: one compiled specialisation
        self._pos[:, : self.dim] = particles.positions
        self._vel = np.zeros((n, 3))
        self._vel[:, : self.dim] = particles.velocities
        self._mass = np.ascontiguousarray(particles.masses, dtype=np.float64)
        self.box_lo, self.box_hi, self.periodic = particles.padded_box()
        self._frozen = np.ascontiguousarray(particles.boundary, dtype=np.bool_)
        self._active = ~self._frozen
        self._h = np.array(particles.h, dtype=np.float64)
        self.gravity = np.zeros(0)  # empty: no external field is built
        if gravity is not None:
            g = np.asarray(gravity, dtype=np.float64)
            if g.shape != (self.dim,) or not np.all(np.isfinite(g)):
                raise ValueError(f"gravity must be {self.dim} finite numbers, got {gravity!r}")
            self.gravity = np.zeros(3)
            self.gravity[: self.dim] = g
        self._alloc()
        self._init_boundary(particles)
        self._u_initial = np.array(particles.internal_energy, dtype=np.float64)
        # The problem's own density, for the initial A of pressure-entropy (or empty).
        self._rho_true = (np.zeros(0) if particles.density is None
                          else np.array(particles.density, dtype=np.float64))
        self.time = 0.0
        self.steps = 0
        self.h_failures = 0
        self.list_rebuilds = 0
        self.dt = 0.0
        self._initialised = False
        self._order = np.arange(n)
        # Tuning knobs (measured defaults; the tests and benchmarks vary them).
        self.serial_below = SERIAL_BELOW
        self.thread_choice = "auto"  # or "threads" / "serial" (tests, benchmarks)
        self._serial_faster = False
        self._trial = None
        self.reorder = True  # re-sort into cell order at each rebuild
        self.extrapolate_h = True  # one-evaluation h solve in steps (density module)

    # ------------------------------------------------------------------ setup
    def _alloc(self) -> None:
        n = self.n
        z = lambda: np.zeros(n)  # noqa: E731 - local allocator
        self._e, self._xw = z(), z()  # evolved variable (u or A), weights
        self._rho, self._drho_dh, self._y, self._dy_dh = z(), z(), z(), z()
        self._pressure, self._q_factor, self._c_corr, self._f_gradh = z(), z(), z(), z()
        self._sound_speed, self._nngb = z(), z()
        self._hstatus, self._h_iterations = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
        self._acc, self._v_pred = np.zeros((n, 3)), np.zeros((n, 3))
        self._du_thermo, self._du_visc, self._drho_dt, self._vsig = z(), z(), z(), z()
        self._de_dt, self._du_dt, self._e_pred = z(), z(), z()
        # Zero-length placeholders where unused: nothing is computed or stored.
        self._divv, self._curlv = (z(), z()) if self.use_balsara else (np.zeros(0), np.zeros(0))
        self._balsara = np.ones(n)
        self._h_cap, self._h_guess = z(), z()
        self._u_spec = z() if self._conductivity else np.zeros(0)  # conductivity only
        # Per-particle conductivity strength (constant, or the Price 2008 switch).
        self._alpha_u = (np.full(n, self._alpha_u_max) if self._conductivity
                         else np.zeros(0))
        self._lap_u = z() if self._switch else np.zeros(0)
        # rho_bar = y / A^(1/g) of pressure-entropy's dA/dt (that formulation only).
        self._rho_bar = z() if self.formulation.entropy_rate_uses_rho_bar else np.zeros(0)

    def _init_boundary(self, particles: ParticleSet) -> None:
        # Empty when there are no boundary particles (the kernels test the length).
        self._rho_frozen = np.zeros(0)
        if np.any(self._frozen):
            rho0 = np.array(particles.density, dtype=np.float64)  # own, contiguous copy
            self._rho_frozen = rho0
            fz = self._frozen
            self._h[fz] = self.eta * (self._mass[fz] / rho0[fz]) ** (1.0 / self.dim)

    # -------------------------------------------------------------- pair list
    def _rebuild_list(self, h_for_radius: np.ndarray) -> bool:
        """Re-sort the particles into cell order and build the pair list."""
        radius = (1.0 + self.scheme.skin) * self.support * h_for_radius
        perm = cell_order(self._pos, radius, self.box_lo, self.box_hi, self.periodic)
        if self.reorder and not np.array_equal(perm, np.arange(self.n)):
            self._permute(perm)
            radius = radius[perm]
        expected = 0  # the last list's length, scaled by the search volumes
        if self.list_rebuilds and self.neigh.size:  # (none after a failed build)
            volume = np.sum(self.list_radius ** self.dim)
            expected = int(self.neigh.size * np.sum(radius ** self.dim) / volume)
        # The old list goes before the new one is built: both at once were
        # 1.24 kB per particle at 1M particles in 3-d, against 0.81 kB. Until the
        # new one is in place no h is covered (a failed build leaves no stale list).
        self.neigh = self.offsets = self.designated_end = np.zeros(0, dtype=np.int64)
        self.list_radius = np.zeros(self.n)
        (self.offsets, self.neigh, self.designated_end, self.slab_start, self.slab_members,
         self.n_colours, status) = build_pair_list(self._pos, radius, self.box_lo,
                                                   self.box_hi, self.periodic, expected)
        if status != STATUS_OK:
            return False
        self.list_radius = radius
        self.pos_ref = self._pos.copy()
        self.list_rebuilds += 1
        return True

    def _list_covers(self) -> bool:
        return list_capacity(self._pos, self.pos_ref, self.list_radius, self.support,
                             self.box_lo, self.box_hi, self.periodic, self._h,
                             self._active, self._h_cap)

    def _density(self, predicted: bool, extrapolate: bool,
                 skip: np.ndarray | None = None) -> str:
        """Solve h and the density sums (weights ``xw`` already formed).

        ``predicted`` takes the predicted velocities and evolved variable
        (a step) instead of the stored ones; ``extrapolate`` lets the solver
        accept its one-evaluation extrapolation (``solvers.sph.density``).
        ``skip`` (internal order; default: the boundary particles) marks
        particles whose h and sums are kept as they are (block time steps
        solve the active ones only, and do not re-sort). Rebuilds (and
        re-sorts) the pair list when it no longer covers the predicted h, and
        again when a root lies beyond it. Ends with the thermodynamic state.
        """
        if skip is not None and self.reorder:
            raise ValueError("a skip mask needs reorder=False (a re-sort would stale it)")
        frozen_only = skip is None
        if not self._list_covers():
            if not self._rebuild_list(self._h):
                return BOX_TOO_SMALL
            self._list_covers()
        self._h_guess[:] = self._h
        for _attempt in range(4):
            vel = self._v_pred if predicted else self._vel  # after any re-sort
            # Read after any re-sort too: a mask taken before a rebuild would
            # freeze the wrong particles (and solve the walls).
            mask = self._frozen if frozen_only else skip
            fails, beyond_count = _density.solve_density(
                self._pos, vel, self._mass, self._xw, self._h, self._h_cap,
                mask, self.offsets, self.neigh, self.kid, self.dim, self.eta,
                self.box_lo, self.box_hi, self.periodic, self._h_tolerance,
                self._h_max_iterations, self.use_balsara, extrapolate, self._rho,
                self._drho_dh, self._y, self._dy_dh, self._divv, self._curlv, self._nngb,
                self._hstatus, self._h_iterations)
            if beyond_count == 0:
                break
            beyond = self._hstatus == _density.H_BEYOND_LIST
            # The root lies outside the list: widen it and solve again.
            h_guess = self._h_guess
            grown = np.where(beyond, 1.5 * self._h, np.maximum(self._h, h_guess))
            self._h[:] = np.where(beyond, grown, h_guess)
            if not self._rebuild_list(grown):
                return BOX_TOO_SMALL
            self._list_covers()
        else:
            return H_FAILURE
        self.h_failures += int(fails)
        self._thermodynamics(self._e_pred if predicted else self._e)
        return OK

    def _weights(self) -> None:
        particle_weights(self.smooth_pressure, self.evolve_entropy, self.gamma, self._mass,
                         self._e, self._xw)

    def _thermodynamics(self, e_state: np.ndarray) -> None:
        after_density(self.smooth_pressure, self.evolve_entropy, self.gamma, self.dim,
                      self._mass, self._xw, e_state, self._h, self._rho, self._drho_dh, self._y,
                      self._dy_dh, self._frozen, self._rho_frozen, self._pressure,
                      self._q_factor, self._c_corr, self._f_gradh, self._sound_speed,
                      self.use_balsara, self._divv, self._curlv, self._balsara,
                      self._conductivity, self._u_spec)

    # ------------------------------------------------------------------ forces
    def _forces(self, predicted: bool) -> None:
        compute_forces(self._pos, self._v_pred if predicted else self._vel, self._mass,
                       self._xw, self._rho, self._h,
                       self._q_factor, self._c_corr, self._f_gradh, self._sound_speed,
                       self._balsara, self._active, self.offsets, self.designated_end,
                       self.neigh, self.slab_start, self.slab_members, self.n_colours,
                       self.kid, self.dim, self.box_lo, self.box_hi, self.periodic,
                       self._alpha, self._beta, self._viscosity,
                       self._u_spec, self._pressure, self._alpha_u, self._conduction,
                       self._acc, self._du_thermo, self._du_visc, self._drho_dt, self._vsig)

    def _rate_density(self, e_state: np.ndarray) -> np.ndarray:
        """The density in the formulation's dA/dt: rho, or pressure-entropy's rho_bar.

        Pressure-entropy's u = A rho_bar^(g-1) / (g-1) with rho_bar = y / A^(1/g)
        (``Formulation.entropy_rate_uses_rho_bar``).
        """
        if not self._rho_bar.size:
            return self._rho
        return entropy_rate_density(self.gamma, self._y, e_state, self._rho, self._rho_bar)

    def _end(self, half_dt: float, e_state: np.ndarray) -> None:
        end_step(half_dt, self.evolve_entropy, self.gamma, self._mass,
                 self._rate_density(e_state), self._du_thermo, self._du_visc, self._de_dt,
                 self._du_dt, self._acc, self.gravity, self._vel, self._e, self._active)

    def _conductivity_switch(self, dt: float) -> None:
        """Advance the per-particle alpha_u over dt (dt = 0: its steady value)."""
        laplacian_u(self._pos, self._mass, self._rho, self._h, self._u_spec, self._active,
                    self.offsets, self.neigh, self.kid, self.dim, self.box_lo, self.box_hi,
                    self.periodic, self._lap_u)
        update_alpha_u(float(dt), self._alpha_u_max, DECAY, self._lap_u, self._u_spec,
                       self._h, self._vsig, self._active, self._alpha_u)

    def _timestep_and_health(self) -> str:
        self.dt, code = health_and_timestep(self._active, self._vsig, self._h, self._acc,
                                            self._e, self._pressure, self._courant)
        status = _HEALTH[int(code)]
        if status == OK and not (self.dt > 1e-14 * max(1.0, self.time)):
            return TIMESTEP_COLLAPSE
        return status

    def initialise(self) -> str:
        """Compute h, densities, the evolved variable and the first forces.

        Returns
        -------
        str
            ``OK`` or the named status of the first failure.

        Raises
        ------
        ValueError
            If a periodic period is shorter than two kernel supports.
        """
        with self._threads():
            return self._initialise()

    def _initialise(self) -> str:
        if not self._rebuild_list(self._h):
            raise ValueError("periodic box shorter than two kernel supports; "
                             "use more particles or a larger box")
        # The first density needs weights, and pressure-energy ones need u.
        self._e[:] = self._u_initial
        self._weights()
        status = self._density(predicted=False, extrapolate=False)
        if status != OK:
            return status
        rho_for_a = self._rho
        if self.formulation.entropy_from_true_density and self._rho_true.size:
            rho_for_a = self._rho_true  # A = P / rho_true^g (pressure-entropy)
        evolved_from_internal_energy(self.evolve_entropy, self.gamma, self._u_initial,
                                     rho_for_a, self._e)
        if self.formulation.resmooths_at_start:  # weights from A, not u: smooth again
            self._weights()
            status = self._density(predicted=False, extrapolate=False)
            if status != OK:
                return status
        else:  # the state variable changed from u to A (or stayed u)
            self._thermodynamics(self._e)
        if self._switch:  # alpha_u at its steady value, v_sig ~ 2c before any force pass
            self._vsig[:] = 2.0 * self._sound_speed
            self._conductivity_switch(0.0)
        self._forces(predicted=False)
        self._end(0.0, self._e)
        self._initialised = True
        return self._timestep_and_health()

    # ------------------------------------------------------------------- step
    def step(self, dt_max: float = np.inf) -> str:
        """Advance one KDK leapfrog step of size min(Courant step, dt_max).

        Returns
        -------
        str
            ``OK`` or a named failure status (see the module constants).
        """
        if not self._initialised:
            status = self.initialise()
            if status != OK:
                return status
        with self._threads():
            return self._step(min(self.dt, dt_max))

    def _step(self, dt: float) -> str:
        begin_step(dt, self.dim, self.smooth_pressure, self.evolve_entropy, self.gamma,
                   self._pos, self._vel, self._acc, self._e, self._de_dt, self._h, self._drho_dt,
                   self._rho, self._mass, self._active, self.box_lo, self.box_hi, self.periodic,
                   self._v_pred, self._e_pred, self._xw)
        status = self._density(predicted=True, extrapolate=self.extrapolate_h)
        if status != OK:
            return status
        self._forces(predicted=True)
        self._end(0.5 * dt, self._e_pred)
        if self._switch:
            self._conductivity_switch(dt)
        self.time += dt
        self.steps += 1
        return self._timestep_and_health()

    def run(self, t_end: float, max_steps: int = 10_000_000) -> StepReport:
        """Step until ``t_end`` (the last step is shortened to land on it).

        Parameters
        ----------
        t_end : float
            End time, > 0.
        max_steps : int
            Stop with ``MAX_STEPS`` after this many steps in total.

        Returns
        -------
        StepReport
        """
        if not (np.isfinite(t_end) and t_end > 0):
            raise ValueError(f"t_end must be a finite number > 0, got {t_end}")
        status = OK if self._initialised else self.initialise()
        while status == OK and self.time < t_end * (1 - 1e-12):
            if self.steps >= max_steps:
                status = MAX_STEPS
                break
            status = self.step(dt_max=t_end - self.time)
        return StepReport(status, self.steps, self.time, self.h_failures,
                          self.list_rebuilds)

    def rebuild_pair_list(self) -> bool:
        """Re-sort the particles and rebuild the pair list now, as a step does
        when the list no longer covers h (warm-ups and memory benchmarks).

        Returns
        -------
        bool
            False when the periodic box is too short for the list radius.
        """
        with self._threads():
            return self._rebuild_list(self._h)

    def finalise(self) -> str:
        """Re-evaluate densities and pressures at the final (kicked) state.

        The last force evaluation used the predicted velocities and energies;
        this makes the reported fields consistent with the stored state.

        Returns
        -------
        str
            ``OK`` or the named status of the density solve.
        """
        if not self._initialised:
            return self.initialise()
        self._weights()
        with self._threads():
            return self._density(predicted=False, extrapolate=False)
