"""The 9-point Galerkin-level kernels (residual, four-colour Gauss-Seidel) against
plain loops written from their definitions, on every boundary kind: Dirichlet
levels take the kernels' direct-indexing rows, the others the neighbour maps."""

import numpy as np
import pytest

from solvers.elliptic.multigrid.hierarchy import StencilLevel

SHAPES = [(7, 9), (8, 6), (10, 10)]
BCS = ["dirichlet", "neumann", "periodic"]


def _neighbour(i, d, n, bc):
    """Index of node i + d along an axis: wrapped (periodic), clamped otherwise."""
    return (i + d) % n if bc == "periodic" else min(max(i + d, 0), n - 1)


def _unknowns(n, bc):
    return range(1, n - 1) if bc == "dirichlet" else range(n)


def _stencil(shape, seed):
    rng = np.random.default_rng(seed)
    S = rng.uniform(-1.0, 0.2, (9,) + shape)
    S[4] = -(np.abs(np.delete(S, 4, axis=0)).sum(axis=0) + 0.5)  # dominant centre
    return S


def _row_sum(S, u, i, j, bc):
    nx, ny = u.shape
    total = 0.0
    for s in range(9):
        if s == 4:
            continue
        a = _neighbour(i, s // 3 - 1, nx, bc)
        b = _neighbour(j, s % 3 - 1, ny, bc)
        total += S[s, i, j] * u[a, b]
    return total


@pytest.mark.parametrize("shape", SHAPES)
@pytest.mark.parametrize("bc", BCS)
def test_residual_is_f_minus_the_stencil_sum(shape, bc):
    S = _stencil(shape, 1)
    rng = np.random.default_rng(2)
    u, f = rng.standard_normal(shape), rng.standard_normal(shape)
    level = StencilLevel(shape, bc, S)
    r = np.zeros(shape)
    norm = level.residual_of(u, f, r)
    expect = np.zeros(shape)
    for i in _unknowns(shape[0], bc):
        for j in _unknowns(shape[1], bc):
            expect[i, j] = f[i, j] - S[4, i, j] * u[i, j] - _row_sum(S, u, i, j, bc)
    np.testing.assert_allclose(r, expect, rtol=1e-13, atol=1e-13)
    assert norm == pytest.approx(np.sqrt((expect ** 2).sum()), rel=1e-12)


# Periodic grids of odd length couple two nodes of a colour across the seam,
# where the order inside a colour matters: they keep even lengths here.
SWEEP_CASES = [(shape, bc) for shape in SHAPES for bc in BCS
               if bc != "periodic" or (shape[0] % 2 == 0 and shape[1] % 2 == 0)]


@pytest.mark.parametrize("shape, bc", SWEEP_CASES)
@pytest.mark.parametrize("reverse", [False, True])
def test_sweeps_are_four_colour_gauss_seidel(shape, bc, reverse):
    """Colours (i % 2, j % 2) in the order (0,0), (0,1), (1,0), (1,1), reversed
    for the adjoint; two sweeps in one call equal two calls."""
    S = _stencil(shape, 3)
    rng = np.random.default_rng(4)
    u0, f = rng.standard_normal(shape), rng.standard_normal(shape)
    level = StencilLevel(shape, bc, S, u=u0.copy(), f=f.copy())
    level.gs_sweep(reverse, 2)
    expect = u0.copy()
    colours = [(0, 0), (0, 1), (1, 0), (1, 1)]
    for _ in range(2):
        for ci, cj in (colours[::-1] if reverse else colours):
            for i in _unknowns(shape[0], bc):
                for j in _unknowns(shape[1], bc):
                    if i % 2 == ci and j % 2 == cj:
                        expect[i, j] = (f[i, j] - _row_sum(S, expect, i, j, bc)) / S[4, i, j]
    np.testing.assert_allclose(level.u, expect, rtol=1e-12, atol=1e-12)
    twice = StencilLevel(shape, bc, S, u=u0.copy(), f=f.copy())
    twice.gs_sweep(reverse)
    twice.gs_sweep(reverse)
    assert np.array_equal(twice.u, level.u)
