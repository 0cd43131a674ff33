"""Zebra line Gauss-Seidel (``smoother="line"``) on the 2-d geometric hierarchy.

Independent checks: one sweep against block Gauss-Seidel written out with
dense line matrices assembled from ``operators.residual`` (no shared code with
the Thomas/Sherman-Morrison kernels); the threaded schedule against the serial
one; the symmetric cycle's preconditioner symmetric and definite; convergence
factors of cycles on ``A e = 0`` from a random start (so round-off never sets
the rate).
"""

import numpy as np
import pytest

from problems.elliptic import PROBLEMS
from solvers.elliptic import solve
from solvers.elliptic.grid import GridProblem
from solvers.elliptic.methods import check_call
from solvers.elliptic.multigrid import solve_mg_cg, solve_multigrid
from solvers.elliptic.multigrid.cycles import cycle
from solvers.elliptic.multigrid.levels import Level, build_levels
from solvers.elliptic.multigrid.lines2d import LineRelaxation
from solvers.elliptic.multigrid.solver import VCyclePreconditioner
from solvers.elliptic.operators import residual
from tests.elliptic.test_multigrid_kernels import _assert_symmetric_negative

BCS = ("dirichlet", "neumann", "periodic")


def _problem(rng, n, bc, kind, transpose=False):
    """A random 2-d problem: k = 1, constant anisotropic, or random per axis."""
    shape = (n, n)
    k = None
    if kind == "aniso":
        k = np.stack([np.full(shape, 1e-2), np.ones(shape)])
        if transpose:
            k = k[::-1].copy()
    elif kind == "variable":
        k = np.exp(rng.uniform(-2.0, 2.0, (2,) + shape))
    f = rng.standard_normal(shape)
    h = 1.0 / n if bc == "periodic" else 1.0 / (n - 1)
    if bc == "dirichlet":
        return GridProblem(f=f, h=h, boundary=rng.standard_normal(shape), k=k)
    p = GridProblem(f=f, h=h, bc=bc, k=k)
    w = p.weights()
    return GridProblem(f=f - np.sum(w * f) / np.sum(w), h=h, bc=bc, k=k)


def _block_gauss_seidel(p, u, axis, first, lo, hi):
    """One zebra sweep by dense algebra: each line's correction solves its own
    block of L against the current residual."""
    n = p.n
    zero = np.zeros((n, n))
    u = u.copy()
    for colour in (first, 1 - first):
        for line in range(lo, hi):
            if (line - lo) % 2 != colour:
                continue
            cells = [(line, q) if axis == 1 else (q, line) for q in range(lo, hi)]
            block = np.empty((len(cells), len(cells)))
            for c, cell in enumerate(cells):
                e = np.zeros((n, n))
                e[cell] = 1.0
                le = -residual(p, e, zero)  # L e, homogeneous boundary values
                block[:, c] = [le[x] for x in cells]
            r = residual(p, u, p.f)
            du = np.linalg.solve(block, np.array([r[x] for x in cells]))
            for cell, d in zip(cells, du):
                u[cell] += d
    return u


@pytest.mark.parametrize("n", [4, 7, 12])
@pytest.mark.parametrize("kind", ["one", "aniso", "variable"])
@pytest.mark.parametrize("bc", BCS)
def test_zebra_sweep_is_exact_block_gauss_seidel(bc, kind, n):
    if bc == "periodic" and n % 2:
        n += 1  # smoothed periodic levels are even (geometric sizes c 2^k, c >= 3)
    rng = np.random.default_rng(n)
    p = _problem(rng, n, bc, kind)
    for axis in (0, 1):
        for first in (0, 1):
            u0 = p.initial_guess(rng.standard_normal((n, n)))
            ref = _block_gauss_seidel(p, u0, axis, first, *_unknowns(n, bc))
            results = []
            # serial pairs of lines, and threaded blocks (one array layout: each
            # layout is a compiled specialisation of the parallel kernel)
            for nchunk in (1, 3) if axis == 1 else (1,):
                lev = Level(n, p.h, 2, bc, p.face_coefficients(), u=u0.copy(),
                            f=p.f.copy())
                lines = LineRelaxation(lev, axis)
                assert lines.vary == (kind == "variable")
                lines.sweep(first, nchunk)
                results.append(lev.u)
            scale = np.abs(ref).max()
            assert np.abs(results[0] - ref).max() <= 1e-12 * scale, (axis, first)
            assert all(np.array_equal(results[0], r) for r in results[1:]), (axis, first)


