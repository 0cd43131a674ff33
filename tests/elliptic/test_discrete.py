"""The exact discrete reference beyond the direct size (``problems.elliptic.discrete``).

The direct-size limits are lowered so that the iterative references run on
33^2 grids, where the sparse direct solve checks them.
"""

import numpy as np
import pytest

import problems.elliptic.discrete as discrete
from problems.elliptic import PROBLEMS, exact_discrete
from reports.runners.elliptic import solve_case
from solvers.elliptic import solve


@pytest.fixture
def small_direct_limit(monkeypatch):
    monkeypatch.setattr(discrete, "DIRECT_MAX_UNKNOWNS", {2: 10, 3: 10})


def _direct(grid, remove):
    return solve(grid, "direct", remove_mean=remove).u


@pytest.mark.parametrize("name", ["high-contrast", "anisotropic", "neumann-2d",
                                  "rotated-anisotropic"])
def test_iterative_reference_matches_direct(small_direct_limit, name):
    p = PROBLEMS[name]
    remove = p.solve_options.get("remove_mean", False)
    g = p.build(33)
    direct = _direct(g, remove)
    scale = np.abs(direct).max()
    u = exact_discrete(g, remove_mean=remove)
    assert discrete.exact_discrete_method(g, remove) == "mg-cg"
    # mg-cg to the round-off floor: k = 1e6 makes the operator's condition
    # number ~1e9, so its floor error is ~1e-9 relative (measured 1.6e-9)
    tol = 1e-8 if name == "high-contrast" else 1e-11
    assert np.abs(u - direct).max() <= tol * scale
    v = exact_discrete(g, remove_mean=remove, avoid="mg-cg")
    method = discrete.exact_discrete_method(g, remove)
    assert method in ("multigrid", "mg-cg") and "not at" not in method
    assert np.abs(v - direct).max() <= tol * scale


def test_mg_cg_is_not_its_own_reference(small_direct_limit):
    p = PROBLEMS["high-contrast"]
    assert solve_case(p, 33, "mg-cg", rtol=1e-8)["reference"] == "multigrid"
    assert solve_case(p, 33, "multigrid", rtol=1e-8)["reference"] == "mg-cg"
    assert solve_case(p, 33, "cg", rtol=1e-8)["reference"] == "mg-cg"


def test_rotated_multigrid_falls_back_to_mg_cg(small_direct_limit, monkeypatch):
    """V-cycles run at ~0.9 per cycle on the rotated anisotropy (257^2) and do
    not reach the floor in ``REFERENCE_MAXITER`` cycles (the default auto
    cycles do, in 43): with multigrid held to V-cycles, mg-cg takes over and
    the record says that the reference is the method itself."""
    def v_cycles(problem, method, **opts):
        return solve(problem, method, **({"cycle": "V"} if method == "multigrid" else {}),
                     **opts)

    monkeypatch.setattr(discrete, "solve", v_cycles)
    g = PROBLEMS["rotated-anisotropic"].build(257)
    exact_discrete(g, avoid="mg-cg")
    assert discrete.exact_discrete_method(g) == "mg-cg"


def test_reference_off_the_floor_is_labelled(small_direct_limit, monkeypatch):
    monkeypatch.setattr(discrete, "REFERENCE_MAXITER", 2)
    g = PROBLEMS["high-contrast"].build(33)
    exact_discrete(g)
    assert discrete.exact_discrete_method(g).startswith("mg-cg (not at the round-off floor")
