"""``hydroverify report``: the default catalogue (or a TOML sweep) into one report.

``hydroverify report [--out DIR] [--full] [--sweep FILE.toml] [--from-benchmarks FILE]
[--workers N | --scheduler ADDRESS] [--fresh] [--retry-failed] [--no-contact]
[--contact-resolution N] [--no-stability]
[--no-progress] [--sph-scheme NAME] [--elliptic-solver NAME]``
runs every study (``reports.report.default_studies``; the contact and
stability studies are part of the default catalogue) and writes ``DIR/index.md``.
"""

from __future__ import annotations

import sys
from pathlib import Path

from reports.cli.args import add_sweep_options, prepare_out


def register(subparsers) -> None:
    """Add ``report``."""
    rep = subparsers.add_parser("report", help="run the verification catalogue and write "
                                "the report (index.md, plots, tables, data)")
    add_sweep_options(rep)
    rep.add_argument("--full", action="store_true", help="publication resolutions")
    rep.add_argument("--sweep", default=None, metavar="FILE.toml",
                     help="run this TOML sweep instead of the default catalogue")
    rep.add_argument("--from-benchmarks", default=None, metavar="FILE",
                     help="pytest-benchmark JSON to fold into the work-precision view")
    rep.add_argument("--no-contact", action="store_true",
                     help="skip the formulations-at-contacts comparison")
    rep.add_argument("--contact-resolution", type=int, default=None, metavar="N",
                     help="particles per unit length in the contact comparison's light "
                          "fluid (default 64, 128 with --full; the kernel support must fit)")
    rep.add_argument("--sph-scheme", default=None, metavar="NAME[,NAME]",
                     help="external SPH scheme(s) run beside ours in the SPH studies: "
                          "module:function, file.py:function or an entry point of "
                          "hydroverify.sph_schemes")
    rep.add_argument("--elliptic-solver", default=None, metavar="NAME[,NAME]",
                     help="external elliptic solver(s) run beside ours in the elliptic "
                          "studies, not the stiff-cases table (entry points: "
                          "hydroverify.elliptic_solvers)")
    rep.add_argument("--no-stability", action="store_true",
                     help="skip the stability section (Sedov, Noh, Gresho, extreme states, "
                          "block time steps)")
    perf = rep.add_mutually_exclusive_group()
    perf.add_argument("--performance", default=None, metavar="FILE",
                      help="step-cost JSON (python -m benchmarks.sph_scaling --json FILE) "
                      "for the performance section instead of the quick sweep")
    perf.add_argument("--no-performance", action="store_true",
                      help="skip the performance section (and its quick sweep; a "
                      "--sweep report has none unless --performance FILE)")
    rep.set_defaults(func=cmd_report)


def cmd_report(args) -> int:
    """``hydroverify report``."""
    from reports.report import build_report, default_studies
    from reports.studies import studies_from_specs

    if args.sweep and (args.sph_scheme or args.elliptic_solver):
        raise ValueError("with --sweep, name external solvers in the sweep file's "
                         "formulations or methods instead of --sph-scheme/--elliptic-solver")
    if args.contact_resolution is not None and (args.no_contact or args.sweep):
        raise ValueError("--contact-resolution needs the contact comparison (not "
                         "--no-contact or --sweep)")
    if args.sweep:
        from reports.store.sweep import load_toml

        studies, notes = studies_from_specs(load_toml(args.sweep)), [f"Sweep file `{args.sweep}`."]
    else:
        try:
            studies, notes = default_studies(full=args.full, contact=not args.no_contact,
                                             stability=not args.no_stability,
                                             contact_resolution=args.contact_resolution)
        except ValueError as exc:
            if args.contact_resolution is None:
                raise
            raise ValueError(f"--contact-resolution {args.contact_resolution}: {exc}") from None
    studies = with_externals(studies, args.sph_scheme, args.elliptic_solver)
    if args.from_benchmarks and not Path(args.from_benchmarks).is_file():
        raise ValueError(f"--from-benchmarks: no such file {args.from_benchmarks!r}")
    if args.performance and not Path(args.performance).is_file():
        raise ValueError(f"--performance: no such file {args.performance!r}")
    out = prepare_out(args)  # after every check of the arguments: nothing made on bad input
    # A --sweep report holds the user's cases only: no SPH step-cost sweep unless a
    # saved one is named (--performance FILE).
    performance = False if args.no_performance else (args.performance or not args.sweep)
    index = build_report(studies, out, workers=args.workers, scheduler=args.scheduler,
                         benchmarks=args.from_benchmarks, notes=notes,
                         progress=not args.no_progress, retry_failed=args.retry_failed,
                         performance=performance)
    _print_summary(index)
    print(f"wrote {index}")
    return 0


def with_externals(studies, sph: str | None, elliptic: str | None) -> list:
    """The studies with external SPH schemes / elliptic solvers added to their methods."""
    from dataclasses import replace

    from reports.external import methods
    from reports.studies import Study

    extra = {}
    for kind, text in (("sph", sph), ("elliptic", elliptic)):
        if text:
            extra[kind] = methods(text.split(","), (), kind, f"external {kind} solver")
    out = []
    for study in studies:
        if isinstance(study, Study) and study.kind in extra and not study.cases:
            names, externals = extra[study.kind]
            study = replace(study, methods=tuple(study.methods) + names,
                            externals=tuple(study.externals) + externals)
        out.append(study)
    return out


def _print_summary(index: Path) -> None:
    text = index.read_text(encoding="utf-8")
    start = text.find("## Summary of every case")
    end = text.find("\n## ", start + 1)
    if start >= 0:
        sys.stdout.write(text[start:end if end > 0 else None] + "\n")