def test_odd_periodic_lines_are_refused():
    p = _problem(np.random.default_rng(0), 7, "periodic", "one")
    lev = Level(7, p.h, 2, "periodic", None)
    with pytest.raises(ValueError, match="even periodic size"):
        LineRelaxation(lev, 1)


def _unknowns(n, bc):
    return (1, n - 1) if bc == "dirichlet" else (0, n)


def _cycle_factors(p, cycles, pre=2, post=2, seed=0):
    """Per-cycle residual reductions on ``A e = 0`` (geometric, line smoother)."""
    z = np.zeros(p.f.shape)
    q = GridProblem(f=z, h=p.h, bc=p.bc, boundary=z if p.bc == "dirichlet" else None,
                    k=p.k)
    u = q.initial_guess(np.random.default_rng(seed).standard_normal(z.shape))
    levels, coarse = build_levels(q, q.f, u, smoother="line")
    r = [levels[0].residual()]
    for _ in range(cycles):
        cycle(levels, coarse, 0, "V", pre, post, False)
        r.append(levels[0].residual())
    return np.array(r[1:]) / np.array(r[:-1]), levels


@pytest.mark.parametrize("transpose", [False, True])
@pytest.mark.parametrize("eps", [1.0, 1e-1, 1e-2, 1e-3, 1e-4])
def test_line_smoothing_factor_under_grid_aligned_anisotropy(eps, transpose):
    """Target <= 0.2 with full coarsening (measured 0.005-0.04 at 257^2, V(2,2)),
    with the weak axis along x or along y (the lines follow the strong one)."""
    p = PROBLEMS[f"anisotropic@eps={eps:g}"].build(129)
    if transpose:
        p = GridProblem(f=p.f.T.copy(), h=p.h, boundary=p.boundary.T.copy(),
                        k=p.k[::-1].transpose(0, 2, 1).copy())
    fac, levels = _cycle_factors(p, cycles=5)
    assert levels[1].n == 65  # full coarsening
    assert levels[0].lines.axis == (0 if transpose else 1) or eps == 1.0
    assert fac[1:].max() <= 0.2, fac


def test_point_smoothing_fails_where_lines_do_not():
    """The reason for lines: point Gauss-Seidel on the same geometric hierarchy at
    eps = 1e-2 stagnates (factor 0.69 measured at 257^2)."""
    p = PROBLEMS["anisotropic@eps=1e-2"].build(129)
    point = solve_multigrid(p, stop="iterations", maxiter=8, smoother="gs")
    fac = (point.residual_history[-1] / point.residual_history[3]) ** (1 / 4)
    assert point.info["coarsening"] == "geometric" and fac > 0.5
    line = solve_multigrid(p, rtol=1e-10)
    assert line.info["smoother"] == "line" and line.converged and line.factor <= 0.1


@pytest.mark.parametrize("bc", BCS)
@pytest.mark.parametrize("kind", ["aniso", "variable"])
def test_line_preconditioner_is_symmetric_and_definite(bc, kind):
    rng = np.random.default_rng(3)
    p = _problem(rng, 16 if bc == "periodic" else 17, bc, kind)
    prec = VCyclePreconditioner(p, 2, 2, False, "geometric", "line")
    assert all(lev.lines is not None for lev in prec.levels[:-1])
    _assert_symmetric_negative(prec, p.f.shape, p.weights(), bc, rng)


