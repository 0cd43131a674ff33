"""The static mode test: the restoring omega^2 of a particle arrangement.

A fluid at rest in pressure equilibrium has no restoring force against a
*transverse* displacement (k along x, displacement along y): the
displacement is divergence-free, so neither density nor pressure changes,
and omega^2 = 0 in the continuum. An SPH particle arrangement does resist
it (or amplifies it): its particles sit in a potential set by the kernel
and eta, and the arrangement behaves like an elastic solid with a shear
modulus that refinement does not remove (omega^2 scales with k^2, not with
the resolution). A shear instability that grows at sigma^2 comparable to
that omega^2 is held back by the lattice, not by the physics.

:func:`mode_omega2` measures it: every live particle is displaced by
xi = +/- eps sin(k x_i) along ``polarisation`` (eps = ``amplitude`` times
the mean spacing), the SPH accelerations are evaluated once at each sign
(velocities zero, no viscosity), and the odd part
delta a = (a(+eps) - a(-eps)) / 2 is projected on the mode:

    omega^2 = - sum_i V_i delta a_i s_i / (eps sum_i V_i s_i^2),
    s_i = sin(k x_i),  V_i = m_i / rho_i

(optionally with extra weights w_i V_i, e.g. a mode's envelope).

The odd part cancels the residual forces of an arrangement that is not
exactly in equilibrium and the second-order response. omega^2 > 0: the
arrangement pushes the mode back (a stiff lattice); omega^2 < 0: it
amplifies it (the arrangement is unstable, e.g. the pairing regime).
With ``polarisation`` equal to the wave axis the same test measures a
longitudinal (sound) mode. The test holds each particle's u fixed, so its
continuum value is the isothermal c_T^2 k^2, c_T^2 = (gamma - 1) u = P / rho
(not the adiabatic gamma P / rho).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from solvers.sph.scheme import SchemeConfig
from solvers.sph.simulation import OK, SPHSimulation
from solvers.sph.state import ParticleSet

DEFAULT_AMPLITUDE = 1e-3
"""Displacement amplitude in units of the mean particle spacing (linear response)."""


def mode_omega2(particles: ParticleSet, scheme: SchemeConfig, gamma: float, k: float,
                axis: int = 0, polarisation: int = 1,
                amplitude: float = DEFAULT_AMPLITUDE, weights=None) -> float:
    """Restoring omega^2 of the mode sin(k x_axis) displaced along ``polarisation``.

    Parameters
    ----------
    particles : ParticleSet
        The arrangement (its velocities are ignored: the test is static).
        Boundary particles stay in place and are left out of the sums.
    scheme : SchemeConfig
        Formulation, kernel and eta; viscosity and conductivity are switched
        off (nothing moves).
    gamma : float
    k : float
        Wavenumber along ``axis`` (> 0).
    axis, polarisation : int
        Wave axis and displacement axis (equal: a longitudinal mode).
    amplitude : float
        Displacement in units of the mean spacing.
    weights : ndarray or None
        Extra weights multiplying V_i in both sums (e.g. the KH mode
        diagnostic's exp(-k |y - y_I|), to measure what that mode feels).

    Returns
    -------
    float
        omega^2 in the units of the scene (time^-2).

    Raises
    ------
    ValueError
        For bad axes or k, or an arrangement whose density solve fails.
    """
    dim = particles.dim
    if not (0 <= axis < dim and 0 <= polarisation < dim):
        raise ValueError(f"axis and polarisation must be in 0..{dim - 1}")
    if not (math.isfinite(k) and k > 0):
        raise ValueError(f"k must be a finite number > 0; got {k!r}")
    quiet = replace(scheme, viscosity=False, conductivity=False, balsara=None)
    live = ~np.asarray(particles.boundary, dtype=bool)
    volume = float(np.prod(np.asarray(particles.box_hi) - np.asarray(particles.box_lo)))
    eps = amplitude * (volume / particles.n) ** (1.0 / dim)
    s = np.sin(k * particles.positions[:, axis])
    acc, vol = [], None
    for sign in (1.0, -1.0):
        pos = particles.positions.copy()
        pos[live, polarisation] += sign * eps * s[live]
        if particles.periodic[polarisation]:
            lo, hi = particles.box_lo[polarisation], particles.box_hi[polarisation]
            pos[:, polarisation] = lo + (pos[:, polarisation] - lo) % (hi - lo)
        moved = replace(particles, positions=pos, velocities=np.zeros_like(pos))
        sim = SPHSimulation(moved, quiet, gamma)
        status = sim.initialise()
        if status != OK:
            raise ValueError(f"static mode test: the displaced arrangement gives {status}")
        acc.append(sim.acc[:, polarisation].copy())
        vol = sim.mass / sim.rho if vol is None else vol
    delta = 0.5 * (acc[0] - acc[1])
    w = vol[live] if weights is None else (vol * np.asarray(weights, dtype=float))[live]
    return float(-np.sum(w * delta[live] * s[live]) / (eps * np.sum(w * s[live] ** 2)))


__all__ = ["mode_omega2", "DEFAULT_AMPLITUDE"]
