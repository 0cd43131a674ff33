"""Numba cycle kernels for 2-d Galerkin levels: 9-point stencils, P and P^T.

A level stores its operator as ``S[s, i, j]`` with offset
``(s // 3 - 1, s % 3 - 1)`` (:func:`galerkin.full_offsets`), per-axis
neighbour maps ``imx, ipx, imy, ipy`` (periodic wrap, clamped elsewhere) and
unknown ranges ``lox .. hix-1``, ``loy .. hiy-1``; the arrays may be
rectangular (semicoarsened levels). ``par = 1`` runs the outer loop on all
numba threads with the same result as ``par = 0``.

Smoothing is four-colour Gauss-Seidel (colours ``(i % 2, j % 2)``: a 9-point
stencil couples no two nodes of one colour, so each colour is a block of
independent updates), the two colours of a row fused into one pass over it.
The reverse sweep visits the nodes in exactly the reverse order, so that a
reverse sweep is the adjoint of a forward sweep even where a periodic seam of
odd length joins two nodes of one colour (those grids run serially).

Transfers (``Pw[c, i, j]``, corner ``c = bx*2 + by``; see
:mod:`solvers.elliptic.multigrid.galerkin`): :func:`prolong` adds (or writes)
``P e`` on the fine unknowns; :func:`restrict` writes ``P^T (w r)`` on the
coarse unknowns, ``w = wx[i] wy[j]`` (the Neumann cell weights on level 0,
ones elsewhere).
"""

# ruff: noqa: E741 - index names follow the notation: fine (i, j), coarse (I, J)

import numpy as np
from numba import njit, prange

from ...compile_cache import serial_twin, twin


@njit(cache=True, inline="always")
def _nbsum(u, S, i, j, a, b, c, d):
    return (S[0, i, j] * u[a, c] + S[1, i, j] * u[a, j] + S[2, i, j] * u[a, d]
            + S[3, i, j] * u[i, c] + S[5, i, j] * u[i, d]
            + S[6, i, j] * u[b, c] + S[7, i, j] * u[b, j] + S[8, i, j] * u[b, d])


# Called, not inlined at numba level: six call sites in _gs_row made it cost
# about 10 s of compile per specialisation; gs9 then takes 0.95-1.05x its time.
@njit(cache=True)
def _gs_point(u, f, S, i, j, a, b, imy, ipy):
    if imy is None:  # Dirichlet: the y maps are j -/+ 1 (compiled apart)
        u[i, j] = (f[i, j] - _nbsum(u, S, i, j, a, b, j - 1, j + 1)) / S[4, i, j]
    else:
        u[i, j] = (f[i, j] - _nbsum(u, S, i, j, a, b, imy[j], ipy[j])) / S[4, i, j]


@njit(cache=True)
def _gs_row(u, f, S, imx, ipx, imy, ipy, loy, hiy, i, reverse):
    """Colour (i%2, 0) then (i%2, 1) of row i in one pass (reverse: the exact
    reverse order): an odd node follows once both even neighbours are new."""
    a = imx[i]
    b = ipx[i]
    ev = loy + loy % 2  # first even j
    od = loy + 1 - loy % 2  # first odd j
    if not reverse:
        j = ev
        while j < hiy:
            _gs_point(u, f, S, i, j, a, b, imy, ipy)
            if j - 1 >= od:
                _gs_point(u, f, S, i, j - 1, a, b, imy, ipy)
            j += 2
        j -= 1  # the odd nodes after the last even one
        while j < hiy:
            if j >= od:
                _gs_point(u, f, S, i, j, a, b, imy, ipy)
            j += 2
    else:
        last_odd = hiy - 1 if (hiy - 1) % 2 else hiy - 2
        last_even = hiy - 1 if (hiy - 1) % 2 == 0 else hiy - 2
        j = last_odd
        while j > last_even:  # odd nodes beyond the last even one, reversed
            _gs_point(u, f, S, i, j, a, b, imy, ipy)
            j -= 2
        j = last_even
        while j >= ev:
            if j - 1 >= od:
                _gs_point(u, f, S, i, j - 1, a, b, imy, ipy)
            _gs_point(u, f, S, i, j, a, b, imy, ipy)
            j -= 2


