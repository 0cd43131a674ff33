"""The cell-list pair list against the O(N^2) brute-force search.

``build_pair_list`` must return, row by row, exactly the set of ``j != i``
with ``|r_ij| < R_i`` (minimal image along periodic axes), and designate
every pair of the symmetric rule ``|r_ij| < max(R_i, R_j)`` that
``brute_force_pair_list`` returns exactly once, first in its row, in 1, 2
and 3 dimensions, for periodic, open and mixed boxes, random per-particle
radii, random, clustered and lattice positions (pairs exactly at the radius
included), and whether the radius is small or large against the box. Every
designated pair joins particles at most ``SLAB_SPLIT`` force slabs apart
(cyclically along a periodic x), the property the coloured force loop needs.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from solvers.sph.brute_pairs import brute_force_pair_list
from solvers.sph.cells import SLAB_SPLIT, median
from solvers.sph.neighbours import (
    MAX_CELLS_PER_PARTICLE,
    STATUS_BOX_TOO_SMALL,
    STATUS_OK,
    _one_scan,
    bin_particles,
    build_pair_list,
    cell_counts,
    grid,
    minimal_image,
)
from tests.sph.helpers import lattice, pair_separations
from tests.threads import numba_threads

pytestmark = pytest.mark.usefixtures("one_numba_thread")


def _as3(pos, box_lo, box_hi, periodic):
    """Pad (N, dim) data to the solver's (N, 3) layout (unused axes open, zero)."""
    n, dim = pos.shape
    p3 = np.zeros((n, 3))
    p3[:, :dim] = pos
    lo = np.zeros(3)
    hi = np.ones(3)
    lo[:dim] = box_lo
    hi[:dim] = box_hi
    per = np.zeros(3, dtype=np.bool_)
    per[:dim] = periodic
    return p3, lo, hi, per


def _rows(offsets, neigh):
    return [np.sort(neigh[offsets[i]:offsets[i + 1]]) for i in range(offsets.size - 1)]


def _own_rows(pos, radius, box_lo, box_hi, periodic):
    """Row sets ``{j != i : r_ij < R_i}`` from numpy distances."""
    d = pair_separations(pos, box_lo, box_hi, periodic)
    r2 = np.sum(d * d, axis=2)
    want = (r2 < radius[:, None] ** 2) & ~np.eye(pos.shape[0], dtype=bool)
    return [np.flatnonzero(row) for row in want]


def _slab_of(slab_start, slab_members, n):
    slab = np.empty(n, dtype=np.int64)
    for s in range(slab_start.size - 1):
        slab[slab_members[slab_start[s]:slab_start[s + 1]]] = s
    return slab


def assert_same_pairs(pos, radius, box_lo, box_hi, periodic):
    p3, lo, hi, per = _as3(pos, box_lo, box_hi, periodic)
    off, nb, des, slab_start, slab_members, colours, status = build_pair_list(
        p3, radius, lo, hi, per)
    assert status == STATUS_OK
    n = pos.shape[0]
    for i, (row, ref) in enumerate(zip(_rows(off, nb), _own_rows(pos, radius, box_lo,
                                                                 box_hi, periodic))):
        np.testing.assert_array_equal(row, ref, err_msg=f"row {i}")
    # Designated entries: each symmetric pair exactly once.
    off_ref, nb_ref = brute_force_pair_list(p3, radius, lo, hi, per)
    want = {(min(i, int(j)), max(i, int(j))) for i in range(n)
            for j in nb_ref[off_ref[i]:off_ref[i + 1]]}
    got = [(min(i, int(j)), max(i, int(j))) for i in range(n) for j in nb[off[i]:des[i]]]
    assert len(got) == len(set(got)) and set(got) == want
    assert np.all((off[:-1] <= des) & (des <= off[1:]))
    # A rebuild's one-scan build (told the length to expect: exact, far too
    # short so that it falls back to two scans, generous) gives the same list.
    for expected in (nb.size, 1, 3 * nb.size):
        again = build_pair_list(p3, radius, lo, hi, per, expected)
        for got_array, want_array in zip(again[:3], (off, nb, des)):
            np.testing.assert_array_equal(got_array, want_array)
    # The slabs partition the particles; pairs stay within SLAB_SPLIT slabs.
    assert np.array_equal(np.sort(slab_members), np.arange(n))
    slab = _slab_of(slab_start, slab_members, n)
    n_slabs = slab_start.size - 1
    assert colours == 2 * SLAB_SPLIT + 1
    if per[0] and n_slabs > 1:
        assert n_slabs % colours == 0
    for i, j in got:
        gap = abs(slab[i] - slab[j])
        if per[0]:
            gap = min(gap, n_slabs - gap)
        assert gap <= SLAB_SPLIT, (i, j, slab[i], slab[j])
    return off, nb


