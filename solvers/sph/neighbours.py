"""Cell-list neighbour search producing the Verlet pair list of the SPH loops.

Positions are always stored as ``(N, 3)`` arrays; unused dimensions are zero
and treated as open axes of zero extent. One compiled specialisation
therefore serves 1, 2 and 3 dimensions. The cell geometry lives in
:mod:`solvers.sph.cells`.

Rows: row ``i`` holds every ``j != i`` with ``r_ij < R_i``, where ``R`` is
the per-particle list radius (kernel support times h, plus a skin): a gather
over row ``i`` sees every neighbour inside ``i``'s kernel, and the rows
together hold every pair with ``r_ij < max(R_i, R_j)`` at least once.

Designated entries: each such pair is *designated* in exactly one row, the
lower index's when both rows hold it, otherwise the one row that does. Row
``i`` stores its designated entries first, ``neighbours[offsets[i]:
designated_end[i]]``, then the rest up to ``offsets[i + 1]``. The symmetric
force loop visits the designated entries only, so it evaluates each pair
once and adds its terms to both particles.

Rows are CSR: ``neighbours[offsets[i]:offsets[i + 1]]``, written row by row
in a fixed order, so serial and parallel builds are identical.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from solvers.sph.cells import (  # noqa: F401 - re-exported names
    MAX_CELLS_PER_PARTICLE,
    MAX_SCAN,
    STATUS_BOX_TOO_SMALL,
    STATUS_OK,
    bin_particles,
    cell_counts,
    grid,
    slab_layout,
)
from solvers.sph.parallel import over_ranges

COUNT_ONLY = -1  # modes of _rows and of _scan_row's ``length`` (a row length is >= 0)
ONE_PASS = -2
AT_OFFSETS = 0
LIST_SLACK = 1.1
"""Room a one-pass build leaves above the expected list length (see build_pair_list)."""


@njit(cache=True)
def wrap(d, length, half) -> float:
    """Wrap a coordinate difference into [-half, half]: ``half`` is L/2 on a
    periodic axis and inf on an open one (:func:`half_periods`).

    Positions are kept inside the box, so |d| < L and one conditional shift
    suffices (cheaper than a division in the pair loops). The two branches
    are mirror images, so d and -d wrap to exact negatives.
    """
    if d > half:
        return d - length
    if d < -half:
        return d + length
    return d


@njit(cache=True)
def half_periods(box_len, periodic) -> tuple[float, float, float]:
    """Half of each periodic axis's length, inf along open axes (for :func:`wrap`)."""
    return (0.5 * box_len[0] if periodic[0] else np.inf,
            0.5 * box_len[1] if periodic[1] else np.inf,
            0.5 * box_len[2] if periodic[2] else np.inf)


@njit(cache=True)
def minimal_image(d, length, periodic) -> float:
    """Wrap a coordinate difference into [-L/2, L/2] along a periodic axis."""
    return wrap(d, length, 0.5 * length if periodic else np.inf)


@njit(cache=True)
def separation(pos_a, i, pos_b, j, box_len, periodic) -> tuple[float, float, float, float]:
    """(dx, dy, dz, r^2) of r_i - r_j (minimal image on periodic axes)."""
    dx = minimal_image(pos_a[i, 0] - pos_b[j, 0], box_len[0], periodic[0])
    dy = minimal_image(pos_a[i, 1] - pos_b[j, 1], box_len[1], periodic[1])
    dz = minimal_image(pos_a[i, 2] - pos_b[j, 2], box_len[2], periodic[2])
    return dx, dy, dz, dx * dx + dy * dy + dz * dz


@njit(cache=True)
def _scan_range(c, reach, nc, periodic):
    """First cell offset and number of cells to visit along one axis.

    Along a periodic axis a reach that would wrap onto itself visits every
    cell exactly once instead.
    """
    if periodic:
        if 2 * reach + 1 >= nc:
            return -c, nc
        return -reach, 2 * reach + 1
    first = max(c - reach, 0)
    last = min(c + reach, nc - 1)
    return first - c, last - first + 1


@njit(cache=True)
def _wrap(c, n):
    """c modulo n for -n <= c < 2n, without an integer division."""
    if c < 0:
        return c + n
    if c >= n:
        return c - n
    return c


@njit(cache=True)
def _cell_gap(offset, inside, width, cull):
    """Distance along one axis from a point to the cell ``offset`` cells away.

    ``inside`` is the point's distance from its own cell's lower face; a
    small margin keeps round-off from culling a cell that touches the sphere.
    """
    if not cull or offset == 0:
        return 0.0
    if offset > 0:
        gap = offset * width - inside
    else:
        gap = inside - (offset + 1) * width
    return max(gap - 1e-9 * width, 0.0)


