"""The package's public names, the formulation table as data, validation in one place."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import solvers.sph
from solvers.sph import FORMULATIONS, KERNELS, ParticleSet, SchemeConfig, SPHSimulation
from solvers.sph import formulations as formulations_module
from solvers.sph import kernels as kernels_module
from solvers.sph import scheme as scheme_module
from solvers.sph import simulation as simulation_module
from solvers.sph import state as state_module
from solvers.sph.formulations import Formulation, thermo_state, weight
from tests.sph.helpers import make_particle_set


def test_package_exports_are_the_module_objects():
    assert SPHSimulation is simulation_module.SPHSimulation
    assert SchemeConfig is scheme_module.SchemeConfig
    assert ParticleSet is state_module.ParticleSet
    assert FORMULATIONS is formulations_module.FORMULATIONS
    assert KERNELS is kernels_module.KERNELS
    assert set(solvers.sph.__all__) == set(solvers.sph._EXPORTS)
    for name in solvers.sph.__all__:
        assert getattr(solvers.sph, name) is not None
    with pytest.raises(AttributeError):
        solvers.sph.not_a_name  # noqa: B018


def test_importing_the_package_compiles_nothing():
    """``import solvers.sph`` and the particle set alone do not even import numba."""
    code = ("import sys, solvers.sph; from solvers.sph.state import ParticleSet; "
            "print('numba' in sys.modules)")
    root = Path(__file__).resolve().parents[2]
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=root)
    assert out.stdout.strip() == "False"


def test_formulations_fill_the_two_by_two_table_once():
    cells = {(f.smooths, f.evolves) for f in FORMULATIONS.values()}
    assert cells == {(s, e) for s in ("mass", "pressure") for e in ("energy", "entropy")}
    assert len(FORMULATIONS) == 4
    for f in FORMULATIONS.values():
        assert f.flags == (f.smooths == "pressure", f.evolves == "entropy")
        assert f.density_based is not f.smooths_pressure
    # Only pressure-entropy forms its weights from A, which needs the first density.
    assert [n for n, f in FORMULATIONS.items() if f.resmooths_at_start] == ["pressure-entropy"]


def test_formulation_rejects_values_outside_the_table():
    with pytest.raises(ValueError, match="smooths"):
        Formulation("x", "density", "energy", "")
    with pytest.raises(ValueError, match="evolves"):
        Formulation("x", "mass", "internal_energy", "")


@pytest.mark.parametrize("name", FORMULATIONS)
def test_weights_and_pressures_are_the_docstring_table(name):
    """x_i and P_i of the table in ``solvers.sph.formulations``."""
    g, m, e, rho, y = 1.4, 0.3, 2.5, 1.7, 1.9  # e is u or A
    want_x = {"density-energy": m, "density-entropy": m,
              "pressure-entropy": m * e ** (1 / g), "pressure-energy": (g - 1) * m * e}
    want_p = {"density-energy": (g - 1) * rho * e, "density-entropy": e * rho**g,
              "pressure-entropy": y**g, "pressure-energy": y}
    sp, ee = FORMULATIONS[name].flags
    assert weight(sp, ee, g, m, e) == pytest.approx(want_x[name], rel=1e-15)
    p = thermo_state(sp, ee, g, 2, e, 0.1, rho, 0.0, y, 0.0)[0]
    assert p == pytest.approx(want_p[name], rel=1e-15)


def test_names_are_validated_by_the_scheme_only(monkeypatch):
    with pytest.raises(ValueError, match="known formulations"):
        SchemeConfig(formulation="nope")
    with pytest.raises(ValueError, match="known kernels"):
        SchemeConfig(kernel="nope")
    scheme = SchemeConfig(formulation="pressure-energy", kernel="wendland-c2")
    assert scheme.formulation_spec is FORMULATIONS["pressure-energy"]
    assert scheme.kernel_spec is KERNELS["wendland-c2"]

    def refuse(name):
        raise AssertionError(f"{name!r} validated a second time")

    monkeypatch.setattr(formulations_module, "get_formulation", refuse)
    monkeypatch.setattr(kernels_module, "get_kernel", refuse)
    n = 12
    pset = make_particle_set((np.arange(n)[:, None] + 0.5) / n, np.zeros((n, 1)),
                             np.full(n, 1.0 / n), np.ones(n), np.full(n, 2.0 / n),
                             [0.0], [1.0], [True])
    sim = SPHSimulation(pset, scheme, 1.4)
    assert sim.formulation is scheme.formulation_spec
