"""Black-box multigrid set-up: splitting, operator-dependent interpolation, Galerkin products.

The set-up of the Galerkin hierarchy of "black box multigrid" (Alcouffe,
Brandt, Dendy & Painter 1981; Dendy 1982) for any grid size, 2-d and 3-d,
and any symmetric stencil on the 3^dim neighbourhood of a node.

Arrays
------
The set-up kernels see every grid as three axes: a 2-d grid ``(nx, ny)`` is
``(nx, ny, 1)``. A stencil is ``S[s, i, j, l]`` with offset ``off[s]`` (a row
``(di, dj, dl)``): ``(A u)_p = sum_s S[s, p] u[p + off[s]]``. Operators are
in the solver's sign (``L``-form, negative centre) and symmetric. Couplings
of unknowns to Dirichlet boundary nodes may be present (level 0: they carry
the boundary data); they multiply zero corrections on every coarse level.

Splitting (:func:`split_axis`)
------------------------------
Along a coarsened axis, fine node ``i`` is a C node when ``i`` is even or is
the last node of a non-periodic axis; the others are F nodes, each with C
nodes at ``i - 1`` and ``i + 1`` (its "-" and "+" parents). A non-periodic
axis of ``n`` nodes has ``ceil((n - 1)/2) + 1`` coarse nodes, a periodic one
``ceil(n/2)``: the coarse grid is uniform but for one short interval when
``n`` is even (non-periodic) or odd (periodic), and the Galerkin product
makes the coarse operator consistent there. An axis that is not coarsened
keeps all its nodes (semicoarsening).

Interpolation (``stencil2d.interp_weights``, ``stencil3d.interp_weights``)
---------------------------------------------------------------------------
A C node takes its coarse value. An F node ``p`` with F axes ``F_p`` takes
``u_p = -sum_{r != 0} c_r u_{p + r} / c_0``, where ``c_r`` is the stencil of
``p`` summed over the offsets along its C axes ("collapsed"), and ``r`` runs
over the offsets along its F axes; each neighbour ``p + r`` has fewer F axes
than ``p`` and is done first (edges from C nodes, faces from edges, cell
centres from faces). For constant coefficients this is (bi/tri)linear
interpolation; across a coefficient jump it follows the flux. ``Pw[c, p]``
is the weight of fine node ``p`` on its coarse corner ``c`` (bit ``b_a`` of
``c`` chooses the "+" parent along axis ``a``; ``c = bx*2 + by`` in 2-d,
``bx*4 + by*2 + bz`` in 3-d).

Galerkin product (``stencil2d.galerkin``, ``stencil3d.galerkin``)
------------------------------------------------------------------
The coarse operator is ``P^T A P`` on the coarse unknowns: a symmetric
3^dim-point stencil (9 in 2-d, 27 in 3-d), whatever the fine stencil. The
kernels compute each fine row of ``A P`` once (3^dim values, on the coarse
nodes around the fine node's "-" parents) and gather ``P^T`` of those rows
per coarse node, so that the work per fine node does not grow with its
number of parents. They walk small per-axis tables (:func:`fine_tables`)
instead of testing C/F kinds and wrap-around in their inner loops.
"""

# ruff: noqa: E741 - index names follow the notation: fine (i, j, l), coarse (I, J, L)

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SEMI_THETA = 0.5
"""Semicoarsening: an axis is coarsened when its mean coupling is at least
this fraction of the strongest axis's (so fully coarsened levels are left with
at most 2:1 anisotropy)."""


def full_offsets(dim: int) -> np.ndarray:
    """(3^dim, 3) offsets of the full stencil, ``s = (di+1)*3 + (dj+1)`` in 2-d and
    ``(di+1)*9 + (dj+1)*3 + (dl+1)`` in 3-d."""
    r = (-1, 0, 1)
    if dim == 2:
        return np.array([(a, b, 0) for a in r for b in r], dtype=np.int64)
    return np.array([(a, b, c) for a in r for b in r for c in r], dtype=np.int64)


def star_offsets(dim: int) -> np.ndarray:
    """(2 dim + 1, 3) offsets of the compact stencil: centre, then -/+ per axis."""
    out = [(0, 0, 0)]
    for a in range(dim):
        for d in (-1, 1):
            o = [0, 0, 0]
            o[a] = d
            out.append(tuple(o))
    return np.array(out, dtype=np.int64)


def axis_maps(n: int, bc: str) -> tuple[int, int, np.ndarray, np.ndarray]:
    """(lo, hi, im, ip): unknown range and neighbour maps of an axis.

    Periodic axes wrap; elsewhere the maps are clamped (a Neumann node on the
    wall has a zero coupling across it, a Dirichlet boundary node is not an
    unknown), so every index stays in range.
    """
    i = np.arange(n, dtype=np.int64)
    if bc == "periodic":
        return 0, n, (i - 1) % n, (i + 1) % n
    lo, hi = (1, n - 1) if bc == "dirichlet" else (0, n)
    return lo, hi, np.maximum(i - 1, 0), np.minimum(i + 1, n - 1)


def can_coarsen(n: int, bc: str) -> bool:
    """Whether an axis of ``n`` nodes has a coarser grid (at least 3 coarse nodes)."""
    return n >= (5 if bc == "periodic" else 4)


@dataclass
class AxisSplit:
    """The C/F splitting of one axis (see module notes).

    Attributes
    ----------
    nc : int
        Coarse nodes.
    kind : ndarray of int64, (n,)
        0 for C nodes, 1 for F nodes.
    pm, pp : ndarray of int64, (n,)
        Coarse index of the "-" and "+" parent (both the node's own for C nodes).
    sup, supb : ndarray of int64, (nc, 3)
        Fine nodes interpolated from each coarse node, and their bit (1 when the
        coarse node is their "+" parent); ``supn`` of them are used.
    supn : ndarray of int64, (nc,)
    """

    nc: int
    kind: np.ndarray
    pm: np.ndarray
    pp: np.ndarray
    sup: np.ndarray
    supb: np.ndarray
    supn: np.ndarray


