"""Peak memory of an SPH run per particle, pair-list rebuild included.

Usage (from the repository root)::

    python -m benchmarks.sph_memory                       # 1M particles in 3-d
    python -m benchmarks.sph_memory --dim 2 --side 1024   # 1M in 2-d

Compiles (or loads) the loops first, then sets up a jittered lattice
(``reports.performance.lattice_scene``, the sweep's scene), initialises it,
takes two steps, forces one pair-list rebuild (the moment the old and the
new list could both be alive) and takes one more step. Prints one JSON
object: the peak resident set above the process's peak before the run, in
bytes per particle, and the list entries per particle. Linux (``VmRSS``).
"""

from __future__ import annotations

import argparse
import json
import resource

from reports import performance as perf
from solvers.sph.simulation import SPHSimulation


def _peak_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def main(argv=None) -> int:
    """Measure and print the peak bytes per particle."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dim", type=int, default=3, choices=(2, 3))
    ap.add_argument("--side", type=int, default=100, help="particles per side")
    ap.add_argument("--kernel", default="cubic-spline")
    ap.add_argument("--eta", type=float, default=1.2)
    args = ap.parse_args(argv)
    if args.side < 4:
        ap.error("--side must be at least 4")
    perf.warm(args.dim)
    before = _peak_mib()
    sim = SPHSimulation(perf.lattice_scene(args.dim, args.side),
                        perf.benchmark_scheme(args.kernel, args.eta), perf.GAMMA)
    sim.initialise()
    for _ in range(2):
        sim.step()
    rebuilds = sim.list_rebuilds
    sim.rebuild_pair_list()  # what a step does when the list no longer covers h
    sim.step()
    n = sim.n
    print(json.dumps({
        "dim": args.dim, "n_particles": n, "kernel": args.kernel, "eta": args.eta,
        "peak_bytes_per_particle": (_peak_mib() - before) * 1048576.0 / n,
        "list_entries_per_particle": sim.neigh.size / n,
        "rebuilds_measured": sim.list_rebuilds - rebuilds,
    }))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
