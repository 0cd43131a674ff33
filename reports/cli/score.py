"""``hydroverify score``: score any code's snapshot against the catalogue's reference.

``hydroverify score SNAPSHOT [--problem NAME] [--shift DX[,DY,DZ]] [--gamma G] [--json]``
reads a GADGET-2, SWIFT or hydroverify HDF5 snapshot and prints the errors
at the snapshot's time with the same keys as ``run`` (``reports.score_file``).
"""

from __future__ import annotations

import json

from reports.cli.args import floats_any


def register(subparsers) -> None:
    """Add ``score`` to the CLI."""
    p = subparsers.add_parser("score", help="score a SWIFT, GADGET-2 or hydroverify HDF5 "
                              "snapshot against a problem's exact solution")
    p.add_argument("snapshot", help="the HDF5 snapshot file")
    p.add_argument("--problem", default=None,
                   help="catalogue problem (default: the one recorded by hydroverify)")
    p.add_argument("--shift", default=None, metavar="DX[,DY,DZ]",
                   help="added to the file's coordinates to give the problem's")
    p.add_argument("--gamma", type=float, default=None,
                   help="adiabatic index of the run (default: the file's, else the "
                        "problem's); the reference uses it too")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_score)


def cmd_score(args) -> int:
    """``hydroverify score``: a table or one JSON object; exit 0."""
    from reports.score_file import score_snapshot

    shift = floats_any(args.shift, "--shift", (1, 3)) if args.shift is not None else None
    record = score_snapshot(args.snapshot, args.problem, shift, args.gamma)
    if args.json:
        print(json.dumps(record, allow_nan=True))
        return 0
    lines = [f"{record['problem']}  t = {record['time']:.6g}  gamma = {record['gamma']:.6g}"
             f"  ({record['layout']} snapshot {record['snapshot']})",
             f"  particles       {record['n_particles']} ({record['n_scored']} scored)",
             f"  shift           {', '.join(f'{s:g}' for s in record['shift'])}"]
    if record["norms"]:
        lines.append(f"  {'errors':<16}{'L1':>12}{'L2':>12}{'Linf':>12}")
        for field, d in record["norms"].items():
            lines.append(f"    {field:<14}" + "".join(f"{d[n]:>12.5g}"
                                                     for n in ("L1", "L2", "Linf")))
    else:
        lines.append("  errors          none: the problem has no exact solution")
    for name, value in record["probes"].items():
        lines.append(f"  {name:<16}{value:.6g}")
    print("\n".join(lines))
    return 0
