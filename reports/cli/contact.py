"""``hydroverify contact``: the SPH formulations compared at contact discontinuities.

Runs the contact study (``reports.contact.ContactStudy``) through the sweep
into ``--out/store`` (resumable; ``--fresh`` starts over) and renders
``--out/contact.md`` with its tables and plots from the stored cases.
"""

from __future__ import annotations

import sys

from reports.cli.args import add_sweep_options, prepare_out, set_threads

DEFAULT_OUT = "contact-report"


def register(subparsers) -> None:
    """Add ``contact`` to the CLI."""
    from reports.contact import DEFAULT_RESOLUTION, SCENES, VARIANTS

    p = subparsers.add_parser("contact", help="KH, RT, square test and Sod contact, "
                              "all SPH formulations (Markdown + plots + HDF5)")
    p.add_argument("--resolution", type=int, default=DEFAULT_RESOLUTION,
                   help=f"particles per unit length in the light fluid (default "
                        f"{DEFAULT_RESOLUTION})")
    p.add_argument("--formulations", nargs="+", default=None, metavar="VARIANT",
                   help=f"variants (default all): {', '.join(VARIANTS)}")
    p.add_argument("--scenes", nargs="+", default=list(SCENES), metavar="SCENE",
                   help=f"scenes (default all): {', '.join(SCENES)}")
    p.add_argument("--no-convergence", action="store_true",
                   help="skip the KH runs at N/4 and N/2")
    p.add_argument("--threads", type=int, default=1,
                   help="numba threads in this process (default 1; pool workers get one "
                        "thread per core they share)")
    add_sweep_options(p, DEFAULT_OUT)
    p.set_defaults(func=cmd_contact)


def cmd_contact(args) -> int:
    """Run the contact study and write ``contact.md``; exit 0 (failures are reported)."""
    from reports.contact import VARIANTS, ContactStudy
    from reports.store.store import ResultStore
    from reports.studies import run_studies

    out = prepare_out(args)
    study = ContactStudy(resolution=args.resolution,
                         variants=tuple(args.formulations or VARIANTS),
                         scenes=tuple(args.scenes), convergence=not args.no_convergence)
    set_threads(args.threads)
    store = ResultStore(out / "store")
    _, [(study, cases)] = run_studies([study], store, workers=args.workers,
                                      scheduler=args.scheduler, progress=not args.no_progress,
                                      retry_failed=args.retry_failed)
    md = out / "contact.md"
    md.write_text(study.section(cases, out, heading="#"), encoding="utf-8")
    data = store.consolidate(out / "data" / "results.h5", keys=[c.key for c in cases])
    print(f"report: {md}\ndata:   {data}")
    failed = [c for c in cases if c.record.get("status") != "ok"]
    if failed:
        sys.stderr.write(f"{len(failed)} case(s) ended with a named failure (see the report)\n")
    return 0
