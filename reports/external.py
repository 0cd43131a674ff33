"""External solvers: a user's SPH scheme or elliptic solver in the sweeps, beside ours.

Naming one
----------
Wherever ``converge``, ``work-precision``, ``report`` (``--sph-scheme``,
``--elliptic-solver``) or a TOML sweep takes a formulation or a method, it
also takes

* ``package.module:function`` (imported with the current folder on the path),
* ``path/to/file.py:function``, or
* the name of an installed entry point in the group ``hydroverify.sph_schemes``
  or ``hydroverify.elliptic_solvers`` (``[project.entry-points.
  "hydroverify.sph_schemes"] myscheme = "mypkg.sph:run"``).

The case is stored under the name given, and its store key includes a hash
of the function's source file (``CaseSpec.external`` = ``target@hash``), so
an edited solver is run again. Pool workers import the function themselves
(it must be importable there; on a Dask cluster, on every worker).

The SPH contract
----------------
``scheme(*, problem, initial, t_end, resolution) -> dict``: ``problem`` is
the catalogue problem (``problems.base.Problem``, its ``t_end`` already set),
``initial`` its initial :class:`solvers.sph.ParticleSet` at ``resolution``
(positions, velocities, masses, internal energies, smoothing lengths, box,
periodic axes, boundary mask); evolve it to ``t_end`` and return

* required: ``positions`` and ``velocities`` (N, dim), ``density`` and
  ``internal_energy`` (N,), ``time`` (the time reached);
* optional: ``pressure`` (N,; default (gamma - 1) rho u), ``masses`` (N,;
  default the initial ones), ``h`` (N,), ``boundary`` (N, bool; default the
  initial mask: its particles are not scored), ``status`` ("ok" or a named
  failure), ``steps`` (int), ``compile_seconds`` (set-up or JIT time to
  leave out of the wall time), ``info`` (a dict of scalars, stored).

N must be the initial count unless ``boundary`` is returned. The scores are
ours (:mod:`reports.scoring`), at the returned ``time``.

The elliptic contract
---------------------
``solver(grid, *, tol, stop, maxiter) -> ndarray | dict``: ``grid`` is a
:class:`solvers.elliptic.grid.GridProblem` (``f``, ``h``, ``n``, ``dim``,
``bc``, ``boundary``, ``k``) of ``L u = f``; ``tol`` (None: the solver's own
default), ``stop`` ("residual": ||f - L u|| < tol ||f||; "step") and
``maxiter`` (None) are the case's. Return ``u`` on the full grid (shape of
``grid.f``; Dirichlet boundary entries are overwritten with the boundary
values, as every method of ours does), or a dict with ``u`` and optionally
``iterations``, ``converged`` (default True), ``stop_reason``,
``compile_seconds`` and ``info``. The residual, the true error against the
exact discrete solution and the error against the exact continuous one are
computed here (for periodic and Neumann grids after removing the mean).

Wall time: the call, less ``compile_seconds``; calls shorter than a second
are repeated up to three times and the minimum kept, as for our methods.
Whatever the function returns is validated; a violation is the case's
status (``error: ValueError: external scheme 'x' returned ...``).
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import math
import os
import sys
import time
from importlib import metadata

import numpy as np

GROUPS = {"sph": "hydroverify.sph_schemes", "elliptic": "hydroverify.elliptic_solvers"}
SHORT_RUN_SECONDS = 1.0
MAX_REPEATS = 3


def is_target(name: str) -> bool:
    """Whether ``name`` has the ``module:function`` form."""
    return isinstance(name, str) and ":" in name.strip(":")


def entry_points(kind: str) -> dict[str, str]:
    """Installed entry points of ``kind`` ("sph" or "elliptic"): name -> target."""
    return {ep.name: ep.value for ep in metadata.entry_points(group=GROUPS[kind])}


def resolve(name: str, kind: str) -> str | None:
    """``target@hash`` for an external name, None if it names no external solver."""
    target = name if is_target(name) else entry_points(kind).get(name)
    if target is None:
        return None
    load(target)  # fails now, with a clear message, not in a worker later
    return f"{target}@{_source_hash(target)}"


def load(target: str):
    """The callable named by ``module:function`` or ``file.py:function``."""
    module_name, _, attr = target.rpartition(":")
    try:
        if module_name.endswith(".py") or os.sep in module_name:
            path = os.path.abspath(module_name)
            if not os.path.isfile(path):
                raise ValueError(f"external solver {target!r}: no such file {path!r}")
            unique = "hydroverify_external_" + hashlib.sha256(path.encode()).hexdigest()[:12]
            module = sys.modules.get(unique)
            if module is None:
                spec = importlib.util.spec_from_file_location(unique, path)
                module = importlib.util.module_from_spec(spec)
                sys.modules[unique] = module
                spec.loader.exec_module(module)
        else:
            if os.getcwd() not in sys.path:
                sys.path.append(os.getcwd())
            module = importlib.import_module(module_name)
    except ValueError:
        raise
    except Exception as exc:  # an import error of the user's module, whatever its type
        raise ValueError(f"external solver {target!r}: cannot import {module_name!r} "
                         f"({type(exc).__name__}: {exc})") from None
    fn = getattr(module, attr, None)
    if not callable(fn):
        raise ValueError(f"external solver {target!r}: {module_name!r} has no function "
                         f"{attr!r}")
    return fn


def _source_hash(target: str) -> str:
    fn = load(target)
    path = getattr(sys.modules.get(fn.__module__), "__file__", None)
    digest = hashlib.sha256(target.encode())
    if path and os.path.isfile(path):
        with open(path, "rb") as fh:
            digest.update(fh.read())
    return digest.hexdigest()[:12]


def _timed(call) -> tuple[object, float, int]:
    """(first result, minimum wall time, calls): short calls repeated (module notes)."""
    t0 = time.perf_counter()
    out = call()
    walls = [time.perf_counter() - t0 - _compile(out)]
    while min(walls) < SHORT_RUN_SECONDS and len(walls) < MAX_REPEATS:
        t0 = time.perf_counter()
        again = call()
        walls.append(time.perf_counter() - t0 - _compile(again))
    return out, max(min(walls), 0.0), len(walls)


def _compile(out) -> float:
    value = out.get("compile_seconds", 0.0) if isinstance(out, dict) else 0.0
    return float(value) if isinstance(value, (int, float)) and math.isfinite(value) else 0.0


def _array(out, name, shape, who, dtype=float) -> np.ndarray:
    value = out.get(name)
    try:
        arr = np.asarray(value, dtype=dtype)
    except (TypeError, ValueError):
        raise ValueError(f"{who} returned {name!r} that is not numeric") from None
    if arr.shape != shape:
        raise ValueError(f"{who} returned {name!r} of shape {arr.shape}; expected {shape}")
    return arr


def sph_state(out, problem, initial, who: str) -> tuple[object, np.ndarray, dict]:
    """Validate an SPH scheme's answer; (FinalState, boundary mask, extras)."""
    from reports.scoring import FinalState

    if not isinstance(out, dict):
        raise ValueError(f"{who} returned {type(out).__name__}; expected a dict "
                         "(see reports.external)")
    missing = [k for k in ("positions", "velocities", "density", "internal_energy", "time")
               if k not in out]
    if missing:
        raise ValueError(f"{who} returned no {', '.join(missing)}")
    pos = np.asarray(out["positions"], dtype=float)
    if pos.ndim != 2 or pos.shape[1] != problem.dim:
        raise ValueError(f"{who} returned 'positions' of shape {pos.shape}; expected "
                         f"(N, {problem.dim})")
    n = pos.shape[0]
    if "boundary" not in out and n != initial.n:
        raise ValueError(f"{who} returned {n} particles, the initial state has "
                         f"{initial.n}: return 'boundary' to say which are not scored")
    vel = _array(out, "velocities", (n, problem.dim), who)
    rho = _array(out, "density", (n,), who)
    u = _array(out, "internal_energy", (n,), who)
    pressure = (_array(out, "pressure", (n,), who) if "pressure" in out
                else (problem.gamma - 1.0) * rho * u)
    masses = _array(out, "masses", (n,), who) if "masses" in out else initial.masses
    h = _array(out, "h", (n,), who) if "h" in out else None
    boundary = (_array(out, "boundary", (n,), who, bool) if "boundary" in out
                else np.asarray(initial.boundary, dtype=bool))
    t = out["time"]
    if isinstance(t, bool) or not isinstance(t, (int, float)) or not math.isfinite(t):
        raise ValueError(f"{who} returned time {t!r}; expected a finite number")
    status = out.get("status", "ok")
    if not isinstance(status, str) or not status:
        raise ValueError(f"{who} returned status {status!r}; expected a string")
    extras = {"status": status, "steps": int(out.get("steps", 0) or 0),
              "info": _scalars(out.get("info", {}), who)}
    return FinalState(pos, vel, masses, rho, pressure, u, float(t), h), boundary, extras


