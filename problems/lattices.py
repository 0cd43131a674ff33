"""Regular particle lattices in 1, 2 and 3 dimensions.

A lattice is a block of ``counts[a]`` cells along each axis ``a``, each cell of
size ``cell[a]`` (cells may be rectangular), starting at ``origin``. Two kinds:

* ``"cubic"`` -- one particle per cell, at the cell centre (offset 1/2 on every
  axis). Defined in 1, 2 and 3 dimensions.
* ``"bcc"`` -- body-centred: two particles per cell, at offsets 1/4 and 3/4 on
  every axis (the corner/centre basis shifted by a quarter cell so that no
  particle sits on a cell face). In 2-d this is the centred rectangular lattice.
  Defined in 2 and 3 dimensions only.

Because every cell lies wholly inside the block, a block of whole cells tiles a
periodic box exactly: the images of the lattice across the period continue it
without a seam.
"""

from __future__ import annotations

from numbers import Integral

import numpy as np

LATTICE_KINDS = ("cubic", "bcc")
"""Names accepted by the lattice functions."""

_OFFSETS = {"cubic": (0.5,), "bcc": (0.25, 0.75)}


def validate_kind(kind: str, dim: int) -> str:
    """Return ``kind`` if it is a lattice defined in ``dim`` dimensions.

    Raises
    ------
    ValueError
        For an unknown kind, a dimension other than 1, 2, 3, or ``"bcc"`` in 1-d.
    """
    if dim not in (1, 2, 3):
        raise ValueError(f"lattice dimension must be 1, 2 or 3; got {dim!r}")
    if kind not in LATTICE_KINDS:
        raise ValueError(f"unknown lattice {kind!r}; known lattices: {', '.join(LATTICE_KINDS)}")
    if kind == "bcc" and dim == 1:
        raise ValueError("the 'bcc' lattice needs dim 2 or 3; use 'cubic' in 1-d")
    return kind


def particles_per_cell(kind: str, dim: int) -> int:
    """Number of particles in one cell: 1 for cubic, 2 for bcc."""
    return len(_OFFSETS[validate_kind(kind, dim)])


def layers_per_cell(kind: str, dim: int) -> int:
    """Distinct particle planes per cell along any one axis (1 cubic, 2 bcc)."""
    return particles_per_cell(kind, dim)


def number_density(cell, kind: str) -> float:
    """Particles per unit volume (length, area) of a lattice with cell size ``cell``."""
    cell = _as_sizes(cell)
    return particles_per_cell(kind, cell.size) / float(np.prod(cell))


def mean_spacing(cell, kind: str) -> float:
    """The mean interparticle spacing (volume per particle)^(1/dim)."""
    cell = _as_sizes(cell)
    return (float(np.prod(cell)) / particles_per_cell(kind, cell.size)) ** (1.0 / cell.size)


def lattice_positions(counts, cell, origin, kind: str = "cubic") -> np.ndarray:
    """Positions of a block of lattice cells.

    Parameters
    ----------
    counts : sequence of int
        Cells along each axis (>= 1); its length is the dimension.
    cell : sequence of float
        Cell size along each axis (> 0).
    origin : sequence of float
        Lower corner of the block.
    kind : {"cubic", "bcc"}
        Lattice kind (see module notes).

    Returns
    -------
    ndarray, shape (prod(counts) * particles_per_cell, dim)
        Positions, ordered by cell (first axis slowest), then by basis point.

    Raises
    ------
    ValueError
        For counts < 1 or not integers, sizes <= 0 or non-finite, mismatched
        lengths, or an unknown or unsupported lattice kind.
    """
    counts = _as_counts(counts)
    dim = counts.size
    cell = _as_sizes(cell)
    origin = np.asarray(origin, dtype=float).reshape(-1)
    if cell.size != dim or origin.size != dim:
        raise ValueError(f"counts, cell and origin must have the same length; got "
                         f"{dim}, {cell.size}, {origin.size}")
    if not np.all(np.isfinite(origin)):
        raise ValueError("lattice origin must be finite")
    offsets = _OFFSETS[validate_kind(kind, dim)]
    axes = [np.arange(n, dtype=float) for n in counts]
    corners = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, dim)
    basis = np.array([[o] * dim for o in offsets])
    unit = (corners[:, None, :] + basis[None, :, :]).reshape(-1, dim)
    return origin + unit * cell


