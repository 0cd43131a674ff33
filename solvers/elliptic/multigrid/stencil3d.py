"""Numba cycle kernels for 3-d Galerkin levels: 27-point stencils, P and P^T.

The 3-d twins of :mod:`solvers.elliptic.multigrid.stencil2d`: ``S[s, i, j, l]``
with offset ``(s // 9 - 1, (s // 3) % 3 - 1, s % 3 - 1)``, eight-colour
Gauss-Seidel (colours ``(i % 2, j % 2, l % 2)``) whose reverse sweep is the
exact reverse order, and the transfers with corners ``c = bx*4 + by*2 + bz``.
The outer loop runs over i-planes (``par = 1``: all numba threads).
"""

# ruff: noqa: E741 - index names follow the notation: fine (i, j, l), coarse (I, J, L)

import numpy as np
from numba import njit, prange

from ...compile_cache import serial_twin, twin


@njit(cache=True, inline="always")
def _nbsum(u, S, i, j, l, imx, ipx, imy, ipy, imz, ipz):
    ii = (imx[i], i, ipx[i])
    jj = (imy[j], j, ipy[j])
    ll = (imz[l], l, ipz[l])
    s = 0.0
    for a in range(3):
        for b in range(3):
            for c in range(3):
                t = a * 9 + b * 3 + c
                if t != 13:
                    s += S[t, i, j, l] * u[ii[a], jj[b], ll[c]]
    return s


@njit(cache=True)
def _gs_plane(u, f, S, imx, ipx, imy, ipy, imz, ipz, loy, hiy, loz, hiz, i, cj, cl,
              reverse):
    fj = loy + (cj - loy) % 2
    fl = loz + (cl - loz) % 2
    if fj >= hiy or fl >= hiz:
        return
    nj = (hiy - fj + 1) // 2
    nl = (hiz - fl + 1) // 2
    for tj in range(nj):
        j = fj + 2 * (nj - 1 - tj if reverse else tj)
        for tl in range(nl):
            l = fl + 2 * (nl - 1 - tl if reverse else tl)
            u[i, j, l] = ((f[i, j, l] - _nbsum(u, S, i, j, l, imx, ipx, imy, ipy, imz, ipz))
                          / S[13, i, j, l])


@njit(cache=True, parallel=True)
def gs27(u, f, S, imx, ipx, imy, ipy, imz, ipz, lox, hix, loy, hiy, loz, hiz, reverse,
         par) -> None:
    """One eight-colour Gauss-Seidel sweep (forward, or the exact reverse)."""
    for c in range(8):
        k = 7 - c if reverse else c
        ci, cj, cl = k >> 2, (k >> 1) & 1, k & 1
        first = lox + (ci - lox) % 2
        planes = (hix - first + 1) // 2
        if par:
            for t in prange(planes):
                _gs_plane(u, f, S, imx, ipx, imy, ipy, imz, ipz, loy, hiy, loz, hiz,
                          first + 2 * t, cj, cl, reverse)
        else:
            for t in range(planes):
                tt = planes - 1 - t if reverse else t
                _gs_plane(u, f, S, imx, ipx, imy, ipy, imz, ipz, loy, hiy, loz, hiz,
                          first + 2 * tt, cj, cl, reverse)


@njit(cache=True)
def _res_plane(u, f, r, S, imx, ipx, imy, ipy, imz, ipz, loy, hiy, loz, hiz, i):
    s2 = 0.0
    for j in range(loy, hiy):
        for l in range(loz, hiz):
            v = (f[i, j, l] - S[13, i, j, l] * u[i, j, l]
                 - _nbsum(u, S, i, j, l, imx, ipx, imy, ipy, imz, ipz))
            r[i, j, l] = v
            s2 += v * v
    return s2