@pytest.mark.parametrize("bc", BCS)
def test_line_multigrid_and_mg_cg_reach_the_direct_solution(bc):
    rng = np.random.default_rng(5)
    p = _problem(rng, 32 if bc == "periodic" else 33, bc, "aniso", transpose=True)
    ref = solve(p, "direct").u
    for method in ("multigrid", "mg-cg"):
        r = solve(p, method, rtol=1e-11, smoother="line")
        err = r.u - ref
        if bc != "dirichlet":
            w = p.weights()
            err -= np.sum(w * err) / np.sum(w)
        assert r.converged and r.info["smoother"] == "line", method
        assert np.abs(err).max() <= 1e-8 * np.abs(ref).max(), method


def test_auto_chooses_lines_only_for_constant_grid_aligned_anisotropy():
    cases = {"anisotropic": ("geometric", "line"), "poisson-2d": ("geometric", "gs"),
             "anisotropic@eps=0.9": ("geometric", "gs"),
             "high-contrast": ("semi", "gs"), "rotated-anisotropic": ("semi", "gs")}
    for name, (path, smoother) in cases.items():
        r = solve(PROBLEMS[name].build(33), "multigrid", rtol=1e-6)
        assert (r.info["coarsening"], r.info["smoother"]) == (path, smoother), name
    for method in ("multigrid", "mg-cg"):  # 100 does not coarsen evenly: Galerkin
        r = solve(PROBLEMS["anisotropic"].build(100), method, rtol=1e-6)
        assert (r.info["coarsening"], r.info["smoother"]) == ("galerkin", "line")


def test_mg_cg_with_lines_needs_no_more_iterations_than_multigrid():
    p = PROBLEMS["anisotropic"].build(129)
    m, c = solve_multigrid(p, rtol=1e-10), solve_mg_cg(p, rtol=1e-10)
    assert c.info["smoother"] == m.info["smoother"] == "line"
    assert m.converged and c.converged and c.iterations <= m.iterations


@pytest.mark.parametrize("name,options,match", [
    ("poisson-3d", dict(smoother="line"), "line smoother is 2-d"),
    ("anisotropic", dict(smoother="lines"), "unknown smoother"),
])
def test_line_smoother_refusals(name, options, match):
    p = PROBLEMS[name].build(17)
    with pytest.raises(ValueError, match=match):
        solve(p, "multigrid", rtol=1e-6, **options)
    with pytest.raises(ValueError, match=match):
        check_call("mg-cg", p, rtol=1e-6, **options)


# --- lines on the Galerkin (9-point) levels -----------------------------------------

def _stencil_block_gauss_seidel(lev, u, f, axis, first):
    """The zebra sweep by dense algebra on a StencilLevel (its own residual kernel)."""
    u = u.copy()
    (lox, hix), (loy, hiy) = lev.ranges
    lo_line, hi_line, lo_pos, hi_pos = (lox, hix, loy, hiy) if axis == 1 else \
        (loy, hiy, lox, hix)
    zero, r = np.zeros(u.shape), np.zeros(u.shape)

    def column(cell):
        e = np.zeros(u.shape)
        e[cell] = 1.0
        lev.residual_of(e, zero, r)
        return -r.copy()

    for colour in (first, 1 - first):
        for line in range(lo_line, hi_line):
            if (line - lo_line) % 2 != colour:
                continue
            cells = [(line, q) if axis == 1 else (q, line) for q in range(lo_pos, hi_pos)]
            cols = [column(c) for c in cells]
            block = np.array([[col[x] for col in cols] for x in cells])
            lev.residual_of(u, f, r)
            du = np.linalg.solve(block, np.array([r[x] for x in cells]))
            for cell, d in zip(cells, du):
                u[cell] += d
    return u