@njit(cache=True)
def _scan_row(i, pos, radius, box_len, periodic, lo, width, ncell, cell_start, members,
              cell_xyz, row, length, other):
    """Neighbours j of ``i`` with r_ij < radius_i (i's own search).

    ``length == COUNT_ONLY``: counts only. When ``length >= 0`` (the row's
    length, from a counting scan) the designated ones (``i < j`` or
    ``r_ij >= R_j``) are written forwards from ``row[0]`` and the others
    backwards from ``row[length - 1]``. ``length == ONE_PASS``: the
    designated ones forwards from ``row[0]``, the others forwards into
    ``other`` (the caller appends them reversed: the same row); the count is
    -1 when the row outgrows ``row`` or ``other``. Returns (count,
    designated count).

    Cells are visited x-major as they are numbered; along the innermost axis
    with more than one cell, the cells within reach are consecutive in the
    cell numbering (one run, two where a periodic axis wraps), so their
    members are one contiguous range of ``members``: one loop per run
    instead of one per cell (cells hold 2-4 particles here). Cells wholly
    outside the sphere of radius ri are skipped (not along an axis scanned
    in full, where offsets wrap and do not measure distance); along the run
    they can only be at its ends.
    """
    count = 0
    ndes = 0
    ri = radius[i]
    ri2 = ri * ri
    # Held in registers for the candidate loop (as separation() computes them:
    # the same r^2 bit for bit); stores to ``row`` could alias arrays re-read.
    xi, yi, zi = pos[i, 0], pos[i, 1], pos[i, 2]
    lx, ly, lz = box_len[0], box_len[1], box_len[2]
    half_x, half_y, half_z = half_periods(box_len, periodic)
    ox0, nx = _scan_range(cell_xyz[i, 0], int(np.ceil(ri / width[0])), ncell[0], periodic[0])
    oy0, ny = _scan_range(cell_xyz[i, 1], int(np.ceil(ri / width[1])), ncell[1], periodic[1])
    oz0, nz = _scan_range(cell_xyz[i, 2], int(np.ceil(ri / width[2])), ncell[2], periodic[2])
    cull_x = nx < ncell[0] or not periodic[0]
    cull_y = ny < ncell[1] or not periodic[1]
    cull_z = nz < ncell[2] or not periodic[2]
    in_x = pos[i, 0] - lo[0] - cell_xyz[i, 0] * width[0]
    in_y = pos[i, 1] - lo[1] - cell_xyz[i, 1] * width[1]
    in_z = pos[i, 2] - lo[2] - cell_xyz[i, 2] * width[2]
    # The run axis r: the innermost with more than one cell.
    r = 2 if ncell[2] > 1 else (1 if ncell[1] > 1 else 0)
    ro0 = oz0 if r == 2 else (oy0 if r == 1 else ox0)
    rn = nz if r == 2 else (ny if r == 1 else nx)
    r_in = in_z if r == 2 else (in_y if r == 1 else in_x)
    r_cull = cull_z if r == 2 else (cull_y if r == 1 else cull_x)
    r_cell = cell_xyz[i, r]
    r_count = ncell[r]
    r_width = width[r]
    for kx in range(nx if r > 0 else 1):
        gx = _cell_gap(ox0 + kx, in_x, width[0], cull_x) if r > 0 else 0.0
        cx = _wrap(cell_xyz[i, 0] + ox0 + kx, ncell[0]) if r > 0 else 0
        for ky in range(ny if r > 1 else 1):
            gy = _cell_gap(oy0 + ky, in_y, width[1], cull_y) if r > 1 else 0.0
            gxy = gx * gx + gy * gy
            if gxy >= ri2:
                continue
            cy = _wrap(cell_xyz[i, 1] + oy0 + ky, ncell[1]) if r > 1 else 0
            base = (cx * ncell[1] + cy) * ncell[2]
            # Offsets ro0 + a .. ro0 + b of the run within reach.
            a = 0
            while a < rn and gxy + _cell_gap(ro0 + a, r_in, r_width, r_cull) ** 2 >= ri2:
                a += 1
            b = rn - 1
            while b > a and gxy + _cell_gap(ro0 + b, r_in, r_width, r_cull) ** 2 >= ri2:
                b -= 1
            if a > b:
                continue
            first = r_cell + ro0 + a
            last = r_cell + ro0 + b
            # At most two segments of cell coordinates, in scan order.
            seg0 = _wrap(first, r_count)
            split = first < 0 <= last or first < r_count <= last
            end0 = r_count - 1 if split else _wrap(last, r_count)
            for part in range(2 if split else 1):
                s0 = seg0 if part == 0 else 0
                s1 = end0 if part == 0 else _wrap(last, r_count)
                for k in range(cell_start[base + s0], cell_start[base + s1 + 1]):
                    j = members[k]
                    ju = np.uint64(j)  # unsigned: numba skips its negative-index test
                    dx = wrap(xi - pos[ju, 0], lx, half_x)
                    dy = wrap(yi - pos[ju, 1], ly, half_y)
                    dz = wrap(zi - pos[ju, 2], lz, half_z)
                    r2 = dx * dx + dy * dy + dz * dz
                    inside = (r2 < ri2) & (j != i)
                    if length == COUNT_ONLY:
                        count += inside
                    elif inside:
                        if length == ONE_PASS and (count >= row.shape[0]
                                                   or count - ndes >= other.shape[0]):
                            return -1, ndes
                        rj = radius[ju]
                        if i < j or r2 >= rj * rj:
                            row[ndes] = j
                            ndes += 1
                        elif length == ONE_PASS:
                            other[count - ndes] = j
                        else:
                            row[length - 1 - (count - ndes)] = j
                        count += 1
    return count, ndes


