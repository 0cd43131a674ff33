"""Every method matches the sparse direct reference on random small problems."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from solvers.elliptic.methods import DIRECT_METHODS, METHODS, solve
from tests.elliptic.helpers import installed, random_problem

RTOL = 1e-8


def _applicable(method, p):
    if not installed(method):
        return False  # an optional peer (PyAMG) not installed here
    if method == "dst":
        return p.bc == "dirichlet" and p.k is None
    if method == "fft":
        return p.bc == "periodic" and p.k is None
    if method == "jacobi" and p.singular:
        return False  # eigenvalue -1 (checkerboard): Jacobi cannot converge there
    if method == "red-black" and p.bc == "periodic" and p.n % 2:
        return False  # refused: colours clash across the seam
    if method in ("multigrid", "mg-cg"):
        return False  # covered with admissible sizes by the multigrid tests
    return True


def _check_all(p):
    opts = {"remove_mean": True} if p.singular else {}
    ref = solve(p, "direct", **opts).u
    scale = np.max(np.abs(ref))
    checked = 0
    for method in METHODS:
        if not _applicable(method, p):
            continue
        if method in DIRECT_METHODS:
            r = solve(p, method, **opts)
        else:
            r = solve(p, method, tol=1e-13, stop="residual", maxiter=50000, **opts)
            assert r.converged, (method, r.stop_reason)
        err = np.max(np.abs(r.u - ref)) / scale
        assert err < RTOL, (method, err)
        checked += 1
    assert checked >= 4


@settings(max_examples=15)
@given(n=st.integers(4, 14), seed=st.integers(0, 2**32 - 1),
       bc=st.sampled_from(["dirichlet", "periodic", "neumann"]),
       coefficient=st.sampled_from(["one", "variable", "anisotropic"]))
def test_random_2d_problems_agree_with_direct(n, seed, bc, coefficient):
    _check_all(random_problem(np.random.default_rng(seed), 2, n, bc, coefficient))


@settings(max_examples=6)
@given(n=st.integers(4, 7), seed=st.integers(0, 2**32 - 1),
       bc=st.sampled_from(["dirichlet", "periodic", "neumann"]),
       coefficient=st.sampled_from(["one", "variable"]))
def test_random_3d_problems_agree_with_direct(n, seed, bc, coefficient):
    _check_all(random_problem(np.random.default_rng(seed), 3, n, bc, coefficient))


@pytest.mark.parametrize("bc", ["dirichlet", "periodic", "neumann"])
@pytest.mark.parametrize("dim", [2, 3])
def test_direct_solution_satisfies_the_operator(bc, dim):
    """The reference itself: residual at round-off, computed by the numba operator."""
    from solvers.elliptic.operators import residual_norm

    p = random_problem(np.random.default_rng(7), dim, 9, bc, "variable")
    r = solve(p, "direct", remove_mean=p.singular) if p.singular else solve(p, "direct")
    assert residual_norm(p, r.u) < 1e-9 * np.linalg.norm(p.f.ravel()) * p.n**2 / 4
