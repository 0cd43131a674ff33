"""Serial and parallel runs of the SPH core give identical results.

The density loop gathers each particle's sums over its own pair-list row in
a fixed order; the symmetric force loop adds each pair to both particles,
one colour of slabs at a time, each slab's rows in order, so its sums are
formed in the same order whatever the thread count; the pair list is written
row by row. The thread count therefore cannot change any floating-point
operation: results with one and with two numba threads are compared for
*bitwise* equality (``np.array_equal``, tolerance 0), for the pair list,
smoothing lengths, densities, all rates, and the state after a few KDK
steps. The runs set ``serial_below = 0`` so that small scenes really run on
two threads, and one scene is large enough for many force slabs per colour.
"""

from __future__ import annotations

import numba
import numpy as np
import pytest
from hypothesis import given, settings

from solvers.sph.formulations import FORMULATIONS
from solvers.sph.scheme import SchemeConfig
from solvers.sph.simulation import OK, SPHSimulation
from tests.sph.helpers import Scene, lattice, make_particle_set, scenes
from tests.threads import numba_threads

FORMS = sorted(FORMULATIONS)

pytestmark = pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2,
                                reason="needs at least 2 numba threads")

FIELDS = ("h", "rho", "drho_dh", "y", "dy_dh", "nngb", "hstatus", "pressure",
          "f_gradh", "c_corr", "balsara", "vsig", "offsets", "neigh", "designated_end",
          "slab_start", "slab_members")


def _run(threads, pset, scheme, gamma, steps, choice="threads"):
    with numba_threads(threads):
        sim = SPHSimulation(pset, scheme, gamma)
        sim.serial_below = 0  # two threads even for a small scene ...
        sim.thread_choice = choice  # ... and no serial trial steps (unless "auto")
        out = dict(sim.rates())
        out.update({name: np.array(getattr(sim, name)) for name in FIELDS})
        for _ in range(steps):
            assert sim.step() == OK
        if steps:
            out.update(pos=sim.pos, vel=sim.vel, e=sim.e, acc_end=sim.acc,
                       dt=np.array(sim.dt), order=sim._order.copy(),
                       slabs=np.array(sim.slab_start.size - 1))
        return out


def assert_serial_equals_parallel(scene, formulation, steps=0, **scheme_kw):
    pset = scene.build()
    scheme = scene.scheme(formulation, **scheme_kw)
    serial = _run(1, pset, scheme, scene.gamma, steps)
    parallel = _run(2, pset, scheme, scene.gamma, steps)
    assert serial.keys() == parallel.keys()
    for name in serial:
        np.testing.assert_array_equal(parallel[name], serial[name], err_msg=name)


@pytest.mark.parametrize("formulation", FORMS)
@settings(max_examples=4)
@given(scene=scenes())
def test_rates_bitwise_identical_with_one_and_two_threads(formulation, scene):
    assert_serial_equals_parallel(scene, formulation)


@pytest.mark.parametrize("formulation", FORMS)
def test_kdk_steps_bitwise_identical_with_one_and_two_threads(formulation):
    # A 3-d mixed box with viscosity and the Balsara switch (div and curl).
    scene = Scene(dim=3, periodic=(True, True, False), kernel="cubic-spline", seed=7,
                  jitter=0.25, open_side=4)
    assert_serial_equals_parallel(scene, formulation, steps=2, viscosity=True)


@pytest.mark.parametrize("formulation", ["density-energy", "pressure-entropy"])
def test_many_force_slabs_bitwise_identical_with_one_and_two_threads(formulation):
    # 2-d periodic 40 x 40 jittered lattice with fast random velocities: at
    # least two force slabs per colour, and steps that re-sort the particles
    # and rebuild the list.
    rng = np.random.default_rng(3)
    side = 40
    pos = (lattice([side, side], np.zeros(2), np.ones(2))
           + rng.uniform(-0.3, 0.3, size=(side * side, 2)) / side) % 1.0
    n = pos.shape[0]
    pset = make_particle_set(pos, rng.uniform(-1.0, 1.0, size=(n, 2)),
                             np.full(n, 1.0 / n), rng.uniform(1.0, 2.0, size=n),
                             np.full(n, 1.3 / side), np.zeros(2), np.ones(2), (True, True))
    scheme = SchemeConfig(formulation=formulation, viscosity=True)
    serial = _run(1, pset, scheme, 5.0 / 3.0, 8)
    parallel = _run(2, pset, scheme, 5.0 / 3.0, 8)
    # "auto" times serial and threaded steps and may switch between them.
    auto = _run(2, pset, scheme, 5.0 / 3.0, 8, choice="auto")
    assert serial["slabs"] >= 2 * 5
    for name in serial:
        np.testing.assert_array_equal(parallel[name], serial[name], err_msg=name)
        np.testing.assert_array_equal(auto[name], serial[name], err_msg=name)
