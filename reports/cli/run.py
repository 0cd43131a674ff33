"""``hydroverify run``: one SPH case, printed as a table or one JSON object.

Problem options: ``--left RHO,U,P --right RHO,U,P`` (Riemann problems; the
custom ``riemann`` problem also takes ``--dim`` and ends before its waves
leave the domain unless ``--t-end`` is given), ``--gamma G`` and ``--set
NAME=VALUE`` (any parameter of the problem, e.g. ``--set energy=2``), all
validated by the problem. Time steps: ``--block-steps`` with ``--limiter F|none``,
``--no-wakeup`` and ``--max-depth D`` (validated by ``BlockSteps``).
"""

from __future__ import annotations

import json

import numpy as np

from reports.cli.args import set_threads, sph_problem, writable_dir

DEFAULT_RUN_DIR = "hydroverify-runs"
JSON_KEYS = ("problem", "formulation", "kernel", "resolution", "n_particles", "steps",
             "wall_seconds", "compile_seconds", "status", "errors", "conservation")
"""The keys every ``run --json`` object starts with (the rest of the record follows)."""


def register(subparsers) -> None:
    """Add ``run`` to the CLI."""
    from solvers.sph.formulations import FORMULATIONS
    from solvers.sph.kernels import KERNELS

    run = subparsers.add_parser("run", help="run one SPH case and score it")
    run.add_argument("problem", help="catalogue problem name (see 'hydroverify list')")
    run.add_argument("--formulation", default="density-energy",
                     help=f"one of: {', '.join(FORMULATIONS)}")
    run.add_argument("--resolution", type=int, default=None,
                     help="the problem's resolution parameter (default: the problem's)")
    run.add_argument("--kernel", default="cubic-spline", help=f"one of: {', '.join(KERNELS)}")
    run.add_argument("--t-end", type=float, default=None, help="override the end time")
    run.add_argument("--eta", type=float, default=None, help="h = eta (m/rho)^(1/dim)")
    run.add_argument("--threads", type=int, default=None, help="numba threads (default: all)")
    run.add_argument("--out", default=DEFAULT_RUN_DIR,
                     help=f"directory of the HDF5 snapshot (default ./{DEFAULT_RUN_DIR})")
    run.add_argument("--no-snapshot", action="store_true", help="do not write HDF5")
    run.add_argument("--json", action="store_true", help="print one JSON object")
    opts = run.add_argument_group("problem options")
    opts.add_argument("--left", default=None, metavar="RHO,U,P",
                      help="left state of a Riemann problem")
    opts.add_argument("--right", default=None, metavar="RHO,U,P",
                      help="right state of a Riemann problem")
    opts.add_argument("--gamma", type=float, default=None, help="adiabatic index (> 1)")
    opts.add_argument("--dim", type=int, default=None,
                      help="dimension of the custom 'riemann' problem (1, 2 or 3)")
    opts.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                      help="set a problem parameter (repeatable; see 'list --json')")
    steps = run.add_argument_group("time steps")
    steps.add_argument("--block-steps", action="store_true",
                       help="individual power-of-two time steps (default: one global step)")
    steps.add_argument("--limiter", default=None, metavar="F|none",
                       help="Saitoh & Makino step limiter factor (default 4; 'none' = off, "
                            "which needs --no-wakeup)")
    steps.add_argument("--no-wakeup", action="store_true",
                       help="do not wake sleeping neighbours when a shock arrives")
    steps.add_argument("--max-depth", type=int, default=None,
                       help="bins below t_end (shortest step t_end / 2^D; default 40)")
    run.set_defaults(func=cmd_run)


def parse_state(text: str, what: str) -> tuple[float, float, float]:
    """``"RHO,U,P"`` as three floats (their physics is the problem's to check)."""
    parts = [v.strip() for v in str(text).split(",")]
    try:
        values = tuple(float(v) for v in parts)
    except ValueError:
        raise ValueError(f"{what} must be RHO,U,P (three numbers); got {text!r}") from None
    if len(values) != 3:
        raise ValueError(f"{what} must be RHO,U,P (three numbers); got {text!r}")
    return values


