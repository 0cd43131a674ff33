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
produced the cached answer; the runner records it).
"""

from __future__ import annotations

import numpy as np

from solvers.elliptic.methods import solve

# Above these sizes SuperLU's fill-in makes it slow (2-d 1025^2: ~15 s;
# 3-d 33^3: ~10 s), while the transform solves take milliseconds.
DIRECT_MAX_UNKNOWNS = {2: 300_000, 3: 6_000}
REFERENCE_RTOL = 1e-15


def reference_method(dim: int, n: int, bc: str, constant: bool) -> str:
    """The method ``exact_discrete`` uses for such a grid (module notes)."""
    if n ** dim <= DIRECT_MAX_UNKNOWNS[dim]:
        return "direct"
    if constant and bc == "dirichlet":
        return "dst"
    if constant and bc == "periodic":
        return "fft"
    return "mg-cg"


def _choose(problem) -> str:
    constant = problem.k is None and problem.stencil is None
    return reference_method(problem.dim, problem.n, problem.bc, constant)


def exact_discrete(problem, remove_mean: bool = False) -> np.ndarray:
    """Full-grid exact discrete solution of ``problem`` (cached per instance)."""
    key = ("exact_discrete", bool(remove_mean))
    if key not in problem.cache:
        method = _choose(problem)
        opts = {"remove_mean": remove_mean} if method != "dst" else {}
        if method == "mg-cg":
            opts.update(rtol=REFERENCE_RTOL, maxiter=200)
        problem.cache[key] = solve(problem, method, **opts).u
        problem.cache[key + ("method",)] = method
    return problem.cache[key]


def exact_discrete_method(problem, remove_mean: bool = False) -> str | None:
    """Which solver produced the cached exact discrete solution (or None)."""
    return problem.cache.get(("exact_discrete", bool(remove_mean), "method"))