def _scalars(info, who) -> dict:
    if not isinstance(info, dict):
        raise ValueError(f"{who} returned 'info' that is not a dict")
    return {str(k): v for k, v in info.items()
            if isinstance(v, (bool, int, float, str)) or v is None}


def run_sph(spec, problem) -> dict:
    """One SPH case through an external scheme (the record of ``cases.run_sph``)."""
    from reports.scoring import conservation, sph_errors, sph_profiles

    target = spec.external.rpartition("@")[0]
    scheme = load(target)
    who = f"external scheme {spec.method!r}"
    problem.check_resolution(spec.resolution)

    def call():
        return scheme(problem=problem, initial=problem.initial_state(spec.resolution),
                      t_end=float(problem.t_end), resolution=spec.resolution)

    out, wall, repeats = _timed(call)
    initial = problem.initial_state(spec.resolution)
    state, boundary, extras = sph_state(out, problem, initial, who)
    record = {"status": extras["status"], "wall_seconds": wall,
              "compile_seconds": _compile(out), "repeats": repeats,
              "n_particles": int(state.n), "steps": extras["steps"],
              "t_end": float(problem.t_end), "time_reached": state.time,
              "h": 1.0 / spec.resolution, "external": target, "info": extras["info"],
              "errors": sph_errors(problem, state, boundary)}
    if state.n == initial.n:
        start = _start_state(initial, problem)
        live = ~boundary
        record["conservation"] = conservation(state, live, start.totals(live), problem,
                                              initial)
    return {"record": record, "arrays": sph_profiles(problem, state, boundary)}


