"""Cell geometry of the pair-list build: grid, cell order and force slabs.

Positions are always stored as ``(N, 3)`` arrays; unused dimensions are zero
and treated as open axes of zero extent, so one compiled specialisation
serves 1, 2 and 3 dimensions.

* :func:`grid` picks the cells (about half the median search radius, at most
  ``MAX_CELLS_PER_PARTICLE`` per particle).
* :func:`cell_order` is the permutation that sorts particles by cell, x-major
  (the x cell index varies slowest). The stepper reorders its particles by it
  at every pair-list rebuild, so that neighbours are neighbours in memory.
* :func:`slab_layout` groups the x planes of cells into slabs at least
  ``R_max / SLAB_SPLIT`` wide. A pair then spans at most ``SLAB_SPLIT`` slabs,
  so the rows of slabs ``2 SLAB_SPLIT + 1`` apart write disjoint particles:
  the symmetric force loop runs one colour (slab index modulo the colour
  count) at a time, its slabs in parallel, each slab's rows in order. The
  result does not depend on the number of threads.
"""

from __future__ import annotations

import numpy as np
from numba import njit

STATUS_OK = 0
STATUS_BOX_TOO_SMALL = 1

# Cell width: about half the median search radius, but no less than the
# largest radius / MAX_SCAN. A particle scans +-ceil(R_i / width) cells per
# axis with its own radius only, so particles with small radii (dense gas)
# never pay for the largest radius in the box.
MAX_SCAN = 8

# At most this many cells per particle: the binning allocates and sums one
# counter per cell, so sparse particles with small radii in a large box (200
# particles of radius 0.005 in a box of side 2 asked for 3.7e8 cells and took
# 17-26 s) would cost far more than the pairs. Wider cells stay correct: the
# scan reach ceil(R / width) covers the radius at any width. A filled box
# needs well under one cell per particle, so the bound never binds there.
MAX_CELLS_PER_PARTICLE = 4

# Slabs are at least R_max / SLAB_SPLIT wide; 2 * SLAB_SPLIT + 1 colours.
SLAB_SPLIT = 2


@njit(cache=True)
def grid(pos, radius, box_lo, box_hi, periodic) -> tuple:
    """Cell geometry: origin, cell widths, cell counts and a status code.

    Depends on the positions only through their per-axis extent and on the
    radii through their median, minimum and maximum, so any permutation of
    the particles gives the same grid.
    """
    n = pos.shape[0]
    rmax = 0.0
    rmin = np.inf
    for i in range(n):
        rmax = max(rmax, radius[i])
        rmin = min(rmin, radius[i])
    # Half-width cells for the bulk of the radii: radii up to 1.1x the median
    # scan +-2 cells (a few per cent of scatter in h would otherwise push
    # most particles to +-3, 2.7x the cells in 3-d). The 1e-9 margin keeps
    # radius/width safely below an integer, so that a particle binned one
    # cell low by round-off on a cell face is still within the reach.
    target = max(0.55 * median(radius), 0.5 * rmin, rmax / MAX_SCAN) * (1.0 + 1e-9)
    lo = np.empty(3)
    extent = np.empty(3)
    width = np.empty(3)
    ncell = np.ones(3, dtype=np.int64)
    status = STATUS_OK
    for a in range(3):
        if periodic[a]:
            lo[a] = box_lo[a]
            length = box_hi[a] - box_lo[a]
            if length < 2.0 * rmax * (1.0 - 1e-12):  # rounding slack at equality
                status = STATUS_BOX_TOO_SMALL
        else:
            mn = pos[0, a]
            mx = pos[0, a]
            for i in range(n):
                mn = min(mn, pos[i, a])
                mx = max(mx, pos[i, a])
            lo[a] = mn
            length = mx - mn
        extent[a] = length
    _cell_counts(extent, target, ncell)
    max_cells = MAX_CELLS_PER_PARTICLE * max(n, 1)
    while ncell[0] * ncell[1] * ncell[2] > max_cells:
        # Widen every axis by the factor that would meet the bound if the
        # counts were continuous (flooring can leave a little more: repeat).
        over = ncell[0] * ncell[1] * ncell[2] / max_cells
        axes = (ncell[0] > 1) + (ncell[1] > 1) + (ncell[2] > 1)
        target *= max(over ** (1.0 / axes), 1.0 + 1e-6)
        _cell_counts(extent, target, ncell)
    for a in range(3):
        width[a] = extent[a] / ncell[a] if extent[a] > 0 else 1.0
    return lo, width, ncell, status