def problem_with_options(problem, args):
    """The problem with the command line's problem options applied (validated there)."""
    from problems.riemann import RiemannProblem
    from problems.stability.extreme import CustomRiemann

    changes = {}
    for item in args.set:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise ValueError(f"--set needs NAME=VALUE; got {item!r}")
        try:
            changes[name.strip()] = float(value)
        except ValueError:
            raise ValueError(f"--set {name.strip()}: {value!r} is not a number") from None
    if args.gamma is not None:
        changes["gamma"] = args.gamma
    left = None if args.left is None else parse_state(args.left, "--left")
    right = None if args.right is None else parse_state(args.right, "--right")
    if (left or right or args.dim is not None) and not isinstance(problem, RiemannProblem):
        raise ValueError(f"--left/--right/--dim apply to Riemann problems; {problem.name!r} "
                         "is not one")
    if args.dim is not None and not isinstance(problem, CustomRiemann):
        raise ValueError("--dim applies to the custom 'riemann' problem only")
    if isinstance(problem, CustomRiemann) and (left or right or args.dim is not None
                                                or "gamma" in changes):
        problem = problem.with_states(left, right, changes.pop("gamma", None), args.dim,
                                      t_end=args.t_end)
    elif left or right:
        changes.update({k: v for k, v in (("left", left), ("right", right)) if v})
    return problem.with_options(**changes) if changes else problem


def block_steps_option(args):
    """The ``BlockSteps`` of the command line, or None (global steps)."""
    given = args.limiter is not None or args.no_wakeup or args.max_depth is not None
    if not args.block_steps:
        if given:
            raise ValueError("--limiter, --no-wakeup and --max-depth need --block-steps")
        return None
    from solvers.sph.block_steps import BlockSteps

    options = {"wakeup": not args.no_wakeup}
    if args.limiter is not None:
        if args.limiter.strip().lower() == "none":
            options["limiter"] = None
        else:
            try:
                options["limiter"] = float(args.limiter)
            except ValueError:
                raise ValueError(f"--limiter must be a number >= 2 or 'none'; got "
                                 f"{args.limiter!r}") from None
    if args.max_depth is not None:
        options["max_depth"] = args.max_depth
    return BlockSteps(**options)


def cmd_run(args) -> int:
    """``hydroverify run``: one case, a table or one JSON object.

    The formulation and kernel are validated by ``SchemeConfig``, the
    resolution by the problem, each once, on the way to the compiled loops.
    """
    from reports.environment import versions
    from reports.runners.sph import run_case

    if args.t_end is not None and not (np.isfinite(args.t_end) and args.t_end > 0):
        raise ValueError(f"--t-end must be a finite number > 0, got {args.t_end}")
    problem = problem_with_options(sph_problem(args.problem), args)
    block = block_steps_option(args)
    resolution = args.resolution
    if resolution is None:
        resolution = problem.default_resolution
        if resolution is None:
            raise ValueError(f"problem {problem.name!r} needs --resolution N")
    if not args.no_snapshot:
        writable_dir(args.out)  # before any work: a run never ends by losing its result
    set_threads(args.threads)
    overrides = {} if args.eta is None else {"eta": args.eta}
    if block is not None:
        overrides["block_steps"] = block
    result = run_case(problem, args.formulation, resolution, args.kernel, t_end=args.t_end,
                      snapshot_dir=None if args.no_snapshot else args.out,
                      versions=versions(), **overrides)
    record = result.as_json()
    if args.json:
        out = {k: record[k] for k in JSON_KEYS}
        out.update({k: record[k] for k in record if k not in JSON_KEYS})
        print(json.dumps(out, allow_nan=True))
    else:
        print(format_run_table(record))
    return 0 if result.verdict == "ok" else 1


def format_run_table(record: dict) -> str:
    """A small human-readable table of one run."""
    lines = [f"{record['problem']}  formulation={record['formulation']}  "
             f"kernel={record['kernel']}  resolution={record['resolution']}",
             f"  status          {record['status']}"
             + (f"  (verdict: {record['verdict']})" if record.get("verdict")
                not in (None, "", record["status"]) else ""),
             f"  particles       {record['n_particles']}",
             f"  steps           {record['steps']}  (t = {record['time_reached']:.6g} of "
             f"{record['t_end']:.6g})",
             f"  wall time       {record['wall_seconds']:.3f} s  "
             f"(JIT compile/load {record['compile_seconds']:.2f} s, apart)",
             f"  h solve         {record['h_failures']} unconverged particle-steps, "
             f"{record['list_rebuilds']} pair-list builds",
             f"  force evals     {record.get('force_evaluations', 0)}",
             "  L1 errors (fields; then the problem's own scores)"]
    lines += [f"    {k:<16}{v:.6g}" for k, v in record["errors"].items()]
    check = record.get("acceptance") or {}
    if check:
        lines.append("  stated bounds   " + ", ".join(
            f"{k} {check['values'].get(k, float('nan')):.3g} (<= {b:g})"
            for k, b in check["bounds"].items())
            + ("  passed" if check["passed"] else "  MISSED: " + ", ".join(check["missed"])))
    lines.append("  conservation (relative drift)")
    lines += [f"    {k:<16}{v:.3g}" for k, v in record["conservation"].items()]
    if record.get("snapshot"):
        lines.append(f"  snapshot        {record['snapshot']}")
    return "\n".join(lines)
