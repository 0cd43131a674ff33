"""Zebra line Gauss-Seidel for 2-d ``Level`` grids (grid-aligned anisotropy).

``Level`` grids are the geometric hierarchy's and the finest level of a
Galerkin one with a compact operator; the Galerkin coarse levels have their
own line kernels (:mod:`solvers.elliptic.multigrid.lines9`).

Point smoothing cannot reduce the error modes that are smooth along a strongly
coupled axis: with ``eps u_xx + u_yy`` the coupling along y is ``1/eps`` times
that along x. A line smoother solves every line along the strong axis exactly
(a tridiagonal system: a cyclic one on periodic grids) and treats the weak
couplings to the neighbouring lines as Gauss-Seidel does; full coarsening with
rediscretised coarse operators then stays robust (Trottenberg, Oosterlee &
Schueller 2001, section 5.1).

Lines are coloured by the parity of their index (zebra): a 5-point stencil
couples a line only to the lines beside it, so the lines of one colour are
independent. A sweep does colour ``first`` then the other in one pass over
memory (the second colour of line ``L - 1`` follows the first colour of line
``L``), and the reverse sweep (the other colour first) is its adjoint, so a
symmetric cycle stays a symmetric preconditioner. An odd periodic size, where
colours would meet across the seam, is refused (smoothed geometric periodic
levels are even, and an odd periodic Galerkin grid is a stencil level).

Index space ``[L, p]``: ``L`` numbers the lines, ``p`` the positions along
them. Lines along axis 1 are the array rows; lines along axis 0 are passed as
transposed views. ``kl[L, p]`` is the face between positions ``p`` and
``p + 1`` of line ``L``, ``kc[L, p]`` the face between lines ``L`` and
``L + 1`` at ``p`` (the level's face arrays, transposed with the lines). The
neighbour and face maps of the level serve both axes (square grids).

The line matrices never change, so :func:`line_factors` factors them once per
level. Where the coefficients are constant every line has the same matrix and
the factors are stored for one line only (``vary = 0``): the sweep then reads
no coefficient arrays and costs about as much as a point sweep.
"""

import numpy as np
from numba import njit, prange

_PERIODIC, _NEUMANN, _DIRICHLET = 0, 1, 2


@njit(cache=True)
def _factor_line(kl, kc, im, ip, fm, fp, lo, hi, L, vary, periodic, a, g, cq, z, zs):
    """Factor the matrix of line ``L`` into its row of the factor arrays
    (row 0, with one-row ``kl`` and ``kc``, when ``vary = 0``)."""
    m = hi - lo
    Lf = L if vary else 0
    cm = fm[L] if vary else 0
    cp = fp[L] if vary else 0
    for q in range(m):
        p = lo + q
        wm = kl[Lf, fm[p]]
        wp = kl[Lf, fp[p]]
        diag = wm + wp + kc[cm, p] + kc[cp, p]
        sub = 0.0
        sup = 0.0
        if im[p] == p - 1 and p - 1 >= lo:
            sub -= wm
        elif im[p] == p + 1:  # Neumann wall: the mirrored ghost is node p + 1
            sup -= wm
        if ip[p] == p + 1 and p + 1 < hi:
            sup -= wp
        elif ip[p] == p - 1:
            sub -= wp
        a[Lf, q] = sub
        g[Lf, q] = diag  # the pivot, inverted below
        cq[Lf, q] = sup
    alpha = -kl[Lf, fm[lo]] if periodic else 0.0  # the corners (0, m-1), (m-1, 0)
    beta = -kl[Lf, fp[hi - 1]] if periodic else 0.0
    factor_row(a, g, cq, z, zs, Lf, m, periodic, alpha, beta)