@njit(cache=True, parallel=True)
def residual27(u, f, r, S, imx, ipx, imy, ipy, imz, ipz, lox, hix, loy, hiy, loz, hiz,
               par) -> float:
    """``r = f - A u`` on the unknowns (other entries untouched); returns ``||r||^2``."""
    total = 0.0
    if par:
        acc = np.empty(u.shape[0])
        for i in prange(lox, hix):
            acc[i] = _res_plane(u, f, r, S, imx, ipx, imy, ipy, imz, ipz, loy, hiy, loz,
                                hiz, i)
        for i in range(lox, hix):
            total += acc[i]
    else:
        for i in range(lox, hix):
            total += _res_plane(u, f, r, S, imx, ipx, imy, ipy, imz, ipz, loy, hiy, loz,
                                hiz, i)
    return total


@njit(cache=True)
def _jac_plane(u, r, dinv, omega, loy, hiy, loz, hiz, i):
    for j in range(loy, hiy):
        for l in range(loz, hiz):
            u[i, j, l] += omega * dinv[i, j, l] * r[i, j, l]


@njit(cache=True, parallel=True)
def jacobi_update(u, r, dinv, omega, lox, hix, loy, hiy, loz, hiz, par) -> None:
    """Damped Jacobi from a computed residual: ``u += omega r / diag``."""
    if par:
        for i in prange(lox, hix):
            _jac_plane(u, r, dinv, omega, loy, hiy, loz, hiz, i)
    else:
        for i in range(lox, hix):
            _jac_plane(u, r, dinv, omega, loy, hiy, loz, hiz, i)


@njit(cache=True)
def _restrict_plane(r, fc, Pw, wx, wy, wz, sx, sbx, snx, pmy, ppy, pmz, ppz, loy, hiy,
                    loz, hiz, loyc, hiyc, lozc, hizc, I):
    for J in range(loyc, hiyc):
        for L in range(lozc, hizc):
            fc[I, J, L] = 0.0
    for a in range(snx[I]):
        i = sx[I, a]
        c = sbx[I, a] * 4
        for j in range(loy, hiy):
            wij = wx[i] * wy[j]
            A = pmy[j]
            B = ppy[j]
            for l in range(loz, hiz):
                v = wij * wz[l] * r[i, j, l]
                C = pmz[l]
                D = ppz[l]
                fc[I, A, C] += Pw[c, i, j, l] * v
                fc[I, A, D] += Pw[c + 1, i, j, l] * v
                fc[I, B, C] += Pw[c + 2, i, j, l] * v
                fc[I, B, D] += Pw[c + 3, i, j, l] * v


@njit(cache=True, parallel=True)
def restrict(r, fc, Pw, wx, wy, wz, sx, sbx, snx, pmy, ppy, pmz, ppz, loy, hiy, loz, hiz,
             loxc, hixc, loyc, hiyc, lozc, hizc, par) -> None:
    """``fc = P^T (w r)`` on the coarse unknowns (the 2-d notes)."""
    if par:
        for I in prange(loxc, hixc):
            _restrict_plane(r, fc, Pw, wx, wy, wz, sx, sbx, snx, pmy, ppy, pmz, ppz, loy,
                            hiy, loz, hiz, loyc, hiyc, lozc, hizc, I)
    else:
        for I in range(loxc, hixc):
            _restrict_plane(r, fc, Pw, wx, wy, wz, sx, sbx, snx, pmy, ppy, pmz, ppz, loy,
                            hiy, loz, hiz, loyc, hiyc, lozc, hizc, I)


@njit(cache=True)
def _prolong_plane(ec, u, Pw, pmx, ppx, pmy, ppy, pmz, ppz, loy, hiy, loz, hiz, add, i):
    A0 = pmx[i]
    A1 = ppx[i]
    for j in range(loy, hiy):
        B0 = pmy[j]
        B1 = ppy[j]
        for l in range(loz, hiz):
            C0 = pmz[l]
            C1 = ppz[l]
            v = (Pw[0, i, j, l] * ec[A0, B0, C0] + Pw[1, i, j, l] * ec[A0, B0, C1]
                 + Pw[2, i, j, l] * ec[A0, B1, C0] + Pw[3, i, j, l] * ec[A0, B1, C1]
                 + Pw[4, i, j, l] * ec[A1, B0, C0] + Pw[5, i, j, l] * ec[A1, B0, C1]
                 + Pw[6, i, j, l] * ec[A1, B1, C0] + Pw[7, i, j, l] * ec[A1, B1, C1])
            if add:
                u[i, j, l] += v
            else:
                u[i, j, l] = v


