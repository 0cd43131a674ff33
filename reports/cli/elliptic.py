"""The ``hydroverify elliptic`` command.

``hydroverify elliptic PROBLEM --n N --method M[,M...] [--stop step|residual|iterations]
[--atol X] [--rtol X] [--maxiter K] [--omega W] [--coarsening C] [--smoother S]
[--cycle K] [--eps E] [--contrast C] [--angle A] [--remove-mean] [--json]``
solves and prints, per method, its status, iterations, wall time, final
residual, measured convergence factor, true max error against the exact
discrete solution and the error against the continuous solution (where one
exists). ``--json`` prints one JSON object per method (``RECORD_KEYS``).

Everything is checked before any work (``reports.runners.elliptic.check_case``):
a bad tolerance, ``--omega``, ``--maxiter``, coarsening, smoother, problem
parameter, a method that cannot solve the problem, or a size whose memory
estimate exceeds what the machine has is one line on stderr and exit status
2. A peer method whose library is not installed (``pyamg-rs``, ``pyamg-sa``)
is skipped with a line on stderr and a ``skipped`` row; the others run. Exit
status 0 when every method that ran met its stopping rule, 1 otherwise
(maxiter, stagnated, diverged, or nothing ran). ``--maxiter 0`` evaluates the
initial guess (zero interior) without iterating: its residual and errors,
status ``maxiter`` unless the guess already meets the rule; without
``--maxiter`` each method's default follows its expected work.
``--work-precision`` and ``--convergence`` run the ``work-precision`` and
``converge`` studies (``reports.cli.studies``) into ``--out``.
"""

from __future__ import annotations

import json
import sys

from problems.elliptic import PROBLEMS
from problems.elliptic.boxes import PARAMETERS
from reports.cli.args import add_sweep_options
from reports.runners.elliptic import (
    RECORD_KEYS,
    check_case,
    parse_methods,
    skipped_record,
    solve_case,
)
from solvers.elliptic.peers import PeerUnavailable

DEFAULT_OUT = "hydroverify-elliptic"
DEFAULT_N = 65
DEFAULT_TOL = {"step": 1e-7, "residual": 1e-8}
PROBLEM_FLAGS = ("eps", "contrast", "angle")
"""Problem parameters settable from the command line (``boxes.PARAMETERS``)."""
# CLI flag -> method option
METHOD_FLAGS = ("omega", "coarsening", "smoother", "cycle")


def register(subparsers) -> None:
    """Add the ``elliptic`` sub-command."""
    p = subparsers.add_parser("elliptic", help="run elliptic solvers on a problem",
                              description=__doc__.split("\n\n")[1])
    p.add_argument("problem", help="one of: " + ", ".join(PROBLEMS)
                   + "; or a variant NAME@key=value (eps, contrast, angle, cells)")
    p.add_argument("--n", type=int, default=DEFAULT_N,
                   help=f"points per side (default {DEFAULT_N})")
    p.add_argument("--method", default=None,
                   help="comma-separated methods or 'all' (every method that can solve "
                        "the problem; default: cg; for "
                        "--work-precision every applicable method; for --convergence direct)")
    p.add_argument("--stop", default="residual", choices=("step", "residual", "iterations"))
    p.add_argument("--atol", type=float, default=None)
    p.add_argument("--rtol", type=float, default=None)
    p.add_argument("--maxiter", type=int, default=None,
                   help="iteration budget (default: from each method's expected work; "
                        "0 evaluates the initial guess without iterating)")
    p.add_argument("--omega", type=float, default=None, help="SOR factor (default optimal)")
    p.add_argument("--coarsening", default=None,
                   help="multigrid coarsening: auto, geometric, galerkin, semi")
    p.add_argument("--smoother", default=None,
                   help="multigrid smoother: auto (default), gs, jacobi, line")
    p.add_argument("--cycle", default=None,
                   help="multigrid cycle: auto (default: V, then F once a V-cycle reduces "
                        "the residual less than 5x), V, W, F, FMG; mg-cg: V (default), W")
    p.add_argument("--eps", type=float, default=None,
                   help="anisotropy ratio of the anisotropic problems (> 0)")
    p.add_argument("--contrast", type=float, default=None,
                   help="coefficient contrast of high-contrast and checkerboard (> 0)")
    p.add_argument("--angle", type=float, default=None,
                   help="direction of the strong axis of rotated-anisotropic (degrees)")
    p.add_argument("--remove-mean", action="store_true",
                   help="subtract a non-zero source mean on singular problems")
    p.add_argument("--json", action="store_true", help="one JSON object per method")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--work-precision", action="store_true",
                      help="the work-precision study at --n (same as 'hydroverify "
                           "work-precision')")
    mode.add_argument("--convergence", action="store_true",
                      help="the discretisation-error study on sizes up to --n (same as "
                           "'hydroverify converge')")
    add_sweep_options(p, DEFAULT_OUT)
    p.set_defaults(func=run)


def _problem(name, args):
    problem = PROBLEMS.variant(name)  # a catalogue name or a variant such as x@eps=1e-4
    changes = {}
    for flag in PROBLEM_FLAGS:
        value = getattr(args, flag, None)
        if value is None:
            continue
        kinds = PARAMETERS[flag]
        if getattr(problem, "coefficient", "one") not in kinds:
            have = [p for p, q in PROBLEMS.items() if getattr(q, "coefficient", "") in kinds]
            raise ValueError(f"--{flag} applies to {', '.join(have)}; not to {name}")
        changes[flag] = value
    return problem.with_options(**changes) if changes else problem


def _fmt(v, spec=".3e"):
    return "-" if v is None else format(v, spec)


