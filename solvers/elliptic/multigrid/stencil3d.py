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


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
def _restrict_plane(r, fc, Pw, wx, wy, wz, sx, sbx, snx, sy, sby, sny, sz, sbz, snz,
                    loyc, hiyc, lozc, hizc, I):
    for J in range(loyc, hiyc):
        for L in range(lozc, hizc):
            s = 0.0
            for a in range(snx[I]):
                i = sx[I, a]
                bx = sbx[I, a] * 4
                for b in range(sny[J]):
                    j = sy[J, b]
                    bxy = bx + sby[J, b] * 2
                    wij = wx[i] * wy[j]
                    for c in range(snz[L]):
                        l = sz[L, c]
                        s += Pw[bxy + sbz[L, c], i, j, l] * wij * wz[l] * r[i, j, l]
            fc[I, J, L] = s


@njit(cache=True, parallel=True)
def restrict(r, fc, Pw, wx, wy, wz, sx, sbx, snx, sy, sby, sny, sz, sbz, snz, loxc, hixc,
             loyc, hiyc, lozc, hizc, par) -> None:
    """``fc = P^T (w r)`` on the coarse unknowns."""
    if par:
        for I in prange(loxc, hixc):
            _restrict_plane(r, fc, Pw, wx, wy, wz, sx, sbx, snx, sy, sby, sny, sz, sbz,
                            snz, loyc, hiyc, lozc, hizc, I)
    else:
        for I in range(loxc, hixc):
            _restrict_plane(r, fc, Pw, wx, wy, wz, sx, sbx, snx, sy, sby, sny, sz, sbz,
                            snz, loyc, hiyc, lozc, hizc, I)


@njit(cache=True, inline="always")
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


def _galerkin_py(S, off, Pw, sx, sbx, snx, sy, sby, sny, sz, sbz, snz, tqx, tnx, tdx,
                 tex, tqy, tny, tdy, tey, tqz, tnz, tdz, tez, loxc, hixc, loyc, hiyc,
                 lozc, hizc, Sc):
    ns = S.shape[0]
    for I in prange(loxc, hixc):
        for J in range(loyc, hiyc):
            for L in range(lozc, hizc):
                for a in range(snx[I]):
                    px = sx[I, a]
                    bx = sbx[I, a] * 4
                    for b in range(sny[J]):
                        py = sy[J, b]
                        bxy = bx + sby[J, b] * 2
                        for c in range(snz[L]):
                            pz = sz[L, c]
                            wi = Pw[bxy + sbz[L, c], px, py, pz]
                            if wi == 0.0:
                                continue
                            for s in range(ns):
                                av = S[s, px, py, pz]
                                if av == 0.0:
                                    continue
                                av *= wi
                                ox = off[s, 0] + 1
                                oy = off[s, 1] + 1
                                oz = off[s, 2] + 1
                                qx = tqx[I, a, ox]
                                qy = tqy[J, b, oy]
                                qz = tqz[L, c, oz]
                                for kx in range(tnx[I, a, ox]):
                                    dx = tdx[I, a, ox, kx] * 9
                                    ex = tex[I, a, ox, kx] * 4
                                    for ky in range(tny[J, b, oy]):
                                        dxy = dx + tdy[J, b, oy, ky] * 3
                                        exy = ex + tey[J, b, oy, ky] * 2
                                        for kz in range(tnz[L, c, oz]):
                                            Sc[dxy + tdz[L, c, oz, kz], I, J, L] += (
                                                av * Pw[exy + tez[L, c, oz, kz], qx, qy,
                                                        qz])


galerkin_par = njit(cache=True, parallel=True)(_galerkin_py)
galerkin_ser = njit(cache=True)(_galerkin_py)
