"""3-d relaxation kernels (numba) and the compiled iteration loop.

Same structure, flags and guarantees as ``relaxation.kernels2d`` (see there), on the
7-point stencil; the innermost axis (``l``) runs over affine indices.
"""

# ruff: noqa: E741 - index names follow the notation (i, j, l)

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ...compile_cache import twin
from ..progress import progress
from ..stencil import active_range, nbr, st3


@njit(cache=True)
def _point(u, kf, has_k, i, im, ip, fwi, fei, j, jm, jp, fwj, fej, l, n, bc):
    if l == 0 or l == n - 1:
        lm, lp, fwl, fel = nbr(l, n, bc)
    else:
        lm, lp, fwl, fel = l - 1, l + 1, l - 1, l
    return st3(u, kf, has_k, i, im, ip, fwi, fei, j, jm, jp, fwj, fej,
               l, lm, lp, fwl, fel)


def _jacobi_py(u, out, f, kf, has_k, bc, h2, rowmax, rowss):
    n = u.shape[0]
    a, b = active_range(n, bc)
    for i in prange(a, b):
        im, ip, fwi, fei = nbr(i, n, bc)
        m = 0.0
        ss = 0.0
        for j in range(a, b):
            jm, jp, fwj, fej = nbr(j, n, bc)
            for l in range(a, b):
                s, d = _point(u, kf, has_k, i, im, ip, fwi, fei, j, jm, jp, fwj, fej,
                              l, n, bc)
                v = (s - h2 * f[i, j, l]) / d
                dv = v - u[i, j, l]
                out[i, j, l] = v
                m = max(m, abs(dv))
                ss += (d * dv) ** 2
        rowmax[i] = m
        rowss[i] = ss


@njit(cache=True)
def _relax_point(u, f, kf, has_k, h2, omega, i, im, ip, fwi, fei, j, jm, jp, fwj,
                 fej, l, n, bc):
    s, d = _point(u, kf, has_k, i, im, ip, fwi, fei, j, jm, jp, fwj, fej, l, n, bc)
    old = u[i, j, l]
    v = (s - h2 * f[i, j, l]) / d
    if omega != 1.0:
        v = old + omega * (v - old)
    u[i, j, l] = v
    return abs(v - old)


@njit(cache=True)
def sor_lex(u, f, kf, has_k, bc, h2, omega, rowmax) -> None:
    """One lexicographic SOR sweep in place (i, j, l ascending)."""
    n = u.shape[0]
    a, b = active_range(n, bc)
    for i in range(a, b):
        im, ip, fwi, fei = nbr(i, n, bc)
        m = 0.0
        for j in range(a, b):
            jm, jp, fwj, fej = nbr(j, n, bc)
            for l in range(a, b):
                m = max(m, _relax_point(u, f, kf, has_k, h2, omega, i, im, ip, fwi,
                                        fei, j, jm, jp, fwj, fej, l, n, bc))
        rowmax[i] = m


def _red_black_py(u, f, kf, has_k, bc, h2, omega, rowmax):
    n = u.shape[0]
    a, b = active_range(n, bc)
    for color in range(2):
        for i in prange(a, b):
            im, ip, fwi, fei = nbr(i, n, bc)
            m = 0.0
            for j in range(a, b):
                jm, jp, fwj, fej = nbr(j, n, bc)
                start = (i + j + color) % 2
                if start < a:
                    start += 2
                for l in range(start, b, 2):
                    m = max(m, _relax_point(u, f, kf, has_k, h2, omega, i, im, ip,
                                            fwi, fei, j, jm, jp, fwj, fej, l, n, bc))
            rowmax[i] = max(rowmax[i], m)


def _resnorm_sq_py(u, f, kf, has_k, bc, h, rowss):
    n = u.shape[0]
    ih2 = 1.0 / (h * h)
    a, b = active_range(n, bc)
    for i in prange(a, b):
        im, ip, fwi, fei = nbr(i, n, bc)
        ss = 0.0
        for j in range(a, b):
            jm, jp, fwj, fej = nbr(j, n, bc)
            for l in range(a, b):
                s, d = _point(u, kf, has_k, i, im, ip, fwi, fei, j, jm, jp, fwj, fej,
                              l, n, bc)
                ss += (f[i, j, l] - (s - d * u[i, j, l]) * ih2) ** 2
        rowss[i] = ss


jacobi_par = njit(cache=True, parallel=True)(_jacobi_py)
jacobi_ser = twin(_jacobi_py, "_serial", cache=True)
red_black_par = njit(cache=True, parallel=True)(_red_black_py)
red_black_ser = twin(_red_black_py, "_serial", cache=True)
resnorm_sq_par = njit(cache=True, parallel=True)(_resnorm_sq_py)
resnorm_sq_ser = twin(_resnorm_sq_py, "_serial", cache=True)


@njit(cache=True)
def relax_loop(method, u, work, f, kf, has_k, bc, h, omega, rule, atol, thr,
               maxiter, hist, par, ring, state, window, lag, div_limit, mthr,
               watch, minred) -> tuple[int, int, bool]:
    """3-d twin of ``kernels2d.relax_loop`` (same arguments and returns)."""
    n = u.shape[0]
    h2 = h * h
    rowmax = np.zeros(n)
    rowss = np.zeros(n)
    cur, nxt = u, work
    it = np.int64(0)  # as in kernels2d.relax_loop
    status = 0
    rk = 0.0
    explicit_res = method != 0 or rule == 1
    while True:
        if explicit_res:
            if par:
                resnorm_sq_par(cur, f, kf, has_k, bc, h, rowss)
            else:
                resnorm_sq_ser(cur, f, kf, has_k, bc, h, rowss)
            rk = math.sqrt(rowss.sum())
            if rule == 1 and (rk < thr or rk == 0.0):
                status = 1
                break
            hist[it] = rk
        if it >= maxiter:
            status = 1 if rule == 2 else 0
            break
        if it > 0:
            latest = rk if explicit_res else hist[it - 1]
            code = progress(ring, state, it, latest, window, lag, div_limit, mthr,
                            maxiter, watch, minred)
            if code != 0:
                status = 10 + code
                break
        rowmax[:] = 0.0
        if method == 0:
            if par:
                jacobi_par(cur, nxt, f, kf, has_k, bc, h2, rowmax, rowss)
            else:
                jacobi_ser(cur, nxt, f, kf, has_k, bc, h2, rowmax, rowss)
            if not explicit_res:
                hist[it] = math.sqrt(rowss.sum()) / h2
            cur, nxt = nxt, cur
        elif method == 1:
            sor_lex(cur, f, kf, has_k, bc, h2, omega, rowmax)
        elif par:
            red_black_par(cur, f, kf, has_k, bc, h2, omega, rowmax)
        else:
            red_black_ser(cur, f, kf, has_k, bc, h2, omega, rowmax)
        it += 1
        if rule == 0 and rowmax.max() < atol:
            status = 1
            break
    return it, status, method == 0 and it % 2 == 1


# The loop for serial runs: the same source with every parallel kernel name
# bound to its serial twin, so that a serial run never compiles a parallel
# region (about 1 s of compile time each).
relax_loop_serial = twin(relax_loop.py_func, "_serial", cache=True,
                         replace={"jacobi_par": jacobi_ser, "red_black_par": red_black_ser,
                                  "resnorm_sq_par": resnorm_sq_ser})