def build_pair_list(pos, radius, box_lo, box_hi, periodic, expected_entries=0) -> tuple:
    """Build the CSR pair list (rows ``r_ij < R_i``, designated entries first).

    Parameters
    ----------
    pos : ndarray, shape (N, 3)
    radius : ndarray, shape (N,)
        Per-particle search radius.
    box_lo, box_hi : ndarray, shape (3,)
        Period along periodic axes (ignored along open axes).
    periodic : ndarray of bool, shape (3,)
    expected_entries : int
        The list length the caller expects (a rebuild: the last list's,
        scaled to the new radii); 0 when unknown. With it the rows are found
        in one scan, into a buffer ``LIST_SLACK`` times as long, instead of
        a counting scan and a filling one; a list that outgrows the buffer
        is built in two scans after all. Either way the list is the same.

    Returns
    -------
    offsets : ndarray of int64, shape (N + 1,)
    neighbours : ndarray of int32
        (A view of the first ``offsets[N]`` entries of the one-pass buffer.)
    designated_end : ndarray of int64, shape (N,)
        Row ``i``'s designated entries are ``neighbours[offsets[i]:designated_end[i]]``.
    slab_start, slab_members : ndarray of int64
        The force slabs (:func:`solvers.sph.cells.slab_layout`).
    n_colours : int
    status : int
        ``STATUS_OK`` or ``STATUS_BOX_TOO_SMALL`` (a periodic period shorter
        than twice the largest radius, where minimal images are ambiguous).
    """
    n = pos.shape[0]
    lo, width, ncell, status = grid(pos, radius, box_lo, box_hi, periodic)
    box_len = box_hi - box_lo
    cell_start, members, cell_xyz = bin_particles(pos, lo, width, ncell)
    scan = (pos, radius, box_len, periodic, lo, width, ncell, cell_start, members, cell_xyz)
    built = _one_scan(scan, n, expected_entries) if expected_entries > 0 < n else None
    if built is None:
        own = np.empty(n, dtype=np.int64)
        none32, none64 = np.empty(0, dtype=np.int32), np.empty(0, dtype=np.int64)
        over_ranges(_rows, n, *scan, COUNT_ONLY, none64, none32, own, none64, 0)
        offsets = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(own, out=offsets[1:])
        neighbours = np.empty(offsets[n], dtype=np.int32)
        designated_end = np.empty(n, dtype=np.int64)
        over_ranges(_rows, n, *scan, AT_OFFSETS, offsets, neighbours, own, designated_end, 0)
    else:
        offsets, neighbours, designated_end = built
    slab_start, slab_members, n_colours = slab_layout(cell_xyz, radius, width, ncell,
                                                      periodic)
    return (offsets, neighbours, designated_end, slab_start, slab_members, n_colours,
            status)


