"""Numba kernels for 2-d geometric multigrid on vertex-centred full-grid arrays.

Every kernel has two paths, chosen by a runtime flag so that each compiles once:

* the fast path (``general == 0``): Dirichlet boundaries and ``k = 1``, direct
  neighbour indexing over the interior ``1 .. n-2``;
* the general path (``general == 1``): face coefficients ``kx[i, j]`` (the face
  between nodes ``i`` and ``i+1``) and ``ky[i, j]``, with per-axis index maps:
  neighbours ``im[i]``/``ip[i]`` and faces ``fm[i]``/``fp[i]``. One loop then
  serves Dirichlet (``im[i] = i-1``, unknowns ``1 .. n-2``), periodic (wrap,
  unknowns ``0 .. n-1``) and Neumann (mirror ghost ``u_{-1} = u_1``, both faces
  of a boundary node are its one real face). Unknowns are ``lo .. hi-1``;
* ``general == 2``: Dirichlet with face coefficients, the general path with
  direct indexing along the rows (``j - 1``, ``j + 1``: no map loads in the
  inner loop), the same arithmetic in the same order;
* ``general == 3``: Dirichlet with a constant coefficient per axis (grid-aligned
  anisotropy), read once from ``kx[0, 0]`` and ``ky[0, 0]``: the arithmetic of
  ``general == 2`` without the coefficient loads.

``par = 1`` runs the row loop in parallel (``prange``); ``par = 0`` runs it
serially, without the cost of a parallel region on small coarse grids. Each
row is computed the same way either way, so both give identical results.

The operator is ``(L u)_ij = sum_faces k_face (u_nb - u_ij) / h^2``, the same as
:mod:`solvers.elliptic.operators`; the residual is ``r = f - L u``.
"""

# ruff: noqa: E741 - index names follow the notation: fine (i, j, l), coarse (I, J, L)

import numpy as np
from numba import njit, prange

from ...compile_cache import serial_twin


@njit(cache=True)
def _row_direct(u, f, kx, ky, im, ip, fm, fp, lo, hi, h2, i, colour):
    """A Dirichlet row of :func:`_row`, direct indexing along j: ``k = 1`` when
    ``kx`` is None (``general == 0``; compiled apart, so the test costs
    nothing), else face coefficients (``general == 2``).

    Columns start at the literal 1 (``lo`` of a Dirichlet axis), so that numba
    can prove ``j - 1 >= 0`` and drops its negative-index wrap-around test,
    which halves the time at 100^2."""
    if kx is None:
        for j in range(1 + (i + 1 + colour) % 2, hi, 2):
            u[i, j] = 0.25 * (u[i - 1, j] + u[i + 1, j] + u[i, j - 1]
                              + u[i, j + 1] - h2 * f[i, j])
        return
    a = im[i]
    b = ip[i]
    fa = fm[i]
    fb = fp[i]
    for j in range(1 + (i + 1 + colour) % 2, hi, 2):
        w0 = kx[fa, j]
        w1 = kx[fb, j]
        w2 = ky[i, j - 1]
        w3 = ky[i, j]
        u[i, j] = (w0 * u[a, j] + w1 * u[b, j] + w2 * u[i, j - 1] + w3 * u[i, j + 1]
                   - h2 * f[i, j]) / (w0 + w1 + w2 + w3)


@njit(cache=True)
def _pair_direct(u, f, kx, ky, im, ip, fm, fp, lo, hi, h2, first):
    """The serial schedule of :func:`rbgs2_pair` on :func:`_row_direct` rows,
    apart so that the small row loop is inlined (1.7x faster at 100^2 than
    through the branches of ``_row``)."""
    second = 1 - first
    _row_direct(u, f, kx, ky, im, ip, fm, fp, lo, hi, h2, lo, first)
    for i in range(lo + 1, hi):
        _row_direct(u, f, kx, ky, im, ip, fm, fp, lo, hi, h2, i, first)
        if i - 1 > lo:
            _row_direct(u, f, kx, ky, im, ip, fm, fp, lo, hi, h2, i - 1, second)
    if hi - 1 > lo:
        _row_direct(u, f, kx, ky, im, ip, fm, fp, lo, hi, h2, hi - 1, second)
    _row_direct(u, f, kx, ky, im, ip, fm, fp, lo, hi, h2, lo, second)


