"""Work and memory budgets of the elliptic methods, estimated before any work.

Public API
----------
per_decade(method, problem, omega=None) -> float
    Expected iterations per decade of residual reduction on the model problem
    (the constant-coefficient box of the same size and boundary kind): the
    classical spectral radii ``rho_J = cos(pi h)`` (``cos(2 pi h)`` on the
    unit torus), ``rho_GS = rho_J^2``, Young's SOR radius for the ``omega``
    used, CG's ``ln((sqrt(kappa) + 1)/(sqrt(kappa) - 1))`` with
    ``kappa = cot^2(pi h/2)``, and ``MULTIGRID_FACTOR`` per cycle for the
    multigrid family. Variable coefficients converge more slowly than the
    model; the stopping rules (``stopping.Monitor``) detect it.
memory_bytes(method, dim, n, operator="k", coarsening="auto") -> int
    Peak bytes a solve allocates besides the problem's own arrays (``n``
    points per side; ``operator``: ``"one"`` (k = 1), ``"k"`` (isotropic or
    per-axis k) or ``"stencil"`` (a general 3^dim-point operator)).
available_bytes() -> int | None
    Memory the machine has available now (``MemAvailable`` of
    ``/proc/meminfo``, else physical pages), None when unknown.

The memory model counts full-grid float64 arrays (8 bytes per point) per
method and level; its constants were read off the implementations, and
``tests/elliptic/test_budget.py`` checks them against the peak traced
allocation (tracemalloc) of real solves.
"""

from __future__ import annotations

import math
import os

MULTIGRID_FACTOR = 0.2
"""Residual reduction per cycle the multigrid family is expected to reach
(the issue-12 target on stiff problems; smooth problems do better)."""

_LN10 = math.log(10.0)


def _rho_jacobi(problem) -> float:
    h = problem.h * (2.0 if problem.bc == "periodic" else 1.0)
    return math.cos(math.pi * min(h, 0.5))


def _sor_radius(rho_j: float, omega: float) -> float:
    """Young's spectral radius of SOR (consistently ordered) for ``omega``."""
    omega_opt = 2.0 / (1.0 + math.sqrt(max(1.0 - rho_j * rho_j, 0.0)))
    if omega >= omega_opt:
        return omega - 1.0
    disc = omega * omega * rho_j * rho_j - 4.0 * (omega - 1.0)
    return ((omega * rho_j + math.sqrt(max(disc, 0.0))) / 2.0) ** 2


def _decade(rho: float) -> float:
    if not 0.0 < rho < 1.0:
        return 1.0 if rho <= 0.0 else float("inf")
    return _LN10 / -math.log(rho)


def per_decade(method: str, problem, omega: float | None = None) -> float:
    """Expected iterations per decade of residual reduction (module notes)."""
    rho_j = _rho_jacobi(problem)
    if method == "jacobi":
        return _decade(rho_j)
    if method == "gauss-seidel":
        return _decade(rho_j ** 2)
    if method in ("sor", "red-black"):
        if omega is None:
            omega = 1.0 if method == "red-black" else 2.0 / (1.0 + math.sin(math.pi * problem.h))
        return _decade(_sor_radius(rho_j, float(omega)))
    if method == "cg":
        h = problem.h * (2.0 if problem.bc == "periodic" else 1.0)
        root_kappa = 1.0 / math.tan(math.pi * min(h, 0.5) / 2.0)
        if root_kappa <= 1.0:
            return 1.0
        return _LN10 / math.log((root_kappa + 1.0) / (root_kappa - 1.0))
    return _decade(MULTIGRID_FACTOR)


# Full-grid arrays (of the fine grid) a method allocates, by operator kind.
# Relaxation: iterate (+ Jacobi's second iterate); CG: u, r, z, p, q and
# temporaries; multigrid level 0: u, r (+ dinv for Jacobi smoothing) and the
# coarse levels (1/3 in 2-d, 1/7 in 3-d of level 0 with full coarsening).
_FINE_ARRAYS = {"jacobi": 3, "gauss-seidel": 2, "red-black": 2, "sor": 2, "cg": 8,
                "dst": 6, "fft": 6}
_GALERKIN_PER_POINT = {2: 4 + 9, 3: 8 + 27}  # P weights + coarse stencil entries


def memory_bytes(method: str, dim: int, n: int, operator: str = "k",
                 coarsening: str = "auto") -> int:
    """Peak extra bytes of one solve (module notes)."""
    points = float(n) ** dim
    word = 8.0
    if method in _FINE_ARRAYS:
        arrays = _FINE_ARRAYS[method] + (dim if operator == "k" else 0)
        if operator == "stencil" and method == "cg":
            arrays += 1
        return int(arrays * points * word)
    if method == "direct" or method.startswith("pyamg"):
        # sparse matrix (nnz ~ 3^dim or 2 dim + 1 per row, CSR: 12 bytes per entry)
        nnz = (3 ** dim if operator == "stencil" else 2 * dim + 1) * points
        if method == "direct":
            # SuperLU fill-in of a nested-dissection-like ordering: ~ N log2 N in
            # 2-d, ~ N^(4/3) in 3-d entries (measured ~30 and ~3 entries/unknown
            # at 257^2 and 17^3); 16 bytes per factor entry (value + index).
            fill = (30.0 * points * max(math.log2(points) / 16.0, 1.0) if dim == 2
                    else 3.0 * points ** (4.0 / 3.0))
            return int(nnz * 12 + fill * 16 + 6 * points * word)
        # PyAMG: matrix, hierarchy (~2x the matrix), vectors
        return int(3 * nnz * 12 + 10 * points * word)
    # multigrid family
    coarse_fraction = 1.0 / 3.0 if dim == 2 else 1.0 / 7.0
    level0 = 3 + (dim if operator == "k" else 0) + (3 ** dim if operator == "stencil" else 0)
    if method == "mg-cg":
        level0 += 6
    galerkin = coarsening != "geometric" or operator != "one"
    if galerkin:
        # level-0 P weights, its compact stencil during set-up, coarse stencils
        setup = (2 ** dim + 2 * dim + 1) + _GALERKIN_PER_POINT[dim] * coarse_fraction * 3
        # semicoarsening can keep up to twice the points of full coarsening
        coarse = coarse_fraction * 2 * (3 + 3 ** dim + 2 ** dim)
        arrays = level0 + setup + coarse
    else:
        arrays = level0 + coarse_fraction * (3 + dim)
    return int(arrays * points * word)


def available_bytes() -> int | None:
    """Bytes of memory available now, or None when the platform does not say."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None
