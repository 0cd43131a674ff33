"""Cubic interpolation for the full-multigrid step (coarse solution -> finer grid).

Full multigrid needs an interpolation of higher order than the second-order
discretisation: with bilinear interpolation the interpolation error is of the
same order as the discretisation error and one cycle per level leaves a
problem-dependent multiple of it. The FMG step therefore interpolates the
coarse *solution* by tensor-product cubics, one axis at a time: midpoints get
``(-1, 9, 9, -1)/16`` of the four nearest coarse values; next to a Dirichlet
wall the one-sided ``(5, 15, -5, 1)/16``; periodic grids wrap and Neumann grids
mirror (the ghost ``u_{-1} = u_1`` of the discretisation). Grids with fewer than
4 coarse points per side fall back to linear interpolation.
"""

# ruff: noqa: E741 - index names follow the notation: fine (i, j, l), coarse (I, J, L)

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ...compile_cache import for_call, serial_twin

_MID = np.array([-1.0, 9.0, 9.0, -1.0]) / 16.0
_WALL = np.array([5.0, 15.0, -5.0, 1.0]) / 16.0


def axis_table(nc: int, nf: int, bc: str) -> tuple[np.ndarray, np.ndarray]:
    """(index, weight) arrays of shape (nf, 4).

    Fine value ``i`` is ``sum_q w[i, q] coarse[idx[i, q]]``.
    """
    idx = np.zeros((nf, 4), dtype=np.int64)
    w = np.zeros((nf, 4))
    for i in range(nf):
        I = i // 2
        if i % 2 == 0:
            idx[i, 0], w[i, 0] = I, 1.0
            continue
        if nc < 4 and bc != "periodic":
            idx[i, :2], w[i, :2] = (I, I + 1), 0.5
            continue
        nb = np.arange(I - 1, I + 3)
        if bc == "periodic":
            idx[i], w[i] = nb % nc, _MID
        elif bc == "neumann":
            nb = np.where(nb < 0, -nb, nb)
            nb = np.where(nb > nc - 1, 2 * (nc - 1) - nb, nb)
            idx[i], w[i] = nb, _MID
        elif I == 0:
            idx[i], w[i] = np.arange(4), _WALL
        elif I == nc - 2:
            idx[i], w[i] = np.arange(nc - 1, nc - 5, -1), _WALL
        else:
            idx[i], w[i] = nb, _MID
    return idx, w


@njit(cache=True, parallel=True)
def interp_axis(src, dst, idx, w, par) -> None:
    """dst[a, i, b] = sum_q w[i, q] src[a, idx[i, q], b] (middle axis refined)."""
    if par:
        for a in prange(dst.shape[0]):
            _interp_slab(src, dst, idx, w, np.int64(a))  # prange's index is unsigned
    else:
        for a in range(dst.shape[0]):
            _interp_slab(src, dst, idx, w, a)


@njit(cache=True)
def _interp_slab(src, dst, idx, w, a):
    for i in range(dst.shape[1]):
        i0, i1, i2, i3 = idx[i, 0], idx[i, 1], idx[i, 2], idx[i, 3]
        w0, w1, w2, w3 = w[i, 0], w[i, 1], w[i, 2], w[i, 3]
        for b in range(dst.shape[2]):
            dst[a, i, b] = (w0 * src[a, i0, b] + w1 * src[a, i1, b]
                            + w2 * src[a, i2, b] + w3 * src[a, i3, b])


def cubic_interpolate(coarse_u: np.ndarray, fine, bc: str) -> None:
    """Overwrite the unknowns of ``fine.u`` with the cubic interpolant of ``coarse_u``.

    Dirichlet boundary values of ``fine.u`` are kept.
    """
    dim = coarse_u.ndim
    nc, nf = coarse_u.shape[0], fine.n
    idx, w = axis_table(nc, nf, bc)
    cur = coarse_u
    for axis in range(dim):
        shape = (nf,) * (axis + 1) + (nc,) * (dim - axis - 1)
        out = fine.u if (axis == dim - 1 and bc != "dirichlet") else np.empty(shape)
        pre = int(np.prod(shape[:axis]))
        post = int(np.prod(shape[axis + 1:]))
        for_call(interp_axis, fine.par)(cur.reshape(pre, nc, post),
                                        out.reshape(pre, nf, post), idx, w, fine.par)
        cur = out
    if bc == "dirichlet":
        inner = (slice(1, -1),) * dim
        fine.u[inner] = cur[inner]


# Serial twins (their own cache names: compile_cache.twin) for the calls with
# ``par`` false: a serial call of the parallel dispatcher still pays the
# compile time of its parallel regions, about 1 s each.
interp_axis_serial = serial_twin(interp_axis)
