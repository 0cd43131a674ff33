"""Elliptic catalogue entries and the manufactured solutions behind them."""

import json

import numpy as np
import pytest

from problems.catalogue import describe
from problems.elliptic import PROBLEMS, laplace_box
from reference.manufactured import (
    ExpSine,
    HarmonicExp,
    NeumannBubble,
    PeriodicExp,
    PeriodicTrig,
    PolynomialBubble,
    SineProduct,
)
from solvers.elliptic import solve


@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_catalogue_entry(name):
    p = PROBLEMS[name]
    assert p.name == name and p.requires == frozenset({"elliptic"})
    assert p.gamma is None and p.t_end is None and p.description
    json.dumps(describe(p))
    n = 8 if p.bc == "periodic" else 9
    g = p.build(n)
    assert g.f.shape == (n,) * p.dim and g.dim == p.dim and g.bc == p.bc
    assert (g.exact is None) == (p.reference() is None)
    if g.bc == "dirichlet" and g.exact is not None:
        # boundary data are the exact solution's values
        assert np.array_equal(g.boundary[0], g.exact[0])


def test_laplace_box_api():
    g = laplace_box(6)
    assert g.h == pytest.approx(0.2)
    assert np.all(g.boundary[:, -1] == 1.0)
    assert np.all(g.boundary[:, :-1][[0, -1]] == 0.0)
    assert np.all(g.boundary[0, :-1] == 0.0) and np.all(g.f == 0.0)


SOLUTIONS = [SineProduct(2), SineProduct(3, modes=(1, 2, 1)),
             SineProduct(2, kdiag=(1e-3, 1.0)), PolynomialBubble(2),
             PolynomialBubble(3), HarmonicExp(2), HarmonicExp(3),
             PeriodicTrig(2, modes=(1, 2)), PeriodicTrig(3), ExpSine(2), ExpSine(3),
             PeriodicExp(2), PeriodicExp(3), NeumannBubble(2), NeumannBubble(3)]


@pytest.mark.parametrize("sol", SOLUTIONS, ids=lambda s: f"{type(s).__name__}{s.dim}")
def test_source_is_div_k_grad_u(sol):
    """Finite-difference check (h = 1e-3, 4th-order stencil) at random points."""
    rng = np.random.default_rng(0)
    x = list(rng.uniform(0.1, 0.9, (sol.dim, 20)))
    kdiag = sol.kdiag or (1.0,) * sol.dim
    h = 1e-3
    lap = 0.0
    def shifted(a, s):
        y = [c.copy() for c in x]
        y[a] = y[a] + s * h
        return sol(*y)

    for a in range(sol.dim):
        d2 = (-shifted(a, 2) + 16 * shifted(a, 1) - 30 * sol(*x) + 16 * shifted(a, -1)
              - shifted(a, -2)) / (12 * h * h)
        lap = lap + kdiag[a] * d2
    src = sol.source(*x)
    np.testing.assert_allclose(lap, src, atol=1e-6 * max(1.0, np.max(np.abs(src))))


def test_unknown_parameters_rejected():
    with pytest.raises(ValueError, match="takes"):
        SineProduct(2, wavenumber=3)
    with pytest.raises(ValueError, match="dim"):
        PolynomialBubble(4)
    with pytest.raises(ValueError, match="kdiag"):
        SineProduct(2, kdiag=(1.0, -1.0))


@pytest.mark.parametrize("sol", [SineProduct(2), ExpSine(2), ExpSine(3), PeriodicExp(2),
                                 NeumannBubble(2), PolynomialBubble(2), HarmonicExp(3)],
                         ids=lambda s: f"{type(s).__name__}{s.dim}")
