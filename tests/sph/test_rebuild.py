"""A pair-list rebuild inside a run: the old list is gone before the new one
is built (peak memory), the one-scan build is told a length close to the new
list's, and the list it gives is the one a fresh two-scan build gives."""

from __future__ import annotations

import numpy as np
import pytest

import solvers.sph.simulation as simulation_module
from reports.performance import GAMMA, benchmark_scheme, lattice_scene
from solvers.sph.neighbours import LIST_SLACK, build_pair_list
from solvers.sph.simulation import SPHSimulation

pytestmark = pytest.mark.usefixtures("one_numba_thread")


def test_a_rebuild_frees_the_old_list_and_expects_about_the_new_length(monkeypatch):
    sim = SPHSimulation(lattice_scene(2, 24), benchmark_scheme("cubic-spline", 1.2), GAMMA)
    sim.initialise()
    sim.step()
    calls = []
    real = simulation_module.build_pair_list

    def spy(pos, radius, box_lo, box_hi, periodic, expected):
        calls.append((sim.neigh.size, expected))  # what the simulation still holds
        return real(pos, radius, box_lo, box_hi, periodic, expected)

    monkeypatch.setattr(simulation_module, "build_pair_list", spy)
    assert sim.rebuild_pair_list()
    (held, expected), = calls
    assert held == 0
    new_length = sim.neigh.size
    assert 0.95 * new_length < expected < LIST_SLACK * new_length  # fits: one scan
    fresh = build_pair_list(sim._pos, sim.list_radius, sim.box_lo, sim.box_hi, sim.periodic)
    for got, want in zip((sim.offsets, sim.neigh, sim.designated_end), fresh[:3]):
        np.testing.assert_array_equal(got, want)


def test_a_failed_rebuild_leaves_no_list_that_claims_to_cover(monkeypatch):
    """The old list is gone before the build: if the build fails, the next step
    must rebuild rather than read the emptied arrays."""
    sim = SPHSimulation(lattice_scene(2, 16), benchmark_scheme("cubic-spline", 1.2), GAMMA)
    sim.initialise()
    assert sim._list_covers()

    def fails(*args):
        raise MemoryError("no room for the list")

    monkeypatch.setattr(simulation_module, "build_pair_list", fails)
    with pytest.raises(MemoryError):
        sim.rebuild_pair_list()
    assert sim.neigh.size == 0 and not sim._list_covers()
    monkeypatch.undo()
    assert sim.step() == "ok" and sim.neigh.size > 0
