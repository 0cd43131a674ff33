"""The stepper's particle order and the caller's.

:class:`solvers.sph.simulation.SPHSimulation` keeps its particles in cell
order (x-major), re-sorted at every pair-list rebuild, so that the neighbours
of a particle are close to it in memory. Every per-particle array is stored
privately (``_rho``, ``_pos``, ...) in that internal order; ``_order[k]`` is
the caller's index of internal particle ``k``. The public per-particle
attributes (``rho``, ``pressure``, ``h``, ``mass`` and the diagnostic fields
listed in ``FIELDS``) and accessors return new arrays in the caller's
original order, so runners, scores and snapshots never see the internal one.
"""

from __future__ import annotations

import numpy as np

from solvers.sph.formulations import specific_internal_energy
from solvers.sph.status import OK

FIELDS = {
    "mass": "Particle masses.",
    "h": "Smoothing lengths.",
    "rho": "Mass densities (at the last density evaluation).",
    "pressure": "Pressures.",
    "e": "Evolved thermodynamic variable (u or A).",
    "xw": "Particle weights x_i of the formulation.",
    "y": "Smoothed weights y_i = sum_j x_j W_ij(h_i).",
    "drho_dh": "d rho / dh at the returned h.",
    "dy_dh": "d y / dh at the returned h.",
    "nngb": "Neighbours inside the kernel support (self included).",
    "hstatus": "Status of each smoothing-length solve (``solvers.sph.density``).",
    "h_iterations": "Sum evaluations each smoothing-length solve used.",
    "f_gradh": "Grad-h factors f_i.",
    "c_corr": "Grad-h correction c_i of the pressure formulations.",
    "q_factor": "P_i / y_i^2.",
    "sound_speed": "Sound speeds.",
    "balsara": "Balsara factors (1 where the switch is off).",
    "vsig": "Largest pair signal velocity of each particle.",
    "alpha_u": "Conductivity strengths (constant or switched; empty without conductivity).",
    "divv": "div v (empty unless the Balsara switch is on).",
    "curlv": "|curl v| (empty unless the Balsara switch is on).",
    "drho_dt": "Continuity rates.",
    "de_dt": "Rates of the evolved variable.",
    "du_dt": "Specific internal-energy rates.",
    "acc": "Accelerations, shape (N, 3).",
    "pos": "Positions, shape (N, 3) (unused axes zero).",
    "vel": "Velocities, shape (N, 3).",
    "frozen": "Boundary (fixed-state) particles.",
    "active": "Particles that are evolved (not boundary).",
}

SETTABLE = ("e", "vel", "pos")
"""Fields :meth:`ParticleOrder.set_field` may overwrite between steps."""

# Private per-particle arrays that carry state across steps and so follow
# the reordering (scratch and outputs that every step recomputes follow it
# too, which keeps them consistent for the accessors between steps).
PRIVATE = ("_u_initial", "_h_guess", "_h_cap", "_rho_frozen", "_du_thermo", "_du_visc",
           "_v_pred", "_e_pred", "_u_spec", "_lap_u", "_rho_bar", "_rho_true")


