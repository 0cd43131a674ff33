"""Invariance of the SPH rates under the symmetries of the equations.

A random particle set and its image under

* a translation by a random vector (wrapped back into the box along periodic
  axes, so particles cross the periodic faces and the cell lists change),
* a relabelling of the particles (random permutation),
* a permutation of the coordinate axes and reflections of some of them

must give the same smoothing lengths, densities, accelerations (transformed
like vectors) and energy rates, to ``RTOL = 1e-10`` relative to the largest
value of each field (the neighbour order, hence the summation order, changes;
measured over 60 sets x 4 formulations, translation: rates <= 7.1e-14,
h and rho <= 2.5e-15). Every formulation; viscosity on, so the
viscous and Balsara terms are covered too.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from solvers.sph.formulations import FORMULATIONS
from tests.sph.helpers import scenes, simulate, translated, wrap

pytestmark = pytest.mark.usefixtures("one_numba_thread")

FORMS = sorted(FORMULATIONS)
RTOL = 1e-10
SCALARS = ("du_dt", "du_visc_dt", "de_dt", "drho_dt")


def _close(got, want, name):
    scale = np.max(np.abs(want))
    np.testing.assert_allclose(got, want, rtol=0, atol=RTOL * scale + 1e-300,
                               err_msg=name)


def assert_same_results(sim_a, r_a, sim_b, r_b, index=None, vector_map=None):
    """Compare two runs; ``index`` maps b's particles onto a's order,
    ``vector_map`` maps a's vectors into b's frame."""
    index = np.arange(sim_a.n) if index is None else index
    vector_map = (lambda v: v) if vector_map is None else vector_map
    for name in ("h", "rho", "y", "pressure"):
        _close(getattr(sim_b, name)[index], getattr(sim_a, name), name)
    np.testing.assert_array_equal(sim_b.hstatus[index], sim_a.hstatus)
    _close(r_b["acceleration"][index], vector_map(r_a["acceleration"]), "acceleration")
    for name in SCALARS:
        _close(r_b[name][index], r_a[name], name)


@pytest.mark.parametrize("formulation", FORMS)
@given(scene=scenes(), data=st.data())
def test_translation_and_periodic_wrap(formulation, scene, data):
    pset = scene.build()
    span = pset.box_hi - pset.box_lo
    frac = np.array(data.draw(st.lists(st.floats(-1.0, 1.0), min_size=scene.dim,
                                       max_size=scene.dim)))
    moved = translated(pset, frac * span)
    scheme = scene.scheme(formulation)
    sim_a, r_a = simulate(pset, scheme, scene.gamma)
    sim_b, r_b = simulate(moved, scheme, scene.gamma)
    assert_same_results(sim_a, r_a, sim_b, r_b)


@pytest.mark.parametrize("formulation", FORMS)
@settings(max_examples=10)  # beyond the brief; kept cheap
@given(scene=scenes(), seed=st.integers(0, 2**32 - 1))
def test_relabelling_particles(formulation, scene, seed):
    pset = scene.build()
    perm = np.random.default_rng(seed).permutation(pset.n)
    shuffled = replace(pset, positions=pset.positions[perm],
                       velocities=pset.velocities[perm], masses=pset.masses[perm],
                       internal_energy=pset.internal_energy[perm], h=pset.h[perm],
                       boundary=pset.boundary[perm])
    scheme = scene.scheme(formulation)
    sim_a, r_a = simulate(pset, scheme, scene.gamma)
    sim_b, r_b = simulate(shuffled, scheme, scene.gamma)
    inverse = np.argsort(perm)  # shuffled[inverse] == original order
    assert_same_results(sim_a, r_a, sim_b, r_b, index=inverse)


@pytest.mark.parametrize("formulation", FORMS)
@settings(max_examples=10)  # beyond the brief; kept cheap
@given(scene=scenes(dims=(2, 3)), data=st.data())
def test_axis_permutation_and_reflection(formulation, scene, data):
    pset = scene.build()
    dim = scene.dim
    axes = np.array(data.draw(st.permutations(range(dim))))
    flip = np.array(data.draw(st.lists(st.booleans(), min_size=dim, max_size=dim)))
    sign = np.where(flip, -1.0, 1.0)

    def vec(v):
        return v[:, axes] * sign

    lo, hi = pset.box_lo[axes], pset.box_hi[axes]
    box_lo = np.where(flip, -hi, lo)
    box_hi = np.where(flip, -lo, hi)
    periodic = pset.periodic[axes]
    pos = wrap(vec(pset.positions), box_lo, box_hi, periodic)
    image = replace(pset, positions=pos, velocities=vec(pset.velocities),
                    box_lo=box_lo, box_hi=box_hi, periodic=periodic)
    scheme = scene.scheme(formulation)
    sim_a, r_a = simulate(pset, scheme, scene.gamma)
    sim_b, r_b = simulate(image, scheme, scene.gamma)
    assert_same_results(sim_a, r_a, sim_b, r_b, vector_map=vec)
