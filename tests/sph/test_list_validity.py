"""The pair list's validity bound and its use across steps."""

import numpy as np
import pytest

from problems.catalogue import get_problem
from solvers.sph import SchemeConfig, SPHSimulation
from solvers.sph.brute_pairs import brute_force_pair_list
from solvers.sph.neighbours import max_relative_displacement


@pytest.mark.parametrize("seed", range(5))
def test_relative_displacement_bounds_every_pair(seed):
    rng = np.random.default_rng(seed)
    n = 60
    ref = rng.uniform(0.0, 1.0, (n, 3))
    shift = rng.normal(0.0, 0.05, (n, 3)) + rng.normal(0.0, 0.2, 3)  # bulk + scatter
    pos = (ref + shift) % 1.0
    lo, hi, per = np.zeros(3), np.ones(3), np.ones(3, dtype=bool)
    dmax = max_relative_displacement(pos, ref, lo, hi, per)
    d = shift
    worst = np.max(np.linalg.norm(d[:, None, :] - d[None, :, :], axis=2))
    assert worst <= 2.0 * dmax * (1 + 1e-12)
    # A pure bulk shift changes no separation.
    bulk = (ref + 0.3) % 1.0
    assert max_relative_displacement(bulk, ref, lo, hi, per) < 1e-12


def _r2(sim, i, js):
    """Squared minimal-image distances from internal particle i to js."""
    d = sim._pos[js] - sim._pos[i]
    per = sim.periodic
    length = sim.box_hi - sim.box_lo
    d[:, per] -= length[per] * np.rint(d[:, per] / length[per])
    return np.sum(d * d, axis=1)


def test_list_kept_across_steps_stays_complete():
    """After steps without a rebuild, the list still holds every interacting pair."""
    problem = get_problem("sod")
    scheme = SchemeConfig(formulation="density-energy", kernel="cubic-spline",
                          viscosity="viscosity" in problem.requires)
    sim = SPHSimulation(problem.initial_state(80), scheme, problem.gamma)
    sim.initialise()
    reused = 0
    for _ in range(60):
        before = sim.list_rebuilds
        sim.step()
        # The loops work in the stepper's internal (cell) order.
        radius = sim.support * sim._h
        want_off, want = brute_force_pair_list(sim._pos, radius, sim.box_lo, sim.box_hi,
                                               sim.periodic)
        designated = set()
        for i in range(sim.n):
            row = sim.neigh[sim.offsets[i]:sim.offsets[i + 1]].tolist()
            designated |= {(min(i, j), max(i, j))
                           for j in sim.neigh[sim.offsets[i]:sim.designated_end[i]].tolist()}
            cands = want[want_off[i]:want_off[i + 1]]
            # every neighbour inside i's own kernel is in i's row (density) ...
            inside = set(cands[_r2(sim, i, cands) < radius[i] ** 2].tolist())
            assert inside <= set(row)
        # ... and every interacting pair is designated once (forces).
        pairs = {(min(i, int(j)), max(i, int(j))) for i in range(sim.n)
                 for j in want[want_off[i]:want_off[i + 1]]}
        assert pairs <= designated
        reused += sim.list_rebuilds == before
    assert reused > 10  # the check covered steps that kept an old list