def default_sizes(problem, n_max: int) -> list[int]:
    """Grids halving h up to ``n_max``: 2^p + 1 points (Dirichlet) or 2^p nodes (periodic)."""
    if n_max < 9:
        raise ValueError(f"a convergence study needs --n >= 9, got {n_max}")
    offset = 0 if problem.bc == "periodic" else 1
    sizes, p = [], 3
    while 2**p + offset <= n_max:
        sizes.append(2**p + offset)
        p += 1
    return sizes


def _method_options(args, methods) -> dict:
    """The method options given on the command line, refused where no method takes them."""
    from solvers.elliptic.methods import METHOD_OPTIONS

    per = {m: {} for m in methods}
    for flag in METHOD_FLAGS:
        value = getattr(args, flag)
        if value is None:
            continue
        takes = [m for m in METHOD_OPTIONS if flag in METHOD_OPTIONS[m]]
        others = [m for m in methods if m not in takes]
        if others:
            raise ValueError(f"--{flag} applies to {', '.join(takes)}; not to "
                             f"{', '.join(others)}")
        for m in methods:
            per[m][flag] = value
    if args.remove_mean:
        for m in methods:
            per[m]["remove_mean"] = True
    return per


def run(args) -> int:
    """Entry of ``hydroverify elliptic``; returns the exit status."""
    problem = _problem(args.problem, args)
    if args.work_precision or args.convergence:
        return _study(problem, args)
    methods = parse_methods(args.method or "cg")
    if args.method == "all":  # every method that can solve this problem
        from reports.runners.elliptic import applicable

        methods = [m for m in methods if applicable(problem, m)]
    per = _method_options(args, methods)
    atol, rtol = args.atol, args.rtol
    if args.stop == "step" and atol is None:
        atol = DEFAULT_TOL["step"]
    if args.stop == "residual" and atol is None and rtol is None:
        rtol = DEFAULT_TOL["residual"]
    rule = {"stop": args.stop, "atol": atol, "rtol": rtol, "maxiter": args.maxiter}
    # Refuse bad input before any work: every method is checked first.
    skipped = {}
    for m in methods:
        try:
            check_case(problem, args.n, m, options=per[m], **rule)
        except PeerUnavailable as exc:
            skipped[m] = exc
            sys.stderr.write(f"hydroverify: {m}: skipped: {exc}\n")
    records = []
    for m in methods:
        if m in skipped:
            records.append(skipped_record(m, skipped[m]))
            continue
        records.append(solve_case(problem, args.n, m, options=per[m], **rule))
    ran = [r for r in records if r["iterations"] is not None]
    status = 0 if ran and all(r["converged"] for r in ran) else 1
    if args.json:
        for rec in records:
            print(json.dumps({k: rec.get(k) for k in RECORD_KEYS}))
        return status
    h = 1.0 / (args.n - (problem.bc != "periodic"))
    print(f"{problem.name}: n = {args.n}, h = {h:.6g}, stop = {args.stop}, atol = {atol}, "
          f"rtol = {rtol}, maxiter = {args.maxiter if args.maxiter is not None else 'default'}")
    print(f"{'method':<13}{'status':>10}{'iters':>8} {'wall [s]':>10} {'residual':>10} "
          f"{'factor':>7} {'true err':>10} {'cont err':>10}  stop reason")
    for r in records:
        if r["iterations"] is None:
            print(f"{r['method']:<13}{'skipped':>10}{'-':>8} {'-':>10} {'-':>10} {'-':>7} "
                  f"{'-':>10} {'-':>10}  {r['stop_reason']}")
            continue
        solver_status = r.get("solver_status") or r["status"]
        print(f"{r['method']:<13}{solver_status:>10}{r['iterations']:>8d} "
              f"{r['wall_seconds']:>10.4f} {_fmt(r['residual']):>10} "
              f"{_fmt(r['factor'], '.3f'):>7} {_fmt(r['true_error_max']):>10} "
              f"{_fmt(r['continuum_error_max']):>10}  {r['stop_reason']}")
    for r in records:
        removed = r["info"].get("mean_removed")
        if removed:
            print(f"{r['method']}: the source had mean {removed:.6g}; it was removed "
                  "(the singular problem has no solution otherwise)")
    refs = {r["reference"] for r in records if r.get("reference")}
    if refs:
        print("true err: against the exact discrete solution by " + ", ".join(sorted(refs)))
    return status


def _study(problem, args) -> int:
    """``--work-precision`` / ``--convergence``: the same code as the study commands."""
    from reports.cli.studies import run_single, study_for
    from reports.runners.elliptic import applicable
    from solvers.elliptic.methods import METHODS, PEERS
    from solvers.elliptic.peers import available

    single = ("omega", "maxiter", "coarsening", "smoother", "cycle", "eps", "contrast",
              "angle")
    if args.json or any(getattr(args, a) is not None for a in single):
        raise ValueError("--json, --omega, --maxiter, --coarsening, --smoother, --cycle and the "
                         "problem parameters apply to single solves, not to "
                         "--work-precision or --convergence")
    if args.work_precision:
        chosen = args.method if args.method not in (None, "all") else ",".join(
            m for m in METHODS if applicable(problem, m) and (m not in PEERS or available()))
        study = study_for(problem.name, chosen, str(args.n), None, None, "tolerance")
    else:
        sizes = ",".join(str(n) for n in default_sizes(problem, args.n))
        chosen = args.method if args.method not in (None, "all") else "direct"
        study = study_for(problem.name, chosen, sizes, None, None, "convergence")
    return run_single(study, args)
