"""Score a snapshot written by any code against the catalogue: ``hydroverify score``.

:func:`score_snapshot` reads a GADGET-2, SWIFT or hydroverify HDF5 snapshot
(:mod:`reports.store.snapshot_read`), maps it onto the problem's frame and
scores it with the same functions as ``run`` (:mod:`reports.scoring`): the
same ``errors`` keys (L1 of density, x velocity, pressure and specific
internal energy over the problem's scored particles, at the snapshot's
time), the full ``norms`` (L1, L2, L∞) and the problem's own ``probes``
(the Kelvin-Helmholtz mode amplitude).

* **Problem**: ``problem`` if given, else the one recorded in our metadata.
* **Coordinates**: the file's, less its ``Header/Shift`` (SWIFT's record of
  a shift it applied; ours is the shift into ``[0, BoxSize)``), plus
  ``shift`` (per axis; the problem's coordinates = file's + shift).
* **gamma**: ``gamma`` if given, else the file's
  (``HydroScheme/Adiabatic index``), else the problem's; the reference is the
  problem's exact solution at that gamma.
* **Pressure**: the file's, else (gamma - 1) rho u, else A rho^gamma from
  the entropy; u from the entropy likewise when the file has none.
* **Boundary particles** (our ``Boundary`` dataset) are not scored.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from reports import HydroverifyWarning
from reports.scoring import FinalState, l1_only, probe_values, sph_errors
from reports.store.snapshot_read import problem_name, read_snapshot

RECORD_KEYS = ("snapshot", "layout", "problem", "time", "gamma", "n_particles",
               "n_scored", "errors", "norms", "probes", "shift", "notes")
"""The keys of ``hydroverify score --json``, in order."""


def score_snapshot(path, problem: str | None = None, shift=None,
                   gamma: float | None = None) -> dict:
    """Score one snapshot (module notes).

    Parameters
    ----------
    path : path
        The HDF5 snapshot (any part of a multi-file one).
    problem : str or None
        Catalogue name; default: the problem in our metadata.
    shift : sequence of up to 3 floats, optional
        Added to the file's coordinates to give the problem's.
    gamma : float or None
        Adiabatic index of the run (module notes).

    Returns
    -------
    dict
        With the keys of ``RECORD_KEYS``; ``errors`` as in ``run --json``.

    Raises
    ------
    ValueError
        An unreadable file, an unknown or non-SPH problem, a dimension that
        does not match, missing fields, or a bad shift or gamma.
    """
    from problems import get_problem

    snap = read_snapshot(path)
    recorded = problem_name(snap)
    if problem is None and recorded is None:
        raise ValueError(f"snapshot {str(path)!r} does not say which problem it is (not "
                         "written by hydroverify): pass --problem NAME")
    notes = []
    if problem is not None and recorded is not None and problem != recorded:
        notes.append(f"the snapshot says problem {recorded!r}; scored as {problem!r}")
    prob = get_problem(problem or recorded)
    if not prob.is_particle_problem:
        raise ValueError(f"problem {prob.name!r} is not an SPH problem")
    if snap["dim"] is not None and snap["dim"] != prob.dim:
        raise ValueError(f"snapshot {str(path)!r} is {snap['dim']}-d and problem "
                         f"{prob.name!r} is {prob.dim}-d")
    g = _gamma(gamma, snap, prob, notes)
    if g != prob.gamma:
        prob = prob.with_options(gamma=g)
    state, boundary, offset = _state(snap, prob, shift, g)
    if not math.isfinite(state.time) or state.time < 0:
        raise ValueError(f"snapshot {str(path)!r} has no valid time (Header/Time = "
                         f"{state.time})")
    norms = sph_errors(prob, state, boundary)
    mask = prob.score_mask(state.positions(), boundary, state.time)
    if not np.any(mask):
        notes.append("no particle lies in the problem's scored region: check --shift")
    initial = _initial(prob, state, boundary)
    for note in notes:
        warnings.warn(note, HydroverifyWarning, stacklevel=2)
    return {"snapshot": str(path), "layout": snap["layout"], "problem": prob.name,
            "time": state.time, "gamma": g, "n_particles": int(state.n),
            "n_scored": int(np.count_nonzero(mask)), "errors": l1_only(norms),
            "norms": norms, "probes": probe_values(prob, state, initial),
            "shift": offset.tolist(), "notes": notes}


def _gamma(gamma, snap, prob, notes) -> float:
    if gamma is not None:
        if not (isinstance(gamma, (int, float)) and math.isfinite(gamma) and gamma > 1):
            raise ValueError(f"--gamma must be a finite number > 1; got {gamma!r}")
        return float(gamma)
    if snap["gamma"] is not None and math.isfinite(snap["gamma"]) and snap["gamma"] > 1:
        if snap["gamma"] != prob.gamma:
            notes.append(f"gamma {snap['gamma']:.6g} from the file (the catalogue's "
                         f"{prob.name} has {prob.gamma:.6g}); the reference uses the file's")
        return float(snap["gamma"])
    return float(prob.gamma)


def _state(snap, prob, shift, gamma) -> tuple[FinalState, np.ndarray, np.ndarray]:
    p = snap["particles"]
    dim = prob.dim
    missing = [name for name in ("Coordinates", "Velocities", "Densities") if name not in p]
    if missing:
        raise ValueError(f"snapshot {snap['path']!r} has no {', '.join(missing)} for the "
                         "gas; cannot score it")
    offset = np.zeros(3)
    if shift is not None:
        values = np.asarray(shift, dtype=float).reshape(-1)
        if values.size > 3 or not np.all(np.isfinite(values)):
            raise ValueError(f"--shift takes 1 to 3 finite numbers; got {shift!r}")
        offset[: values.size] = values
    pos = np.asarray(p["Coordinates"], dtype=float)[:, :dim] + offset[:dim]
    vel = np.asarray(p["Velocities"], dtype=float)[:, :dim]
    rho = np.asarray(p["Densities"], dtype=float)
    u = p.get("InternalEnergies")
    pressure = p.get("Pressures")
    entropy = p.get("Entropies")
    if u is None and entropy is not None:
        u = np.asarray(entropy) * rho ** (gamma - 1.0) / (gamma - 1.0)
    if u is None and pressure is not None:
        u = np.asarray(pressure) / ((gamma - 1.0) * rho)
    if u is None:
        raise ValueError(f"snapshot {snap['path']!r} has neither internal energies, "
                         "entropies nor pressures: cannot score its thermodynamics")
    if pressure is None:
        pressure = (gamma - 1.0) * rho * np.asarray(u)
    n = pos.shape[0]
    boundary = np.asarray(p.get("Boundary", np.zeros(n)), dtype=bool)
    state = FinalState(pos, vel, p.get("Masses", np.full(n, np.nan)), rho, pressure, u,
                       snap["time"], p.get("SmoothingLengths"))
    return state, boundary, offset


def _initial(prob, state, boundary):
    """The ParticleSet a probe reads next to the state (geometry and boundary mask)."""
    from reports.resources import LADDER
    from solvers.sph.state import ParticleSet

    for r in LADDER:  # the problem's geometry, from its smallest initial state
        try:
            prob.check_resolution(r)
        except ValueError:
            continue
        geometry = prob.initial_state(r)
        break
    else:  # pragma: no cover - every catalogue problem accepts one of the ladder
        return None
    return ParticleSet(positions=state.positions(), velocities=state.velocities(),
                       masses=state.mass, internal_energy=state.internal_energy(),
                       h=state.h, box_lo=geometry.box_lo, box_hi=geometry.box_hi,
                       periodic=geometry.periodic, boundary=boundary)