@njit(cache=True, parallel=True)
def prolong(ec, u, Pw, pmx, ppx, pmy, ppy, pmz, ppz, lox, hix, loy, hiy, loz, hiz, add,
            par) -> None:
    """``u += P ec`` (``add = 1``) or ``u = P ec`` on the fine unknowns."""
    if par:
        for i in prange(lox, hix):
            _prolong_plane(ec, u, Pw, pmx, ppx, pmy, ppy, pmz, ppz, loy, hiy, loz, hiz,
                           add, i)
    else:
        for i in range(lox, hix):
            _prolong_plane(ec, u, Pw, pmx, ppx, pmy, ppy, pmz, ppz, loy, hiy, loz, hiz,
                           add, i)


# --- set-up: operator-dependent interpolation and the Galerkin product --------

@njit(cache=True, inline="always")
def _step(i, d, im, ip):
    if d < 0:
        return im[i]
    if d > 0:
        return ip[i]
    return i


@njit(cache=True)
def interp_weights(S, off, kx, ky, kz, imx, ipx, imy, ipy, imz, ipz, lox, hix, loy,
                   hiy, loz, hiz, Pw) -> None:
    """Operator-dependent interpolation weights ``Pw`` (``galerkin`` notes): C
    nodes, then nodes with one, two and three F axes, each from the stencil
    collapsed along its C axes over the neighbours already done."""
    ns = S.shape[0]
    Pw[:] = 0.0
    coll = np.zeros(27)
    for nf in range(4):
        for i in range(lox, hix):
            fx = kx[i]
            for j in range(loy, hiy):
                fy = ky[j]
                for l in range(loz, hiz):
                    fz = kz[l]
                    if fx + fy + fz != nf:
                        continue
                    if nf == 0:
                        Pw[0, i, j, l] = 1.0
                        continue
                    coll[:] = 0.0
                    for s in range(ns):
                        r = ((off[s, 0] * fx + 1) * 9 + (off[s, 1] * fy + 1) * 3
                             + off[s, 2] * fz + 1)
                        coll[r] += S[s, i, j, l]
                    c0 = coll[13]
                    absum = 0.0
                    for r in range(27):
                        if r != 13:
                            absum += abs(coll[r])
                    if absum == 0.0:
                        continue
                    if not c0 < -1e-12 * absum:
                        c0 = -absum
                    for r in range(27):
                        if r == 13 or coll[r] == 0.0:
                            continue
                        rx = r // 9 - 1
                        ry = (r // 3) % 3 - 1
                        rz = r % 3 - 1
                        fac = -coll[r] / c0
                        a = _step(i, rx, imx, ipx)
                        b = _step(j, ry, imy, ipy)
                        c = _step(l, rz, imz, ipz)
                        for corner in range(8):
                            bx = corner >> 2
                            by = (corner >> 1) & 1
                            bz = corner & 1
                            if (bx and not fx) or (by and not fy) or (bz and not fz):
                                continue
                            # along an axis with r != 0 the neighbour is the C
                            # node on the parent r points to (its bit 0)
                            if (rx < 0 and bx) or (rx > 0 and not bx):
                                continue
                            if (ry < 0 and by) or (ry > 0 and not by):
                                continue
                            if (rz < 0 and bz) or (rz > 0 and not bz):
                                continue
                            nb = ((bx if rx == 0 else 0) * 4 + (by if ry == 0 else 0) * 2
                                  + (bz if rz == 0 else 0))
                            Pw[corner, i, j, l] += fac * Pw[nb, a, b, c]


@njit(cache=True)
def _ap_plane(S, off, Pw, nbx, relx, nby, rely, nbz, relz, loy, hiy, loz, hiz, i,
              B) -> None:
    """``B[j, l, r]``: row ``p = (i, j, l)`` of ``A P`` on the 3x3x3 coarse nodes
    around p's "-" parents, ``r = (dx+1)*9 + (dy+1)*3 + dz+1`` (the 2-d notes:
    all eight corner weights of a neighbour, those of missing parents zero)."""
    ns = S.shape[0]
    for j in range(loy, hiy):
        for l in range(loz, hiz):
            b = B[j, l]
            for r in range(27):
                b[r] = 0.0
            for s in range(ns):
                av = S[s, i, j, l]
                if av == 0.0:
                    continue
                ox = off[s, 0] + 1
                oy = off[s, 1] + 1
                oz = off[s, 2] + 1
                qx = nbx[i, ox]
                qy = nby[j, oy]
                qz = nbz[l, oz]
                for kx in range(2):
                    rx = relx[i, ox, kx] * 9
                    for ky in range(2):
                        rxy = rx + rely[j, oy, ky] * 3
                        kxy = kx * 4 + ky * 2
                        b[rxy + relz[l, oz, 0]] += av * Pw[kxy, qx, qy, qz]
                        b[rxy + relz[l, oz, 1]] += av * Pw[kxy + 1, qx, qy, qz]


def _galerkin_py(S, off, Pw, sx, sbx, snx, sy, sby, sny, sz, sbz, snz, nbx, relx, nby,
                 rely, nbz, relz, loy, hiy, loz, hiz, loxc, hixc, loyc, hiyc, lozc, hizc,
                 nchunk, Sc):
    rows = hixc - loxc
    ny = S.shape[2]
    nz = S.shape[3]
    for c in prange(nchunk):
        B = np.empty((4, ny, nz, 27))  # A P by fine plane, as in the 2-d kernel
        tag = np.full(4, -1, dtype=np.int64)
        for I in range(loxc + (rows * c) // nchunk, loxc + (rows * (c + 1)) // nchunk):
            for a in range(snx[I]):
                i = sx[I, a]
                bx = sbx[I, a]
                slot = i % 4
                if tag[slot] != i:
                    _ap_plane(S, off, Pw, nbx, relx, nby, rely, nbz, relz, loy, hiy, loz,
                              hiz, i, B[slot])
                    tag[slot] = i
                Bi = B[slot]
                for J in range(loyc, hiyc):
                    for b in range(sny[J]):
                        j = sy[J, b]
                        by = sby[J, b]
                        for L in range(lozc, hizc):
                            for cc in range(snz[L]):
                                l = sz[L, cc]
                                bz = sbz[L, cc]
                                w = Pw[bx * 4 + by * 2 + bz, i, j, l]
                                if w == 0.0:
                                    continue
                                b = Bi[j, l]
                                for rx in range(bx, 3):
                                    for ry in range(by, 3):
                                        t = (rx - bx) * 9 + (ry - by) * 3 - bz
                                        u = rx * 9 + ry * 3
                                        for rz in range(bz, 3):
                                            Sc[t + rz, I, J, L] += w * b[u + rz]


galerkin_par = njit(cache=True, parallel=True)(_galerkin_py)
galerkin_ser = twin(_galerkin_py, "_serial", cache=True)


# Serial twins (their own cache names: compile_cache.twin) for the calls with
# ``par`` false: a serial call of the parallel dispatcher still pays the
# compile time of its parallel regions, about 1 s each.
gs27_serial = serial_twin(gs27)
residual27_serial = serial_twin(residual27)
jacobi_update_serial = serial_twin(jacobi_update)
restrict_serial = serial_twin(restrict)
prolong_serial = serial_twin(prolong)