@njit(cache=True)
def median(x) -> float:
    """``np.median(x)`` by quickselect on a copy (NaN for an empty array).

    numba's own ``np.median`` costs about 7 s of cold compilation; this is
    the same number (the middle element, or the mean of the two middle ones).
    """
    n = x.shape[0]
    if n == 0:
        return np.nan
    a = x.copy()
    k = n // 2
    lo = 0
    hi = n - 1
    while lo < hi:  # Hoare partition: a[lo..j] <= pivot <= a[i..hi]
        pivot = a[(lo + hi) // 2]
        i = lo
        j = hi
        while i <= j:
            while a[i] < pivot:
                i += 1
            while a[j] > pivot:
                j -= 1
            if i <= j:
                a[i], a[j] = a[j], a[i]
                i += 1
                j -= 1
        if k <= j:
            hi = j
        elif k >= i:
            lo = i
        else:
            break
    upper = a[k]
    if n % 2:
        return upper
    lower = a[0]  # the largest of a[:k], all <= a[k]
    for m in range(1, k):
        lower = max(lower, a[m])
    return (lower + upper) / 2


@njit(cache=True)
def _cell_counts(extent, target, ncell):
    """Cells per axis of width at least ``target`` (at least one)."""
    for a in range(3):
        nc = int(extent[a] / target) if target > 0 else 1
        ncell[a] = max(nc, 1)


def cell_counts(pos: np.ndarray, radius: np.ndarray, box_lo: np.ndarray, box_hi: np.ndarray,
                periodic: np.ndarray) -> np.ndarray:
    """Cells per axis the pair-list build uses for these particles (diagnostics, tests).

    Returns
    -------
    ndarray of int64, shape (3,)
        At most ``MAX_CELLS_PER_PARTICLE * N`` in product.
    """
    return grid(pos, radius, box_lo, box_hi, periodic)[2]


@njit(cache=True)
def cell_of(x, lo, width, ncell, a) -> int:
    """Cell index of coordinate ``x`` along axis ``a`` (clamped to the grid)."""
    c = int((x - lo[a]) / width[a])
    if c < 0:
        c = 0
    if c >= ncell[a]:
        c = ncell[a] - 1
    return c


@njit(cache=True)
def bin_particles(pos, lo, width, ncell) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stable counting sort of particles by cell: (cell_start, members, cell_xyz).

    ``members[cell_start[c]:cell_start[c + 1]]`` are the particles of the
    linear cell ``c = (cx * ny + cy) * nz + cz`` in index order; when the
    particles are already in cell order ``members`` is the identity.
    """
    n = pos.shape[0]
    ntot = ncell[0] * ncell[1] * ncell[2]
    cell_xyz = np.empty((n, 3), dtype=np.int64)
    counts = np.zeros(ntot + 1, dtype=np.int64)
    for i in range(n):
        for a in range(3):  # a loop, not literal axes: cell_of compiles once
            cell_xyz[i, a] = cell_of(pos[i, a], lo, width, ncell, a)
        cx, cy, cz = cell_xyz[i, 0], cell_xyz[i, 1], cell_xyz[i, 2]
        counts[(cx * ncell[1] + cy) * ncell[2] + cz + 1] += 1
    for c in range(ntot):
        counts[c + 1] += counts[c]
    fill = counts[:-1].copy()
    members = np.empty(n, dtype=np.int64)
    for i in range(n):
        c = (cell_xyz[i, 0] * ncell[1] + cell_xyz[i, 1]) * ncell[2] + cell_xyz[i, 2]
        members[fill[c]] = i
        fill[c] += 1
    return counts, members, cell_xyz


@njit(cache=True)
def cell_order(pos, radius, box_lo, box_hi, periodic) -> np.ndarray:
    """The permutation that puts the particles in cell order (x-major, stable).

    ``pos[perm]`` lists the particles cell by cell; particles already in
    cell order give the identity.
    """
    lo, width, ncell, _ = grid(pos, radius, box_lo, box_hi, periodic)
    return bin_particles(pos, lo, width, ncell)[1]


@njit(cache=True)
def slab_layout(cell_xyz, radius, width, ncell, periodic) -> tuple:
    """Slabs of x planes for the coloured symmetric force loop.

    Returns
    -------
    slab_start : ndarray of int64, shape (n_slabs + 1,)
    slab_members : ndarray of int64, shape (N,)
        ``slab_members[slab_start[s]:slab_start[s + 1]]`` are the particles
        of slab ``s`` in index order (contiguous ranges in cell order).
    n_colours : int
        Slabs ``s`` with equal ``s % n_colours`` write disjoint particles.
    """
    n = cell_xyz.shape[0]
    rmax = 0.0
    for i in range(n):
        rmax = max(rmax, radius[i])
    colours = 2 * SLAB_SPLIT + 1
    per_slab = max(int(np.ceil(rmax / SLAB_SPLIT / width[0] * (1.0 + 1e-9))), 1)
    n_slabs = max(ncell[0] // per_slab, 1)
    if periodic[0]:
        # Slabs wrap: only whole multiples of the colour count keep slabs of
        # one colour apart across the seam; fewer run as one slab.
        n_slabs = (n_slabs // colours) * colours if n_slabs >= colours else 1
    planes = ncell[0] // n_slabs  # >= per_slab; the last slab takes the rest
    counts = np.zeros(n_slabs + 1, dtype=np.int64)
    slab = np.empty(n, dtype=np.int64)
    for i in range(n):
        s = min(cell_xyz[i, 0] // planes, n_slabs - 1)
        slab[i] = s
        counts[s + 1] += 1
    for s in range(n_slabs):
        counts[s + 1] += counts[s]
    fill = counts[:-1].copy()
    members = np.empty(n, dtype=np.int64)
    for i in range(n):
        members[fill[slab[i]]] = i
        fill[slab[i]] += 1
    return counts, members, colours