def split_axis(n: int, bc: str, coarsen: bool) -> AxisSplit:
    """Split an axis of ``n`` nodes (``coarsen`` False: every node is a C node)."""
    i = np.arange(n, dtype=np.int64)
    if not coarsen:
        sup = np.zeros((n, 3), dtype=np.int64)
        sup[:, 0] = i
        return AxisSplit(n, np.zeros(n, np.int64), i.copy(), i.copy(), sup,
                         np.zeros((n, 3), np.int64), np.ones(n, np.int64))
    is_c = i % 2 == 0
    if bc != "periodic":
        is_c[-1] = True
    fine_of = np.flatnonzero(is_c)
    nc = fine_of.size
    cidx = np.full(n, -1, dtype=np.int64)
    cidx[fine_of] = np.arange(nc)
    _, _, im, ip = axis_maps(n, bc)
    pm = np.where(is_c, cidx, cidx[im])
    pp = np.where(is_c, cidx, cidx[ip])
    if np.any(pm < 0) or np.any(pp < 0):  # an F node next to an F node
        raise AssertionError("C/F splitting left an F node without C neighbours")
    sup = np.zeros((nc, 3), dtype=np.int64)
    supb = np.zeros((nc, 3), dtype=np.int64)
    sup[:, 0] = fine_of
    # Each coarse node's F children in the order (F node ascending, "-" parent
    # before "+"): a stable sort of the (parent, child, bit) list by parent.
    f = np.flatnonzero(~is_c)
    parent = np.stack([pm[f], pp[f]], axis=1).ravel()
    child = np.repeat(f, 2)
    bit = np.tile(np.array([0, 1], dtype=np.int64), f.size)
    order = np.argsort(parent, kind="stable")
    parent, child, bit = parent[order], child[order], bit[order]
    counts = np.bincount(parent, minlength=nc)
    if counts.max(initial=0) > 2:
        raise AssertionError("C/F splitting gave a coarse node more than two F children")
    slot = 1 + np.arange(parent.size) - np.repeat(np.cumsum(counts) - counts, counts)
    sup[parent, slot] = child
    supb[parent, slot] = bit
    return AxisSplit(nc, (~is_c).astype(np.int64), pm, pp, sup, supb, 1 + counts)


def fine_tables(sp: AxisSplit, n: int, bc: str) -> tuple[np.ndarray, ...]:
    """Per-axis tables of the Galerkin product (``P^T A P`` kernels).

    For fine node ``i`` and stencil step ``o`` in (-1, 0, 1): ``nb[i, o+1]`` is
    the neighbour ``q = i + o`` and ``rel[i, o+1, k] - 1`` the offset of its
    parent ``k`` (bit ``k``) from the "-" parent of ``i``, in -1..1 (periodic
    offsets wrapped). A C node has one parent: its ``k = 1`` entry is 1 (a
    valid index) and its weights on that corner are zero.
    """
    _, _, im, ip = axis_maps(n, bc)
    i = np.arange(n, dtype=np.int64)
    q = np.stack([im, i, ip], axis=1)  # (n, 3)
    nq = 1 + sp.kind[q]
    d = np.stack([sp.pm[q], sp.pp[q]], axis=2) - sp.pm[:, None, None]
    if bc == "periodic":
        d = np.where(d > 1, d - sp.nc, np.where(d < -1, d + sp.nc, d))
    used = np.arange(2)[None, None, :] < nq[..., None]
    if np.any(np.abs(d[used]) > 1):
        raise AssertionError("Galerkin product: parent beyond the coarse neighbourhood")
    rel = np.where(used, d + 1, 1).astype(np.int64)
    return np.ascontiguousarray(q), rel


def zero_outside(Pw: np.ndarray, splits, coarse_ranges) -> None:
    """Zero the weights on coarse parents that are not unknowns (Dirichlet
    boundary nodes, whose correction is zero), so that no kernel tests it."""
    dim = len(splits)
    for a, (sp, (lo, hi)) in enumerate(zip(splits, coarse_ranges)):
        for bit, parent in ((0, sp.pm), (1, sp.pp)):
            outside = np.flatnonzero((parent < lo) | (parent >= hi))
            if outside.size == 0:
                continue
            index = [slice(None)] * dim
            index[a] = outside
            for c in range(2 ** dim):
                if (c >> (dim - 1 - a)) & 1 == bit:
                    Pw[c][tuple(index)] = 0.0


def axis_strengths(S: np.ndarray, off: np.ndarray, dim: int, inner: tuple) -> np.ndarray:
    """Mean absolute coupling of the unknowns along each axis (``inner``: their slice)."""
    out = np.zeros(dim)
    planes = np.abs(S[(slice(None),) + tuple(inner)])
    for s in range(S.shape[0]):
        if not off[s].any():
            continue
        m = float(planes[s].mean())
        for a in range(dim):
            if off[s, a]:
                out[a] += m
    return out


def choose_axes(shape, bc: str, strengths: np.ndarray, semi: bool) -> list[bool]:
    """Which axes to coarsen: the coarsenable ones that are strongly coupled
    (``semi``; at least ``SEMI_THETA`` of the strongest), else all coarsenable ones."""
    able = [can_coarsen(n, bc) for n in shape]
    if semi and strengths.max() > 0:
        strong = [ok and c >= SEMI_THETA * strengths.max()
                  for ok, c in zip(able, strengths)]
        if any(strong):
            return strong
    return able
