"""The pairing map: does a relaxed, jittered lattice pair, and how stiff is the lattice?

For a kernel, an eta and a dimension (Dehnen & Aly 2012, sec. 3-4):

* a uniform cubic lattice of ``cells`` per side (unit spacing, the
  smallest periodic box that holds two pair-list radii unless given) is
  jittered by ``JITTER`` spacings (uniform, fixed seed) and relaxed for
  ``RELAX_STEPS`` damped SPH steps at uniform pressure
  (:func:`problems.arrangements.glass.relax` with the target density 1),
  stopping early once it has paired (checked every ``CHECK_EVERY``
  steps). Pairing shows as particles that close up:
  ``min_pair`` = the smallest pair distance over the mean spacing (about 1
  on a lattice or a glass; well below 1, down to 0, where particles pair;
  ``PAIRED_BELOW`` is the line the map draws);
* the static mode test (:func:`problems.arrangements.modes.mode_omega2`) on
  the *unjittered* lattice, for the longest wave of the box, gives the
  lattice's restoring omega^2 in units of (c_T k)^2 (c_T^2 = P/rho, the
  static test's isothermal sound speed): transverse (k along x,
  displacement along y) in 2-d and 3-d, where the continuum value is 0;
  longitudinal in 1-d, where it is 1. omega^2 < 0: the lattice amplifies
  the mode.

Expectation (Dehnen & Aly 2012): the B-splines pair beyond some eta (the
larger the eta, the sooner); the Wendland kernels never do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from problems.arrangements.glass import min_pair_distance, relax
from problems.arrangements.modes import mode_omega2
from problems.lattices import periodic_lattice
from solvers.sph.scheme import SchemeConfig
from solvers.sph.state import ParticleSet

ETAS = (1.2, 1.5, 1.8, 2.1, 2.5)
"""The etas of the map (at least five from 1.2 to 2.5)."""
DIMS = (1, 2, 3)
JITTER = 0.1
"""Jitter amplitude in lattice spacings."""
RELAX_STEPS = 200
CHECK_EVERY = 20
PAIRED_BELOW = 0.5
"""min_pair below this (in mean spacings) counts as paired."""
SKIN = 0.05
"""Pair-list skin of the map's runs (small: a box of two list radii is the cost)."""
GAMMA = 5.0 / 3.0
MIN_CELLS = {1: 32, 2: 12, 3: 8}


def work(kernel: str, eta: float, dim: int) -> float:
    """Particles times neighbours of one cell (its cost grows as (support eta)^(2 dim))."""
    scheme = SchemeConfig(kernel=kernel, eta=eta, skin=SKIN)
    return cells_for(kernel, eta, dim) ** dim * scheme.neighbour_number(dim)


def cells_for(kernel: str, eta: float, dim: int) -> int:
    """The smallest lattice (cells per side) whose periodic box holds two list radii."""
    scheme = SchemeConfig(kernel=kernel, eta=eta, skin=SKIN)
    need = 2.0 * (1.0 + SKIN) * scheme.kernel_spec.support * eta
    return max(MIN_CELLS[dim], math.floor(need) + 2)


@dataclass(frozen=True)
class PairingResult:
    """One cell of the map (module notes)."""

    kernel: str
    eta: float
    dim: int
    cells: int
    min_pair: float
    paired: bool
    omega2: float
    relax_status: str
    steps: int

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def _lattice(cells: int, dim: int, eta: float) -> ParticleSet:
    pos = periodic_lattice(np.zeros(dim), np.full(dim, float(cells)), (cells,) * dim)
    n = len(pos)
    return ParticleSet(positions=pos, velocities=np.zeros_like(pos), masses=np.ones(n),
                       internal_energy=np.full(n, 1.0 / (GAMMA - 1.0)), h=np.full(n, eta),
                       box_lo=np.zeros(dim), box_hi=np.full(dim, float(cells)),
                       periodic=np.ones(dim, dtype=bool), boundary=np.zeros(n, dtype=bool),
                       density=np.ones(n))


def pairing_cell(kernel: str, eta: float, dim: int, cells: int | None = None,
                 seed: int = 0) -> PairingResult:
    """Relax a jittered lattice and measure pairing and stiffness (module notes)."""
    cells = cells_for(kernel, eta, dim) if cells is None else int(cells)
    scheme = SchemeConfig(kernel=kernel, eta=eta, skin=SKIN, viscosity=False)
    lattice = _lattice(cells, dim, eta)
    rng = np.random.default_rng(seed)
    jittered = (lattice.positions + JITTER * rng.uniform(-1.0, 1.0, lattice.positions.shape)) \
        % float(cells)
    def closest(pos) -> float:
        return min_pair_distance(pos, lattice.box_lo, lattice.box_hi, lattice.periodic)

    result = relax(replace(lattice, positions=jittered), lambda x: np.ones(len(x)), scheme,
                   noise_tolerance=1e-300, max_steps=RELAX_STEPS, check_every=CHECK_EVERY,
                   until=lambda pos: closest(pos) < PAIRED_BELOW)
    d = closest(result.positions)
    k = 2.0 * math.pi / cells
    c2 = (GAMMA - 1.0) * float(lattice.internal_energy[0])  # c_T^2 = P / rho, rho = 1
    pol = 0 if dim == 1 else 1
    w2 = mode_omega2(lattice, scheme, GAMMA, k, axis=0, polarisation=pol) / (c2 * k * k)
    return PairingResult(kernel, float(eta), dim, cells, float(d), bool(d < PAIRED_BELOW),
                         float(w2), result.status, result.steps)
