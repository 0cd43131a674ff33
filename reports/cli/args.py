"""Argument parsing shared by the commands: lists, worker counts, threads, output folders.

Each helper raises ``ValueError`` with a message that says what was wrong and
what is allowed; ``reports.cli.main`` prints it as one line and exits 2.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from problems.base import Problem

DEFAULT_REPORT_OUT = "hydroverify-report"


def ints(text, what: str) -> tuple[int, ...]:
    """Comma-separated integers (their range is the problem's to check)."""
    try:
        values = tuple(int(v) for v in str(text).split(",") if v.strip())
    except ValueError:
        raise ValueError(f"{what} must be comma-separated integers; got {text!r}") from None
    if not values:
        raise ValueError(f"{what} needs at least one integer; got {text!r}")
    return values


def floats(text, what: str) -> tuple[float, ...]:
    """Comma-separated positive numbers."""
    try:
        values = tuple(float(v) for v in str(text).split(",") if v.strip())
    except ValueError:
        raise ValueError(f"{what} must be comma-separated numbers; got {text!r}") from None
    if not values or any(not v > 0 for v in values):
        raise ValueError(f"{what} must be positive numbers; got {text!r}")
    return values


def names(text, known, what: str) -> tuple[str, ...]:
    """Comma-separated names, each one of ``known``."""
    out = tuple(n.strip() for n in str(text).split(",") if n.strip())
    unknown = [n for n in out if n not in known]
    if not out or unknown:
        raise ValueError(f"unknown {what} {', '.join(unknown) or '(none given)'}; known: "
                         f"{', '.join(known)}")
    return out


def add_sweep_options(p, default_out: str = DEFAULT_REPORT_OUT) -> None:
    """``--out``, ``--workers`` | ``--scheduler``, ``--fresh`` and ``--no-progress``."""
    p.add_argument("--out", default=default_out,
                   help=f"output folder (default ./{default_out} in the current directory)")
    run = p.add_mutually_exclusive_group()
    run.add_argument("--workers", type=int, default=None,
                     help="local worker processes (default: one per core)")
    run.add_argument("--scheduler", default=None, metavar="ADDRESS",
                     help="run on a Dask distributed scheduler, e.g. tcp://host:8786")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--fresh", action="store_true",
                   help="discard the stored cases of an earlier run in --out first")
    p.add_argument("--retry-failed", action="store_true",
                   help="run again the stored cases whose status is not ok")


def check_workers(args) -> None:
    """``--workers`` must be a positive count."""
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers must be >= 1; got {args.workers}")


def prepare_out(args) -> Path:
    """Validate ``--workers`` and ``--out`` before any work; apply ``--fresh``.

    Returns the output folder (created). ``--fresh`` removes ``--out/store``.
    """
    import shutil

    check_workers(args)
    out = writable_dir(args.out)
    store = out / "store"
    if args.fresh and store.exists():
        if not store.is_dir():
            raise ValueError(f"--fresh: {str(store)!r} is not a store folder")
        try:
            shutil.rmtree(store)
        except OSError as exc:
            raise ValueError(f"--fresh: cannot remove {str(store)!r} "
                             f"({exc.strerror or exc})") from None
    return out


def set_threads(threads: int | None) -> None:
    """Set the numba thread count, or refuse one outside 1..(available threads)."""
    if threads is None:
        return
    import numba

    if not 1 <= threads <= numba.config.NUMBA_NUM_THREADS:
        raise ValueError(f"--threads must be in 1..{numba.config.NUMBA_NUM_THREADS}; "
                         f"got {threads}")
    numba.set_num_threads(threads)


def sph_problem(name: str) -> Problem:
    """A catalogue problem that SPH runs, or ValueError naming the right command."""
    from problems import get_problem

    problem = get_problem(name)
    if not problem.is_particle_problem:
        raise ValueError(f"problem {name!r} is not an SPH problem (requires "
                         f"{', '.join(sorted(problem.requires))}); use 'hydroverify elliptic'")
    return problem


def writable_dir(path, what: str = "--out") -> Path:
    """``path`` as a folder this process can write to, created if missing.

    Checked before any work, so that a run never ends by losing its result:
    a path that is a file, lies under a file, or is not writable is refused
    (ValueError naming it).
    """
    folder = Path(path)
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"{what} {str(path)!r} is a file, not a folder")
    ancestor = folder
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if ancestor.exists() and not ancestor.is_dir():
        raise ValueError(f"{what} {str(path)!r} lies under the file {str(ancestor)!r}")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe_writable(folder)
    except OSError as exc:
        raise ValueError(f"{what} {str(path)!r} is not writable "
                         f"({exc.strerror or exc})") from None
    return folder


def probe_writable(folder) -> None:
    """Create and remove a file in ``folder``; OSError if it cannot be written."""
    fd, name = tempfile.mkstemp(prefix=".hydroverify-probe-", dir=folder)
    os.close(fd)
    os.unlink(name)


def floats_any(text, what: str, count: tuple[int, int]) -> tuple[float, ...]:
    """Comma-separated finite numbers, between ``count[0]`` and ``count[1]`` of them."""
    import math

    try:
        values = tuple(float(v) for v in str(text).split(","))
    except ValueError:
        raise ValueError(f"{what} must be comma-separated numbers; got {text!r}") from None
    lo, hi = count
    if not lo <= len(values) <= hi or not all(math.isfinite(v) for v in values):
        raise ValueError(f"{what} must be {lo} to {hi} finite numbers; got {text!r}")
    return values