@pytest.mark.parametrize("bc,n", [("dirichlet", 33), ("dirichlet", 30), ("neumann", 25),
                                  ("periodic", 24)])
def test_stencil_line_sweep_is_exact_block_gauss_seidel(bc, n):
    from solvers.elliptic.multigrid.hierarchy import StencilLevel, build_galerkin
    from solvers.elliptic.multigrid.lines9 import StencilLines

    rng = np.random.default_rng(n)
    p = _problem(rng, n, bc, "variable")
    levels, _ = build_galerkin(p, p.f.copy(), p.initial_guess(), semi=False,
                               smoother="line")
    lev = levels[1]
    assert isinstance(lev, StencilLevel) and lev.lines is not None
    for axis in (0, 1):
        for first in (0, 1):
            u0, f0 = rng.standard_normal(lev.shape), rng.standard_normal(lev.shape)
            if bc == "dirichlet":  # coarse corrections vanish on the boundary
                u0[[0, -1], :] = 0.0
                u0[:, [0, -1]] = 0.0
            ref = _stencil_block_gauss_seidel(lev, u0, f0, axis, first)
            lines, results = StencilLines(lev, axis), []
            for nchunk in (1, 2) if axis == 1 else (1,):  # threaded: one layout
                lev.u[...], lev.f[...] = u0, f0
                lines.sweep(first, nchunk)
                results.append(lev.u.copy())
            assert np.abs(results[0] - ref).max() <= 1e-12 * np.abs(ref).max()
            assert all(np.array_equal(results[0], r) for r in results[1:])


def test_odd_periodic_stencil_lines_are_refused_and_point_smoothed():
    from solvers.elliptic.multigrid.hierarchy import build_galerkin
    from solvers.elliptic.multigrid.lines9 import StencilLines

    p = _problem(np.random.default_rng(2), 26, "periodic", "aniso")
    levels, _ = build_galerkin(p, p.f.copy(), p.initial_guess(), semi=False,
                               smoother="line")
    odd = [lev for lev in levels[1:-1] if lev.shape[0] % 2]
    assert odd and all(lev.lines is None for lev in odd)  # 13 lines: point GS there
    with pytest.raises(ValueError, match="even number of periodic lines"):
        StencilLines(odd[0], 1)


@pytest.mark.parametrize("eps", [1.0, 1e-1, 1e-2, 1e-3, 1e-4])
def test_galerkin_line_factor_on_an_uneven_size(eps):
    """n = 100 (no geometric hierarchy): full Galerkin coarsening with lines, target
    <= 0.2 (measured 0.01-0.04 at rtol 1e-8)."""
    from solvers.elliptic.multigrid.hierarchy import build_galerkin

    p = PROBLEMS[f"anisotropic@eps={eps:g}"].build(100)
    z = np.zeros(p.f.shape)
    q = GridProblem(f=z, h=p.h, boundary=z, k=p.k)
    u = q.initial_guess(np.random.default_rng(1).standard_normal(z.shape))
    levels, coarse = build_galerkin(q, q.f, u, semi=False, smoother="line")
    r = [levels[0].residual()]
    for _ in range(5):
        cycle(levels, coarse, 0, "V", 2, 2, False)
        r.append(levels[0].residual())
    fac = np.array(r[1:]) / np.array(r[:-1])
    assert levels[1].shape == (51, 51)  # full coarsening
    assert fac[1:].max() <= 0.2, fac


@pytest.mark.parametrize("bc", BCS)
def test_galerkin_line_preconditioner_is_symmetric_and_definite(bc):
    rng = np.random.default_rng(4)
    p = _problem(rng, 40 if bc == "periodic" else 33, bc, "variable")
    prec = VCyclePreconditioner(p, 2, 2, False, "galerkin", "line")
    assert any(lev.lines is not None for lev in prec.levels[1:-1])
    _assert_symmetric_negative(prec, p.f.shape, p.weights(), bc, rng)
