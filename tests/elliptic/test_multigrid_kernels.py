"""Multigrid building blocks checked against independent properties.

The level kernels must apply exactly the project's operator
(``operators.residual``), the fused red-black sweep must equal two half-sweeps,
serial and parallel runs must agree bit for bit, the transfers must be exact on
the functions they are built for, restriction must be the (weighted) adjoint of
prolongation, and the mg-cg preconditioner must be symmetric and definite.
"""

import numba
import numpy as np
import pytest

from solvers.elliptic.direct import axis_neighbours
from solvers.elliptic.grid import GridProblem
from solvers.elliptic.multigrid.cycles import cycle
from solvers.elliptic.multigrid.levels import Level, build_levels
from solvers.elliptic.multigrid.solver import VCyclePreconditioner
from solvers.elliptic.operators import residual

CASES = [  # (dim, bc, n, coefficient kind)
    (2, "dirichlet", 17, None), (2, "dirichlet", 17, "iso"), (2, "periodic", 16, "iso"),
    (2, "neumann", 17, "aniso"), (2, "periodic", 16, None), (2, "neumann", 17, None),
    (3, "dirichlet", 9, None), (3, "dirichlet", 9, "iso"), (3, "periodic", 8, "aniso"),
    (3, "neumann", 9, "iso"),
]


def random_problem(rng, dim, bc, n, kind):
    shape = (n,) * dim
    k = None
    if kind == "iso":
        k = np.exp(rng.uniform(-2, 2, shape))
    elif kind == "aniso":
        k = np.exp(rng.uniform(-2, 2, (dim,) + shape))
    f = rng.standard_normal(shape)
    boundary = rng.standard_normal(shape) if bc == "dirichlet" else None
    return GridProblem(f=f, h=1.0 / (n - 1), bc=bc, boundary=boundary, k=k)


@pytest.mark.parametrize("dim,bc,n,kind", CASES)
def test_level_residual_is_the_project_operator(dim, bc, n, kind):
    rng = np.random.default_rng(1)
    p = random_problem(rng, dim, bc, n, kind)
    u = p.initial_guess(rng.standard_normal(p.f.shape))
    levels, _ = build_levels(p, p.f, u)
    norm = levels[0].residual()
    ref = residual(p, u)
    assert np.allclose(levels[0].r, ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())
    assert norm == pytest.approx(np.linalg.norm(ref), rel=1e-12)


def half_sweep_reference(p, u, colour):
    """Red-black half-sweep in numpy from the project's own neighbour maps:
    every unknown of one colour solves its equation with the others fixed."""
    im, ip, fw, fe = axis_neighbours(p.n, p.bc)
    kf = p.face_coefficients()
    kf = np.ones((p.dim,) + u.shape) if kf is None else kf
    s = np.zeros_like(u)
    d = np.zeros_like(u)
    for a in range(p.dim):
        km, kp = np.take(kf[a], fw, axis=a), np.take(kf[a], fe, axis=a)
        s += km * np.take(u, im % p.n, axis=a) + kp * np.take(u, ip % p.n, axis=a)
        d += km + kp
    idx = np.indices(u.shape)
    mask = (idx.sum(axis=0) % 2 == colour) & (p.weights() > 0)
    u[mask] = ((s - p.h ** 2 * p.f) / d)[mask]


@pytest.mark.parametrize("dim,bc,n,kind", CASES)
def test_fused_sweep_equals_two_half_sweeps(dim, bc, n, kind):
    rng = np.random.default_rng(2)
    p = random_problem(rng, dim, bc, n, kind)
    levels, _ = build_levels(p, p.f, p.initial_guess(rng.standard_normal(p.f.shape)))
    top = levels[0]
    u0 = top.u.copy()
    for first in (0, 1):
        ref = u0.copy()
        half_sweep_reference(p, ref, first)
        half_sweep_reference(p, ref, 1 - first)
        for par in (0, 1):
            top.u[...] = u0
            top.par = par
            top.sweep(first)
            assert np.allclose(top.u, ref, rtol=1e-13, atol=1e-13 * np.abs(ref).max())
        assert not np.allclose(ref, u0)


def test_sweep_zeroes_the_residual_of_its_last_colour():
    rng = np.random.default_rng(3)
    p = random_problem(rng, 2, "neumann", 17, "iso")
    levels, _ = build_levels(p, p.f, rng.standard_normal(p.f.shape))
    top = levels[0]
    top.sweep(0)  # red then black
    top.residual()
    i, j = np.indices(p.f.shape)
    black = (i + j) % 2 == 1
    assert np.abs(top.r[black]).max() < 1e-10 * np.abs(top.r[~black]).max()


@pytest.mark.parametrize("dim,bc,n,kind", [CASES[0], CASES[1], CASES[2], CASES[3],
                                           CASES[6], CASES[7], CASES[8]])
def test_serial_and_parallel_cycles_agree(dim, bc, n, kind):
    """Every level forced parallel (all threads) versus every level serial."""
    rng = np.random.default_rng(4)
    p = random_problem(rng, dim, bc, n, kind)
    f = p.f - (p.f.mean() if bc != "dirichlet" else 0.0)
    u0 = p.initial_guess(rng.standard_normal(p.f.shape))
    out = []
    for par in (0, 1):
        levels, coarse = build_levels(p, f, u0.copy())
        for lev in levels:
            lev.par = par
        cycle(levels, coarse, 0, "W", 2, 1, False)
        out.append(levels[0].u.copy())
        cycle(levels, coarse, 0, "F", 1, 1, True)
        out.append(levels[0].u.copy())
    assert numba.get_num_threads() >= 1
    assert np.array_equal(out[0], out[2]) and np.array_equal(out[1], out[3])


