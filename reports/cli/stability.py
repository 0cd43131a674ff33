"""``hydroverify stability``: the stability study on its own (the report's stability section).

Runs :class:`reports.stability.StabilityStudy` at the quick budget (or
``--full``) through the sweep into ``--out/store`` (resumable; ``--fresh``
starts over) and renders ``--out/stability.md`` with its tables and plots.
``--parts`` picks any of the catalogue table, the Gresho convergence study
and the block-step comparison.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

from reports.cli.args import add_sweep_options, check_workers, names, set_threads

DEFAULT_OUT = "stability-report"
PARTS = ("table", "gresho", "block")


def register(subparsers) -> None:
    """Add ``stability`` to the CLI."""
    p = subparsers.add_parser("stability", help="Sedov, Noh, Gresho, extreme states and "
                              "block time steps for the SPH formulations")
    p.add_argument("--full", action="store_true", help="publication resolutions")
    p.add_argument("--parts", default=",".join(PARTS),
                   help=f"comma-separated parts (default all): {', '.join(PARTS)}")
    p.add_argument("--threads", type=int, default=1,
                   help="numba threads in this process (default 1)")
    add_sweep_options(p, DEFAULT_OUT)
    p.set_defaults(func=cmd_stability)


def cmd_stability(args) -> int:
    """Run the stability study and write ``stability.md``; exit 0 (failures are reported)."""
    from reports.stability import StabilityStudy
    from reports.store.store import ResultStore
    from reports.studies import run_studies

    check_workers(args)
    study = StabilityStudy(budget="full" if args.full else "quick",
                           parts=names(args.parts, PARTS, "part"))
    set_threads(args.threads)
    out = Path(args.out)
    if args.fresh and (out / "store").exists():
        shutil.rmtree(out / "store")
    store = ResultStore(out / "store")
    _, [(study, cases)] = run_studies([study], store, workers=args.workers,
                                      scheduler=args.scheduler, progress=not args.no_progress)
    md = out / "stability.md"
    md.write_text(study.section(cases, out, heading="#"), encoding="utf-8")
    data = store.consolidate(out / "data" / "results.h5", keys=[c.key for c in cases])
    print(f"report: {md}\ndata:   {data}")
    failed = [c for c in cases if c.record.get("verdict", c.record.get("status")) != "ok"]
    if failed:
        sys.stderr.write(f"{len(failed)} case(s) not ok: named failures or missed bounds "
                         "(see the report)\n")
    return 0