@njit(cache=True)
def factor_row(a, g, cq, z, zs, Lf, m, periodic, alpha, beta):
    """Factor, in place, the line matrix held in row ``Lf``: sub-diagonal ``a``,
    diagonal ``g``, super-diagonal ``cq`` (and, periodic, the corners ``alpha`` at
    (0, m-1) and ``beta`` at (m-1, 0): ``A = T' + u v^T``, Sherman-Morrison).

    Leaves the multipliers ``a / pivot``, the inverse pivots, ``c / pivot`` and,
    periodic, ``z = T'^{-1} u`` with its scalars (``line_factors``).
    """
    gamma = 1.0
    if periodic:
        gamma = -g[Lf, 0]
        g[Lf, 0] -= gamma
        g[Lf, m - 1] -= alpha * beta / gamma
    for q in range(m):
        piv = g[Lf, q] - (a[Lf, q] * cq[Lf, q - 1] if q > 0 else 0.0)
        g[Lf, q] = 1.0 / piv
        cq[Lf, q] = cq[Lf, q] / piv  # c'_q = c_q / pivot
        a[Lf, q] = a[Lf, q] / piv  # the elimination multiplier a_q / pivot
    if periodic:
        # z = T'^{-1} u with u = (gamma, 0, ..., 0, beta)
        for q in range(m):
            rhs = gamma if q == 0 else (beta if q == m - 1 else 0.0)
            prev = z[Lf, q - 1] if q > 0 else 0.0
            z[Lf, q] = rhs * g[Lf, q] - a[Lf, q] * prev
        for q in range(m - 2, -1, -1):
            z[Lf, q] -= cq[Lf, q] * z[Lf, q + 1]
        zs[Lf, 0] = alpha / gamma
        zs[Lf, 1] = 1.0 + z[Lf, 0] + zs[Lf, 0] * z[Lf, m - 1]


@njit(cache=True)
def line_factors(kl, kc, im, ip, fm, fp, lo, hi, vary, periodic):
    """Tridiagonal (Thomas) factors of the line matrices of a level.

    Parameters
    ----------
    kl, kc : ndarray, C-contiguous
        Faces along and across the lines (module notes); one row each when
        ``vary = 0``.
    im, ip, fm, fp : ndarray of int64
        Neighbour and face maps; unknowns ``lo .. hi-1`` along both axes.
    vary : int
        1: one factor row per line; 0: constant coefficients, one row for all.
    periodic : int
        1 for cyclic lines (Sherman-Morrison on the two corners).

    Returns
    -------
    a, g, cq, z, zs : ndarray
        Sub-diagonal and super-diagonal over the pivots, inverse pivots, the periodic
        correction vector ``T'^{-1} u`` and its scalars ``(alpha/gamma, 1 + v.z)``.
    """
    m = hi - lo
    rows = kl.shape[0] if vary else 1
    a = np.zeros((rows, m))
    g = np.zeros((rows, m))
    cq = np.zeros((rows, m))
    z = np.zeros((rows if periodic else 1, m))
    zs = np.zeros((rows if periodic else 1, 2))
    for L in range(lo, hi if vary else lo + 1):
        _factor_line(kl, kc, im, ip, fm, fp, lo, hi, L, vary, periodic, a, g, cq, z, zs)
    return a, g, cq, z, zs


@njit(cache=True)
def _line(u, f, kc, a, g, cq, z, zs, kl, im, ip, fm, fp, lo, hi, h2, L, colour, vary,
          bc):
    """Solve line ``L`` exactly for the current neighbouring lines (if its colour).

    ``kl`` is only read for the Dirichlet end values, which enter the first and
    last rows of the line system.
    """
    if (L - lo) % 2 != colour:
        return
    Lf = L if vary else 0
    cm = fm[L] if vary else 0
    cp = fp[L] if vary else 0
    below = im[L]
    above = ip[L]
    m = hi - lo
    prev = 0.0
    for q in range(m):  # forward elimination, d_q stored in u[L, p]
        p = lo + q
        rhs = kc[cm, p] * u[below, p] + kc[cp, p] * u[above, p] - h2 * f[L, p]
        if bc == _DIRICHLET:
            if q == 0:
                rhs += kl[Lf, lo - 1] * u[L, lo - 1]
            if q == m - 1:
                rhs += kl[Lf, hi - 1] * u[L, hi]
        prev = rhs * g[Lf, q] - a[Lf, q] * prev  # one multiply-add on the chain
        u[L, p] = prev
    nxt = prev  # back substitution, the carried value kept out of memory
    for q in range(m - 2, -1, -1):
        p = lo + q
        nxt = u[L, p] - cq[Lf, q] * nxt
        u[L, p] = nxt
    if bc == _PERIODIC:  # Sherman-Morrison for the two corners
        s = (u[L, lo] + zs[Lf, 0] * u[L, hi - 1]) / zs[Lf, 1]
        for q in range(m):
            u[L, lo + q] -= s * z[Lf, q]


