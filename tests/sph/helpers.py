"""Shared builders of random, non-degenerate SPH particle sets for the tests.

Particles sit on jittered lattices (every particle moves at most ``jitter``
lattice spacings from its site, so the minimum separation is at least
``1 - 2 jitter`` spacings), masses vary within a factor ``mass_ratio`` and
the specific internal energy within ``[u_lo, u_hi]``, so that h is smooth-ish
but not uniform. Along periodic axes the lattice is made long enough that the
period exceeds twice the largest pair-list radius the solver may ask for.

A :class:`Scene` is a small frozen record of everything that defines a set;
hypothesis draws scenes (:func:`scenes`), which then build themselves
deterministically from their seed, so a failing example prints every
parameter needed to reproduce it.
"""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass, replace

import numpy as np
from hypothesis import strategies as st

from solvers.sph.kernels import KERNELS, kernel_values
from solvers.sph.scheme import SchemeConfig
from solvers.sph.simulation import SPHSimulation
from solvers.sph.state import ParticleSet

KERNEL_NAMES = tuple(sorted(KERNELS))
# Kernels whose W and dW/dr are continuous (all but the truncated Gaussian,
# which jumps at q = 3); finite-difference checks need a continuous W.
SMOOTH_KERNEL_NAMES = tuple(k for k in KERNEL_NAMES if k != "gaussian")

# Lattice sites per open axis, by dimension (small: cost grows as n^dim).
OPEN_SIDE = {1: (12, 40), 2: (5, 10), 3: (4, 6)}


def lattice(n_side, box_lo, box_hi):
    """Cell-centred rectangular lattice filling ``[box_lo, box_hi)``.

    Parameters
    ----------
    n_side : sequence of int
        Sites per axis.
    box_lo, box_hi : array_like
        Bounds per axis.

    Returns
    -------
    ndarray, shape (prod(n_side), dim)
    """
    box_lo = np.asarray(box_lo, dtype=float)
    box_hi = np.asarray(box_hi, dtype=float)
    axes = [box_lo[a] + (np.arange(n) + 0.5) * (box_hi[a] - box_lo[a]) / n
            for a, n in enumerate(n_side)]
    grid = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in grid], axis=1)


def wrap(positions, box_lo, box_hi, periodic):
    """Wrap coordinates into ``[lo, hi)`` along the periodic axes."""
    out = np.array(positions, dtype=float)
    for a in np.flatnonzero(periodic):
        length = box_hi[a] - box_lo[a]
        out[:, a] = box_lo[a] + np.mod(out[:, a] - box_lo[a], length)
        # np.mod can return exactly `length` for tiny negative inputs.
        out[out[:, a] >= box_hi[a], a] = box_lo[a]
    return out


def make_particle_set(positions, velocities, masses, u, h, box_lo, box_hi, periodic):
    """A :class:`ParticleSet` without boundary particles (all arrays copied)."""
    positions = np.array(positions, dtype=float)
    n = positions.shape[0]
    return ParticleSet(
        positions=positions,
        velocities=np.array(velocities, dtype=float),
        masses=np.array(masses, dtype=float),
        internal_energy=np.array(u, dtype=float),
        h=np.array(h, dtype=float),
        box_lo=np.array(box_lo, dtype=float),
        box_hi=np.array(box_hi, dtype=float),
        periodic=np.array(periodic, dtype=bool),
        boundary=np.zeros(n, dtype=bool),
        density=None,
    )


def _lattice_sum(kernel: str, dim: int, r: np.ndarray, h: float) -> float:
    """``rho h^dim / m`` of a unit-mass particle: sum_j w(r_j / h)."""
    w, _ = kernel_values(kernel, r, np.full(r.shape, h), dim)
    return float(np.sum(w)) * h**dim


@functools.cache
def lattice_h_table(kernel: str, dim: int, n_open: int, open_side: int) -> dict:
    """Smoothing lengths on a unit-spacing, unit-mass lattice, by site class.

    The lattice has ``n_open`` open axes of ``open_side`` sites and its other
    axes unbounded. A site's class is its distance (in sites) to the nearer
    face of each open axis, sorted; by symmetry h depends on the class only.
    h solves ``sum_j w(r_j / h) = eta^dim`` (the solver's condition) by
    bisection, with the kernel's default eta.

    Returns
    -------
    dict
        class tuple -> h.
    """
    eta = KERNELS[kernel].default_eta
    support = KERNELS[kernel].support
    reach = 16  # unbounded axes: sites out to +-reach (checked below)
    axes = [np.arange(open_side, dtype=float)] * n_open
    axes += [np.arange(-reach, reach + 1, dtype=float)] * (dim - n_open)
    sites = np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=1)
    half = (open_side + 1) // 2
    table = {}
    for cls in itertools.combinations_with_replacement(range(half), n_open):
        probe = np.zeros(dim)
        probe[:n_open] = cls
        r = np.linalg.norm(sites - probe, axis=1)
        lo, hi = 0.05, 0.5 * reach / support
        target = eta**dim
        if _lattice_sum(kernel, dim, r, hi) < target:
            raise RuntimeError("lattice_h_table: probe lattice too small")
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            if _lattice_sum(kernel, dim, r, mid) < target:
                lo = mid
            else:
                hi = mid
        table[cls] = hi
    return table


