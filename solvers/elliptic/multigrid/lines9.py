"""Zebra line Gauss-Seidel on 2-d Galerkin levels (9-point stencils).

The line smoother of :mod:`solvers.elliptic.multigrid.lines2d` for the
:class:`~solvers.elliptic.multigrid.hierarchy.StencilLevel` operators
``S[s, i, j]`` (offset ``(s // 3 - 1, s % 3 - 1)``). A 9-point stencil couples
a line only to the lines beside it (the corner entries included), so the lines
of one colour are again independent. Each line system is the tridiagonal of
the along-line entries (cyclic on periodic axes); the six entries to the
neighbouring lines go to the right-hand side.

The kernels read the stencil as ``T[dL + 1, dp + 1, L, p]`` (line ``L``,
position ``p``): a reshaped view of ``S`` for lines along axis 1, and for lines
along axis 0 the same view with both index pairs swapped (no copy), with ``u``
and ``f`` transposed, so one kernel serves both axes. A sweep does the
lines of colour ``first`` (parity of ``L - lo``), then the others; the reverse
sweep (the other colour first) is its adjoint. Levels with an odd number of
periodic lines (two lines of one colour meet across the seam) are not
line-smoothed (:class:`StencilLines` refuses them; the hierarchy keeps point
smoothing there).
"""

import numpy as np
from numba import njit, prange

from .lines2d import factor_row


@njit(cache=True)
def line_factors9(T, imp, ipp, loL, hiL, lop, hip, periodic):
    """Factors of every line's matrix (rows ``loL .. hiL-1``, positions ``lop .. hip-1``).

    Returns ``(a, g, cq, z, zs)`` as ``lines2d.line_factors``, one row per line.
    """
    m = hip - lop
    rows = T.shape[2]
    a = np.zeros((rows, m))
    g = np.zeros((rows, m))
    cq = np.zeros((rows, m))
    z = np.zeros((rows if periodic else 1, m))
    zs = np.zeros((rows if periodic else 1, 2))
    for L in range(loL, hiL):
        for q in range(m):
            p = lop + q
            g[L, q] = T[1, 1, L, p]
            if imp[p] == p - 1 and p - 1 >= lop:
                a[L, q] = T[1, 0, L, p]
            if ipp[p] == p + 1 and p + 1 < hip:
                cq[L, q] = T[1, 2, L, p]
        alpha = T[1, 0, L, lop] if periodic else 0.0
        beta = T[1, 2, L, hip - 1] if periodic else 0.0
        factor_row(a, g, cq, z, zs, L, m, periodic, alpha, beta)
    return a, g, cq, z, zs


@njit(cache=True)
def _line9(u, f, T, a, g, cq, z, zs, imL, ipL, imp, ipp, lop, hip, L, periodic):
    """Solve line ``L`` exactly for the current neighbouring lines."""
    b = imL[L]
    c = ipL[L]
    m = hip - lop
    prev = 0.0
    for q in range(m):
        p = lop + q
        pm = imp[p]
        pp = ipp[p]
        rhs = (f[L, p] - T[0, 0, L, p] * u[b, pm] - T[0, 1, L, p] * u[b, p]
               - T[0, 2, L, p] * u[b, pp] - T[2, 0, L, p] * u[c, pm]
               - T[2, 1, L, p] * u[c, p] - T[2, 2, L, p] * u[c, pp])
        if not periodic:  # couplings to nodes beyond the line's unknowns (fixed)
            if q == 0 and pm < lop:
                rhs -= T[1, 0, L, p] * u[L, pm]
            if q == m - 1 and pp >= hip:
                rhs -= T[1, 2, L, p] * u[L, pp]
        prev = rhs * g[L, q] - a[L, q] * prev
        u[L, p] = prev
    for q in range(m - 2, -1, -1):  # the carried value kept out of memory
        p = lop + q
        prev = u[L, p] - cq[L, q] * prev
        u[L, p] = prev
    if periodic:
        s = (u[L, lop] + zs[L, 0] * u[L, hip - 1]) / zs[L, 1]
        for q in range(m):
            u[L, lop + q] -= s * z[L, q]


@njit(cache=True)
def zebra9(u, f, T, a, g, cq, z, zs, imL, ipL, imp, ipp, loL, hiL, lop, hip, periodic,
           first) -> None:
    """The lines of colour ``first``, then the others."""
    for c in range(2):
        start = loL + (first if c == 0 else 1 - first)
        for L in range(start, hiL, 2):
            _line9(u, f, T, a, g, cq, z, zs, imL, ipL, imp, ipp, lop, hip, L, periodic)


@njit(cache=True, parallel=True)
def zebra9_threads(u, f, T, a, g, cq, z, zs, imL, ipL, imp, ipp, loL, hiL, lop, hip,
                   periodic, first) -> None:
    """:func:`zebra9` with each colour's lines on all threads (the same result)."""
    for c in range(2):
        start = loL + (first if c == 0 else 1 - first)
        for t in prange((hiL - start + 1) // 2):
            _line9(u, f, T, a, g, cq, z, zs, imL, ipL, imp, ipp, lop, hip, start + 2 * t,
                   periodic)


class StencilLines:
    """Zebra line Gauss-Seidel on a 2-d ``StencilLevel``, lines along ``axis``."""

    def __init__(self, level, axis: int):
        if level.dim != 2:
            raise ValueError("stencil lines are 2-d")
        self.level, self.axis = level, int(axis)
        lines = level.shape[1 - self.axis]
        if level.bc == "periodic" and lines % 2:
            raise ValueError(f"zebra lines need an even number of periodic lines (got "
                             f"{lines}): an odd one joins two lines of one colour")
        imx, ipx, imy, ipy = level.maps
        (lox, hix), (loy, hiy) = level.ranges
        if self.axis == 1:
            self.maps, self.ranges = (imx, ipx, imy, ipy), (lox, hix, loy, hiy)
        else:
            self.maps, self.ranges = (imy, ipy, imx, ipx), (loy, hiy, lox, hix)
        self.periodic = int(level.bc == "periodic")
        self.factors = line_factors9(self._stencil(), *self.maps[2:], *self.ranges,
                                     self.periodic)

    def _stencil(self):
        S = self.level.S
        T = S.reshape((3, 3) + S.shape[1:])
        return T if self.axis == 1 else T.transpose(1, 0, 3, 2)

    def sweep(self, first: int, nchunk: int) -> None:
        """One zebra sweep, the lines of colour ``first`` first."""
        lev = self.level
        u, f = (lev.u, lev.f) if self.axis == 1 else (lev.u.T, lev.f.T)
        kern = zebra9_threads if nchunk > 1 else zebra9
        kern(u, f, self._stencil(), *self.factors, *self.maps, *self.ranges, self.periodic,
             first)