@njit(cache=True, parallel=True)
def gs9(u, f, S, imx, ipx, imy, ipy, lox, hix, loy, hiy, reverse, par, sweeps) -> None:
    """``sweeps`` four-colour Gauss-Seidel sweeps, each in the colour order
    (0,0), (0,1), (1,0), (1,1) of ``(i % 2, j % 2)`` (forward), or its exact
    reverse.

    The two colours of a row are done in one pass over it (even rows, then
    odd rows), which is the same sequence of updates, with half the memory
    traffic of four colour passes.
    """
    # Unknowns away from both ends of y (Dirichlet, loy = 1): the maps there
    # are j -/+ 1, and the rows compiled for None maps do not load them; the
    # literal 1 lets numba prove j - 1 >= 0 (no wrap-around test).
    direct = loy == 1 and hiy <= u.shape[1] - 1
    for _ in range(sweeps):
        for c in range(2):
            ci = 1 - c if reverse else c
            first = lox + (ci - lox) % 2
            rows = (hix - first + 1) // 2
            if par:
                for t in prange(rows):
                    if direct:
                        _gs_row(u, f, S, imx, ipx, None, None, 1, hiy, first + 2 * t,
                                reverse)
                    else:
                        _gs_row(u, f, S, imx, ipx, imy, ipy, loy, hiy, first + 2 * t,
                                reverse)
            else:
                for t in range(rows):
                    tt = rows - 1 - t if reverse else t
                    if direct:
                        _gs_row(u, f, S, imx, ipx, None, None, 1, hiy, first + 2 * tt,
                                reverse)
                    else:
                        _gs_row(u, f, S, imx, ipx, imy, ipy, loy, hiy, first + 2 * tt,
                                reverse)


@njit(cache=True)
def _res_row(u, f, r, S, imx, ipx, imy, ipy, loy, hiy, i):
    a = imx[i]
    b = ipx[i]
    s2 = 0.0
    for j in range(loy, hiy):
        if imy is None:  # as in _gs_point
            nb = _nbsum(u, S, i, j, a, b, j - 1, j + 1)
        else:
            nb = _nbsum(u, S, i, j, a, b, imy[j], ipy[j])
        v = f[i, j] - S[4, i, j] * u[i, j] - nb
        r[i, j] = v
        s2 += v * v
    return s2


@njit(cache=True, parallel=True)
def residual9(u, f, r, S, imx, ipx, imy, ipy, lox, hix, loy, hiy, par) -> float:
    """``r = f - A u`` on the unknowns (other entries untouched); returns ``||r||^2``."""
    total = 0.0
    direct = loy == 1 and hiy <= u.shape[1] - 1  # as in gs9
    if par:
        acc = np.empty(u.shape[0])
        for i in prange(lox, hix):
            if direct:
                acc[i] = _res_row(u, f, r, S, imx, ipx, None, None, 1, hiy, i)
            else:
                acc[i] = _res_row(u, f, r, S, imx, ipx, imy, ipy, loy, hiy, i)
        for i in range(lox, hix):
            total += acc[i]
    else:
        for i in range(lox, hix):
            if direct:
                total += _res_row(u, f, r, S, imx, ipx, None, None, 1, hiy, i)
            else:
                total += _res_row(u, f, r, S, imx, ipx, imy, ipy, loy, hiy, i)
    return total


@njit(cache=True)
def _jac_row(u, r, dinv, omega, loy, hiy, i):
    for j in range(loy, hiy):
        u[i, j] += omega * dinv[i, j] * r[i, j]


@njit(cache=True, parallel=True)
def jacobi_update(u, r, dinv, omega, lox, hix, loy, hiy, par) -> None:
    """Damped Jacobi from a computed residual: ``u += omega r / diag``."""
    if par:
        for i in prange(lox, hix):
            _jac_row(u, r, dinv, omega, loy, hiy, i)
    else:
        for i in range(lox, hix):
            _jac_row(u, r, dinv, omega, loy, hiy, i)


@njit(cache=True)
def _restrict_row(r, fc, Pw, wx, wy, supx, supbx, supnx, pmy, ppy, loy, hiy, loyc, hiyc,
                  I):
    for J in range(loyc, hiyc):
        fc[I, J] = 0.0
    for a in range(supnx[I]):
        i = supx[I, a]
        c = supbx[I, a] * 2
        wi = wx[i]
        # Each fine node of the row adds to its two y-parents (one, twice, for
        # a C node: its second weight is zero); the coarse nodes beyond the
        # unknowns get zero weights (galerkin.zero_outside).
        for j in range(loy, hiy):
            v = wi * wy[j] * r[i, j]
            fc[I, pmy[j]] += Pw[c, i, j] * v
            fc[I, ppy[j]] += Pw[c + 1, i, j] * v


@njit(cache=True, parallel=True)
def restrict(r, fc, Pw, wx, wy, supx, supbx, supnx, pmy, ppy, loy, hiy, loxc, hixc, loyc,
             hiyc, par) -> None:
    """``fc = P^T (w r)`` on the coarse unknowns (module notes); ``loy .. hiy-1``
    are the fine unknowns along y."""
    if par:
        for I in prange(loxc, hixc):
            _restrict_row(r, fc, Pw, wx, wy, supx, supbx, supnx, pmy, ppy, loy, hiy,
                          loyc, hiyc, I)
    else:
        for I in range(loxc, hixc):
            _restrict_row(r, fc, Pw, wx, wy, supx, supbx, supnx, pmy, ppy, loy, hiy,
                          loyc, hiyc, I)