def periodic_lattice(box_lo, box_hi, counts, kind: str = "cubic") -> np.ndarray:
    """A lattice that tiles the box [box_lo, box_hi) exactly with ``counts`` cells.

    The cell size is (box_hi - box_lo) / counts on each axis, so the periodic
    images continue the lattice seamlessly.
    """
    lo = np.asarray(box_lo, dtype=float).reshape(-1)
    hi = np.asarray(box_hi, dtype=float).reshape(-1)
    counts = _as_counts(counts)
    if lo.size != counts.size or hi.size != counts.size:
        raise ValueError("box_lo, box_hi and counts must have the same length")
    if not np.all(hi > lo):
        raise ValueError("box_hi must exceed box_lo on every axis")
    return lattice_positions(counts, (hi - lo) / counts, lo, kind)


def whole_cells(length: float, cell: float, what: str = "length") -> int:
    """The integer number of cells of size ``cell`` in ``length``.

    Raises
    ------
    ValueError
        If ``length / cell`` is not an integer to within 1e-9 relative.
    """
    ratio = length / cell
    n = int(round(ratio))
    if n < 1 or abs(ratio - n) > 1e-9 * max(1.0, ratio):
        raise ValueError(f"{what} {length!r} is not a whole number of cells of size "
                         f"{cell!r} (ratio {ratio!r})")
    return n


def _as_counts(counts) -> np.ndarray:
    values = list(np.atleast_1d(counts))
    for n in values:
        if isinstance(n, bool) or not isinstance(n, Integral) or n < 1:
            raise ValueError(f"cell counts must be integers >= 1; got {list(values)!r}")
    return np.array(values, dtype=np.int64)


def _as_sizes(cell) -> np.ndarray:
    cell = np.asarray(cell, dtype=float).reshape(-1)
    if cell.size not in (1, 2, 3):
        raise ValueError(f"cell must have 1, 2 or 3 sizes; got {cell.size}")
    if not np.all(np.isfinite(cell)) or np.any(cell <= 0.0):
        raise ValueError(f"cell sizes must be finite and > 0; got {cell.tolist()}")
    return cell


def isotropy_ratio(cell, kind: str) -> float:
    """Largest over smallest cell edge (1 for an isotropic lattice)."""
    cell = _as_sizes(cell)
    validate_kind(kind, cell.size)
    return float(cell.max() / cell.min()) if cell.size > 1 else 1.0


def lattice_density_error(kernel: str, eta: float, dim: int = 1) -> float:
    """Relative error of the SPH density at a particle of a uniform cubic lattice.

    The density sum rho(h) = sum_j m W(r_j, h) over a unit-spacing lattice
    with h from the same rule as the runs, rho h^dim = m eta^dim (solved by
    fixed-point iteration), minus 1. It is the lattice bias that floors the
    L1 density error of a 1-d Riemann run at the kernel's resolution.
    """
    from solvers.sph.kernels import get_kernel, kernel_values

    reach = int(np.ceil(get_kernel(kernel).support * eta * 1.5)) + 1
    axes = [np.arange(-reach, reach + 1, dtype=float)] * dim
    r = np.sqrt(sum(a ** 2 for a in np.meshgrid(*axes, indexing="ij"))).ravel()
    h = float(eta)
    for _ in range(200):
        rho = float(np.sum(kernel_values(kernel, r, np.full_like(r, h), dim)[0]))
        h_new = eta / rho ** (1.0 / dim)
        if abs(h_new - h) < 1e-14 * h:
            break
        h = h_new
    return rho - 1.0


__all__ = [
    "lattice_density_error",
    "LATTICE_KINDS", "validate_kind", "particles_per_cell", "layers_per_cell",
    "number_density", "mean_spacing", "lattice_positions", "periodic_lattice",
    "whole_cells", "isotropy_ratio",
]
