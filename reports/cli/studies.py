"""``hydroverify converge`` and ``hydroverify work-precision``: one study, written alone.

``converge PROBLEM --formulations a,b --resolutions 100,200,400,800`` writes
the convergence tables (Markdown, CSV, LaTeX), the GCI table and the log–log
plot; for an elliptic problem pass ``--methods`` and grid sizes.
``work-precision PROBLEM --formulations a,b --resolutions ...`` (SPH) or
``--methods a,b --n 129 --tolerances 1e-2,1e-4,...`` (elliptic) writes the
work–precision plot with its Pareto front and the table. Both run through
the same sweep and store as ``hydroverify report`` (``--fresh`` starts over),
and ``hydroverify elliptic --convergence/--work-precision`` is this code.
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING

from reports.cli.args import add_sweep_options, floats, ints, names, prepare_out

if TYPE_CHECKING:
    from reports.studies import Study


def register(subparsers) -> None:
    """Add ``converge`` and ``work-precision``."""
    for name, helptext in (("converge", "convergence table, GCI and log-log plot"),
                           ("work-precision", "error against wall time, Pareto front")):
        p = subparsers.add_parser(name, help=helptext)
        p.add_argument("problem", help="catalogue problem (see 'hydroverify list')")
        p.add_argument("--formulations", "--methods", dest="methods", default=None,
                       help="comma-separated SPH formulations or elliptic methods")
        p.add_argument("--resolutions", "--n", dest="resolutions", default=None,
                       help="comma-separated resolutions (SPH N, elliptic points per side)")
        p.add_argument("--kernel", default=None, help="SPH kernel (default cubic-spline)")
        p.add_argument("--tolerances", default=None,
                       help="elliptic relative-residual tolerances (comma-separated)")
        add_sweep_options(p)
        purpose = "convergence" if name == "converge" else "tolerance"
        p.set_defaults(func=lambda args, purpose=purpose: run_single(
            study_for(args.problem, args.methods, args.resolutions, args.kernel,
                      args.tolerances, purpose), args))


def study_for(problem_name: str, methods, resolutions, kernel, tolerances, purpose: str) -> Study:
    """The Study of one ``converge``/``work-precision`` request, validated up front."""
    from problems import get_problem
    from reports.external import methods as external_methods
    from reports.resources import check_elliptic_memory
    from reports.studies import CONVERGENCE_RTOL, WP_TOLERANCES, Study

    problem = get_problem(problem_name)
    if resolutions is None:
        raise ValueError("--resolutions (or --n) is required, e.g. --resolutions 100,200,400")
    sizes = ints(resolutions, "--resolutions")
    if purpose == "convergence" and problem.reference() is None:
        raise ValueError(f"problem {problem.name!r} has no exact continuous solution, so it "
                         "has no convergence study against one")
    if problem.is_particle_problem:
        from solvers.sph.formulations import FORMULATIONS
        from solvers.sph.kernels import KERNELS

        if tolerances:
            raise ValueError("--tolerances applies to elliptic problems only")
        forms, externals = external_methods(str(methods or "density-energy").split(","),
                                            list(FORMULATIONS), "sph", "formulation")
        if kernel is not None:
            names(kernel, list(KERNELS), "kernel")
        for n in sizes:
            problem.check_resolution(n)  # refuses a bad resolution before any work
        return Study("sph", problem.name, forms, sizes, kernel=kernel, title=problem.name,
                     externals=externals)
    if problem.is_grid_problem:
        from reports.runners.elliptic import applicable
        from solvers.elliptic.methods import METHODS

        if kernel is not None:
            raise ValueError("--kernel applies to SPH problems only")
        default = "multigrid,cg,dst" if purpose == "convergence" else "cg,multigrid,sor"
        chosen, externals = external_methods(str(methods or default).split(","),
                                             list(METHODS), "elliptic", "method")
        refused = [m for m in chosen if m in METHODS and not applicable(problem, m)]
        if refused:
            kind = "constant" if problem.constant_coefficient else "variable"
            raise ValueError(f"method(s) {', '.join(refused)} cannot solve {problem.name!r} "
                             f"({problem.bc}, {kind} coefficient)")
        tols = floats(tolerances, "--tolerances") if tolerances else (
            (CONVERGENCE_RTOL,) if purpose == "convergence" else WP_TOLERANCES)
        if purpose == "tolerance" and len(sizes) != 1:
            raise ValueError("an elliptic work-precision sweep takes one grid size (--n N)")
        for n in sizes:
            for m in chosen:
                if m in METHODS:  # before the grid is built
                    check_elliptic_memory(problem, n, m)
            problem.build(n)  # refuses a bad size before any work
        return Study("elliptic", problem.name, chosen, sizes, tuple(tols), purpose,
                     problem.name, externals=externals)
    raise ValueError(f"problem {problem.name!r} requires {sorted(problem.requires)}; "
                     "neither SPH nor elliptic")


def run_single(study, args) -> int:
    """Run one study into ``args.out`` and write ``<problem>-<purpose>.md``."""
    from reports.store.store import ResultStore
    from reports.studies import run_studies, write_single

    out = prepare_out(args)
    store = ResultStore(out / "store")
    _, [(study, cases)] = run_studies([study], store, workers=args.workers,
                                      scheduler=args.scheduler,
                                      progress=not args.no_progress,
                                      retry_failed=args.retry_failed)
    suffix = "convergence" if study.purpose == "convergence" else "work-precision"
    path = write_single(study, cases, out, suffix)
    sys.stdout.write(path.read_text(encoding="utf-8") + "\n")
    print(f"wrote {path} (tables in {out / 'tables'}, plots in {out / 'plots'})")
    return 0
