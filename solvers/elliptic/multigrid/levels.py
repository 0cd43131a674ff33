"""The multigrid level hierarchy: sizes, preallocated arrays, coarse operators.

A hierarchy is built once per solve. Level 0 is the problem's grid; level
``l + 1`` keeps every second node of level ``l``: ``n_c = (n - 1)/2 + 1`` for
Dirichlet and Neumann grids (nodes on both walls), ``n_c = n/2`` for periodic
grids (``n`` unique nodes per period). Coarsening stops when the size no longer
halves or the grid reaches its smallest size; that coarsest level is solved by a
dense (pseudo-)inverse, so its unknown count is capped by ``MAX_COARSE_UNKNOWNS``.

Coarse operators are rediscretised: the nodal coefficient ``k`` is coarsened by
full weighting (injection on Dirichlet boundary nodes) and the coarse face
coefficients are again harmonic means (``GridProblem.face_coefficients``).
"""

from __future__ import annotations

import numba
import numpy as np

from ...compile_cache import for_call
from ..grid import GridProblem
from . import kernels2d as k2
from . import kernels3d as k3
from . import stencil2d as s2
from . import stencil3d as s3
from .coarsest import CoarseSolver
from .lines2d import level_lines

MAX_COARSE_UNKNOWNS = 1024
"""Largest unknown count of the coarsest level (solved by a dense inverse)."""

PARALLEL_MIN_POINTS = 1 << 16
"""Levels with fewer grid points run their kernels serially: a parallel region
costs more than the work on small coarse grids (and much more when the cores
are shared with other processes)."""

_SMALLEST = {"dirichlet": 3, "neumann": 3, "periodic": 3}

JACOBI_OMEGA = {2: 0.8, 3: 6.0 / 7.0}
"""Damping of the Jacobi smoother (the optimal smoothing factor of the 5-/7-point
Laplacian); the same value on the Galerkin levels."""

SMOOTHERS = ("gs", "jacobi", "line")
"""``gs``: red-black (multicolour on 9-/27-point levels) Gauss-Seidel, the
post-smoothing reversed in symmetric cycles; ``jacobi``: damped point Jacobi
(``JACOBI_OMEGA``), self-adjoint; ``line``: zebra line Gauss-Seidel along each
level's strongly coupled axis (2-d; :mod:`solvers.elliptic.multigrid.lines2d`
on grids, :mod:`~solvers.elliptic.multigrid.lines9` on Galerkin levels), the
colours reversed in symmetric cycles."""
RED, BLACK = 0, 1


class LevelInterface:
    """What the cycles use of a level: smoothing, residual and the transfers.

    ``transfer`` is None for geometric levels (full weighting and bilinear
    interpolation between nested grids) and a
    :class:`~solvers.elliptic.multigrid.hierarchy.Transfer` (``P^T``, ``P``)
    in a Galerkin hierarchy.
    """

    transfer = None
    smoother = "gs"
    lines = None  # the line smoother (lines2d / lines9) of a level smoothed by lines

    def smooth(self, sweeps: int, reverse: bool) -> None:
        """``sweeps`` smoothing steps; ``reverse`` runs the adjoint order."""
        if self.lines is not None:
            nchunk = numba.get_num_threads() if self.par else 1
            for _ in range(sweeps):
                self.lines.sweep(BLACK if reverse else RED, nchunk)
            return
        if self.smoother == "jacobi":
            omega = JACOBI_OMEGA[self.dim]
            kern = for_call(s2.jacobi_update if self.dim == 2 else s3.jacobi_update,
                            self.par)
            bounds = [b for r in self.ranges for b in r]
            for _ in range(sweeps):
                self.residual()
                kern(self.u, self.r, self.dinv, omega, *bounds, self.par)
            return
        self.gs_sweep(reverse, sweeps)

    def restrict_residual(self, coarse) -> None:
        """The coarse right-hand side from this level's residual ``r``."""
        if self.transfer is None:
            self.restrict_to(coarse, self.r, coarse.f)
        else:
            self.transfer.restrict(self.r, coarse.f)

    def correct(self, coarse) -> None:
        """Add the interpolated coarse correction ``coarse.u`` to ``u``."""
        if self.transfer is None:
            self.prolong_from(coarse, add=True)
        else:
            self.transfer.prolong(coarse.u, self.u, True)


def _halve(n: int, bc: str) -> int | None:
    """Next coarser size, or None when ``n`` does not halve."""
    if bc == "periodic":
        return n // 2 if n % 2 == 0 and n // 2 >= _SMALLEST[bc] else None
    return (n - 1) // 2 + 1 if (n - 1) % 2 == 0 and n > _SMALLEST[bc] else None


def _unknowns(n: int, dim: int, bc: str) -> int:
    return (n - 2) ** dim if bc == "dirichlet" else n ** dim


