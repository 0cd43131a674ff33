"""Multigrid cycles (V, W, F) and full multigrid on a prebuilt hierarchy.

All work arrays live in the levels (see :mod:`solvers.elliptic.multigrid.levels`), so
a cycle allocates nothing proportional to the grid. Coarse levels carry
corrections with homogeneous boundaries; level 0 carries the iterate with the
problem's boundary values.

The cycles use the level interface (``levels.LevelInterface``: ``smooth``,
``residual``, ``restrict_residual``, ``correct``), so the same code runs the
geometric and the Galerkin hierarchies.

Smoothing order: pre-smoothing runs the forward order (red then black). With
``symmetric=True`` the post-smoothing runs the adjoint (reverse) order, so
that one cycle from a zero guess is a symmetric (definite) preconditioner
given that restriction is a multiple of the transposed prolongation and the
coarsest solve is exact; otherwise the post-smoothing runs the forward order
as well (the usual solver choice: a black sweep last leaves the black
residuals zero, and the next pre-smoothing red sweep is not wasted).
"""

from __future__ import annotations

from .fmg import cubic_interpolate

CYCLE_GAMMA = {"V": 1, "W": 2}
CYCLES = ("V", "W", "F")
SYMMETRIC_CYCLES = ("V", "W")
"""Cycles that are palindromes (an F-cycle is not: F then V on the coarse grid)."""


def cycle(levels, coarse_solver, depth, kind, pre, post, symmetric) -> None:
    """One multigrid cycle on ``levels[depth]`` for ``L u = f`` there.

    Parameters
    ----------
    levels : list of Level
    coarse_solver : CoarseSolver
        Direct solver of the last level.
    depth : int
        Level index the cycle starts on.
    kind : {"V", "W", "F"}
    pre, post : int
        Red-black sweeps before and after the coarse-grid correction.
    symmetric : bool
        Reverse the colour order of the post-smoothing.
    """
    if depth == len(levels) - 1:
        coarse_solver.solve()
        return
    fine, coarse = levels[depth], levels[depth + 1]
    fine.smooth(pre, False)
    fine.residual()
    fine.restrict_residual(coarse)
    coarse.u[...] = 0.0
    if kind == "F":
        # F-cycle: an F-cycle then a V-cycle on the coarse grid.
        cycle(levels, coarse_solver, depth + 1, "F", pre, post, symmetric)
        cycle(levels, coarse_solver, depth + 1, "V", pre, post, symmetric)
    else:
        for _ in range(CYCLE_GAMMA[kind]):
            cycle(levels, coarse_solver, depth + 1, kind, pre, post, symmetric)
    fine.correct(coarse)
    fine.smooth(post, symmetric)


def full_multigrid(levels, coarse_solver, boundary_values, kind, pre, post,
                   cycles_per_level=1) -> None:
    """Full multigrid: solve on the coarsest grid, interpolate up, cycle each level.

    Parameters
    ----------
    levels : list of Level
        ``levels[0].f`` holds the source and ``levels[0].u`` the Dirichlet
        boundary values (its interior is overwritten).
    boundary_values : bool
        Whether level 0 has (possibly inhomogeneous) Dirichlet boundary values
        to inject onto the coarse grids; False for periodic problems.
    kind, pre, post : as in :func:`cycle`
    cycles_per_level : int
        Cycles on each level after interpolation.

    Notes
    -----
    The source is restricted by full weighting and the boundary values by
    injection, so every coarse level solves the coarse discretisation of the
    same problem; the coarse solution, interpolated by cubics
    (:mod:`solvers.elliptic.multigrid.fmg`), is the initial guess one level finer.
    """
    last = len(levels) - 1
    for d in range(last):
        fine, coarse = levels[d], levels[d + 1]
        fine.restrict_to(coarse, fine.f, coarse.f)
        coarse.u[...] = 0.0
        if boundary_values:
            _inject_boundary(fine.u, coarse.u)
    coarse_solver.solve()
    for d in range(last - 1, -1, -1):
        cubic_interpolate(levels[d + 1].u, levels[d], levels[d].bc)
        for _ in range(cycles_per_level):
            cycle(levels, coarse_solver, d, kind, pre, post, False)


def nested_iteration(levels, coarse_solver, kind, pre, post) -> None:
    """Full multigrid on a Galerkin hierarchy, in correction form.

    The residual of ``levels[0].u`` is restricted (``P^T``) to every level,
    the coarsest correction equation solved, and each level's correction
    interpolated (``P``) as the initial guess one level finer and improved by
    one cycle. The interpolation is the operator-dependent ``P`` (second
    order), so one pass ends at a few times the discretisation error rather
    than below it (the geometric pass interpolates by cubics).
    """
    last = len(levels) - 1
    top = levels[0]
    top.residual()
    if last == 0:
        coarse_solver.solve()
        return
    top.restrict_residual(levels[1])
    for d in range(1, last):
        levels[d].transfer.restrict(levels[d].f, levels[d + 1].f)
    levels[last].u[...] = 0.0
    coarse_solver.solve()
    for d in range(last - 1, 0, -1):
        levels[d].transfer.prolong(levels[d + 1].u, levels[d].u, False)
        cycle(levels, coarse_solver, d, kind, pre, post, False)
    top.correct(levels[1])
    cycle(levels, coarse_solver, 0, kind, pre, post, False)


def _inject_boundary(fine_u, coarse_u):
    """Coarse Dirichlet boundary values = fine values at the coincident nodes."""
    dim = fine_u.ndim
    sub = fine_u[(slice(None, None, 2),) * dim]
    for axis in range(dim):
        for end in (0, -1):
            sl = [slice(None)] * dim
            sl[axis] = end
            coarse_u[tuple(sl)] = sub[tuple(sl)]