@njit(cache=True)
def _row(u, f, kx, ky, im, ip, fm, fp, lo, hi, h2, i, colour, general):
    """Gauss-Seidel update of the unknowns of colour ``colour`` in row i."""
    if general == 0:
        _row_direct(u, f, None, None, im, ip, fm, fp, lo, hi, h2, i, colour)
        return
    if general == 2:  # Dirichlet with coefficients: the maps are j - 1, j + 1, j
        _row_direct(u, f, kx, ky, im, ip, fm, fp, lo, hi, h2, i, colour)
        return
    a = im[i]
    b = ip[i]
    fa = fm[i]
    fb = fp[i]
    if general == 3:  # constant per axis
        cx = kx[0, 0]
        cy = ky[0, 0]
        den = cx + cx + cy + cy
        for j in range(lo + (i + lo + colour) % 2, hi, 2):
            u[i, j] = (cx * u[a, j] + cx * u[b, j] + cy * u[i, j - 1] + cy * u[i, j + 1]
                       - h2 * f[i, j]) / den
        return
    for j in range(lo + (i + lo + colour) % 2, hi, 2):
        w0 = kx[fa, j]
        w1 = kx[fb, j]
        w2 = ky[i, fm[j]]
        w3 = ky[i, fp[j]]
        u[i, j] = (w0 * u[a, j] + w1 * u[b, j] + w2 * u[i, im[j]] + w3 * u[i, ip[j]]
                   - h2 * f[i, j]) / (w0 + w1 + w2 + w3)


