"""2-d relaxation kernels (numba) and the compiled iteration loop.

Sweeps write per-row maxima of ``|u_new - u_old|`` (and, for Jacobi, per-row
sums of the squared residual of the old iterate, which Jacobi gives for free:
``r = D (u_old - u_new)/h^2``) so that serial and parallel runs reduce in the
same order and agree bit for bit.

Method flags: 0 Jacobi, 1 lexicographic SOR (``omega = 1`` is exactly
Gauss-Seidel), 2 red-black SOR. Rule flags: ``stopping.StoppingRule.code``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ...compile_cache import twin
from ..progress import progress
from ..stencil import active_range, nbr, st2
from .fused2d import WAVE_ROWS, _k1_point, gs_wave_k1, rb_fused_k1


def _jacobi_py(u, out, f, kf, has_k, bc, h2, rowmax, rowss):
    n = u.shape[0]
    a, b = active_range(n, bc)
    for i in prange(a, b):
        im, ip, fwi, fei = nbr(i, n, bc)
        m = 0.0
        ss = 0.0
        if bc != 0:
            for j in (0, n - 1):
                jm, jp, fwj, fej = nbr(j, n, bc)
                s, d = st2(u, kf, has_k, i, im, ip, fwi, fei, j, jm, jp, fwj, fej)
                v = (s - h2 * f[i, j]) / d
                dv = v - u[i, j]
                out[i, j] = v
                m = max(m, abs(dv))
                ss += (d * dv) ** 2
        if has_k:
            for j in range(1, n - 1):
                s, d = st2(u, kf, has_k, i, im, ip, fwi, fei, j, j - 1, j + 1, j - 1, j)
                v = (s - h2 * f[i, j]) / d
                dv = v - u[i, j]
                out[i, j] = v
                m = max(m, abs(dv))
                ss += (d * dv) ** 2
        else:  # k = 1: a pure stencil loop (vectorises), statistics after
            for j in range(1, n - 1):
                out[i, j] = (u[im, j] + u[ip, j] + u[i, j + 1] + u[i, j - 1]
                             - h2 * f[i, j]) * 0.25
            m2, s2 = row_stats(out, u, i, 1, n - 1)
            m = max(m, m2)
            ss += 16.0 * s2
        rowmax[i] = m
        rowss[i] = ss


@njit(cache=True)
def row_stats(a, b, i, j0, j1) -> tuple[float, float]:
    """(max |a - b|, sum (a - b)^2) along row ``i`` for ``j0 <= j < j1``.

    Four interleaved accumulators break the max/sum dependency chains (the
    order is fixed, so serial and parallel runs reduce identically).
    """
    m0 = m1 = m2 = m3 = 0.0
    s0 = s1 = s2 = s3 = 0.0
    j = j0
    while j + 4 <= j1:
        d0 = a[i, j] - b[i, j]
        d1 = a[i, j + 1] - b[i, j + 1]
        d2 = a[i, j + 2] - b[i, j + 2]
        d3 = a[i, j + 3] - b[i, j + 3]
        m0 = max(m0, abs(d0))
        m1 = max(m1, abs(d1))
        m2 = max(m2, abs(d2))
        m3 = max(m3, abs(d3))
        s0 += d0 * d0
        s1 += d1 * d1
        s2 += d2 * d2
        s3 += d3 * d3
        j += 4
    while j < j1:
        d0 = a[i, j] - b[i, j]
        m0 = max(m0, abs(d0))
        s0 += d0 * d0
        j += 1
    return max(max(m0, m1), max(m2, m3)), (s0 + s1) + (s2 + s3)


@njit(inline="always", cache=True)
def _relax_point(u, f, kf, has_k, h2, omega, i, im, ip, fwi, fei, j, jm, jp, fwj, fej):
    s, d = st2(u, kf, has_k, i, im, ip, fwi, fei, j, jm, jp, fwj, fej)
    old = u[i, j]
    v = (s - h2 * f[i, j]) / d
    if omega != 1.0:
        v = old + omega * (v - old)
    u[i, j] = v
    return abs(v - old)


@njit(cache=True)
def sor_lex(u, f, kf, has_k, bc, h2, omega, rowmax) -> None:
    """One lexicographic SOR sweep in place (i outer, j inner, both ascending);
    the general path (any k, any boundary). The k = 1 Dirichlet fast path is
    ``fused2d.gs_wave_k1``."""
    n = u.shape[0]
    a, b = active_range(n, bc)
    for i in range(a, b):
        im, ip, fwi, fei = nbr(i, n, bc)
        m = 0.0
        if bc != 0:
            jm, jp, fwj, fej = nbr(0, n, bc)
            m = _relax_point(u, f, kf, has_k, h2, omega, i, im, ip, fwi, fei,
                             0, jm, jp, fwj, fej)
        for j in range(1, n - 1):
            m = max(m, _relax_point(u, f, kf, has_k, h2, omega, i, im, ip, fwi, fei,
                                    j, j - 1, j + 1, j - 1, j))
        if bc != 0:
            jm, jp, fwj, fej = nbr(n - 1, n, bc)
            m = max(m, _relax_point(u, f, kf, has_k, h2, omega, i, im, ip, fwi, fei,
                                    n - 1, jm, jp, fwj, fej))
        rowmax[i] = m


def _red_black_py(u, f, kf, has_k, bc, h2, omega, rowmax):
    n = u.shape[0]
    a, b = active_range(n, bc)
    for color in range(2):
        for i in prange(a, b):
            im, ip, fwi, fei = nbr(i, n, bc)
            m = 0.0
            if bc != 0:
                for j in (0, n - 1):
                    if (i + j) % 2 == color:
                        jm, jp, fwj, fej = nbr(j, n, bc)
                        m = max(m, _relax_point(u, f, kf, has_k, h2, omega, i, im, ip,
                                                fwi, fei, j, jm, jp, fwj, fej))
            start = 2 - (i + color) % 2  # first interior j with (i + j) % 2 == color
            if has_k:
                for j in range(start, n - 1, 2):
                    m = max(m, _relax_point(u, f, kf, has_k, h2, omega, i, im, ip, fwi,
                                            fei, j, j - 1, j + 1, j - 1, j))
            else:
                for j in range(start, n - 1, 2):
                    m = max(m, _k1_point(u, f, h2, omega, i, j, im, ip))
            rowmax[i] = max(rowmax[i], m)


def _resnorm_sq_py(u, f, kf, has_k, bc, h, rowss):
    n = u.shape[0]
    ih2 = 1.0 / (h * h)
    a, b = active_range(n, bc)
    for i in prange(a, b):
        im, ip, fwi, fei = nbr(i, n, bc)
        ss = 0.0
        if bc != 0:
            for j in (0, n - 1):
                jm, jp, fwj, fej = nbr(j, n, bc)
                s, d = st2(u, kf, has_k, i, im, ip, fwi, fei, j, jm, jp, fwj, fej)
                ss += (f[i, j] - (s - d * u[i, j]) * ih2) ** 2
        for j in range(1, n - 1):
            s, d = st2(u, kf, has_k, i, im, ip, fwi, fei, j, j - 1, j + 1, j - 1, j)
            ss += (f[i, j] - (s - d * u[i, j]) * ih2) ** 2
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
    """Run sweeps until the rule is met or ``maxiter``; see module docstring.

    ``hist[k]`` receives ``||r(u_k)||`` for ``k < iterations``. Returns
    ``(iterations, status, in_work)``: status 1 rule met, 0 maxiter reached,
    ``10 + code`` when ``stopping.progress`` (arguments ``ring`` ..
    ``minred``, see ``stopping.Monitor.kernel_args``) stopped the run;
    ``in_work`` tells that the final Jacobi iterate lies in ``work``.
    Serial k = 1 Dirichlet GS/SOR/red-black sweeps compute the residual of the
    new iterate in the same pass (``fused2d``); elsewhere it takes an
    extra pass. Jacobi's residual of the old iterate comes free.
    """
    n = u.shape[0]
    h2 = h * h
    ih2 = 1.0 / h2
    rowmax = np.zeros(n)
    rowss = np.zeros(n)
    cur, nxt = u, work
    it = np.int64(0)  # not the literal 0: progress() then compiles once
    status = 0
    # GS/SOR are serial anyway; red-black fuses only on the serial path
    fused = bc == 0 and not has_k and n - 2 >= WAVE_ROWS and (method == 1 or not par)
    if par:
        resnorm_sq_par(cur, f, kf, has_k, bc, h, rowss)
    else:
        resnorm_sq_ser(cur, f, kf, has_k, bc, h, rowss)
    rk = math.sqrt(rowss.sum())
    while True:
        if rule == 1 and (rk < thr or rk == 0.0):
            status = 1
            break
        hist[it] = rk
        if it >= maxiter:
            status = 1 if rule == 2 else 0
            break
        rowmax[:] = 0.0
        if method == 0:
            if par:
                jacobi_par(cur, nxt, f, kf, has_k, bc, h2, rowmax, rowss)
            else:
                jacobi_ser(cur, nxt, f, kf, has_k, bc, h2, rowmax, rowss)
            hist[it] = math.sqrt(rowss.sum()) * ih2  # residual of the old iterate
            cur, nxt = nxt, cur
        elif fused:
            if method == 1:
                gs_wave_k1(cur, f, h2, omega, ih2, rowmax, rowss)
            else:
                rb_fused_k1(cur, f, h2, omega, ih2, rowmax, rowss)
        else:
            if method == 1:
                sor_lex(cur, f, kf, has_k, bc, h2, omega, rowmax)
            elif par:
                red_black_par(cur, f, kf, has_k, bc, h2, omega, rowmax)
            else:
                red_black_ser(cur, f, kf, has_k, bc, h2, omega, rowmax)
        it += 1
        if method != 0 and not fused:
            if par:
                resnorm_sq_par(cur, f, kf, has_k, bc, h, rowss)
            else:
                resnorm_sq_ser(cur, f, kf, has_k, bc, h, rowss)
        if method != 0 or rule == 1:
            # Jacobi: the free residual lags one sweep; the rule needs the new one
            if method == 0:
                if par:
                    resnorm_sq_par(cur, f, kf, has_k, bc, h, rowss)
                else:
                    resnorm_sq_ser(cur, f, kf, has_k, bc, h, rowss)
            rk = math.sqrt(rowss.sum())
        if rule == 0 and rowmax.max() < atol:
            status = 1
            break
        if it < maxiter and not (rule == 1 and (rk < thr or rk == 0.0)):
            latest = rk if (method != 0 or rule == 1) else hist[it - 1]
            code = progress(ring, state, it, latest, window, lag, div_limit, mthr,
                            maxiter, watch, minred)
            if code != 0:
                status = 10 + code
                break
    return it, status, method == 0 and it % 2 == 1


# The loop for serial runs: the same source with every parallel kernel name
# bound to its serial twin, so that a serial run never compiles a parallel
# region (about 1 s of compile time each).
relax_loop_serial = twin(relax_loop.py_func, "_serial", cache=True,
                         replace={"jacobi_par": jacobi_ser, "red_black_par": red_black_ser,
                                  "resnorm_sq_par": resnorm_sq_ser})
