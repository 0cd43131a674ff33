"""Frozen boundary particles across pair-list rebuilds inside the density solve."""

import numpy as np

from problems import get_problem
from reports.runners.sph import build_simulation, scheme_for
from solvers.sph import density


def test_walls_stay_frozen_when_the_density_solve_rebuilds_the_list():
    """RT's walls are frozen particles. At N = 32 with Wendland C6 at eta 2.4 the
    first density solve finds roots beyond the list and rebuilds (re-sorting the
    particles). The frozen mask must follow the re-sort: before the fix, the
    pre-sort mask froze live gas and solved the walls, whose grown h made the
    periodic width 0.5 'too small' (the quick report's RT cases stopped at t = 0)."""
    problem = get_problem("rayleigh-taylor")
    particles = problem.initial_state(32)
    scheme = scheme_for(problem, "density-energy", "wendland-c6", eta=2.4)
    sim = build_simulation(problem, particles, scheme)
    wall = np.asarray(particles.boundary)
    h_walls = sim.h[wall]  # the accessor returns a new array
    status = sim.initialise()
    assert status == "ok"
    assert sim.list_rebuilds >= 2  # the path under test: a rebuild inside the solve
    np.testing.assert_array_equal(sim.h[wall], h_walls)
    assert np.all(sim._hstatus[sim._frozen] == density.H_FIXED)
    assert not np.any(sim._hstatus[~sim._frozen] == density.H_FIXED)