@pytest.mark.parametrize("dim,bc,nc", [(2, "dirichlet", 9), (2, "periodic", 8),
                                       (2, "neumann", 9), (3, "dirichlet", 5),
                                       (3, "periodic", 4), (3, "neumann", 5)])
def test_prolongation_is_exact_for_multilinear_functions(dim, bc, nc):
    nf = 2 * nc if bc == "periodic" else 2 * (nc - 1) + 1
    fine, coarse = Level(nf, 0.5, dim, bc, None), Level(nc, 1.0, dim, bc, None)
    rng = np.random.default_rng(5)
    if bc == "periodic":  # periodic grids reproduce constants only
        func = lambda *x: 3.0 + 0 * x[0]  # noqa: E731
    else:
        c = rng.standard_normal(dim + 1)
        def func(*x):
            return c[0] + sum(c[a + 1] * x[a] for a in range(dim)) + np.prod(x, 0)
    xc = np.meshgrid(*([np.arange(nc) * 2.0] * dim), indexing="ij")
    xf = np.meshgrid(*([np.arange(nf) * 1.0] * dim), indexing="ij")
    coarse.u[...] = func(*xc)
    fine.prolong_from(coarse, add=False)
    inner = (slice(fine.lo, fine.hi),) * dim
    assert np.allclose(fine.u[inner], func(*xf)[inner], atol=1e-12)


@pytest.mark.parametrize("dim,bc,nc", [(2, "dirichlet", 9), (2, "periodic", 8),
                                       (2, "neumann", 9), (3, "dirichlet", 5),
                                       (3, "periodic", 4), (3, "neumann", 5)])
def test_restriction_is_weighted_adjoint_of_prolongation(dim, bc, nc):
    """<R r, e>_coarse = 2^-d <r, P e>_fine in the operator's inner product."""
    nf = 2 * nc if bc == "periodic" else 2 * (nc - 1) + 1
    fine, coarse = Level(nf, 0.5, dim, bc, None), Level(nc, 1.0, dim, bc, None)
    wf = _weights(nf, dim, bc)
    wc = _weights(nc, dim, bc)
    rng = np.random.default_rng(6)
    r = rng.standard_normal(fine.u.shape) * (wf > 0)
    e = rng.standard_normal(coarse.u.shape) * (wc > 0)
    rc = np.zeros_like(e)
    fine.restrict_to(coarse, r, rc)
    coarse.u[...] = e
    fine.u[...] = 0.0
    fine.prolong_from(coarse, add=True)
    lhs = np.sum(wc * rc * e)
    rhs = np.sum(wf * r * fine.u) / 2 ** dim
    assert lhs == pytest.approx(rhs, rel=1e-12)


def _assert_symmetric_negative(prec, shape, w, bc, rng) -> None:
    """<z1, r2>_w = <r1, z2>_w for z = prec(r), and <z1, r1>_w < 0 (the sign of L^-1:
    negative definite on the compatible subspace)."""
    def rand_rhs():
        r = rng.standard_normal(shape) * (w > 0)
        if bc != "dirichlet":
            r -= np.sum(w * r) / np.sum(w)
        return r

    r1, r2 = rand_rhs(), rand_rhs()
    z1, z2 = prec(r1).copy(), prec(r2).copy()
    assert np.sum(w * z1 * r2) == pytest.approx(np.sum(w * r1 * z2), rel=1e-10)
    if bc != "dirichlet":
        z1 -= np.sum(w * z1) / np.sum(w)
    assert np.sum(w * z1 * r1) < 0


def _weights(n, dim, bc):
    zeros = np.zeros((n,) * dim)
    return GridProblem(f=zeros, h=1.0, bc=bc,
                       boundary=zeros if bc == "dirichlet" else None).weights()


@pytest.mark.parametrize("dim,bc,n,kind", [CASES[1], CASES[2], CASES[3], CASES[7],
                                           CASES[9]])
def test_vcycle_preconditioner_is_symmetric_and_definite(dim, bc, n, kind):
    rng = np.random.default_rng(7)
    p = random_problem(rng, dim, bc, n, kind)
    w = p.weights()
    prec = VCyclePreconditioner(p, 1, 1)

    _assert_symmetric_negative(prec, p.f.shape, w, bc, rng)


GALERKIN_CASES = [(2, "dirichlet", 20, "iso"), (2, "dirichlet", 19, "aniso"),
                  (2, "neumann", 18, "iso"), (2, "periodic", 17, "iso"),
                  (2, "periodic", 16, None), (3, "dirichlet", 10, "iso"),
                  (3, "neumann", 9, "aniso"), (3, "periodic", 9, "iso")]


@pytest.mark.parametrize("smoother", ["gs", "jacobi"])
@pytest.mark.parametrize("path,cycle_kind", [("galerkin", "V"), ("semi", "V"),
                                             ("semi", "W")])
@pytest.mark.parametrize("dim,bc,n,kind", GALERKIN_CASES)
def test_galerkin_preconditioner_is_symmetric_and_definite(dim, bc, n, kind, path,
                                                           cycle_kind, smoother):
    """mg-cg's preconditioner on the Galerkin hierarchies (any size, odd periodic
    seams included): post-smoothing the exact adjoint of the pre-smoothing,
    restriction the transpose of prolongation (with the Neumann cell weights)."""
    rng = np.random.default_rng(11)
    p = random_problem(rng, dim, bc, n, kind)
    w = p.weights()
    prec = VCyclePreconditioner(p, 2, 2, False, path, smoother, cycle_kind)
    assert len(prec.levels) > 1

    _assert_symmetric_negative(prec, p.f.shape, w, bc, rng)