@st.composite
def pair_problems(draw):
    """Positions, radii and a box such that every periodic period >= 2 R_max."""
    dim = draw(st.sampled_from((1, 2, 3)))
    periodic = np.array(draw(st.lists(st.booleans(), min_size=dim, max_size=dim)))
    n = draw(st.integers(2, {1: 60, 2: 150, 3: 200}[dim]))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    box_lo = rng.uniform(-5.0, 5.0, size=dim)
    box_len = rng.uniform(0.5, 2.0, size=dim)
    box_hi = box_lo + box_len
    layout = draw(st.sampled_from(("uniform", "clustered", "lattice")))
    if layout == "uniform":
        pos = box_lo + rng.uniform(0.0, 1.0, size=(n, dim)) * box_len
    elif layout == "clustered":
        centres = box_lo + rng.uniform(0.0, 1.0, size=(3, dim)) * box_len
        pos = centres[rng.integers(0, 3, size=n)] + rng.normal(0.0, 0.05, size=(n, dim))
        for a in np.flatnonzero(periodic):
            pos[:, a] = box_lo[a] + np.mod(pos[:, a] - box_lo[a], box_len[a])
            pos[pos[:, a] >= box_hi[a], a] = box_lo[a]
    else:
        side = max(2, int(round(n ** (1.0 / dim))))
        pos = lattice([side] * dim, box_lo, box_hi)
        n = pos.shape[0]
    # Radii up to half the shortest period (or a fraction of the box if none).
    r_cap = 0.5 * (box_len[periodic].min() if periodic.any() else box_len.max())
    r_max = draw(st.floats(0.02, 1.0)) * r_cap
    spread = draw(st.floats(0.0, 1.0))
    radius = r_max * (1.0 - spread * rng.uniform(0.0, 1.0, size=n))
    if layout == "lattice" and draw(st.booleans()):
        # Radii equal to lattice distances: pairs exactly on the boundary.
        radius[:] = box_len[0] / side * draw(st.sampled_from((1.0, 2.0, np.sqrt(2.0))))
        radius = np.minimum(radius, r_cap)
    return pos, radius, box_lo, box_hi, periodic


@given(problem=pair_problems())
def test_pair_list_equals_brute_force(problem):
    assert_same_pairs(*problem)