class ParticleOrder:
    """Mix-in: internal cell order with accessors (fields, totals, rates) in the caller's order."""

    n: int
    dim: int
    gravity: np.ndarray
    _order: np.ndarray

    def _permute(self, perm: np.ndarray) -> None:
        """Reorder every per-particle array by ``perm`` (internal k <- perm[k])."""
        for name in tuple("_" + f for f in FIELDS) + PRIVATE:
            arr = getattr(self, name)
            if arr.shape[0] == self.n:  # empty placeholders stay empty
                setattr(self, name, arr[perm])
        self._order = self._order[perm]

    def _original(self, arr: np.ndarray) -> np.ndarray:
        """A new array with ``arr``'s rows in the caller's particle order."""
        if arr.shape[0] != self.n:
            return arr.copy()
        out = np.empty_like(arr)
        out[self._order] = arr
        return out

    def set_field(self, name: str, values, mask: np.ndarray | None = None) -> None:
        """Overwrite a per-particle field in place, between steps.

        The attributes (``sim.e``, ``sim.vel``, ...) are read-only copies in
        the caller's order; this is the way to change the state (a glass
        relaxation resets u and damps the velocities).

        Parameters
        ----------
        name : str
            One of ``SETTABLE``.
        values : array_like
            The new values of the selected particles, in the caller's order:
            shape (M,) or, for ``vel``/``pos``, (M, dim); M = mask.sum().
        mask : ndarray of bool or None
            The caller's particles to set (default all).
        """
        if name not in SETTABLE:
            raise ValueError(f"cannot set field {name!r}; settable: {', '.join(SETTABLE)}")
        arr = getattr(self, "_" + name)
        mask = np.ones(self.n, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
        if mask.shape != (self.n,):
            raise ValueError(f"mask must have shape ({self.n},), got {mask.shape}")
        full = np.zeros((self.n,) + ((self.dim,) if arr.ndim == 2 else ()))
        full[mask] = values
        rows = np.flatnonzero(mask[self._order])  # internal rows of the selected particles
        if arr.ndim == 2:
            arr[rows, : self.dim] = full[self._order[rows]]
        else:
            arr[rows] = full[self._order[rows]]

    def positions(self) -> np.ndarray:
        """Positions, shape (N, dim), in the caller's particle order (a new array)."""
        return self._original(self._pos[:, : self.dim])

    def velocities(self) -> np.ndarray:
        """Velocities, shape (N, dim), in the caller's particle order (a new array)."""
        return self._original(self._vel[:, : self.dim])

    def totals(self, mask: np.ndarray | None = None) -> dict:
        """Total mass, momentum (vector) and energy of the particles in ``mask``.

        Parameters
        ----------
        mask : ndarray of bool or None
            Particles to include (default all), in the caller's order.

        Returns
        -------
        dict
            ``mass`` (float), ``momentum`` (ndarray, shape (dim,)), ``energy``
            (float: kinetic plus thermal, minus m g.x with gravity). The sums
            run in the caller's particle order.
        """
        sel = slice(None) if mask is None else mask
        m = self.mass[sel]
        v = self.velocities()[sel]
        u = self.internal_energy()[sel]
        energy = float(np.sum(0.5 * m * np.sum(v * v, axis=1) + m * u))
        if self.gravity.size:
            x = self.positions()[sel]
            energy -= float(np.sum(m * (x @ self.gravity[: self.dim])))  # potential -m g.x
        return {
            "mass": float(np.sum(m)),
            "momentum": np.sum(m[:, None] * v, axis=0),
            "energy": energy,
        }

    def rates(self) -> dict[str, np.ndarray]:
        """Instantaneous rates at the current state (initialising if needed).

        Returns
        -------
        dict
            Copies: ``acceleration`` (N, dim); ``du_dt`` the specific
            internal-energy rate implied by the formulation (reversible part
            plus viscous heating; for entropy formulations the rate implied
            by their own d rho/dt or d P/dt); ``du_visc_dt`` the viscous
            heating alone; ``de_dt`` the rate of the evolved variable (u or
            A); ``drho_dt`` the continuity rate.
        """
        if not self._initialised:
            status = self.initialise()
            if status != OK:
                raise ValueError(f"cannot evaluate rates: initial state is {status}")
        return {
            "acceleration": self._original(self._acc[:, : self.dim]),
            "du_dt": self._original(self._du_dt),
            "du_visc_dt": self._original(self._du_visc / self._mass),
            "de_dt": self._original(self._de_dt),
            "drho_dt": self._original(self._drho_dt),
        }

    def internal_energy(self) -> np.ndarray:
        """Specific internal energy implied by the formulation's state (a new array)."""
        out = np.empty(self.n)
        specific_internal_energy(self.smooth_pressure, self.evolve_entropy, self.gamma,
                                 self._e, self._rho, self._y, out)
        return self._original(out)

    def _internal(self, mask: np.ndarray) -> np.ndarray:
        """A per-particle array given in the caller's order, in internal order."""
        return np.asarray(mask)[self._order]


def _accessor(name: str, doc: str) -> property:
    private = "_" + name

    def get(self) -> np.ndarray:
        out = self._original(getattr(self, private))
        out.flags.writeable = False  # a write would not reach the state: say so
        return out

    return property(get, doc=f"{doc} A new read-only array in the caller's particle "
                            "order (``set_field`` changes the state).")


for _name, _doc in FIELDS.items():
    setattr(ParticleOrder, _name, _accessor(_name, _doc))
