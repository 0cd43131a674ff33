"""Relaxed, glass-like arrangements of equal-mass particles.

:func:`relax` moves the live particles of a particle set until the SPH
density follows a target density rho_t(x) to within a noise tolerance. It
is the damped SPH "glass" relaxation: a density-energy SPH run without
viscosity in which, before every step, each particle's specific energy is
set to u_i = P0 / ((gamma - 1) rho_t(x_i)), so that its pressure is
P_i = P0 rho_i / rho_t(x_i), and every velocity is multiplied by
(1 - ``damping``). Where the SPH density exceeds the target the pressure
is high and pushes particles out, where it falls short they are pulled in;
where the density is right the pressure is uniform and what is left is the
zeroth-order SPH error of a uniform pressure on a disordered arrangement,
which pushes the particles towards a locally regular (glass-like)
arrangement. Boundary (frozen) particles stay where they are.

The noise is the scatter of r_i = rho_i / rho_t(x_i) about its mean,
``std(r) / mean(r)`` (a uniform offset, the kernel's own lattice bias, is not
noise), over the live particles where the target is uniform on the kernel
scale: rho_t(x_i +- R_i e_a) within ``UNIFORM_TOLERANCE`` of rho_t(x_i) along
every axis, R_i the particle's kernel support. Where the target varies
within a kernel support (the KH interfaces are 0.025 wide, narrower than h
at N = 64) the SPH density is a smoothed version of it and cannot follow it
to 1e-3; the noise over all live particles is reported beside
(``noise_all``). The relaxation stops when the noise is
below ``noise_tolerance`` (checked every ``check_every`` steps) or after
``max_steps`` steps; the result says which.

:func:`random_start` draws the starting positions: equal masses at random
(a fixed seed), with the coordinate along the density gradient stratified
by cumulative mass so that each particle starts in its own mass slice.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from solvers.sph.scheme import SchemeConfig
from solvers.sph.simulation import OK, SPHSimulation
from solvers.sph.state import ParticleSet

NOISE_TOLERANCE = 1e-3
"""Relaxation target: density noise std(r)/mean(r) below this."""
UNIFORM_TOLERANCE = 1e-3
"""The target counts as uniform on the kernel scale where it varies less than this."""
GAMMA = 5.0 / 3.0
"""Adiabatic index of the relaxation run (it only sets the sound speed)."""
PRESSURE = 1.0
"""Pressure scale P0 of the relaxation run."""
DAMPING = 0.05
"""Fraction of every velocity removed after each step."""
MAX_STEPS = 3000
CHECK_EVERY = 10


@dataclass(frozen=True)
class Relaxed:
    """Result of :func:`relax`.

    Attributes
    ----------
    positions : ndarray (N, dim)
        Final positions (boundary particles unchanged).
    noise : float
        Final density noise std(r)/mean(r) where the target is uniform on the
        kernel scale (module notes).
    noise_all : float
        The same over every live particle.
    steps : int
    converged : bool
        Whether ``noise < noise_tolerance``.
    status : str
        The SPH run status (``ok`` unless the relaxation run failed).
    noise_history : ndarray
        Noise at every check, first at step 0.
    """

    positions: np.ndarray
    noise: float
    noise_all: float
    steps: int
    converged: bool
    status: str
    noise_history: np.ndarray


def density_noise(rho, target) -> float:
    """std(r)/mean(r) of r = rho/target (see module notes)."""
    r = np.asarray(rho, dtype=float) / np.asarray(target, dtype=float)
    return float(np.std(r) / np.mean(r))


def _uniform(target_density, pos, reach) -> np.ndarray:
    """Where the target varies by less than UNIFORM_TOLERANCE within ``reach``."""
    base = np.asarray(target_density(pos), dtype=float)
    ok = np.ones(len(pos), dtype=bool)
    for a in range(pos.shape[1]):
        for sign in (1.0, -1.0):
            moved = pos.copy()
            moved[:, a] += sign * reach
            ok &= np.abs(np.asarray(target_density(moved)) / base - 1.0) < UNIFORM_TOLERANCE
    return ok


def relax(particles: ParticleSet, target_density: Callable[[np.ndarray], np.ndarray],
          scheme: SchemeConfig, noise_tolerance: float = NOISE_TOLERANCE,
          max_steps: int = MAX_STEPS, damping: float = DAMPING,
          check_every: int = CHECK_EVERY, until=None) -> Relaxed:
    """Relax the live particles towards ``target_density`` (module notes).

    Parameters
    ----------
    particles : ParticleSet
        Starting positions, masses, box, boundary flags (and exact boundary
        densities). Velocities and energies are ignored.
    target_density : callable
        rho_t(positions (M, dim)) -> (M,), > 0.
    scheme : SchemeConfig
        The kernel and eta of the run the arrangement is made for; its
        formulation is replaced by density-energy without viscosity.
    noise_tolerance, max_steps, damping, check_every
        See module notes.
    until : callable or None
        ``until(positions) -> bool``, checked with the noise: stop early when True.

    Returns
    -------
    Relaxed
    """
    if not (0.0 < damping < 1.0):
        raise ValueError(f"damping must be in (0, 1); got {damping!r}")
    if not (noise_tolerance > 0 and max_steps >= 0 and check_every >= 1):
        raise ValueError("noise_tolerance > 0, max_steps >= 0 and check_every >= 1 needed")
    live = ~np.asarray(particles.boundary, dtype=bool)
    dim = particles.dim

    def energy(pos):
        return PRESSURE / ((GAMMA - 1.0) * np.asarray(target_density(pos), dtype=float))

    start = replace(particles, velocities=np.zeros_like(particles.positions),
                    internal_energy=energy(particles.positions))
    quiet = replace(scheme, formulation="density-energy", viscosity=False,
                    conductivity=False, balsara=None)
    sim = SPHSimulation(start, quiet, GAMMA)
    status = sim.initialise()
    history = []
    keep = 1.0 - damping
    support = quiet.kernel_spec.support

    def noises() -> tuple[float, float]:
        pos = sim.positions()[live]
        target = target_density(pos)
        flat = _uniform(target_density, pos, support * sim.h[live])
        rho = sim.rho[live]
        every = density_noise(rho, target)
        return (density_noise(rho[flat], target[flat]) if flat.sum() > 1 else every), every

    while status == OK:
        pos = sim.positions()
        noise = noises()[0]
        history.append(noise)
        if noise < noise_tolerance or sim.steps >= max_steps or (
                until is not None and until(pos)):
            break
        for _ in range(check_every):
            sim.set_field("e", energy(sim.positions()[live]), live)
            sim.set_field("vel", sim.velocities()[live] * keep, live)
            status = sim.step()
            if status != OK:
                break
    if status == OK:
        status = sim.finalise()
    final, every = noises()
    return Relaxed(sim.positions()[:, :dim].copy(), final, every, int(sim.steps),
                   bool(status == OK and final < noise_tolerance), status,
                   np.array(history + [final]))


def random_start(n: int, box_lo, box_hi, cumulative_fraction=None, axis: int = 1,
                 seed: int = 0) -> np.ndarray:
    """``n`` random positions in the box, stratified by cumulative mass along ``axis``.

    Parameters
    ----------
    n : int
    box_lo, box_hi : sequence of float
    cumulative_fraction : callable or None
        The inverse of the cumulative mass fraction along ``axis``:
        F^-1(q) for q in [0, 1) -> coordinate. None: uniform.
    axis : int
    seed : int
    """
    lo, hi = np.asarray(box_lo, dtype=float), np.asarray(box_hi, dtype=float)
    rng = np.random.default_rng(seed)
    pos = lo + rng.random((n, lo.size)) * (hi - lo)
    q = (np.arange(n) + rng.random(n)) / n
    if cumulative_fraction is None:
        pos[:, axis] = lo[axis] + q * (hi[axis] - lo[axis])
    else:
        pos[:, axis] = np.asarray(cumulative_fraction(q), dtype=float)
    return pos


def min_pair_distance(positions, box_lo, box_hi, periodic) -> float:
    """Smallest distance between two particles (minimal image on periodic axes)."""
    from scipy.spatial import cKDTree

    pos = np.asarray(positions, dtype=float)
    lo, hi = np.asarray(box_lo, dtype=float), np.asarray(box_hi, dtype=float)
    per = np.asarray(periodic, dtype=bool)
    if np.all(per):
        tree = cKDTree(pos - lo, boxsize=hi - lo)
        d, _ = tree.query(pos - lo, k=2)
    elif not np.any(per):
        d, _ = cKDTree(pos).query(pos, k=2)
    else:
        # Mixed: tile the periodic axes once each way (a small set's minimum).
        shifts = np.array(np.meshgrid(*[(-1, 0, 1) if p else (0,) for p in per],
                                      indexing="ij")).reshape(pos.shape[1], -1).T
        images = np.vstack([pos + s * (hi - lo) for s in shifts])
        d, _ = cKDTree(images).query(pos, k=2)
    return float(np.min(d[:, 1])) if len(pos) > 1 else math.inf


__all__ = ["Relaxed", "relax", "random_start", "density_noise", "min_pair_distance",
           "NOISE_TOLERANCE"]