def site_classes(n_side, periodic):
    """Class (see :func:`lattice_h_table`) of every site of a lattice."""
    idx = np.stack(np.meshgrid(*[np.arange(n) for n in n_side], indexing="ij"), axis=-1)
    idx = idx.reshape(-1, len(n_side))
    open_axes = [a for a, p in enumerate(periodic) if not p]
    dist = np.stack([np.minimum(idx[:, a], n_side[a] - 1 - idx[:, a]) for a in open_axes],
                    axis=1) if open_axes else np.zeros((idx.shape[0], 0), dtype=int)
    return [tuple(sorted(row)) for row in dist.tolist()]


# Initial guesses are this much above the lattice estimate, so that jitter and
# mass noise rarely push a root beyond the first pair list (which covers
# (1 + skin) times the guess) and force a wider list.
H_GUESS_FACTOR = 1.1


@dataclass(frozen=True)
class Scene:
    """Everything that defines a random particle set (built by :meth:`build`)."""

    dim: int
    periodic: tuple
    kernel: str
    seed: int
    jitter: float = 0.2
    mass_ratio: float = 2.0
    u_lo: float = 1.0
    u_hi: float = 2.0
    v_amp: float = 0.5
    gamma: float = 5.0 / 3.0
    open_side: int = 6
    origin: float = 0.0

    def scheme(self, formulation: str, **kw) -> SchemeConfig:
        """The scheme of this scene's kernel (keywords override defaults)."""
        return SchemeConfig(formulation=formulation, kernel=self.kernel, **kw)

    def _h_table(self):
        n_open = sum(not p for p in self.periodic)
        return lattice_h_table(self.kernel, self.dim, n_open, self.open_side)

    def n_side(self):
        """Sites per axis: ``open_side`` on open axes; on periodic axes enough
        that the period exceeds twice the first pair-list radius of any
        particle, (1 + skin) * support * h_guess, with 5% to spare.

        In 1-d and 2-d (where it is cheap) there is also room for one
        widening of the list (the solver grows it 1.5x): in 1-d a particle's
        own mass is a large part of its density sum, so with unequal masses
        roots stray further from the guess.
        """
        m_mean = 0.5 * (1.0 + self.mass_ratio)
        h_max = (max(self._h_table().values()) * H_GUESS_FACTOR
                 * (self.mass_ratio / m_mean) ** (1.0 / self.dim))
        radius = (1.0 + SchemeConfig.skin) * KERNELS[self.kernel].support * h_max
        widen = 1.5 if self.dim < 3 else 1.0
        p_side = int(math.ceil(2.1 * widen * radius))
        return [p_side if p else self.open_side for p in self.periodic]

    def build(self) -> ParticleSet:
        """The particle set: jittered lattice of unit spacing at ``origin``."""
        rng = np.random.default_rng(self.seed)
        n_side = self.n_side()
        box_lo = np.full(self.dim, self.origin)
        box_hi = box_lo + np.asarray(n_side, dtype=float)
        pos = lattice(n_side, box_lo, box_hi)
        n = pos.shape[0]
        pos += rng.uniform(-self.jitter, self.jitter, size=pos.shape)
        pos = wrap(pos, box_lo, box_hi, self.periodic)
        vel = rng.uniform(-self.v_amp, self.v_amp, size=(n, self.dim))
        masses = rng.uniform(1.0, self.mass_ratio, size=n)
        u = rng.uniform(self.u_lo, self.u_hi, size=n)
        # A guess close to the root: the lattice h of the site's class,
        # scaled by (m / m_mean)^(1/dim).
        table = self._h_table()
        h_site = np.array([table[c] for c in site_classes(n_side, self.periodic)])
        h = H_GUESS_FACTOR * h_site * (masses / masses.mean()) ** (1.0 / self.dim)
        return make_particle_set(pos, vel, masses, u, h, box_lo, box_hi, self.periodic)

    def with_(self, **kw) -> Scene:
        return replace(self, **kw)