def _start_state(initial, problem):
    from reports.scoring import FinalState

    nan = np.full(initial.n, np.nan)
    return FinalState(initial.positions, initial.velocities, initial.masses, nan, nan,
                      initial.internal_energy, 0.0, gravity=problem.gravity)


def run_elliptic(spec, problem) -> dict:
    """One elliptic case through an external solver (the record of ``solve_case``)."""
    from problems.elliptic import exact_discrete
    from reports.scoring import centre_value, elliptic_errors
    from solvers.elliptic.grid import impose_boundary
    from solvers.elliptic.operators import residual_norm, weighted_mean

    target = spec.external.rpartition("@")[0]
    solver = load(target)
    who = f"external solver {spec.method!r}"
    grid = problem.build(spec.resolution)

    def call():
        return solver(problem.build(spec.resolution), tol=spec.tol, stop=spec.stop,
                      maxiter=None)

    out, wall, repeats = _timed(call)
    answer = out if isinstance(out, dict) else {"u": out}
    if "u" not in answer:
        raise ValueError(f"{who} returned a dict without 'u'")
    u = _array(answer, "u", grid.f.shape, who).copy()
    if grid.bc == "dirichlet":
        impose_boundary(u, grid.boundary)
    ref = exact_discrete(grid, remove_mean=grid.singular)
    if grid.singular:  # the solution is defined up to a constant
        u += weighted_mean(grid, ref) - weighted_mean(grid, u)
    converged = bool(answer.get("converged", True))
    errors = elliptic_errors(grid, u)
    reason = str(answer.get("stop_reason", "external"))
    record = {"method": spec.method, "external": target,
              "status": "ok" if converged else f"not-converged: {reason}",
              "iterations": int(answer.get("iterations", 0) or 0), "converged": converged,
              "stop_reason": reason, "wall_seconds": wall, "compile_seconds": _compile(out),
              "repeats": repeats, "residual": residual_norm(grid, u), "h": float(grid.h),
              "true_error_max": float(np.max(np.abs(u - ref))),
              "continuum_error_max": errors["u"]["Linf"] if errors else None,
              "errors": errors, "info": _scalars(answer.get("info", {}), who)}
    centre = centre_value(grid, u)
    if centre is not None:
        record["u_centre"], record["u_centre_exact"] = centre
    return {"record": record, "arrays": {}}


def methods(names, known, kind: str, what: str) -> tuple[tuple, tuple]:
    """Split method names into ours and external ones.

    Returns ``(names, externals)``: every name in order, and ``(name,
    target@hash)`` for each external one. An unknown name raises ValueError
    listing what is allowed.
    """
    names = tuple(n.strip() for n in names if n and n.strip())
    externals = []
    for name in names:
        if name in known:
            continue
        ext = resolve(name, kind)
        if ext is None:
            installed = ", ".join(entry_points(kind)) or "none installed"
            raise ValueError(f"unknown {what} {name!r}; known: {', '.join(known)}; or an "
                             f"external one as module:function, file.py:function or an "
                             f"entry point of {GROUPS[kind]} ({installed})")
        externals.append((name, ext))
    if not names:
        raise ValueError(f"no {what} given; known: {', '.join(known)}")
    return names, tuple(externals)