def _one_scan(scan, n, expected_entries):
    """(offsets, neighbours, designated_end) from one scan, or None if they outgrow it.

    Each thread's range of rows fills its share of one buffer (shares in
    proportion to the rows); the ranges are then moved down to be contiguous.
    """
    capacity = int(LIST_SLACK * expected_entries) + 64
    buffer = np.empty(capacity, dtype=np.int32)
    own = np.empty(n, dtype=np.int64)
    ndes = np.empty(n, dtype=np.int64)
    # Scratch for one row's non-designated entries: rows far above the mean
    # length fall back to the two-scan build.
    other_width = 8 * (expected_entries // max(n, 1)) + 256
    unused = np.empty(0, dtype=np.int64)  # the offsets of the AT_OFFSETS mode
    ranges = over_ranges(_rows, n, *scan, ONE_PASS, unused, buffer, own, ndes, other_width)
    if not all(ok for ok, _, _, _ in ranges):
        return None
    offsets = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(own, out=offsets[1:])
    for _, source, first, stop in ranges:  # in order: each moves into freed space
        _move_down(buffer, source, offsets[first], offsets[stop] - offsets[first])
    return offsets, buffer[:offsets[n]], offsets[:n] + ndes


@njit(cache=True, nogil=True)
def _rows(pos, radius, box_len, periodic, lo, width, ncell, cell_start, members, cell_xyz,
          mode, offsets, buffer, own, ndes, other_width, start, stop):
    """Rows ``start .. stop - 1`` of :func:`build_pair_list`, by ``mode``:

    * ``COUNT_ONLY``: their lengths into ``own``;
    * ``AT_OFFSETS``: each row at ``offsets[i]`` of ``buffer``, designated
      entries first, the end of the designated ones into ``ndes``;
    * ``ONE_PASS``: packed from the range's share of ``buffer`` (rows
      ``start / N`` of it on), lengths into ``own``, designated counts into
      ``ndes``; not fitted when a row outgrows the share or the scratch
      (``other_width`` entries) for its non-designated entries.

    One compiled function for the three (each costs compile time). Returns
    (fitted, share start, start, stop).
    """
    n = pos.shape[0]
    one_pass = mode == ONE_PASS
    share = buffer.shape[0] * start // n if one_pass else 0
    end = buffer.shape[0] * stop // n if one_pass else 0
    other = np.empty(other_width if one_pass else 0, dtype=np.int32)
    p = share
    for i in range(start, stop):
        if mode == COUNT_ONLY:
            own[i] = _scan_row(i, pos, radius, box_len, periodic, lo, width, ncell,
                               cell_start, members, cell_xyz, other, mode, other)[0]
        elif one_pass:
            count, nd = _scan_row(i, pos, radius, box_len, periodic, lo, width, ncell,
                                  cell_start, members, cell_xyz, buffer[p:end], mode, other)
            if count < 0:
                return False, share, start, stop
            rest = count - nd
            for t in range(rest):  # the order the AT_OFFSETS fill writes them in
                buffer[p + nd + t] = other[rest - 1 - t]
            own[i] = count
            ndes[i] = nd
            p += count
        else:
            a = offsets[i]
            length = offsets[i + 1] - a
            nd = _scan_row(i, pos, radius, box_len, periodic, lo, width, ncell, cell_start,
                           members, cell_xyz, buffer[a:a + length], length, other)[1]
            ndes[i] = a + nd
    return True, share, start, stop


@njit(cache=True)
def _move_down(buffer, source, target, length) -> None:
    """``buffer[target:target + length] = buffer[source:...]`` for target <= source
    (forwards, in place: overlap is safe, no temporary copy)."""
    if target != source:
        for k in range(length):
            buffer[target + k] = buffer[source + k]


# O(N) per step against O(N x neighbours) for the pair loops: serial, it costs
# nothing measurable (and one call less to hand to the threads).
@njit(cache=True)
def max_relative_displacement(pos, pos_ref, box_lo, box_hi, periodic) -> float:
    """Half the largest change of any pair separation's bound since ``pos_ref``.

    A uniform shift does not change separations, so for any vector c,
    |d_i - d_j| <= 2 max_k |d_k - c| (d the displacements). With c the
    per-axis midrange of the displacements, a bulk flow (a moving square, the
    post-shock gas of a tube) no longer forces pair-list rebuilds. Returns
    max_k |d_k - c|, which bounds half of every |d_i - d_j|.
    """
    n = pos.shape[0]
    if n == 0:
        return 0.0
    box_len = box_hi - box_lo
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for i in range(n):
        d = separation(pos, i, pos_ref, np.uint64(i), box_len, periodic)  # one signature
        for a in range(3):
            lo[a] = min(lo[a], d[a])
            hi[a] = max(hi[a], d[a])
    centre = 0.5 * (lo + hi)
    d2 = 0.0
    for i in range(n):  # the displacements again rather than an (N, 3) array per step
        dx, dy, dz, _ = separation(pos, i, pos_ref, np.uint64(i), box_len, periodic)
        d2 = max(d2, (dx - centre[0]) ** 2 + (dy - centre[1]) ** 2 + (dz - centre[2]) ** 2)
    return np.sqrt(d2)


@njit(cache=True)
def longest_row(offsets) -> int:
    """Length of the longest row of a CSR list (the size of a row scratch buffer)."""
    width = 0
    for i in range(offsets.shape[0] - 1):
        width = max(width, offsets[i + 1] - offsets[i])
    return width
