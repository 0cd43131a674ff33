"""Memory estimates of a case before it runs, and the memory this process may use.

A run that cannot fit is refused up front with its estimate (a ``ValueError``
that the CLI prints as one line), instead of a ``MemoryError`` after minutes
of work or a swap storm that never ends.

* **SPH**: the particle count at a resolution is extrapolated from the
  problem's own initial states at two small resolutions (counts grow as an
  integer power of the resolution: 1 for the slab tubes, 2 for the 2-d
  scenes); the bytes per particle are those of ``SPHSimulation`` (about 380
  bytes of per-particle fields plus 4 bytes per pair-list entry, measured:
  380/480/770 bytes in 1/2/3-d with the cubic spline at eta = 1.2), times
  ``HEADROOM`` for the pair list's spare capacity, rebuild temporaries and
  snapshot copies.
* **Elliptic grids**: the one estimate of a case (:func:`elliptic_bytes`):
  the problem's arrays (``problem.memory_bytes(n)``: source, boundary data,
  exact solution, coefficients and the temporaries that build them), the
  method's (``solvers.elliptic.budget.memory_bytes``: iterates, residuals,
  work arrays, the multigrid hierarchy, SuperLU's fill, PyAMG's matrices) and
  those of the exact discrete reference the runner scores against (the same
  model for the method that computes it, plus its solution), and
  ``BASE_BYTES``. The models were checked against tracemalloc peaks
  (``tests/elliptic/test_budget.py``: never below the measured peak).

The limit is the smallest of the memory available on the machine
(``MemAvailable``), the cgroup's limit less its usage, and the address-space
limit (``ulimit -v``) less what this process already maps.
"""

from __future__ import annotations

import functools
import math
import os
import resource

BYTES_PER_FIELDS = 400
"""Per-particle bytes of the SPH state's fields (measured ~380, rounded up)."""
BYTES_PER_PAIR = 4
"""Bytes per pair-list entry (int32 neighbour indices)."""
PAIRS_PER_NEIGHBOUR = 1.7
"""Pair-list entries per kernel neighbour (measured 1.66: the rule r < max(H_i, H_j))."""
HEADROOM = 2.0
"""Factor for spare pair-list capacity, rebuild temporaries and finalised copies."""
BASE_BYTES = 400 * 2**20
"""Interpreter, numpy, numba and the compiled loops."""
COUNT_MARGIN = 1.1
"""Extrapolated counts are raised by this factor (lower-order terms: the KH rows)."""
LADDER = (8, 16, 32, 64, 128, 256)
"""Resolutions tried, smallest first, to find two that a problem accepts."""