@st.composite
def scenes(draw, dims=(1, 2, 3), periodic=None, kernels=KERNEL_NAMES,
           mass_ratio=(1.0, 2.0), u_spread=(1.0, 3.0)):
    """Hypothesis strategy of :class:`Scene`.

    Parameters
    ----------
    dims : tuple of int
        Dimensions to draw from.
    periodic : None, True or False
        None draws each axis independently (mixed boxes); True / False makes
        every axis periodic / open.
    kernels : tuple of str
    mass_ratio : (float, float)
        Range of the drawn mass ratio.
    u_spread : (float, float)
        Range of the drawn ratio u_max / u_min (u is uniform in [1, ratio]).
    """
    dim = draw(st.sampled_from(dims))
    if periodic is None:
        per = tuple(draw(st.lists(st.booleans(), min_size=dim, max_size=dim)))
    else:
        per = (bool(periodic),) * dim
    lo_side, hi_side = OPEN_SIDE[dim]
    u_hi = draw(st.floats(*u_spread))
    return Scene(
        dim=dim,
        periodic=per,
        kernel=draw(st.sampled_from(kernels)),
        seed=draw(st.integers(0, 2**32 - 1)),
        # Some jitter always: on a perfect lattice with equal masses and u
        # the forces are pure round-off and relative residuals meaningless.
        jitter=draw(st.floats(0.02, 0.3)),
        mass_ratio=draw(st.floats(*mass_ratio)),
        u_lo=1.0,
        u_hi=u_hi,
        v_amp=draw(st.floats(0.05, 1.0)),
        gamma=draw(st.sampled_from((5.0 / 3.0, 1.4, 1.1, 2.0))),
        open_side=draw(st.integers(lo_side, hi_side)),
        origin=draw(st.floats(-10.0, 10.0)),
    )


def simulate(pset: ParticleSet, scheme: SchemeConfig, gamma: float):
    """Build a simulation and evaluate its rates; returns ``(sim, rates)``."""
    sim = SPHSimulation(pset, scheme, gamma)
    return sim, sim.rates()


def relative_residual(total, magnitudes):
    """``|total| / sum(magnitudes)`` with a zero denominator mapped to 0 or inf."""
    denom = float(np.sum(magnitudes))
    num = float(np.linalg.norm(total))
    if denom == 0.0:
        return 0.0 if num == 0.0 else math.inf
    return num / denom


def pair_separations(pos, box_lo, box_hi, periodic, rows=None):
    """Minimal-image separations ``r_i - r_j`` for all pairs, brute force.

    Parameters
    ----------
    pos : ndarray, shape (N, dim)
    rows : ndarray of int or None
        Only these ``i`` (default all).

    Returns
    -------
    ndarray, shape (len(rows), N, dim)
    """
    rows = np.arange(pos.shape[0]) if rows is None else np.asarray(rows)
    d = pos[rows, None, :] - pos[None, :, :]
    for a in np.flatnonzero(periodic):
        length = box_hi[a] - box_lo[a]
        d[..., a] -= length * np.rint(d[..., a] / length)
    return d


def brute_smoothed(kernel, pos, weights, h, box_lo, box_hi, periodic):
    """``y_i = sum_j x_j W(|r_ij|, h_i)`` (self term included), brute force.

    Returns ``(y, dy/dh, count)`` where ``count`` is the number of particles
    (self included) strictly inside ``support * h_i``.
    """
    dim = pos.shape[1]
    support = KERNELS[kernel].support
    n = pos.shape[0]
    y = np.empty(n)
    dy = np.empty(n)
    count = np.empty(n, dtype=np.int64)
    for chunk in np.array_split(np.arange(n), max(1, n // 128)):
        r = np.linalg.norm(pair_separations(pos, box_lo, box_hi, periodic, chunk), axis=2)
        hh = np.broadcast_to(h[chunk, None], r.shape)
        w, dwdr = kernel_values(kernel, r, hh, dim)
        # dW/dh at fixed r = -(dim W + r dW/dr) / h
        dwdh = -(dim * w + r * dwdr) / hh
        y[chunk] = w @ weights
        dy[chunk] = dwdh @ weights
        count[chunk] = np.sum(r < support * hh, axis=1)
    return y, dy, count


def translated(pset: ParticleSet, shift) -> ParticleSet:
    """The set moved by ``shift``, wrapped along periodic axes.

    A global shift (shape ``(dim,)``) moves the open-axis box bounds with the
    particles; a per-particle shift (shape ``(N, dim)``, small displacements)
    keeps the box.
    """
    shift = np.asarray(shift, dtype=float)
    box_lo = np.array(pset.box_lo, dtype=float)
    box_hi = np.array(pset.box_hi, dtype=float)
    if shift.ndim == 1:
        open_axes = ~np.asarray(pset.periodic, dtype=bool)
        box_lo[open_axes] += shift[open_axes]
        box_hi[open_axes] += shift[open_axes]
    pos = wrap(pset.positions + shift, box_lo, box_hi, pset.periodic)
    return replace(pset, positions=pos, box_lo=box_lo, box_hi=box_hi)