@njit(cache=True)
def _line_pair(u, f, kc, a, g, cq, z, zs, kl, im, ip, fm, fp, lo, hi, h2, La, Lb, vary,
               bc):
    """:func:`_line` for two lines of one colour at once (``La < Lb``, not adjacent).

    The elimination is a chain of dependent multiply-adds along each line;
    interleaving two independent lines keeps the floating-point units busy.
    """
    Fa = La if vary else 0
    Fb = Lb if vary else 0
    ma = fm[La] if vary else 0
    pa = fp[La] if vary else 0
    mb = fm[Lb] if vary else 0
    pb = fp[Lb] if vary else 0
    ba = im[La]
    aa = ip[La]
    bb = im[Lb]
    ab = ip[Lb]
    m = hi - lo
    da = 0.0
    db = 0.0
    for q in range(m):
        p = lo + q
        ra = kc[ma, p] * u[ba, p] + kc[pa, p] * u[aa, p] - h2 * f[La, p]
        rb = kc[mb, p] * u[bb, p] + kc[pb, p] * u[ab, p] - h2 * f[Lb, p]
        if bc == _DIRICHLET:
            if q == 0:
                ra += kl[Fa, lo - 1] * u[La, lo - 1]
                rb += kl[Fb, lo - 1] * u[Lb, lo - 1]
            if q == m - 1:
                ra += kl[Fa, hi - 1] * u[La, hi]
                rb += kl[Fb, hi - 1] * u[Lb, hi]
        da = ra * g[Fa, q] - a[Fa, q] * da
        db = rb * g[Fb, q] - a[Fb, q] * db
        u[La, p] = da
        u[Lb, p] = db
    for q in range(m - 2, -1, -1):
        p = lo + q
        da = u[La, p] - cq[Fa, q] * da
        db = u[Lb, p] - cq[Fb, q] * db
        u[La, p] = da
        u[Lb, p] = db
    if bc == _PERIODIC:
        sa = (u[La, lo] + zs[Fa, 0] * u[La, hi - 1]) / zs[Fa, 1]
        sb = (u[Lb, lo] + zs[Fb, 0] * u[Lb, hi - 1]) / zs[Fb, 1]
        for q in range(m):
            u[La, lo + q] -= sa * z[Fa, q]
            u[Lb, lo + q] -= sb * z[Fb, q]


@njit(cache=True)
def _colour_run(u, f, kc, a, g, cq, z, zs, kl, im, ip, fm, fp, lo, hi, h2, start, stop,
                colour, vary, bc):
    """Lines ``start, start + 2, ... < stop`` (all of ``colour``), two at a time."""
    L = start
    while L + 2 < stop:
        _line_pair(u, f, kc, a, g, cq, z, zs, kl, im, ip, fm, fp, lo, hi, h2, L, L + 2,
                   vary, bc)
        L += 4
    if L < stop:
        _line(u, f, kc, a, g, cq, z, zs, kl, im, ip, fm, fp, lo, hi, h2, L, colour, vary,
              bc)