def format_bytes(n: float) -> str:
    """``n`` bytes in GiB/MiB/KiB, for messages."""
    for unit, size in (("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n:.0f} B"


def available_bytes() -> float:
    """What this process may still allocate (module notes); inf if unknown."""
    limits = [_meminfo_available(), _cgroup_available(), _address_space_available()]
    return min(limits)


def _meminfo_available() -> float:
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024
    except OSError:
        pass
    return math.inf


def _cgroup_available() -> float:
    for limit, usage in (("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"),
                         ("/sys/fs/cgroup/memory/memory.limit_in_bytes",
                          "/sys/fs/cgroup/memory/memory.usage_in_bytes")):
        try:
            with open(limit) as fh:
                text = fh.read().strip()
            if text == "max":
                return math.inf
            with open(usage) as fh:
                used = float(fh.read().strip())
            return max(float(text) - used, 0.0)
        except (OSError, ValueError):
            continue
    return math.inf


def _address_space_available() -> float:
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft == resource.RLIM_INFINITY:
        return math.inf
    mapped = 0.0
    try:
        with open(f"/proc/{os.getpid()}/status") as fh:
            for line in fh:
                if line.startswith("VmSize:"):
                    mapped = float(line.split()[1]) * 1024
    except OSError:
        pass
    return max(float(soft) - mapped, 0.0)


class NoEstimate(ValueError):
    """The problem cannot be set up at any probe resolution: no size estimate."""


@functools.cache
def _counts(problem) -> tuple[int, int, int, int]:
    """(r1, n1, r2, n2): particle counts at the two smallest accepted resolutions."""
    found = []
    for r in LADDER:
        try:
            problem.check_resolution(r)
        except ValueError:
            continue
        found.append((r, problem.initial_state(r).n))
        if len(found) == 2:
            return (*found[0], *found[1])
    raise NoEstimate(f"problem {problem.name!r} accepts none of the resolutions "
                     f"{LADDER}; cannot estimate its size")


def estimate_particles(problem, resolution: int) -> float:
    """The particle count of ``problem`` at ``resolution`` (module notes), as a float."""
    r1, n1, r2, n2 = _counts(problem)
    slope = math.log(n2 / n1) / math.log(r2 / r1)
    power = max(1, min(problem.dim, math.ceil(slope - 0.1)))
    if resolution <= r2:
        return float(n2)
    return COUNT_MARGIN * n2 * (float(resolution) / r2) ** power


def sph_bytes(problem, resolution: int, neighbours: float | None = None) -> tuple[float,
                                                                                   float]:
    """(bytes, particles) a run of ``problem`` at ``resolution`` needs."""
    if neighbours is None:
        from solvers.sph.scheme import SchemeConfig

        neighbours = SchemeConfig().neighbour_number(problem.dim)
    n = estimate_particles(problem, resolution)
    per = BYTES_PER_FIELDS + BYTES_PER_PAIR * PAIRS_PER_NEIGHBOUR * neighbours
    return BASE_BYTES + HEADROOM * per * n, n


def check_sph_memory(problem, resolution: int, neighbours: float | None = None) -> float:
    """Refuse (ValueError) a run that would not fit; return its estimate in bytes.

    A problem that accepts none of the probe resolutions (a tiny custom tube)
    gets no estimate (0 is returned): its own resolution check says what is wrong.
    """
    try:
        need, n = sph_bytes(problem, resolution, neighbours)
    except NoEstimate:
        return 0.0
    have = available_bytes()
    if need > have:
        raise ValueError(f"{problem.name} at resolution {resolution} needs about "
                         f"{format_bytes(need)} (~{n:.3g} particles); "
                         f"{format_bytes(have)} is available here")
    return need


def elliptic_bytes(problem, n: int, method: str, options: dict | None = None) -> dict:
    """Bytes one elliptic case needs (module notes).

    Parameters
    ----------
    problem : problems.elliptic.EllipticProblem or LaplaceBox
        The catalogue problem (it knows its operator and the arrays it builds).
    n : int
        Points per side.
    method : str
        The elliptic method (``solvers.elliptic.methods.METHODS``).
    options : dict, optional
        Its options (``coarsening`` changes the multigrid hierarchy,
        ``smoother="line"`` adds its factors).

    Returns
    -------
    dict
        ``{"base", "problem", "solver", "reference", "total"}`` in bytes.
    """
    from problems.elliptic.discrete import reference_method
    from solvers.elliptic import budget

    options = options or {}
    op = problem.operator
    ref = reference_method(problem.dim, n, problem.bc, op == "one")
    aniso = getattr(problem, "coefficient", "one") in ("anisotropic", "rotated")
    out = {"base": float(BASE_BYTES),
           "problem": float(problem.memory_bytes(n)),
           "solver": float(budget.memory_bytes(method, problem.dim, n, op,
                                               options.get("coarsening", "auto"),
                                               problem.bc, aniso,
                                               options.get("smoother", "auto"))),
           "reference": float(budget.memory_bytes(ref, problem.dim, n, op, "auto",
                                                  problem.bc, aniso)
                              + 8.0 * float(n) ** problem.dim)}
    out["total"] = sum(out.values())
    return out


def check_elliptic_memory(problem, n: int, method: str, options: dict | None = None,
                          available: float | None = None) -> dict:
    """Refuse (ValueError) an elliptic case that would not fit; return its estimate.

    ``available`` overrides :func:`available_bytes` (tests).
    """
    est = elliptic_bytes(problem, n, method, options)
    have = available_bytes() if available is None else available
    if est["total"] > have:
        raise ValueError(
            f"{problem.name} on {n}^{problem.dim} points with {method} needs about "
            f"{format_bytes(est['total'])} (problem {format_bytes(est['problem'])}, solver "
            f"{format_bytes(est['solver'])}, exact reference "
            f"{format_bytes(est['reference'])}); {format_bytes(have)} is available here")
    return est


def check_spec(spec) -> None:
    """Refuse a sweep case (``CaseSpec``) that would not fit, before the sweep starts."""
    from problems import get_problem

    if spec.kind in ("sph", "contact"):
        try:
            problem = get_problem(spec.problem)
        except ValueError:
            return  # the runner records the unknown name as the case's error
        if problem.is_particle_problem:
            check_sph_memory(problem, spec.resolution)
    elif spec.kind == "elliptic":
        from problems.elliptic import PROBLEMS
        from solvers.elliptic.methods import METHODS

        try:
            problem = PROBLEMS.variant(spec.problem)  # a variant such as x@eps=1e-4 too
        except ValueError:
            return  # the runner records the unknown name as the case's error
        if spec.method in METHODS:  # external solvers estimate nothing here
            check_elliptic_memory(problem, spec.resolution, spec.method)
