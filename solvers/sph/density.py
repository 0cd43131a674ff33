"""Smoothing lengths and density sums (gather, over the Verlet pair list).

Each particle's h solves the implicit condition

    rho_i(h_i) * h_i**dim = m_i * eta**dim,    i.e.  h_i = eta (m_i / rho_i)^(1/dim),

by Newton-Raphson on ``F(h) = rho(h) - m eta^dim / h^dim`` inside a bracket
that is kept up to date, with bisection whenever a Newton step leaves it.
The iteration stops when the Newton correction is below ``tol * h``; the
returned density, its h-derivative and the grad-h factor are those evaluated
*at* the returned h (so they are mutually consistent to round-off).

The same pass returns the weighted sum ``y_i = sum_j x_j W(r_ij, h_i)`` that
pressure-based formulations smooth, and, when asked, the SPH estimates of
div v and |curl v| for the Balsara switch.

One pass per step (``extrapolate=True``, the stepper's steps): the first
evaluation, at the predicted h_0, also sums the second h-derivatives of rho
and y, the first h-derivatives of div v and curl v, and the squared distance
of the nearest neighbour to the support edge. Newton on that quadratic model
gives the root h_1 = h_0 + Delta. When ``|Delta| <= sqrt(tol) h_0``, no
neighbour crosses the support edge between h_0 and h_1 and h_1 is within
the list, the sums are extrapolated to h_1 (rho, y to second order, their
h-derivatives and div/curl to first order) and the particle is done after one
evaluation: the condition then holds to O((Delta/h)^3), better than ``tol``,
and the extrapolated d rho/dh differs from the sum at h_1 by O(tol). Every
other particle continues with the Newton-bisection iteration from h_0,
whose first evaluation it already has, and returns exact sums as before.
``extrapolate=False`` (initialisation, ``finalise``) always iterates, so
reported states are exact sums at their h.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from solvers.sph.kernels import inverse_power, kernel_support, kernel_table, kernel_w_dw
from solvers.sph.neighbours import half_periods, longest_row, separation, wrap
from solvers.sph.parallel import over_ranges

H_OK = 0
H_NOT_CONVERGED = 1
H_BEYOND_LIST = 2  # the root lies beyond the radius the pair list covers
H_FIXED = 3  # boundary particle: h and state are frozen
H_EXTRAPOLATED = 4  # internal: accepted from the extrapolation (reported as H_OK)

# Rows per parallel task: each task allocates its row scratch once.
ROWS_PER_CHUNK = 256


@njit(cache=True)
def _velocity_derivatives(i, h, rho, pos, vel, mass, offsets, neigh, kid, dim, box_len,
                          periodic):
    """SPH estimates (div v_i, |curl v_i|) at smoothing length ``h``."""
    support = kernel_support(kid)
    hinv = 1.0 / h
    g0 = inverse_power(hinv, dim) * hinv
    rmax2 = (support * h) ** 2
    div = 0.0
    cx = 0.0
    cy = 0.0
    cz = 0.0
    for k in range(offsets[i], offsets[i + 1]):
        j = np.uint64(neigh[k])  # as the pair-list scan: separation compiles once
        dx, dy, dz, r2 = separation(pos, i, pos, j, box_len, periodic)
        if r2 >= rmax2 or r2 == 0.0:
            continue
        r = np.sqrt(r2)
        _, dw = kernel_w_dw(kid, dim, r * hinv)
        g = mass[j] * dw * g0 / r  # m_j |grad W| / r, with grad_i W along r_ij
        vx = vel[i, 0] - vel[j, 0]
        vy = vel[i, 1] - vel[j, 1]
        vz = vel[i, 2] - vel[j, 2]
        div += g * (vx * dx + vy * dy + vz * dz)
        cx += g * (vy * dz - vz * dy)
        cy += g * (vz * dx - vx * dz)
        cz += g * (vx * dy - vy * dx)
    return -div / rho, np.sqrt(cx * cx + cy * cy + cz * cz) / rho


# Inlined in numba IR at its one call site: as a call, its 22 arguments cost
# about 85 ns per particle (the density pass 575 -> 490 ns per particle, 2-d
# cubic 65k; compile 0.5 s shorter, the body is typed once either way).
@njit(cache=True, error_model="numpy", inline="always")
def _model_sums(i, h, pos, vel, mass, xw, offsets, neigh, kid, dim, box_len, periodic,
                want_extras, scratch_j, sq, sr, sx, sy, sz, sw, sdw, sd2w):
    """Sums of ``i`` at ``h`` with their h-derivatives, for the extrapolation.

    Returns a tuple: rho, rho', rho'', y, y', y'', count, edge gap (the least
    |r^2 - (support h)^2| over the row, in units of (support h)^2), and the
    velocity sums D, D', Cx, Cx', Cy, Cy', Cz, Cz' (zero unless
    ``want_extras``; div v = -D / rho, |curl v| = |C| / rho). The Newton
    iteration takes rho, rho', y, y' and the count from the same sums.

    The row is done in three passes over the ``scratch_j`` and ``s*`` buffers
    (at least as long as the row): the geometry of every entry, compacted to
    those inside the support; the kernel at all of them in one vectorised
    call (:func:`~solvers.sph.kernels.kernel_table`); then the sums.
    """
    support = kernel_support(kid)
    hinv = 1.0 / h
    hd = inverse_power(hinv, dim)
    rmax2 = (support * h) ** 2
    lx, ly, lz = box_len[0], box_len[1], box_len[2]
    half_x, half_y, half_z = half_periods(box_len, periodic)
    xi, yi, zi = pos[i, 0], pos[i, 1], pos[i, 2]
    gap = np.inf
    inside = np.int64(0)  # not the literal 0: kernel_table then compiles once
    for k in range(offsets[i], offsets[i + 1]):
        j = np.uint64(neigh[k])  # unsigned: numba skips its negative-index test
        dx = wrap(xi - pos[j, 0], lx, half_x)
        dy = wrap(yi - pos[j, 1], ly, half_y)
        dz = wrap(zi - pos[j, 2], lz, half_z)
        r2 = dx * dx + dy * dy + dz * dz
        gap = min(gap, abs(r2 - rmax2))
        r = np.sqrt(r2)
        # Written always, kept only when inside: no branch on the distance.
        scratch_j[inside] = j
        sr[inside] = r
        sq[inside] = r * hinv
        sx[inside] = dx
        sy[inside] = dy
        sz[inside] = dz
        inside += r2 < rmax2
    kernel_table(kid, dim, sq, inside, sw, sdw, sd2w)
    w0, _ = kernel_w_dw(kid, dim, 0.0)
    rho = mass[i] * w0 * hd
    drho = -dim * mass[i] * w0 * hd * hinv
    d2rho = dim * (dim + 1) * mass[i] * w0 * hd * hinv * hinv
    y = xw[i] * w0 * hd
    d_y = -dim * xw[i] * w0 * hd * hinv
    d2y = dim * (dim + 1) * xw[i] * w0 * hd * hinv * hinv
    for m in range(inside):
        j = scratch_j[m]
        q = sq[m]
        w = sw[m]
        dw = sdw[m]
        wh = w * hd
        dwdh = -(dim * w + q * dw) * hd * hinv
        d2wdh2 = ((dim * (dim + 1) * w + 2 * (dim + 1) * q * dw + q * q * sd2w[m])
                  * hd * hinv * hinv)
        rho += mass[j] * wh
        drho += mass[j] * dwdh
        d2rho += mass[j] * d2wdh2
        y += xw[j] * wh
        d_y += xw[j] * dwdh
        d2y += xw[j] * d2wdh2
    dv = ddv = cx = dcx = cy = dcy = cz = dcz = 0.0
    if want_extras:
        g0 = hd * hinv
        vxi, vyi, vzi = vel[i, 0], vel[i, 1], vel[i, 2]
        for m in range(inside):
            r = sr[m]
            if r == 0.0:
                continue
            j = scratch_j[m]
            q = sq[m]
            dw = sdw[m]
            dx, dy, dz = sx[m], sy[m], sz[m]
            mr = mass[j] * g0 / r
            g = mr * dw
            dg = -mr * ((dim + 1) * dw + q * sd2w[m]) * hinv
            vx = vxi - vel[j, 0]
            vy = vyi - vel[j, 1]
            vz = vzi - vel[j, 2]
            vr = vx * dx + vy * dy + vz * dz
            dv += g * vr
            ddv += dg * vr
            px = vy * dz - vz * dy
            py = vz * dx - vx * dz
            pz = vx * dy - vy * dx
            cx += g * px
            dcx += dg * px
            cy += g * py
            dcy += dg * py
            cz += g * pz
            dcz += dg * pz
    return (rho, drho, d2rho, y, d_y, d2y, 1.0 + inside, gap / rmax2,
            dv, ddv, cx, dcx, cy, dcy, cz, dcz)


@njit(cache=True)
def _model_root(h0, s0, s1, s2, target, dim):
    """Root h_0 + Delta of rho(h) - target / h^dim on the quadratic model of rho.

    Returns (Delta, converged); a few Newton steps from Delta = 0 (the model
    is smooth and Delta small where it is used).
    """
    delta = 0.0
    step = 0.0
    for _ in range(6):
        hh = h0 + delta
        hd = 1.0 / inverse_power(1.0 / hh, dim)
        f = s0 + delta * (s1 + 0.5 * s2 * delta) - target / hd
        df = s1 + s2 * delta + dim * target / (hd * hh)
        if not df > 0.0:
            return 0.0, False
        step = f / df
        delta -= step
        if abs(step) <= 1e-15 * h0:
            return delta, True
    return delta, abs(step) <= 1e-12 * h0


def solve_density(pos, vel, mass, xw, h, h_cap, frozen, offsets, neigh, kid, dim,
                  eta, box_lo, box_hi, periodic, tol, maxiter, want_extras, extrapolate,
                  rho, drho_dh, y, dy_dh, divv, curlv, nngb, hstatus,
                  iterations) -> tuple[int, int]:
    """Solve for h_i and fill the density sums of every non-frozen particle.

    Parameters
    ----------
    h : ndarray
        Initial guesses on entry, solutions on exit.
    h_cap : ndarray
        Largest h whose kernel support the pair list still covers.
    frozen : ndarray of bool
        Boundary particles; they are skipped (status ``H_FIXED``).
    tol : float
        Relative tolerance on the Newton correction.
    extrapolate : bool
        Accept the second-order extrapolation of the first evaluation where
        it is valid (module notes); False always iterates to exact sums.
    Other arrays are outputs (length N). ``divv`` and ``curlv`` are filled
    only when ``want_extras`` (Balsara switch or diagnostics), in one extra
    pass after the iteration. ``iterations`` receives the number of sum
    evaluations each particle needed.

    Returns
    -------
    not_converged : int
        Particles whose iteration hit ``maxiter`` (status ``H_NOT_CONVERGED``).
    beyond_list : int
        Particles whose root lies beyond ``h_cap`` (status ``H_BEYOND_LIST``);
        the caller must widen the pair list and solve again.
    """
    n_chunks = (pos.shape[0] + ROWS_PER_CHUNK - 1) // ROWS_PER_CHUNK
    parts = over_ranges(_solve_chunks, n_chunks, pos, vel, mass, xw, h, h_cap, frozen,
                        offsets, neigh, kid, dim, eta, box_lo, box_hi, periodic, tol,
                        maxiter, want_extras, extrapolate, rho, drho_dh, y, dy_dh, divv,
                        curlv, nngb, hstatus, iterations)
    return sum(p[0] for p in parts), sum(p[1] for p in parts)


@njit(cache=True, nogil=True, error_model="numpy")
def _solve_chunks(pos, vel, mass, xw, h, h_cap, frozen, offsets, neigh, kid, dim,
                  eta, box_lo, box_hi, periodic, tol, maxiter, want_extras, extrapolate,
                  rho, drho_dh, y, dy_dh, divv, curlv, nngb, hstatus, iterations,
                  c_start, c_stop) -> tuple[int, int]:
    """:func:`solve_density` on the row chunks ``c_start .. c_stop - 1``; returns
    their (not converged, beyond list) counts."""
    n = pos.shape[0]
    box_len = box_hi - box_lo
    target_c = eta ** dim
    failures = 0
    beyond = 0
    width = longest_row(offsets)
    for c in range(c_start, c_stop):
        # Row scratch for the pair passes, one set per chunk of rows.
        scratch_j = np.empty(width, dtype=np.uint64)  # unsigned: no wrap-around test
        sq, sr, sx, sy = np.empty(width), np.empty(width), np.empty(width), np.empty(width)
        sz, sw, sdw, sd2w = np.empty(width), np.empty(width), np.empty(width), np.empty(width)
        # The particle's solve stays inline here: as a function taking this many
        # arrays it was not inlined, and the call's reference counting cost
        # about as much as a short row's sums.
        for t in range(c * ROWS_PER_CHUNK, min(n, (c + 1) * ROWS_PER_CHUNK)):
            i = np.int64(t)
            if frozen[i]:
                hstatus[i] = H_FIXED
                continue
            rho_i = drho_i = y_i = dy_i = nn = 0.0
            used = 0
            hi_b = np.inf
            lo_b = 0.0
            hh = min(h[i], h_cap[i])
            status = H_NOT_CONVERGED
            target = mass[i] * target_c
            taylor_limit = np.sqrt(tol)
            for it in range(maxiter):
                model = it == 0 and extrapolate
                # One call site: the row passes are compiled (inlined) once.
                m = _model_sums(i, hh, pos, vel, mass, xw, offsets, neigh, kid, dim,
                                box_len, periodic, want_extras and model, scratch_j, sq, sr,
                                sx, sy, sz, sw, sdw, sd2w)
                rho_i, drho_i, y_i, dy_i, nn = m[0], m[1], m[3], m[4], m[6]
                if model:
                    delta, ok = _model_root(hh, m[0], m[1], m[2], target, dim)
                    h1 = hh + delta
                    # The support edge moves by ~2 |Delta|/h in r^2/(support h)^2.
                    if (ok and abs(delta) <= taylor_limit * hh and m[7] > 2.5 * abs(delta) / hh
                            and h1 <= h_cap[i]):
                        h[i] = h1
                        rho_i = m[0] + delta * (m[1] + 0.5 * m[2] * delta)
                        rho[i] = rho_i
                        drho_dh[i] = m[1] + m[2] * delta
                        y[i] = m[3] + delta * (m[4] + 0.5 * m[5] * delta)
                        dy_dh[i] = m[4] + m[5] * delta
                        nngb[i] = nn
                        iterations[i] = 1
                        if want_extras:
                            divv[i] = -(m[8] + m[9] * delta) / rho_i
                            ccx = m[10] + m[11] * delta
                            ccy = m[12] + m[13] * delta
                            ccz = m[14] + m[15] * delta
                            curlv[i] = np.sqrt(ccx * ccx + ccy * ccy + ccz * ccz) / rho_i
                        status = H_EXTRAPOLATED
                        break
                used = it + 1
                hd = 1.0 / inverse_power(1.0 / hh, dim)
                F = rho_i - target / hd
                dF = drho_i + dim * target / (hd * hh)
                if F < 0.0:
                    lo_b = hh
                else:
                    hi_b = hh
                step = F / dF if dF > 0.0 else np.inf
                if abs(step) < tol * hh:
                    status = H_OK
                    break
                # A kernel with a jump (the truncated Gaussian) can make F jump
                # across zero, so the condition has no root: once the bracket is
                # narrower than the tolerance, stop and report it unconverged.
                if hi_b - lo_b < tol * hh:
                    break
                hn = hh - step
                if not (hn > lo_b and hn < hi_b):
                    if hi_b == np.inf:
                        hn = 2.0 * hh
                    else:
                        hn = 0.5 * (lo_b + hi_b)
                if hn > h_cap[i]:
                    if hh >= h_cap[i]:
                        status = H_BEYOND_LIST
                        break
                    hn = h_cap[i]
                hh = hn
            if status == H_EXTRAPOLATED:
                hstatus[i] = H_OK
                continue
            h[i] = hh
            rho[i] = rho_i
            drho_dh[i] = drho_i
            y[i] = y_i
            dy_dh[i] = dy_i
            nngb[i] = nn
            iterations[i] = used
            if want_extras:
                divv[i], curlv[i] = _velocity_derivatives(
                    i, hh, rho_i, pos, vel, mass, offsets, neigh, kid, dim, box_len, periodic)
            hstatus[i] = status
            if status == H_NOT_CONVERGED:
                failures += 1
            elif status == H_BEYOND_LIST:
                beyond += 1
    return failures, beyond