def coarsening_sizes(n: int, dim: int, bc: str) -> list[int]:
    """Grid sizes (points per side, counting the boundary) of every level.

    Raises
    ------
    ValueError
        If ``n`` does not coarsen down to a coarsest grid with at most
        ``MAX_COARSE_UNKNOWNS`` unknowns.
    """
    if n < _SMALLEST[bc]:
        raise ValueError(f"multigrid needs n >= {_SMALLEST[bc]} for {bc} grids, "
                         f"got {n}")
    sizes = [n]
    while (nxt := _halve(sizes[-1], bc)) is not None:
        sizes.append(nxt)
    if _unknowns(sizes[-1], dim, bc) > MAX_COARSE_UNKNOWNS:
        nc_max = _SMALLEST[bc]  # largest coarsest grid the direct solve takes
        while _unknowns(nc_max + 1, dim, bc) <= MAX_COARSE_UNKNOWNS:
            nc_max += 1
        c_max = nc_max if bc == "periodic" else nc_max - 1
        form = "c * 2^k" if bc == "periodic" else "c * 2^k + 1"
        raise ValueError(
            f"grid size n = {n} does not coarsen evenly for {bc} multigrid: it stops "
            f"at {sizes[-1]} points per side "
            f"({_unknowns(sizes[-1], dim, bc)} unknowns, "
            f"more than the {MAX_COARSE_UNKNOWNS} a direct coarsest solve takes). "
            f"Allowed sizes are n = {form} with c <= {c_max} in {dim}-d, e.g. "
            + ("n = 2^k: 32, 64, 128, ..." if bc == "periodic"
               else "n = 2^k + 1: 33, 65, 129, 257, ..."))
    return sizes


def _axis_maps(n: int, bc: str):
    """(lo, hi, im, ip, fm, fp): unknown range, neighbour and face maps of an axis."""
    i = np.arange(n, dtype=np.int64)
    if bc == "periodic":
        im, ip = (i - 1) % n, (i + 1) % n
        return 0, n, im, ip, im.copy(), i.copy()
    im, ip, fm, fp = i - 1, i + 1, i - 1, i.copy()
    if bc == "dirichlet":
        im[0], fm[0], ip[-1] = 0, 0, n - 1  # never used: boundary nodes are fixed
        return 1, n - 1, im, ip, fm, fp
    # Neumann: mirror ghost u_{-1} = u_1, so both faces of a wall node are its real
    # face.
    im[0], fm[0] = 1, 0
    ip[-1], fp[-1] = n - 2, n - 2
    return 0, n, im, ip, fm, fp


class Level(LevelInterface):
    """One grid of the hierarchy with its preallocated work arrays.

    Attributes
    ----------
    u, f, r : ndarray
        Iterate (or correction), right-hand side and residual; full grid.
    faces : tuple of ndarray
        Face coefficients per axis (tiny dummies on the k = 1 Dirichlet path).
    general : int
        0 for the Dirichlet k = 1 fast path, 2 for Dirichlet with coefficients
        (direct neighbour indexing along the rows in 2-d), 3 for 2-d Dirichlet
        with a constant coefficient per axis, 1 otherwise.
    """

    def __init__(self, n, h, dim, bc, faces, parallel=False, u=None, f=None):
        self.n, self.h, self.dim, self.bc = n, h, dim, bc
        shape = (n,) * dim
        self.u = np.zeros(shape) if u is None else u
        self.f = np.zeros(shape) if f is None else f
        self.r = np.zeros(shape)
        self.lo, self.hi, self.im, self.ip, self.fm, self.fp = _axis_maps(n, bc)
        self.general = 1 if bc != "dirichlet" else (0 if faces is None else 2)
        if self.general == 2 and dim == 2 and all(np.all(k == k.flat[0]) for k in faces):
            self.general = 3
        self.par = int(bool(parallel) and n ** dim >= PARALLEL_MIN_POINTS)
        if faces is None:
            faces = np.ones((dim,) + (shape if self.general else (1,) * dim))
        self.faces = tuple(faces[a] for a in range(dim))
        self.h2 = h * h
        self.ih2 = 1.0 / self.h2
        self._dinv = None

    @property
    def ranges(self) -> list[tuple[int, int]]:
        """Unknown index range per axis."""
        return [(self.lo, self.hi)] * self.dim

    @property
    def shape(self) -> tuple[int, ...]:
        """Array shape of the level."""
        return self.u.shape

    @property
    def dinv(self) -> np.ndarray:
        """``1 / diag(L)`` on the grid (for the Jacobi smoother; built on first use)."""
        if self._dinv is None:
            diag = np.zeros(self.u.shape)
            for a, face in enumerate(self.faces):
                if not self.general:
                    diag -= 2.0
                    continue
                fm = np.take(face, self.fm, axis=a)
                fp = np.take(face, self.fp, axis=a)
                diag -= fm + fp
            with np.errstate(divide="ignore"):
                self._dinv = np.where(diag != 0.0, self.h2 / np.where(diag == 0, 1, diag),
                                      0.0)
        return self._dinv

    def gs_sweep(self, reverse: bool, sweeps: int = 1) -> None:
        """``sweeps`` red-black sweeps, black first when ``reverse`` (the adjoint)."""
        self.sweep(BLACK if reverse else RED, sweeps)

    def sweep(self, first: int, sweeps: int = 1) -> None:
        """``sweeps`` full red-black Gauss-Seidel sweeps: colour ``first`` (0 red,
        1 black), then the other, each in one pass over memory."""
        nchunk = numba.get_num_threads() if self.par else 1
        if self.dim == 2:  # one call for all sweeps
            kern = for_call(k2.rbgs2_pair, nchunk > 1)
            kern(self.u, self.f, *self.faces, self.im, self.ip, self.fm, self.fp, self.lo,
                 self.hi, self.h2, first, self.general, nchunk, sweeps)
            return
        kern = for_call(k3.rbgs3_pair, nchunk > 1)
        for _ in range(sweeps):
            kern(self.u, self.f, *self.faces, self.im, self.ip, self.fm, self.fp, self.lo,
                 self.hi, self.h2, first, self.general, nchunk)

    def residual(self) -> float:
        """Fill ``r = f - L u``; return ``||r||_2`` over the unknowns."""
        return self.residual_of(self.u, self.f, self.r)

    def residual_of(self, u, f, r) -> float:
        """``r = f - L u`` on the unknowns for any arrays of this grid; ``||r||_2``."""
        kern = for_call(k2.residual2 if self.dim == 2 else k3.residual3, self.par)
        s = kern(u, f, r, *self.faces, self.im, self.ip, self.fm, self.fp,
                 self.lo, self.hi, self.ih2, self.general, self.par)
        return float(np.sqrt(s))

    def restrict_to(self, coarse: Level, src: np.ndarray, dst: np.ndarray) -> None:
        """Full weighting of ``src`` (this grid) into the unknowns of ``dst``."""
        kern = for_call(k2.restrict2 if self.dim == 2 else k3.restrict3, coarse.par)
        kern(src, dst, self.im, self.ip, coarse.lo, coarse.hi, coarse.par)

    def prolong_from(self, coarse: Level, add: bool) -> None:
        """Interpolate ``coarse.u`` onto the unknowns of ``self.u``.

        The values are added to ``self.u`` when ``add`` is True.
        """
        kern = for_call(k2.prolong2 if self.dim == 2 else k3.prolong3, self.par)
        kern(coarse.u, self.u, coarse.ip, self.lo, self.hi, int(add), self.par)


