"""SPH step cost against N, serial and threaded: the sweep behind the report's plot.

Usage (from the repository root)::

    python -m benchmarks.sph_scaling --json sph-scaling.json          # 4k .. 1M
    python -m benchmarks.sph_scaling --quick --json quick.json        # what the report runs
    hydroverify report --performance sph-scaling.json                 # plot it in the report

Each line printed is one :class:`reports.performance.StepCost` (µs per
particle-step on the calling thread's CPU clock and on the wall clock, ns per
neighbour, list rebuilds, the load average when measured). The minimum over
``--repeats`` is kept. Compilation is done first and reported apart.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

from reports import performance as perf

FULL_SIDES = {2: (64, 128, 256, 512, 1024), 3: (16, 32, 64, 100)}


def main(argv=None) -> int:
    """Run the sweep and print (and optionally write) its records."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", default=None, help="write the records here")
    ap.add_argument("--quick", action="store_true", help="the report's small sweep")
    ap.add_argument("--dims", default="2,3")
    ap.add_argument("--kernels", default="cubic-spline:1.2",
                    help="comma-separated kernel:eta (e.g. cubic-spline:1.2,wendland-c6:2)")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--max-n", type=float, default=1.1e6)
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--repeats", type=int, default=2)
    args = ap.parse_args(argv)
    sides = perf.QUICK_SIDES if args.quick else FULL_SIDES
    dims = [int(d) for d in args.dims.split(",")]
    kernels = [(k.split(":")[0], float(k.split(":")[1])) for k in args.kernels.split(",")]
    threads = [int(t) for t in args.threads.split(",")]
    print(json.dumps({"compile_or_load_seconds": perf.warm(2) + perf.warm(3),
                      "load_average": os.getloadavg()}), flush=True)
    records = []
    for dim in dims:
        for kernel, eta in kernels:
            for side in sides[dim]:
                if side**dim > args.max_n:
                    continue
                for t in threads:
                    runs = [perf.measure(dim, side, kernel, eta, t, args.steps, serial_below=0)
                            for _ in range(args.repeats)]
                    best = min(runs, key=lambda r: r.us_wall)
                    records.append(best)
                    print(json.dumps(best.as_dict()), flush=True)
    if args.json:
        perf.write_json(records, args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
