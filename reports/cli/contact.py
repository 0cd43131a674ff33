"""``hydroverify contact``: the SPH formulations compared at contact discontinuities.

Runs the contact study (``reports.contact.ContactStudy``) through the sweep
into ``--out/store`` (resumable; ``--fresh`` starts over) and renders
``--out/contact.md`` with its tables and plots from the stored cases;
``--json`` prints the study as one JSON object (``reports.contact.summary``).
Bad input (an unknown arrangement, a kernel and eta whose support does not
fit the box at the resolution) is refused before any work.
"""

from __future__ import annotations

import json
import sys

from reports.cli.args import add_sweep_options, prepare_out, set_threads

DEFAULT_OUT = "contact-report"


def register(subparsers) -> None:
    """Add ``contact`` to the CLI."""
    from reports.contact import (
        ARRANGEMENTS,
        DEFAULT_ARRANGEMENT,
        DEFAULT_ETA,
        DEFAULT_KERNEL,
        DEFAULT_RESOLUTION,
        SCENES,
        VARIANTS,
    )

    p = subparsers.add_parser("contact", help="KH, RT, square test and Sod contact, "
                              "all SPH formulations (Markdown + plots + HDF5)")
    p.add_argument("--resolution", type=int, default=DEFAULT_RESOLUTION,
                   help=f"particles per unit length in the light fluid (default "
                        f"{DEFAULT_RESOLUTION})")
    p.add_argument("--formulations", nargs="+", default=None, metavar="VARIANT",
                   help=f"variants (default all): {', '.join(VARIANTS)}")
    p.add_argument("--scenes", nargs="+", default=list(SCENES), metavar="SCENE",
                   help=f"scenes (default all): {', '.join(SCENES)}")
    p.add_argument("--kernel", default=DEFAULT_KERNEL,
                   help=f"kernel of every scene (default {DEFAULT_KERNEL})")
    p.add_argument("--eta", type=float, default=None,
                   help=f"h = eta (m/rho)^(1/dim) (default {DEFAULT_ETA} with the default "
                        "kernel, else the kernel's default)")
    p.add_argument("--arrangement", default=DEFAULT_ARRANGEMENT,
                   help=f"initial particles: {', '.join(ARRANGEMENTS)} (default "
                        f"{DEFAULT_ARRANGEMENT})")
    p.add_argument("--no-convergence", action="store_true",
                   help="skip the KH runs at N/4 and N/2")
    p.add_argument("--no-lattice", action="store_true",
                   help="skip the lattice diagnostics (null test, omega^2 scan)")
    p.add_argument("--json", action="store_true", help="print the study as one JSON object")
    p.add_argument("--threads", type=int, default=1,
                   help="numba threads in this process (default 1; pool workers get one "
                        "thread per core they share)")
    add_sweep_options(p, DEFAULT_OUT)
    p.set_defaults(func=cmd_contact)


def study_from_args(args):
    """The ContactStudy the arguments ask for (ValueError on bad input, before any work)."""
    from reports.contact import DEFAULT_ETA, DEFAULT_KERNEL, VARIANTS, ContactStudy
    from reports.contact.arrangements import validate_arrangement

    validate_arrangement(args.arrangement)
    eta = args.eta
    if eta is None and args.kernel == DEFAULT_KERNEL:
        eta = DEFAULT_ETA
    return ContactStudy(resolution=args.resolution,
                        variants=tuple(args.formulations or VARIANTS),
                        scenes=tuple(args.scenes), convergence=not args.no_convergence,
                        kernel=args.kernel, eta=eta, arrangement=args.arrangement,
                        lattice=not args.no_lattice)


def cmd_contact(args) -> int:
    """Run the contact study and write ``contact.md``; exit 0 (failures are reported)."""
    from reports.contact.summary import contact_json
    from reports.store.store import ResultStore
    from reports.studies import run_studies

    study = study_from_args(args)  # bad input refused before the folder is made
    out = prepare_out(args)
    set_threads(args.threads)
    store = ResultStore(out / "store")
    _, [(study, cases)] = run_studies([study], store, workers=args.workers,
                                      scheduler=args.scheduler, progress=not args.no_progress,
                                      retry_failed=args.retry_failed)
    md = out / "contact.md"
    md.write_text(study.section(cases, out, heading="#"), encoding="utf-8")
    data = store.consolidate(out / "data" / "results.h5", keys=[c.key for c in cases])
    if args.json:
        print(json.dumps(contact_json(study, cases)))
    else:
        print(f"report: {md}\ndata:   {data}")
    failed = [c for c in cases if c.record.get("status") != "ok"]
    if failed:
        sys.stderr.write(f"{len(failed)} case(s) ended with a named failure (see the report)\n")
    return 0