@njit(cache=True)
def _prolong_row(ec, u, Pw, pmx, ppx, pmy, ppy, loy, hiy, add, i):
    A = pmx[i]
    B = ppx[i]
    for j in range(loy, hiy):
        C = pmy[j]
        D = ppy[j]
        v = (Pw[0, i, j] * ec[A, C] + Pw[1, i, j] * ec[A, D]
             + Pw[2, i, j] * ec[B, C] + Pw[3, i, j] * ec[B, D])
        if add:
            u[i, j] += v
        else:
            u[i, j] = v


@njit(cache=True, parallel=True)
def prolong(ec, u, Pw, pmx, ppx, pmy, ppy, lox, hix, loy, hiy, add, par) -> None:
    """``u += P ec`` (``add = 1``) or ``u = P ec`` on the fine unknowns."""
    if par:
        for i in prange(lox, hix):
            _prolong_row(ec, u, Pw, pmx, ppx, pmy, ppy, loy, hiy, add, i)
    else:
        for i in range(lox, hix):
            _prolong_row(ec, u, Pw, pmx, ppx, pmy, ppy, loy, hiy, add, i)


# --- set-up: operator-dependent interpolation and the Galerkin product --------

@njit(cache=True)
def interp_weights(S, off, centre, kx, ky, imx, ipx, imy, ipy, lox, hix, loy, hiy,
                   Pw) -> None:
    """Operator-dependent interpolation weights ``Pw`` (``galerkin`` notes).

    ``S`` (ns, nx, ny) with offsets ``off`` (ns, 3) and centre entry ``centre``;
    ``kx``, ``ky`` the C/F kinds. Edges (one F axis) take the collapsed stencil,
    cell centres (two F axes) the full one over the interpolated edges.
    """
    ns = S.shape[0]
    Pw[:] = 0.0
    for i in range(lox, hix):
        fx = kx[i]
        for j in range(loy, hiy):
            fy = ky[j]
            if fx == 0 and fy == 0:
                Pw[0, i, j] = 1.0
            elif fx + fy == 1:
                lo = 0.0
                hi = 0.0
                c0 = 0.0
                for s in range(ns):
                    o = off[s, 0] if fx else off[s, 1]
                    v = S[s, i, j]
                    if o < 0:
                        lo += v
                    elif o > 0:
                        hi += v
                    else:
                        c0 += v
                absum = abs(lo) + abs(hi)
                if absum == 0.0:
                    continue
                if not c0 < -1e-12 * absum:  # guard a collapsed centre of the wrong sign
                    c0 = -absum
                Pw[0, i, j] = -lo / c0
                Pw[2 if fx else 1, i, j] = -hi / c0
    for i in range(lox, hix):
        if kx[i] == 0:
            continue
        for j in range(loy, hiy):
            if ky[j] == 0:
                continue
            c0 = S[centre, i, j]
            absum = 0.0
            for s in range(ns):
                if s != centre:
                    absum += abs(S[s, i, j])
            if absum == 0.0:
                continue
            if not c0 < -1e-12 * absum:
                c0 = -absum
            for s in range(ns):
                v = S[s, i, j]
                if s == centre or v == 0.0:
                    continue
                ox = off[s, 0]
                oy = off[s, 1]
                a = imx[i] if ox < 0 else (ipx[i] if ox > 0 else i)
                b = imy[j] if oy < 0 else (ipy[j] if oy > 0 else j)
                fac = -v / c0
                if ox != 0 and oy != 0:  # a C node
                    Pw[(ox > 0) * 2 + (oy > 0), i, j] += fac * Pw[0, a, b]
                elif ox != 0:  # C in x, F in y: its two y-parents
                    bx = (ox > 0) * 2
                    Pw[bx, i, j] += fac * Pw[0, a, b]
                    Pw[bx + 1, i, j] += fac * Pw[1, a, b]
                else:  # F in x, C in y
                    by = int(oy > 0)
                    Pw[by, i, j] += fac * Pw[0, a, b]
                    Pw[2 + by, i, j] += fac * Pw[2, a, b]


