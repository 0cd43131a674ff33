"""Numba kernels for 3-d geometric multigrid on vertex-centred full-grid arrays.

The 3-d twins of :mod:`solvers.elliptic.multigrid.kernels2d`, with the same flags and
index maps: ``general == 0`` is the Dirichlet ``k = 1`` fast path over the
interior; ``general == 1`` uses face coefficients ``kx, ky, kz`` and the
per-axis maps ``im, ip`` (neighbours) and ``fm, fp`` (faces) over unknowns
``lo .. hi-1`` (``general == 2``, Dirichlet with coefficients, takes this
path too); ``par`` selects a parallel or serial loop over i-planes. The
operator is the 7-point ``(L u) = sum_faces k_face (u_nb - u) / h^2`` and the
residual ``r = f - L u``.
"""

# ruff: noqa: E741 - index names follow the notation: fine (i, j, l), coarse (I, J, L)

import numpy as np
from numba import njit, prange

from ...compile_cache import serial_twin


@njit(cache=True)
def _plane(u, f, kx, ky, kz, im, ip, fm, fp, lo, hi, h2, i, colour, general):
    """Gauss-Seidel update of the unknowns of colour ``colour`` in plane i."""
    if general == 0:
        n = u.shape[0]
        s6 = 1.0 / 6.0
        for j in range(1, n - 1):
            for l in range(1 + (i + j + 1 + colour) % 2, n - 1, 2):
                u[i, j, l] = s6 * (u[i - 1, j, l] + u[i + 1, j, l] + u[i, j - 1, l]
                                   + u[i, j + 1, l] + u[i, j, l - 1] + u[i, j, l + 1]
                                   - h2 * f[i, j, l])
        return
    a = im[i]
    b = ip[i]
    fa = fm[i]
    fb = fp[i]
    for j in range(lo, hi):
        c = im[j]
        d = ip[j]
        fc = fm[j]
        fd = fp[j]
        for l in range(lo + (i + j + lo + colour) % 2, hi, 2):
            w0 = kx[fa, j, l]
            w1 = kx[fb, j, l]
            w2 = ky[i, fc, l]
            w3 = ky[i, fd, l]
            w4 = kz[i, j, fm[l]]
            w5 = kz[i, j, fp[l]]
            u[i, j, l] = (w0 * u[a, j, l] + w1 * u[b, j, l] + w2 * u[i, c, l]
                          + w3 * u[i, d, l] + w4 * u[i, j, im[l]] + w5 * u[i, j, ip[l]]
                          - h2 * f[i, j, l]) / (w0 + w1 + w2 + w3 + w4 + w5)


