"""``hydroverify list`` (the catalogue) and ``hydroverify exact`` (a reference as CSV)."""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

import numpy as np

from reports.cli.args import sph_problem

EXACT_FIELDS = ("density", "velocity", "pressure", "internal_energy")
MAX_EXACT_POINTS = 10_000_000
"""Most sample points ``exact`` writes (a CSV of about 1 GB)."""


def register(subparsers) -> None:
    """Add ``list`` and ``exact`` to the CLI."""
    lst = subparsers.add_parser("list", help="show the problem catalogue")
    lst.add_argument("--json", action="store_true", help="print JSON records")
    lst.set_defaults(func=cmd_list)

    exact = subparsers.add_parser("exact", help="write a problem's exact solution as CSV")
    exact.add_argument("problem")
    exact.add_argument("--time", type=float, default=None, help="time (default: t_end)")
    exact.add_argument("--points", type=int, default=1001, help="sample points")
    exact.add_argument("--output", default="-", help="CSV file (default: stdout)")
    exact.set_defaults(func=cmd_exact)


def cmd_list(args) -> int:
    """``hydroverify list``: the catalogue."""
    from problems import all_problems, describe

    records = [describe(p) for p in all_problems().values()]
    if args.json:
        print(json.dumps(records, indent=1))
        return 0
    print(f"{'name':<20}{'dim':>4}  {'gamma':>7}  {'t_end':>7}  requires")
    for r in records:
        gamma = "-" if r["gamma"] is None else f"{r['gamma']:.4g}"
        t_end = "-" if r["t_end"] is None else f"{r['t_end']:.4g}"
        print(f"{r['name']:<20}{r['dim']:>4}  {gamma:>7}  {t_end:>7}  "
              f"{', '.join(r['requires'])}")
    return 0


def cmd_exact(args) -> int:
    """``hydroverify exact``: the reference solution on a uniform x grid, as CSV."""
    problem = sph_problem(args.problem)
    t = problem.t_end if args.time is None else args.time
    if not (np.isfinite(t) and t >= 0):
        raise ValueError(f"--time must be a finite number >= 0, got {t}")
    if not 2 <= args.points <= MAX_EXACT_POINTS:
        raise ValueError(f"--points must be in 2..{MAX_EXACT_POINTS}, got {args.points}")
    profile = problem.exact_profile(t, args.points)
    if profile is None:
        raise ValueError(f"problem {problem.name!r} has no exact profile to write "
                         "(its reference, if any, is not a function of one coordinate)")
    axis, x, sol = profile
    handle = sys.stdout if args.output == "-" else open(Path(args.output), "w", newline="")
    try:
        writer = csv.writer(handle)
        writer.writerow([axis, *EXACT_FIELDS])
        for k in range(x.size):
            writer.writerow([f"{x[k]:.10g}", *(f"{getattr(sol, n)[k]:.10g}"
                                               for n in EXACT_FIELDS)])
    finally:
        if handle is not sys.stdout:
            handle.close()
    return 0