def build_levels(problem: GridProblem, f: np.ndarray, u0: np.ndarray,
                 parallel: bool = False,
                 smoother: str = "gs") -> tuple[list[Level], CoarseSolver]:
    """Build the hierarchy for ``problem`` with source ``f`` and iterate ``u0``.

    Level 0 works on ``u0`` itself (the iterate, carrying the Dirichlet boundary
    values; pass a fresh array) and reads ``f`` without writing to it. With
    ``parallel`` False every level runs serially; otherwise levels of at least
    ``PARALLEL_MIN_POINTS`` points use all numba threads. ``smoother`` is one
    of ``SMOOTHERS``.

    Returns
    -------
    (levels, coarse_solver)
    """
    dim, bc = problem.dim, problem.bc
    sizes = coarsening_sizes(problem.n, dim, bc)
    for name, a in (("f", f), ("u0", u0)):
        if (a.shape != problem.f.shape or a.dtype != np.float64
                or not a.flags.c_contiguous):
            raise ValueError(f"{name} must be a C-contiguous float64 array of shape "
                             f"{problem.f.shape}")
    levels = [Level(sizes[0], float(problem.h), dim, bc, problem.face_coefficients(),
                    parallel, u=u0, f=f)]
    k = problem.k
    for nc in sizes[1:]:
        fine = levels[-1]
        faces = None
        if k is not None:
            k = coarsen_coefficient(fine, k, nc)
            faces = _coarse_problem(nc, 2 * fine.h, dim, bc, k).face_coefficients()
        levels.append(Level(nc, 2 * fine.h, dim, bc, faces, parallel))
    for lev in levels:
        lev.smoother = smoother
    if smoother == "line":
        for lev in levels[:-1]:  # the coarsest level is solved directly
            lev.lines = level_lines(lev)
    return levels, CoarseSolver(levels[-1])


def _coarse_problem(n, h, dim, bc, k):
    shape = (n,) * dim
    zeros = np.zeros(shape)
    boundary = zeros if bc == "dirichlet" else None
    return GridProblem(f=zeros, h=h, bc=bc, boundary=boundary, k=k)


def coarsen_coefficient(fine: Level, k: np.ndarray, nc: int) -> np.ndarray:
    """Nodal k (isotropic, or one per axis) on the next coarser grid.

    Full weighting on the coarse unknowns; injection on Dirichlet boundary nodes.
    """
    dim = fine.dim
    if k.ndim == dim + 1:
        per_axis = [coarsen_coefficient(fine, ka, nc) for ka in k]
        return np.ascontiguousarray(np.stack(per_axis))
    kc = np.ascontiguousarray(k[(slice(None, None, 2),) * dim])  # injection everywhere
    lo, hi = _axis_maps(nc, fine.bc)[:2]
    kern = for_call(k2.restrict2 if dim == 2 else k3.restrict3, False)
    kern(np.ascontiguousarray(k), kc, fine.im, fine.ip, lo, hi, 0)  # FW on unknowns
    return kc