@njit(cache=True)
def _ap_row(S, off, Pw, nbx, relx, nby, rely, loy, hiy, i, B) -> None:
    """``B[j, r]``: row ``p = (i, j)`` of ``A P`` on the coarse nodes around p's
    "-" parents, ``r = (dx + 1) * 4 + dy + 1`` for offsets ``dx, dy`` in -1..1
    (``galerkin.axis_tables``); the entries with ``dx`` or ``dy`` = 2 stay zero.

    Every neighbour's four corner weights are used: those of a missing parent
    are zero (and its ``rel`` a valid index), so the loop has no branches.
    """
    ns = S.shape[0]
    for j in range(loy, hiy):
        for r in range(16):
            B[j, r] = 0.0
    # Offsets outside, columns inside: each entry still sums over s in order.
    for s in range(ns):
        ox = off[s, 0] + 1
        oy = off[s, 1] + 1
        qx = nbx[i, ox]
        x0 = relx[i, ox, 0] * 4
        x1 = relx[i, ox, 1] * 4
        for j in range(loy, hiy):
            av = S[s, i, j]
            if av == 0.0:
                continue
            qy = nby[j, oy]
            y0 = rely[j, oy, 0]
            y1 = rely[j, oy, 1]
            B[j, x0 + y0] += av * Pw[0, qx, qy]
            B[j, x0 + y1] += av * Pw[1, qx, qy]
            B[j, x1 + y0] += av * Pw[2, qx, qy]
            B[j, x1 + y1] += av * Pw[3, qx, qy]


def _galerkin_py(S, off, Pw, supx, supbx, supnx, supy, supby, supny, nbx, relx, nby,
                 rely, loy, hiy, loxc, hixc, loyc, hiyc, nchunk, Sc):
    rows = hixc - loxc
    ny = S.shape[2]
    for c in prange(nchunk):
        # Rows of A P are cached by fine row (a chunk walks them in order), so
        # each is computed once per chunk however many coarse rows use it.
        B = np.empty((4, ny, 16))
        tag = np.full(4, -1, dtype=np.int64)
        slot = np.empty(3, dtype=np.int64)  # the B row of each child row of I
        for I in range(loxc + (rows * c) // nchunk, loxc + (rows * (c + 1)) // nchunk):
            for a in range(supnx[I]):
                i = supx[I, a]
                k = -1
                for q in range(4):
                    if tag[q] == i:
                        k = q
                if k < 0:
                    # Not cached: a slot that no earlier child row of I holds
                    # (a periodic seam gives coarse row 0 the rows 0, 1, n-1).
                    k = i % 4
                    for _ in range(a):
                        for q in range(a):
                            if slot[q] == k:
                                k = (k + 1) % 4
                    _ap_row(S, off, Pw, nbx, relx, nby, rely, loy, hiy, i, B[k])
                    tag[k] = i
                slot[a] = k
            for J in range(loyc, hiyc):
                # The nine entries of C = (I, J) summed in registers, in the
                # order (fine row, fine column) of its children.
                s0 = s1 = s2 = s3 = s4 = s5 = s6 = s7 = s8 = 0.0
                for a in range(supnx[I]):
                    i = supx[I, a]
                    bx = supbx[I, a]
                    k = slot[a]
                    for t in range(supny[J]):
                        j = supy[J, t]
                        by = supby[J, t]
                        w = Pw[bx * 2 + by, i, j]
                        if w == 0.0:
                            continue
                        # Entry (dx, dy) of C's stencil is B's (dx + bx, dy + by):
                        # D - C = rel - bit (an F node's row lies on its parents'
                        # side, so nothing is lost below dx + bx = 0).
                        # (B indexed in full: a view per child would cost a
                        # reference count each.)
                        r = bx * 4 + by
                        s0 += w * B[k, j, r]
                        s1 += w * B[k, j, r + 1]
                        s2 += w * B[k, j, r + 2]
                        s3 += w * B[k, j, r + 4]
                        s4 += w * B[k, j, r + 5]
                        s5 += w * B[k, j, r + 6]
                        s6 += w * B[k, j, r + 8]
                        s7 += w * B[k, j, r + 9]
                        s8 += w * B[k, j, r + 10]
                Sc[0, I, J] = s0
                Sc[1, I, J] = s1
                Sc[2, I, J] = s2
                Sc[3, I, J] = s3
                Sc[4, I, J] = s4
                Sc[5, I, J] = s5
                Sc[6, I, J] = s6
                Sc[7, I, J] = s7
                Sc[8, I, J] = s8


galerkin_par = njit(cache=True, parallel=True)(_galerkin_py)
galerkin_ser = twin(_galerkin_py, "_serial", cache=True)


# Serial twins (their own cache names: compile_cache.twin) for the calls with
# ``par`` false: a serial call of the parallel dispatcher still pays the
# compile time of its parallel regions, about 1 s each.
gs9_serial = serial_twin(gs9)
residual9_serial = serial_twin(residual9)
jacobi_update_serial = serial_twin(jacobi_update)
restrict_serial = serial_twin(restrict)
prolong_serial = serial_twin(prolong)