@njit(cache=True, parallel=True)
def rbgs2_pair(u, f, kx, ky, im, ip, fm, fp, lo, hi, h2, first, general,
               nchunk, sweeps) -> None:
    """``sweeps`` full red-black Gauss-Seidel sweeps, each colour ``first`` then
    the other (one call for a level's pre- or post-smoothing).

    One pass over memory with the arithmetic of two half-sweeps: rows are split into
    ``nchunk`` blocks of at least 2 rows; inside a block the second colour of
    row i-1 follows the first colour of row i. A block's first row is done
    before (first colour) and after (second colour) the blocks run, so no row
    is read by one thread while another writes it. ``nchunk = 1`` is serial.
    """
    if general == 0:
        lo = 1
        hi = u.shape[0] - 1
    rows = hi - lo
    nchunk = max(1, min(nchunk, rows // 2))
    second = 1 - first
    for _ in range(sweeps):
        if nchunk == 1 and general == 0:
            _pair_direct(u, f, None, None, im, ip, fm, fp, lo, hi, h2, first)
            continue
        if nchunk == 1 and general == 2:
            _pair_direct(u, f, kx, ky, im, ip, fm, fp, lo, hi, h2, first)
            continue
        if nchunk == 1:
            _row(u, f, kx, ky, im, ip, fm, fp, lo, hi, h2, lo, first, general)
            for i in range(lo + 1, hi):
                _row(u, f, kx, ky, im, ip, fm, fp, lo, hi, h2, i, first, general)
                if i - 1 > lo:
                    _row(u, f, kx, ky, im, ip, fm, fp, lo, hi, h2, i - 1, second, general)
            if hi - 1 > lo:
                _row(u, f, kx, ky, im, ip, fm, fp, lo, hi, h2, hi - 1, second, general)
            _row(u, f, kx, ky, im, ip, fm, fp, lo, hi, h2, lo, second, general)
            continue
        for c in prange(nchunk):
            a = lo + (rows * c) // nchunk
            _row(u, f, kx, ky, im, ip, fm, fp, lo, hi, h2, a, first, general)
        for c in prange(nchunk):
            a = lo + (rows * c) // nchunk
            b = lo + (rows * (c + 1)) // nchunk
            for i in range(a + 1, b):
                _row(u, f, kx, ky, im, ip, fm, fp, lo, hi, h2, i, first, general)
                if i - 1 > a:
                    _row(u, f, kx, ky, im, ip, fm, fp, lo, hi, h2, i - 1, second, general)
            if b - 1 > a:
                _row(u, f, kx, ky, im, ip, fm, fp, lo, hi, h2, b - 1, second, general)
        for c in prange(nchunk):
            a = lo + (rows * c) // nchunk
            _row(u, f, kx, ky, im, ip, fm, fp, lo, hi, h2, a, second, general)


@njit(cache=True)
def _res_row_direct(u, f, r, kx, ky, im, ip, fm, fp, lo, hi, ih2, i):
    """A Dirichlet row of :func:`_res_row` (``kx`` None: ``k = 1``; as
    :func:`_row_direct`, columns from the literal 1); returns its sum of squares."""
    s = 0.0
    if kx is None:
        for j in range(1, hi):
            v = f[i, j] - ih2 * (u[i - 1, j] + u[i + 1, j] + u[i, j - 1]
                                 + u[i, j + 1] - 4.0 * u[i, j])
            r[i, j] = v
            s += v * v
        return s
    a = im[i]
    b = ip[i]
    fa = fm[i]
    fb = fp[i]
    for j in range(1, hi):
        uc = u[i, j]
        lu = (kx[fa, j] * (u[a, j] - uc) + kx[fb, j] * (u[b, j] - uc)
              + ky[i, j - 1] * (u[i, j - 1] - uc) + ky[i, j] * (u[i, j + 1] - uc))
        v = f[i, j] - ih2 * lu
        r[i, j] = v
        s += v * v
    return s


@njit(cache=True)
def _res_row(u, f, r, kx, ky, im, ip, fm, fp, lo, hi, ih2, i, general):
    if general == 0:
        return _res_row_direct(u, f, r, None, None, im, ip, fm, fp, lo, hi, ih2, i)
    if general == 2:
        return _res_row_direct(u, f, r, kx, ky, im, ip, fm, fp, lo, hi, ih2, i)
    s = 0.0
    a = im[i]
    b = ip[i]
    fa = fm[i]
    fb = fp[i]
    if general == 3:
        cx = kx[0, 0]
        cy = ky[0, 0]
        for j in range(lo, hi):
            uc = u[i, j]
            lu = (cx * (u[a, j] - uc) + cx * (u[b, j] - uc)
                  + cy * (u[i, j - 1] - uc) + cy * (u[i, j + 1] - uc))
            v = f[i, j] - ih2 * lu
            r[i, j] = v
            s += v * v
        return s
    for j in range(lo, hi):
        uc = u[i, j]
        lu = (kx[fa, j] * (u[a, j] - uc) + kx[fb, j] * (u[b, j] - uc)
              + ky[i, fm[j]] * (u[i, im[j]] - uc) + ky[i, fp[j]] * (u[i, ip[j]] - uc))
        v = f[i, j] - ih2 * lu
        r[i, j] = v
        s += v * v
    return s


@njit(cache=True)
def _residual_direct(u, f, r, kx, ky, im, ip, fm, fp, lo, hi, ih2):
    """The serial loop of :func:`residual2` on :func:`_res_row_direct` rows,
    apart so that the row loop is inlined (as :func:`_pair_direct`); the same
    sums in the same order."""
    total = 0.0
    for i in range(lo, hi):
        total += _res_row_direct(u, f, r, kx, ky, im, ip, fm, fp, lo, hi, ih2, i)
    return total


@njit(cache=True, parallel=True)
def residual2(u, f, r, kx, ky, im, ip, fm, fp, lo, hi, ih2, general, par) -> float:
    """r = f - L u on the unknowns (other entries untouched); returns ||r||_2^2.

    Callers allocate r zeroed once, so Dirichlet boundary entries stay 0.
    """
    if general == 0:
        lo = 1
        hi = u.shape[0] - 1
    # No array expressions here: under parallel=True they would start a
    # parallel region even on the serial path.
    total = 0.0
    if general == 0 and not par:
        return _residual_direct(u, f, r, None, None, im, ip, fm, fp, lo, hi, ih2)
    if general == 2 and not par:
        return _residual_direct(u, f, r, kx, ky, im, ip, fm, fp, lo, hi, ih2)
    if par:
        acc = np.empty(u.shape[0])
        for i in prange(lo, hi):
            acc[i] = _res_row(u, f, r, kx, ky, im, ip, fm, fp, lo, hi, ih2, i, general)
        for i in range(lo, hi):
            total += acc[i]
    else:
        for i in range(lo, hi):
            total += _res_row(u, f, r, kx, ky, im, ip, fm, fp, lo, hi, ih2, i, general)
    return total


@njit(cache=True)
def _restrict_row(r, fc, im, ip, lo, hi, I):
    i = 2 * I
    a = im[i]
    b = ip[i]
    for J in range(lo, hi):
        j = 2 * J
        c = im[j]
        d = ip[j]
        fc[I, J] = 0.0625 * (4.0 * r[i, j]
                             + 2.0 * (r[a, j] + r[b, j] + r[i, c] + r[i, d])
                             + r[a, c] + r[a, d] + r[b, c] + r[b, d])


@njit(cache=True, parallel=True)
def restrict2(r, fc, im, ip, lo, hi, par) -> None:
    """Full weighting of the fine array r onto the coarse unknowns lo..hi-1 of fc.

    Coarse node (I, J) sits on fine node (2I, 2J); ``im``/``ip`` are the fine
    neighbour maps, so periodic wrap and Neumann mirroring come for free (the
    mirrored stencil is the adjoint of bilinear interpolation in the weighted
    inner product). Other coarse entries are not touched.
    """
    if par:
        for I in prange(lo, hi):
            _restrict_row(r, fc, im, ip, lo, hi, I)
    else:
        for I in range(lo, hi):
            _restrict_row(r, fc, im, ip, lo, hi, I)


@njit(cache=True)
def _prolong_row(ec, u, ipc, lo, hi, add, i):
    nc = ec.shape[0]
    I = i // 2
    I1 = ipc[I] if i % 2 else I  # odd fine rows average coarse rows I, I+1
    for J in range(nc):
        c0 = 0.5 * (ec[I, J] + ec[I1, J])
        j = 2 * J
        if j >= lo and j < hi:
            if add:
                u[i, j] += c0
            else:
                u[i, j] = c0
        if j + 1 < hi:
            J1 = ipc[J]
            v = 0.5 * c0 + 0.25 * (ec[I, J1] + ec[I1, J1])
            if add:
                u[i, j + 1] += v
            else:
                u[i, j + 1] = v


@njit(cache=True, parallel=True)
def prolong2(ec, u, ipc, lo, hi, add, par) -> None:
    """Bilinear interpolation of the coarse array ec onto fine nodes lo..hi-1.

    ``ipc`` is the coarse plus-neighbour map (wraps for periodic grids).
    ``add = 1`` adds the interpolant to u (coarse-grid correction); ``add = 0``
    overwrites. Fine nodes outside ``lo .. hi-1`` (Dirichlet boundary values)
    are left alone.
    """
    if par:
        for i in prange(lo, hi):
            _prolong_row(ec, u, ipc, lo, hi, add, i)
    else:
        for i in range(lo, hi):
            _prolong_row(ec, u, ipc, lo, hi, add, i)


# Serial twins (their own cache names: compile_cache.twin) for the calls with
# ``par`` false: a serial call of the parallel dispatcher still pays the
# compile time of its parallel regions, about 1 s each.
rbgs2_pair_serial = serial_twin(rbgs2_pair)
residual2_serial = serial_twin(residual2)
restrict2_serial = serial_twin(restrict2)
prolong2_serial = serial_twin(prolong2)
