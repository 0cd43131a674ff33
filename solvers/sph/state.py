"""Particle sets: the flat arrays every SPH loop works on."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class ParticleSet:
    """Initial particle data of an SPH scene (all arrays are float64 unless noted).

    Parameters
    ----------
    positions : ndarray, shape (N, dim)
    velocities : ndarray, shape (N, dim)
    masses : ndarray, shape (N,)
    internal_energy : ndarray, shape (N,)
        Specific internal energy u; entropy formulations convert it to
        A = (gamma - 1) u / rho**(gamma - 1) using the density they compute.
    h : ndarray, shape (N,)
        Initial guess of the smoothing length (the solver refines it).
    box_lo, box_hi : ndarray, shape (dim,)
        Domain bounds. Along a periodic axis these are the period; along an
        open axis they only bound where particles may start.
    periodic : ndarray of bool, shape (dim,)
    boundary : ndarray of bool, shape (N,)
        Fixed-state boundary particles: they move ballistically with their
        initial velocity, keep their initial thermodynamic state, contribute to
        their neighbours' sums, and are excluded from scores.
    density : ndarray or None, shape (N,)
        The exact initial density, used to freeze the boundary particles'
        state (required when any particle is a boundary particle).
    """

    positions: np.ndarray
    velocities: np.ndarray
    masses: np.ndarray
    internal_energy: np.ndarray
    h: np.ndarray
    box_lo: np.ndarray
    box_hi: np.ndarray
    periodic: np.ndarray
    boundary: np.ndarray
    density: np.ndarray | None = None

    @property
    def n(self) -> int:
        """Number of particles."""
        return self.positions.shape[0]

    @property
    def dim(self) -> int:
        """Dimension, 1, 2 or 3."""
        return self.positions.shape[1]

    def padded_box(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(box_lo, box_hi, periodic)`` as (3,) arrays, the layout of the compiled loops.

        Unused axes are open, with bounds [0, 1].
        """
        lo, hi, periodic = np.zeros(3), np.ones(3), np.zeros(3, dtype=np.bool_)
        lo[: self.dim] = self.box_lo
        hi[: self.dim] = self.box_hi
        periodic[: self.dim] = self.periodic
        return lo, hi, periodic

    def validate(self) -> None:
        """Raise ValueError naming the first inconsistency found."""
        n, dim = self.n, self.dim
        if dim not in (1, 2, 3):
            raise ValueError(f"dimension must be 1, 2 or 3, got {dim}")
        if n < 2:
            raise ValueError(f"need at least 2 particles, got {n}")
        shapes = {
            "velocities": (self.velocities, (n, dim)),
            "masses": (self.masses, (n,)),
            "internal_energy": (self.internal_energy, (n,)),
            "h": (self.h, (n,)),
            "box_lo": (self.box_lo, (dim,)),
            "box_hi": (self.box_hi, (dim,)),
            "periodic": (self.periodic, (dim,)),
            "boundary": (self.boundary, (n,)),
        }
        for name, (arr, shape) in shapes.items():
            if np.shape(arr) != shape:
                raise ValueError(f"{name} has shape {np.shape(arr)}, expected {shape}")
        for name in ("positions", "velocities", "masses", "internal_energy", "h"):
            if not np.all(np.isfinite(getattr(self, name))):
                raise ValueError(f"{name} contains NaN or infinite values")
        if np.any(self.masses <= 0):
            raise ValueError("masses must be > 0")
        if np.any(self.internal_energy < 0):
            raise ValueError("internal energy must be >= 0")
        if np.any(self.h <= 0):
            raise ValueError("smoothing lengths must be > 0")
        if not (np.all(np.isfinite(self.box_lo)) and np.all(np.isfinite(self.box_hi))):
            raise ValueError("box bounds must be finite numbers")
        if np.any(self.box_hi <= self.box_lo):
            raise ValueError("box_hi must exceed box_lo on every axis")
        per = np.asarray(self.periodic, dtype=bool)
        inside = (self.positions >= self.box_lo) & (self.positions < self.box_hi)
        if not np.all(inside[:, per]):
            raise ValueError("particles lie outside the periodic box [box_lo, box_hi)")
        inside_open = (self.positions >= self.box_lo) & (self.positions <= self.box_hi)
        if not np.all(inside_open[:, ~per]):
            raise ValueError("particles lie outside the box bounds along an open axis")
        if np.any(self.boundary):
            if self.density is None or np.shape(self.density) != (n,):
                raise ValueError("boundary particles need the exact initial density")
            if np.any(self.density[self.boundary] <= 0):
                raise ValueError("boundary densities must be > 0")
