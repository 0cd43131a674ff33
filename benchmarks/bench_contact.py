"""Contact-scene benchmarks; also a script for the KH timing of the issue.

``python3 -m pytest benchmarks/bench_contact.py --benchmark-only`` times 20
serial KH steps at N = 64 per formulation. As a script,
``PYTHONPATH=. python3 benchmarks/bench_contact.py [N] [t_short] [repeats]``
times the KH run at resolution N (default 128: 128 particles per unit length
in the light fluid, 24 578 particles) serially to ``t_short`` (default 0.1)
per variant, takes the minimum over repeats, and extrapolates to t = 2 with
the steps-per-time of the short run (stated as an extrapolation: the time
step shrinks a little as the flow develops).
"""

from __future__ import annotations

import sys
import time

import numba
import pytest

from problems import get_problem
from reports.contact import DEFAULT_ETA, KERNEL, VARIANTS
from reports.runners.sph import build_simulation, scheme_for, warm_up


def _kh_sim(variant: str, resolution: int):
    p = get_problem("kelvin-helmholtz")
    formulation, overrides = VARIANTS[variant]
    scheme = scheme_for(p, formulation, KERNEL, eta=DEFAULT_ETA, **overrides)
    warm_up(scheme, 2, p.gamma)
    sim = build_simulation(p, p.initial_state(resolution), scheme)
    assert sim.initialise() == "ok"
    return sim


@pytest.mark.parametrize("variant", list(VARIANTS))
def test_kh_steps_serial(benchmark, variant):
    numba.set_num_threads(1)
    sim = _kh_sim(variant, 64)

    def twenty_steps():
        for _ in range(20):
            assert sim.step() == "ok"

    benchmark.pedantic(twenty_steps, rounds=3, iterations=1)


def kh_timing(resolution: int = 128, t_short: float = 0.1, repeats: int = 2) -> list:
    numba.set_num_threads(1)
    rows = []
    for variant in VARIANTS:
        best, steps = float("inf"), 0
        for _ in range(repeats):
            sim = _kh_sim(variant, resolution)
            t0 = time.perf_counter()
            status = sim.run(t_short).status
            best = min(best, time.perf_counter() - t0)
            steps = sim.steps
        per_step = best / steps
        rows.append((variant, sim.n, steps, best, per_step, per_step * steps * 2.0 / t_short,
                     status))
        print(f"{variant:28s} N={sim.n} steps(t={t_short})={steps} wall={best:.2f}s "
              f"per-step={per_step * 1e3:.1f}ms extrapolated t=2: {rows[-1][5]:.0f}s [{status}]",
              flush=True)
    return rows


if __name__ == "__main__":
    args = [float(a) for a in sys.argv[1:]]
    kh_timing(int(args[0]) if args else 128, args[1] if len(args) > 1 else 0.1,
              int(args[2]) if len(args) > 2 else 2)