@njit(cache=True)
def zebra_serial(u, f, kc, a, g, cq, z, zs, kl, im, ip, fm, fp, lo, hi, h2, first, vary,
                 bc):
    """A zebra sweep: the lines of colour ``first`` (parity of ``L - lo``), then the
    others, in one pass over memory and two lines at a time: first-colour lines
    ``L, L + 2``, then the second-colour lines below ``L + 2`` (both neighbours
    new). Line ``lo`` of the second colour goes last (on a periodic grid its
    lower neighbour is ``hi - 1``)."""
    second = 1 - first
    s = lo + second
    if s == lo:
        s += 2
    L = lo + first
    while L < hi:
        top = min(L + 3, hi)  # first-colour lines below top are new after this step
        _colour_run(u, f, kc, a, g, cq, z, zs, kl, im, ip, fm, fp, lo, hi, h2, L, top,
                    first, vary, bc)
        L += 4
        ready = top - 1 if top < hi else hi  # second-colour lines below are ready
        if ready > s:
            _colour_run(u, f, kc, a, g, cq, z, zs, kl, im, ip, fm, fp, lo, hi, h2, s, ready,
                        second, vary, bc)
            s += 2 * ((ready - s + 1) // 2)
    _colour_run(u, f, kc, a, g, cq, z, zs, kl, im, ip, fm, fp, lo, hi, h2, s, hi, second,
                vary, bc)  # those above the last first-colour line
    if second == 0:
        _line(u, f, kc, a, g, cq, z, zs, kl, im, ip, fm, fp, lo, hi, h2, lo, second, vary,
              bc)


@njit(cache=True, parallel=True)
def zebra_threads(u, f, kc, a, g, cq, z, zs, kl, im, ip, fm, fp, lo, hi, h2, first, vary,
                  bc, nchunk) -> None:
    """The zebra sweep of :func:`zebra_serial` on ``nchunk`` threads, the same result.

    The schedule of ``kernels2d.rbgs2_pair`` with lines for rows: ``nchunk``
    blocks of at least two lines, a block's first line done before (first
    colour) and after (second colour) the blocks run. (A separate function, so
    that serial solves never compile a parallel region.)
    """
    lines = hi - lo
    nchunk = max(1, min(nchunk, lines // 2))
    second = 1 - first
    for c in prange(nchunk):
        s = lo + (lines * c) // nchunk
        _line(u, f, kc, a, g, cq, z, zs, kl, im, ip, fm, fp, lo, hi, h2, s, first, vary, bc)
    for c in prange(nchunk):
        s = lo + (lines * c) // nchunk
        e = lo + (lines * (c + 1)) // nchunk
        for L in range(s + 1, e):
            _line(u, f, kc, a, g, cq, z, zs, kl, im, ip, fm, fp, lo, hi, h2, L, first,
                  vary, bc)
            if L - 1 > s:
                _line(u, f, kc, a, g, cq, z, zs, kl, im, ip, fm, fp, lo, hi, h2, L - 1,
                      second, vary, bc)
        if e - 1 > s:
            _line(u, f, kc, a, g, cq, z, zs, kl, im, ip, fm, fp, lo, hi, h2, e - 1,
                  second, vary, bc)
    for c in prange(nchunk):
        s = lo + (lines * c) // nchunk
        _line(u, f, kc, a, g, cq, z, zs, kl, im, ip, fm, fp, lo, hi, h2, s, second,
              vary, bc)


BC_LINES = {"periodic": _PERIODIC, "neumann": _NEUMANN, "dirichlet": _DIRICHLET}


def strong_axis(faces) -> int:
    """The axis with the largest mean face coefficient (1 on a tie: rows are contiguous)."""
    means = [float(np.mean(k)) for k in faces]
    return 0 if means[0] > means[1] else 1


def level_lines(level) -> "LineRelaxation":
    """Lines along the level's strongly coupled axis (rows where ``k = 1``)."""
    return LineRelaxation(level, strong_axis(level.faces) if level.general else 1)


class LineRelaxation:
    """Zebra line Gauss-Seidel on a 2-d geometric ``Level``, lines along ``axis``.

    Parameters
    ----------
    level : multigrid.levels.Level
        Its face coefficients (dummies on the ``k = 1`` path), maps and ``par``.
    axis : int
        The axis the lines run along (the strongly coupled one).
    """

    def __init__(self, level, axis: int):
        self.level, self.axis = level, int(axis)
        n = level.n
        if level.bc == "periodic" and n % 2:
            raise ValueError(f"zebra lines need an even periodic size (got n = {n}): "
                             "an odd one joins two lines of one colour across the seam")
        if level.general == 0:
            kx = ky = np.ones((1, n))
        else:
            kx, ky = level.faces
        kl, kc = (ky, kx) if self.axis == 1 else (kx.T, ky.T)
        self.vary = int(not (np.all(kl == kl.flat[0]) and np.all(kc == kc.flat[0])))
        if self.vary:
            kl, kc = np.ascontiguousarray(kl), np.ascontiguousarray(kc)
        else:
            kl, kc = np.full((1, n), kl.flat[0]), np.full((1, n), kc.flat[0])
        self.kl, self.kc = kl, kc
        self.bc = BC_LINES[level.bc]
        self.factors = line_factors(kl, kc, level.im, level.ip, level.fm, level.fp,
                                    level.lo, level.hi, self.vary,
                                    int(self.bc == _PERIODIC))

    def sweep(self, first: int, nchunk: int) -> None:
        """One zebra sweep, the lines of colour ``first`` first."""
        lev = self.level
        u, f = (lev.u, lev.f) if self.axis == 1 else (lev.u.T, lev.f.T)
        args = (u, f, self.kc, *self.factors, self.kl, lev.im, lev.ip, lev.fm, lev.fp,
                lev.lo, lev.hi, lev.h2, first, self.vary, self.bc)
        if nchunk > 1:
            zebra_threads(*args, nchunk)
        else:
            zebra_serial(*args)
