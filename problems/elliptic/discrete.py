"""The exact discrete solution of a grid problem (the true-error reference).

``exact_discrete(problem)`` solves ``L u = f`` exactly (to round-off) and
caches the answer on the problem instance (``GridProblem.cache``). It uses the
sparse direct solve (``method="direct"``) up to ``DIRECT_MAX_UNKNOWNS[dim]``
unknowns; larger constant-coefficient Dirichlet and periodic boxes use the
sine/FFT transform solve, which the tests check against the sparse direct
solve. Larger variable-coefficient (and Neumann) problems, where SuperLU's
fill-in would take minutes and gigabytes, use ``mg-cg`` run until it
stagnates at the round-off floor of the residual (``REFERENCE_RTOL`` is far
below it): as exact as float64 allows, like the direct solve, but not
independent of the multigrid code (``exact_discrete_method`` says which one
produced the answer; the runner records it). When the method under test is
``mg-cg`` itself, ``multigrid`` (a different iteration on the same
hierarchy) computes the reference instead, so that the true error is not
that of a run against itself; where ``multigrid`` does not reach the floor
within ``REFERENCE_MAXITER`` cycles (the rotated anisotropy: ~0.9 per cycle),
``mg-cg`` does it after all, and the method name says so.

An iterative reference that ends neither converged nor at the round-off floor
is still returned, with ``" (not at the round-off floor: ||r||/||f|| = ...)"``
appended to its method name, so that a record never passes it off as exact.
"""

from __future__ import annotations

import numpy as np

from solvers.elliptic.methods import solve

# Above these sizes SuperLU's fill-in makes it slow (2-d 1025^2: ~15 s;
# 3-d 33^3: ~10 s), while the transform solves take milliseconds.
DIRECT_MAX_UNKNOWNS = {2: 300_000, 3: 6_000}
REFERENCE_RTOL = 1e-15
REFERENCE_MAXITER = 200
ITERATIVE = ("mg-cg", "multigrid")


def reference_method(dim: int, n: int, bc: str, constant: bool) -> str:
    """The method ``exact_discrete`` uses for such a grid (module notes)."""
    if n ** dim <= DIRECT_MAX_UNKNOWNS[dim]:
        return "direct"
    if constant and bc == "dirichlet":
        return "dst"
    if constant and bc == "periodic":
        return "fft"
    return "mg-cg"


def _candidates(problem, avoid: str | None) -> list[str]:
    constant = problem.k is None and problem.stencil is None
    method = reference_method(problem.dim, problem.n, problem.bc, constant)
    return ["multigrid", "mg-cg"] if method == avoid == "mg-cg" else [method]


def at_floor(res) -> bool:
    """Whether an iterative reference solve ended as exact as float64 allows."""
    return res.converged or "round-off floor" in res.stop_reason


def exact_discrete(problem, remove_mean: bool = False,
                   avoid: str | None = None) -> np.ndarray:
    """Full-grid exact discrete solution of ``problem`` (cached per instance).

    Parameters
    ----------
    problem : GridProblem
    remove_mean : bool
        Solve the projected (zero-mean source) problem of an incompatible
        singular one.
    avoid : str, optional
        The method under test; where the reference would be computed by that
        same method (``mg-cg``), ``multigrid`` to the floor is tried first
        (module notes).

    Returns
    -------
    numpy.ndarray
        The full-grid solution; ``exact_discrete_method`` names its method.
    """
    for method in _candidates(problem, avoid):
        key = ("exact_discrete", bool(remove_mean), method)
        if key not in problem.cache:
            opts = {"remove_mean": remove_mean} if method != "dst" else {}
            label = method
            if method in ITERATIVE:
                opts.update(rtol=REFERENCE_RTOL, maxiter=REFERENCE_MAXITER)
            res = solve(problem, method, **opts)
            if method in ITERATIVE and not at_floor(res):
                rel = res.residual_history[-1] / max(res.residual_history[0], 1e-300)
                label = f"{method} (not at the round-off floor: ||r||/||r0|| = {rel:.1e})"
            problem.cache[key] = (res.u, label)
        u, label = problem.cache[key]
        if label == method:
            break
    problem.cache[("exact_discrete_method", bool(remove_mean))] = label
    return u


def exact_discrete_method(problem, remove_mean: bool = False) -> str | None:
    """Which solver produced the last exact discrete solution asked for (or None)."""
    return problem.cache.get(("exact_discrete_method", bool(remove_mean)))