@pytest.mark.parametrize("threads", [1, 2])
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_one_scan_build_fits_or_falls_back(dim, threads):
    """The one-scan build fills each thread's share of its buffer; a buffer
    too short for a share is reported (the caller then counts first), a long
    enough one gives the two-scan list, entry for entry, on 1 and 2 threads."""
    rng = np.random.default_rng(dim)
    n = {1: 400, 2: 1500, 3: 2000}[dim]
    pos = rng.uniform(0.0, 1.0, size=(n, dim))
    radius = (0.6 + 0.8 * rng.uniform(0.0, 1.0, size=n)) * 2.4 / n ** (1.0 / dim)
    p3, lo, hi, per = _as3(pos, np.zeros(dim), np.ones(dim), np.full(dim, True))
    with numba_threads(threads):
        off, nb, des = build_pair_list(p3, radius, lo, hi, per)[:3]
        scan = _scan_arrays(p3, radius, lo, hi, per)
        assert _one_scan(scan, n, nb.size // 2) is None
        for expected in (nb.size, nb.size + nb.size // 20):
            got = _one_scan(scan, n, expected)
            assert got is not None
            for got_array, want_array in zip(got, (off, nb, des)):
                np.testing.assert_array_equal(got_array, want_array)


def test_one_scan_build_falls_back_on_a_row_far_above_the_mean():
    """A dense clump of wide radii among many isolated particles: the clump's
    last rows hold more non-designated entries than the one-row scratch
    (8 x the mean row + 256), so the one-scan build reports it and the list
    still equals the two-scan one."""
    rng = np.random.default_rng(5)
    clump, sparse = 1000, 20000
    pos = np.vstack([0.5 + 0.01 * rng.uniform(-1.0, 1.0, size=(clump, 2)),
                     rng.uniform(0.0, 1.0, size=(sparse, 2))])
    radius = np.concatenate([np.full(clump, 0.05), np.full(sparse, 1e-4)])
    p3, lo, hi, per = _as3(pos, np.zeros(2), np.ones(2), np.full(2, True))
    off, nb, des = build_pair_list(p3, radius, lo, hi, per)[:3]
    longest_other = int(np.max(off[1:] - des))
    mean = nb.size // pos.shape[0]
    assert longest_other > 8 * mean + 256  # the case this test is about
    # Told the exact length: the buffer fits (LIST_SLACK), the scratch does not.
    assert _one_scan(_scan_arrays(p3, radius, lo, hi, per), pos.shape[0], nb.size) is None
    again = build_pair_list(p3, radius, lo, hi, per, nb.size)
    for got_array, want_array in zip(again[:3], (off, nb, des)):
        np.testing.assert_array_equal(got_array, want_array)


def _scan_arrays(p3, radius, lo, hi, per):
    """The cell arrays ``build_pair_list`` scans (as it forms them)."""
    cell_lo, width, ncell, _ = grid(p3, radius, lo, hi, per)
    cell_start, members, cell_xyz = bin_particles(p3, cell_lo, width, ncell)
    return (p3, radius, hi - lo, per, cell_lo, width, ncell, cell_start, members, cell_xyz)


@given(problem=pair_problems())
def test_pair_list_rows_exclude_self_and_duplicates(problem):
    pos, radius, box_lo, box_hi, periodic = problem
    p3, lo, hi, per = _as3(pos, box_lo, box_hi, periodic)
    off, nb = build_pair_list(p3, radius, lo, hi, per)[:2]
    pairs = {(i, int(j)) for i in range(pos.shape[0]) for j in nb[off[i]:off[i + 1]]}
    assert all(i != j for i, j in pairs)
    assert len(pairs) == nb.size  # no duplicates within a row


@given(problem=pair_problems())
def test_pair_list_matches_numpy_distances(problem):
    """An independent brute force in numpy (the rule, not the solver's loop)."""
    pos, radius, box_lo, box_hi, periodic = problem
    p3, lo, hi, per = _as3(pos, box_lo, box_hi, periodic)
    off, nb = build_pair_list(p3, radius, lo, hi, per)[:2]
    d = pair_separations(pos, box_lo, box_hi, periodic)
    r2 = np.sum(d * d, axis=2)
    rr = np.maximum(radius[:, None], radius[None, :])
    want = (r2 < rr * rr) & ~np.eye(pos.shape[0], dtype=bool)
    got = np.zeros_like(want)
    for i in range(pos.shape[0]):
        got[i, nb[off[i]:off[i + 1]]] = True
    np.testing.assert_array_equal(got | got.T, want)  # the rows hold every pair


@pytest.mark.parametrize("n, lo, length, k, periodic", [
    (7, 0.0, 0.9, 2.0, False), (20, 0.0, 1.3, 2.0, False), (16, -1.0, 1.3, 2.0, False),
    (26, 0.0, 0.7, 2.0, False), (9, 0.1, 1.9, 1.0, True), (17, -1.0, 0.7, 1.0, True),
])
def test_pairs_at_the_radius_on_resonant_grids(n, lo, length, k, periodic):
    """Regression: lattice spacing * k == radius, so the cell width can equal
    radius / CELL_SPLIT to round-off and particles sit on cell faces. Before
    8751a85 every case here lost pairs (the first: (1, 3) at r = R - 5.6e-17)."""
    pos = lo + ((np.arange(n) + 0.5) * length / n)[:, None]
    radius = np.full(n, k * length / n)
    assert_same_pairs(pos, radius, np.array([lo]), np.array([lo + length]),
                      np.array([periodic]))


def test_sparse_small_radii_use_a_bounded_number_of_cells():
    """Regression: 200 particles of radius 0.005 in a box of side 2 asked for
    3.7e8 cells (one counter each) and took 17-26 s to bin."""
    rng = np.random.default_rng(0)
    n = 200
    for periodic in (False, True):
        pos = rng.uniform(0.0, 2.0, size=(n, 3))
        box = (np.zeros(3), np.full(3, 2.0), np.full(3, periodic))
        radius = np.full(n, 0.005)
        p3, lo, hi, per = _as3(pos, *box)
        assert np.prod(cell_counts(p3, radius, lo, hi, per)) <= MAX_CELLS_PER_PARTICLE * n
        assert_same_pairs(pos, radius, *box)


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("k", [1.0, 2.0, np.sqrt(2.0)])
def test_pairs_at_the_radius_with_bounded_cells(dim, periodic, k):
    """Small lattices far apart with radius = k * spacing: pairs sit exactly
    at the radius while the cell bound widens the cells."""
    spacing = 0.01
    side = {1: 6, 2: 4, 3: 3}[dim]
    block = lattice([side] * dim, np.zeros(dim), np.full(dim, side * spacing))
    corners = np.array([np.zeros(dim), np.full(dim, 5.0), np.r_[9.0, np.zeros(dim - 1)]])
    pos = np.concatenate([block + c for c in corners])
    box = (np.zeros(dim), np.full(dim, 10.0), np.full(dim, periodic))
    radius = np.full(pos.shape[0], k * spacing)
    p3, lo, hi, per = _as3(pos, *box)
    ncell = cell_counts(p3, radius, lo, hi, per)
    # Unbounded, cells about 0.55 R wide would span the 9-unit extent.
    unbounded = (9.0 / (0.55 * k * spacing)) ** dim
    assert np.prod(ncell) <= MAX_CELLS_PER_PARTICLE * pos.shape[0] < unbounded
    off, _ = assert_same_pairs(pos, radius, *box)
    assert off[-1] > 0  # there are pairs to lose


def test_duplicate_positions_are_neighbours():
    pos = np.array([[0.5, 0.5], [0.5, 0.5], [0.9, 0.5]])
    off, nb = assert_same_pairs(pos, np.full(3, 0.1), np.zeros(2), np.ones(2),
                                np.array([True, True]))
    assert list(nb[off[0]:off[1]]) == [1]


def test_pairs_across_the_periodic_boundary():
    pos = np.array([[0.01], [0.99], [0.5]])
    periodic = np.array([True])
    off, nb = assert_same_pairs(pos, np.full(3, 0.05), np.zeros(1), np.ones(1), periodic)
    assert list(nb[off[0]:off[1]]) == [1]
    off, nb = assert_same_pairs(pos, np.full(3, 0.05), np.zeros(1), np.ones(1),
                                np.array([False]))
    assert nb.size == 0


def test_asymmetric_radii_use_the_larger_one():
    pos = np.array([[0.0, 0.0], [0.3, 0.0]])
    off, nb = assert_same_pairs(pos, np.array([0.5, 0.1]), np.zeros(2), np.ones(2),
                                np.array([False, False]))
    assert list(nb) == [1]  # only particle 0's radius reaches: one row holds the pair


def test_box_too_small_is_reported():
    pos = np.array([[0.1], [0.2], [0.7]])
    p3, lo, hi, per = _as3(pos, np.zeros(1), np.ones(1), np.array([True]))
    status = build_pair_list(p3, np.full(3, 0.6), lo, hi, per)[-1]
    assert status == STATUS_BOX_TOO_SMALL
    status = build_pair_list(p3, np.full(3, 0.5), lo, hi, per)[-1]
    assert status == STATUS_OK


@pytest.mark.parametrize("d, length, want", [(0.7, 1.0, -0.3), (-0.7, 1.0, 0.3),
                                             (0.2, 1.0, 0.2), (2.4, 2.0, 0.4)])
def test_minimal_image(d, length, want):
    assert minimal_image(d, length, True) == pytest.approx(want, abs=1e-15)
    assert minimal_image(d, length, False) == d


@given(values=st.lists(st.floats(0.0, 10.0, allow_nan=False), min_size=1, max_size=60))
def test_cell_median_is_numpys(values):
    """The grid's compiled median (quickselect) is np.median exactly, ties included."""
    x = np.array(values)
    assert median(x) == np.median(x)
    assert median(np.round(x)) == np.median(np.round(x))