@njit(cache=True, parallel=True)
def rbgs3_pair(u, f, kx, ky, kz, im, ip, fm, fp, lo, hi, h2, first, general,
               nchunk) -> None:
    """A full red-black Gauss-Seidel sweep, colour ``first`` then the other.

    The plane-wise twin of ``kernels2d.rbgs2_pair`` (same arithmetic as two
    half-sweeps; ``nchunk = 1`` is serial).
    """
    if general == 0:
        lo = 1
        hi = u.shape[0] - 1
    rows = hi - lo
    nchunk = max(1, min(nchunk, rows // 2))
    second = 1 - first
    if nchunk == 1:
        _plane(u, f, kx, ky, kz, im, ip, fm, fp, lo, hi, h2, lo, first, general)
        for i in range(lo + 1, hi):
            _plane(u, f, kx, ky, kz, im, ip, fm, fp, lo, hi, h2, i, first, general)
            if i - 1 > lo:
                _plane(u, f, kx, ky, kz, im, ip, fm, fp, lo, hi, h2, i - 1, second,
                       general)
        if hi - 1 > lo:
            _plane(u, f, kx, ky, kz, im, ip, fm, fp, lo, hi, h2, hi - 1, second,
                   general)
        _plane(u, f, kx, ky, kz, im, ip, fm, fp, lo, hi, h2, lo, second, general)
        return
    for c in prange(nchunk):
        a = lo + (rows * c) // nchunk
        _plane(u, f, kx, ky, kz, im, ip, fm, fp, lo, hi, h2, a, first, general)
    for c in prange(nchunk):
        a = lo + (rows * c) // nchunk
        b = lo + (rows * (c + 1)) // nchunk
        for i in range(a + 1, b):
            _plane(u, f, kx, ky, kz, im, ip, fm, fp, lo, hi, h2, i, first, general)
            if i - 1 > a:
                _plane(u, f, kx, ky, kz, im, ip, fm, fp, lo, hi, h2, i - 1, second,
                       general)
        if b - 1 > a:
            _plane(u, f, kx, ky, kz, im, ip, fm, fp, lo, hi, h2, b - 1, second, general)
    for c in prange(nchunk):
        a = lo + (rows * c) // nchunk
        _plane(u, f, kx, ky, kz, im, ip, fm, fp, lo, hi, h2, a, second, general)


@njit(cache=True)
def _res_plane(u, f, r, kx, ky, kz, im, ip, fm, fp, lo, hi, ih2, i, general):
    s = 0.0
    if general == 0:
        n = u.shape[0]
        for j in range(1, n - 1):
            for l in range(1, n - 1):
                v = f[i, j, l] - ih2 * (u[i - 1, j, l] + u[i + 1, j, l] + u[i, j - 1, l]
                                        + u[i, j + 1, l] + u[i, j, l - 1]
                                        + u[i, j, l + 1] - 6.0 * u[i, j, l])
                r[i, j, l] = v
                s += v * v
        return s
    a = im[i]
    b = ip[i]
    fa = fm[i]
    fb = fp[i]
    for j in range(lo, hi):
        c = im[j]
        d = ip[j]
        fc = fm[j]
        fd = fp[j]
        for l in range(lo, hi):
            uc = u[i, j, l]
            lu = (kx[fa, j, l] * (u[a, j, l] - uc) + kx[fb, j, l] * (u[b, j, l] - uc)
                  + ky[i, fc, l] * (u[i, c, l] - uc) + ky[i, fd, l] * (u[i, d, l] - uc)
                  + kz[i, j, fm[l]] * (u[i, j, im[l]] - uc)
                  + kz[i, j, fp[l]] * (u[i, j, ip[l]] - uc))
            v = f[i, j, l] - ih2 * lu
            r[i, j, l] = v
            s += v * v
    return s


@njit(cache=True, parallel=True)
def residual3(u, f, r, kx, ky, kz, im, ip, fm, fp, lo, hi, ih2, general, par) -> float:
    """r = f - L u on the unknowns (others untouched); returns ||r||_2^2."""
    if general == 0:
        lo = 1
        hi = u.shape[0] - 1
    # No array expressions here: under parallel=True they would start a
    # parallel region even on the serial path.
    total = 0.0
    if par:
        acc = np.empty(u.shape[0])
        for i in prange(lo, hi):
            acc[i] = _res_plane(u, f, r, kx, ky, kz, im, ip, fm, fp, lo, hi, ih2, i,
                                general)
        for i in range(lo, hi):
            total += acc[i]
    else:
        for i in range(lo, hi):
            total += _res_plane(u, f, r, kx, ky, kz, im, ip, fm, fp, lo, hi, ih2, i,
                                general)
    return total


@njit(cache=True)
def _restrict_plane(r, fc, im, ip, lo, hi, I):
    i = 2 * I
    ii = (im[i], i, ip[i])
    for J in range(lo, hi):
        j = 2 * J
        jj = (im[j], j, ip[j])
        for L in range(lo, hi):
            l = 2 * L
            a = im[l]
            b = ip[l]
            s = 0.0
            for p in range(3):
                wp = 2.0 if p == 1 else 1.0
                x = ii[p]
                for q in range(3):
                    wq = wp * (2.0 if q == 1 else 1.0)
                    y = jj[q]
                    s += wq * (r[x, y, a] + 2.0 * r[x, y, l] + r[x, y, b])
            fc[I, J, L] = s * (1.0 / 64.0)


@njit(cache=True, parallel=True)
def restrict3(r, fc, im, ip, lo, hi, par) -> None:
    """Full weighting (27 points, weights (1,2,1)^3/64) of r onto coarse unknowns.

    ``im``/``ip`` are the fine neighbour maps (wrap / mirror as in 2-d).
    """
    if par:
        for I in prange(lo, hi):
            _restrict_plane(r, fc, im, ip, lo, hi, I)
    else:
        for I in range(lo, hi):
            _restrict_plane(r, fc, im, ip, lo, hi, I)


@njit(cache=True)
def _prolong_plane(ec, u, ipc, lo, hi, add, i):
    nc = ec.shape[0]
    I = i // 2
    I1 = ipc[I] if i % 2 else I
    for j in range(lo, hi):
        J = j // 2
        J1 = ipc[J] if j % 2 else J
        for L in range(nc):
            c0 = 0.25 * (ec[I, J, L] + ec[I1, J, L] + ec[I, J1, L] + ec[I1, J1, L])
            l = 2 * L
            if l >= lo and l < hi:
                if add:
                    u[i, j, l] += c0
                else:
                    u[i, j, l] = c0
            if l + 1 < hi:
                L1 = ipc[L]
                v = 0.5 * c0 + 0.125 * (ec[I, J, L1] + ec[I1, J, L1] + ec[I, J1, L1]
                                        + ec[I1, J1, L1])
                if add:
                    u[i, j, l + 1] += v
                else:
                    u[i, j, l + 1] = v


@njit(cache=True, parallel=True)
def prolong3(ec, u, ipc, lo, hi, add, par) -> None:
    """Trilinear interpolation of ec onto fine nodes lo..hi-1 (add or overwrite)."""
    if par:
        for i in prange(lo, hi):
            _prolong_plane(ec, u, ipc, lo, hi, add, i)
    else:
        for i in range(lo, hi):
            _prolong_plane(ec, u, ipc, lo, hi, add, i)


# Serial twins (their own cache names: compile_cache.twin) for the calls with
# ``par`` false: a serial call of the parallel dispatcher still pays the
# compile time of its parallel regions, about 1 s each.
rbgs3_pair_serial = serial_twin(rbgs3_pair)
residual3_serial = serial_twin(residual3)
restrict3_serial = serial_twin(restrict3)
prolong3_serial = serial_twin(prolong3)
