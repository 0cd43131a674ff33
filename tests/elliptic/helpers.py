"""Small problem builders shared by the elliptic tests."""

from __future__ import annotations

import numpy as np
import pytest

from solvers.elliptic import peers
from solvers.elliptic.grid import GridProblem
from solvers.elliptic.methods import PEERS


def method_params(methods):
    """``methods`` as pytest params, a peer marked skip where its library is missing.

    The peers (PyAMG) are an optional extra (``pip install -e '.[peers]'``);
    the skip reason says so in the summary rather than the test failing.
    """
    return [pytest.param(m, marks=pytest.mark.skip(reason=f"{m}: {peers.MISSING}"))
            if m in PEERS and not peers.available() else m for m in methods]


def installed(method) -> bool:
    """Whether ``method`` can run here (a peer needs its library)."""
    return method not in PEERS or peers.available()


def random_problem(rng, dim, n, bc, coefficient="one"):
    """A random GridProblem: normal source and boundary values, optional k.

    Singular problems (periodic, Neumann) get a source with zero weighted mean.
    """
    shape = (n,) * dim
    f = rng.standard_normal(shape)
    boundary = rng.standard_normal(shape) if bc == "dirichlet" else None
    k = None
    if coefficient == "variable":
        k = np.exp(rng.uniform(-2.0, 2.0, shape))
    elif coefficient == "anisotropic":
        k = np.exp(rng.uniform(-2.0, 2.0, (dim,) + shape))
    h = 1.0 / n if bc == "periodic" else 1.0 / (n - 1)
    p = GridProblem(f=f, h=h, bc=bc, boundary=boundary, k=k)
    if p.singular:
        w = p.weights()
        f -= np.sum(w * f) / np.sum(w)
    return p
