"""3-d grid-aligned anisotropy (issue 12, item 3): ``auto`` semicoarsens.

Point Gauss-Seidel with full coarsening stalls on eps u_xx + u_yy + u_zz
(V-cycle factor 0.58 at eps = 0.1 and stagnation at 1e-2 on 33^3, measured
before ``auto`` took ``semi`` here); semicoarsening keeps the weak axis fine.
"""

import numpy as np
import pytest

from problems.elliptic import PROBLEMS, exact_discrete
from solvers.elliptic import solve
from solvers.elliptic.multigrid.solver import LINE_ANISOTROPY, resolve_coarsening

EPS = (1.0, 0.5, 1e-1, 1e-2, 1e-3, 1e-4)


@pytest.mark.parametrize("eps", EPS)
def test_auto_semicoarsens_3d_anisotropy_only(eps):
    p = PROBLEMS[f"anisotropic-3d@eps={eps:g}"].build(17)
    want = "semi" if eps <= LINE_ANISOTROPY else "geometric"
    assert resolve_coarsening(p, "auto") == want
    assert resolve_coarsening(PROBLEMS["poisson-3d"].build(17), "auto") == "geometric"


@pytest.mark.parametrize("eps", EPS)
def test_v_cycle_factor_and_pcg_iterations(eps):
    """Factor <= 0.2 whatever eps (the issue's target for grid-aligned
    anisotropy), and PCG no more iterations than multigrid cycles."""
    p = PROBLEMS[f"anisotropic-3d@eps={eps:g}"].build(33)
    mg = solve(p, "multigrid", rtol=1e-8)
    pcg = solve(p, "mg-cg", rtol=1e-8)
    assert mg.status == pcg.status == "converged"
    assert mg.factor <= 0.2, mg.factor
    assert pcg.iterations <= mg.iterations


@pytest.mark.parametrize("eps", (0.5, 1e-3))
def test_solution_is_the_exact_discrete_one(eps):
    p = PROBLEMS[f"anisotropic-3d@eps={eps:g}"].build(17)
    ref = exact_discrete(p, avoid="multigrid")
    for method in ("multigrid", "mg-cg"):
        r = solve(p, method, rtol=1e-11)
        assert r.converged
        assert np.abs(r.u - ref).max() <= 1e-9 * np.abs(ref).max()
