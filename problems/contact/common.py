"""Shared pieces of the contact scenes: particle-set assembly and the initial h."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from solvers.sph.state import ParticleSet

H_FACTOR = 1.2
"""Initial smoothing-length guess in units of the local mean spacing."""


def particle_set(pos, vel, mass, u, rho, box_lo, box_hi, periodic, boundary) -> ParticleSet:
    """A validated 2-d ParticleSet with equal masses and the exact initial density."""
    n = len(pos)
    ps = ParticleSet(positions=pos, velocities=vel, masses=np.full(n, mass),
                     internal_energy=np.asarray(u, dtype=float),
                     h=H_FACTOR * np.sqrt(mass / rho), box_lo=np.array(box_lo, dtype=float),
                     box_hi=np.array(box_hi, dtype=float), periodic=np.array(periodic),
                     boundary=boundary, density=np.asarray(rho, dtype=float))
    ps.validate()
    return ps


def output_times(t_end: float, step: float) -> np.ndarray:
    """Output times 0, step, 2 step, ... with t_end always the last one."""
    t = np.round(np.arange(0.0, t_end + 1e-9, step), 10)
    if t[-1] < t_end * (1 - 1e-12):
        t = np.append(t, t_end)
    return t


@dataclass(frozen=True)
class Fields:
    """Reference fields at points (the names every reference returns)."""

    density: np.ndarray
    velocity: np.ndarray
    pressure: np.ndarray
    internal_energy: np.ndarray