def test_source_with_a_full_tensor(sol):
    """``f = sum_ab K_ab d_ab u`` against mixed central differences (h = 1e-3)."""
    rng = np.random.default_rng(1)
    x = list(rng.uniform(0.1, 0.9, (sol.dim, 10)))
    K = np.array([[1.0, 0.3, 0.1], [0.3, 0.5, -0.2], [0.1, -0.2, 0.8]])[:sol.dim, :sol.dim]
    h = 1e-3
    total = 0.0
    def at(a, b, da, db):
        y = [c.copy() for c in x]
        y[a] = y[a] + da * h
        y[b] = y[b] + db * h
        return sol(*y)

    for a in range(sol.dim):
        for b in range(sol.dim):
            mixed = (at(a, b, 1, 1) - at(a, b, 1, -1) - at(a, b, -1, 1)
                     + at(a, b, -1, -1)) / (4 * h * h)
            total = total + K[a, b] * mixed
    src = sol.source(*x, K=K)
    np.testing.assert_allclose(total, src, atol=2e-4 * max(1.0, np.max(np.abs(src))))


def test_neumann_bubble_has_zero_normal_derivative():
    sol = NeumannBubble(2)
    y = np.linspace(0.05, 0.95, 7)
    h = 1e-6
    for wall in (0.0, 1.0):
        x = np.full_like(y, wall)
        d = (sol(x + h, y) - sol(x - h, y)) / (2 * h)
        assert np.abs(d).max() < 1e-9


NON_DEGENERATE = [n for n, p in PROBLEMS.items()
                  if p.reference() is not None and not n.endswith(("-sine", "-trig"))]


@pytest.mark.parametrize("name", NON_DEGENERATE)
def test_cg_needs_many_iterations(name):
    """Many modes, not an eigenvector: CG needs more than 10 iterations at 129^2
    (the eigenvector variants *-sine, *-trig take one)."""
    p = PROBLEMS[name]
    n = {2: 128 if p.bc == "periodic" else 129, 3: 33}[p.dim]
    r = solve(p.build(n), "cg", rtol=1e-8, **p.solve_options)
    assert r.converged and r.iterations > 10, r.iterations
    if p.dim == 2:
        assert r.iterations > 100


@pytest.mark.parametrize("name", ["poisson-2d-sine", "periodic-2d-trig", "anisotropic-sine"])
def test_eigenvector_variants_are_degenerate(name):
    p = PROBLEMS[name]
    r = solve(p.build(129 if p.bc != "periodic" else 128), "cg", rtol=1e-8)
    assert r.iterations == 1


def test_variants_and_parameters():
    v = PROBLEMS["anisotropic@eps=1e-4"]
    assert v.eps == 1e-4 and v.name == "anisotropic@eps=1e-4" and "anisotropic@eps=1" in PROBLEMS
    assert PROBLEMS["high-contrast@contrast=1e8"].contrast == 1e8
    assert "poisson-2d@eps=2" not in PROBLEMS  # k = 1 has no anisotropy to set
    assert "nope@eps=1" not in PROBLEMS and "laplace-box@eps=1" not in PROBLEMS
    assert set(PROBLEMS) == set(dict.keys(PROBLEMS))  # iteration: the base problems
    for bad in ("anisotropic@eps=0", "anisotropic@eps=-1", "anisotropic@eps=nan",
                "high-contrast@contrast=inf", "anisotropic@eps", "checkerboard@cells=1"):
        with pytest.raises(ValueError):
            PROBLEMS.variant(bad)


def test_rotated_stencil_is_the_tensor_operator():
    """The 9-point stencil applied to a quadratic is exact: div(K grad u) for
    u = x^2 + 3xy - y^2 is 2 K11 + 6 K12 - 2 K22."""
    from solvers.elliptic.operators import apply_operator

    prob = PROBLEMS["rotated-anisotropic"]
    g = prob.build(17)
    X, Y = np.meshgrid(*(2 * [np.arange(17) / 16]), indexing="ij")
    K = prob.tensor()
    Lu = apply_operator(g, X**2 + 3 * X * Y - Y**2)
    want = 2 * K[0, 0] + 6 * K[0, 1] - 2 * K[1, 1]
    assert np.abs(Lu[1:-1, 1:-1] - want).max() < 1e-9
    assert K[0, 1] != 0 and np.allclose(np.linalg.eigvalsh(K), [1e-3, 1.0])
