"""Scores, defined once for every command that reports them.

SPH (``run``, ``report``, ``converge``, ``work-precision``, ``contact``)
------------------------------------------------------------------------
* :func:`sph_errors`: L1 (mean |q - q_exact|), L2 (root mean square) and L∞
  (max) of density, velocity (the component ``problem.velocity_component``
  scores: x, or radial/azimuthal for the radial scenes), pressure and
  specific internal energy over the problem's scored particles
  (``problem.score_mask``) against its exact ``reference()``; ``{}`` when
  the problem has none, NaN when no particle is scored. ``hydroverify run``
  prints the L1 column.
* :func:`problem_scores`: the problem's own scalar errors (``problem.scores``:
  shock radius, peak density, wall-heating dip, relative L1 of the extreme
  states), added to the ``run`` JSON ``errors``.
* :func:`acceptance`: the problem's stated bounds checked against those
  errors, and :func:`verdict`, the one word a stability table shows: the run
  status when it is not ``ok``, ``inaccurate`` when a bound is missed (or the
  measured thing, e.g. a shock, is absent), else ``ok``.
* :func:`conservation`: relative drift of mass, momentum and energy of the
  live particles, net of the exact work done through the boundaries
  (``problem.boundary_work``).
* :func:`sph_profiles`: the scored particles' fields sorted by x (1-d), for
  profile plots.
* :func:`probe_values`: the problem's own diagnostics of a state
  (``problem.probe``; the Kelvin-Helmholtz mode amplitude), as floats.
* :class:`FinalState` stands for a simulation when the state comes from a
  file or an external solver: the same scores are computed from it.

Elliptic
--------
* :func:`elliptic_errors`: L1, L2, L∞ of ``u`` against the exact continuous
  solution (interior nodes for Dirichlet problems; boundary values are exact).
* :func:`centre_value`: ``u`` and its exact value at the centre node (for the
  grid convergence index of a functional with a known limit).
"""

from __future__ import annotations

import numpy as np

SPH_FIELDS = ("density", "velocity", "pressure", "internal_energy")
ELLIPTIC_FIELDS = ("u",)
FIELDS_BY_KIND = {"sph": SPH_FIELDS, "elliptic": ELLIPTIC_FIELDS}
NORMS = ("L1", "L2", "Linf")


def norms(diff) -> dict:
    """L1 (mean |d|), L2 (root mean square) and L∞ (max |d|) of an error array."""
    d = np.abs(np.asarray(diff, dtype=float)).ravel()
    if d.size == 0:
        return {n: float("nan") for n in NORMS}
    return {"L1": float(d.mean()), "L2": float(np.sqrt(np.mean(d * d))),
            "Linf": float(d.max())}


def sph_field_values(sim, problem=None) -> dict:
    """The scored fields of every particle (velocity: the problem's component, else x)."""
    vel = sim.velocities()
    velocity = vel[:, 0] if problem is None else problem.velocity_component(
        sim.positions(), vel)
    return {"density": sim.rho, "velocity": velocity,
            "pressure": sim.pressure, "internal_energy": sim.internal_energy()}


def final_state(sim) -> dict:
    """The particle fields ``problem.scores`` reads (arrays of the simulation)."""
    return {"positions": sim.positions(), "velocities": sim.velocities(),
            "density": sim.rho, "pressure": sim.pressure,
            "internal_energy": sim.internal_energy(), "h": sim.h, "masses": sim.mass}


def problem_scores(problem, sim, boundary) -> dict:
    """``problem.scores`` of the final state: ``{name: float}`` (NaN: not measurable)."""
    return {k: float(v) for k, v in problem.scores(final_state(sim), boundary,
                                                   sim.time).items()}


def acceptance(problem, errors: dict, drifts: dict | None = None) -> dict:
    """The stated bounds against ``errors`` (``{field: L1}`` plus the problem's scores).

    ``drifts`` are the conservation drifts (:func:`conservation`), bounded as
    ``<name>_drift`` (e.g. ``energy_drift``). Returns ``{}`` when the problem
    states no bound, else ``{"bounds": {...}, "values": {...}, "passed": bool,
    "missed": [names]}``; a NaN value (nothing to measure) misses its bound.
    """
    bounds = problem.acceptance()
    if not bounds:
        return {}
    values = {**errors, **{f"{k}_drift": v for k, v in (drifts or {}).items()}}
    got = {k: float(values.get(k, np.nan)) for k in bounds}
    missed = [k for k, b in bounds.items() if not (np.isfinite(got[k]) and abs(got[k]) <= b)]
    return {"bounds": dict(bounds), "values": got, "passed": not missed, "missed": missed}


def verdict(status: str, check: dict) -> str:
    """``status`` unless ``ok``; ``inaccurate`` when a stated bound is missed; else ``ok``."""
    if status != "ok":
        return status
    return "inaccurate" if check and not check["passed"] else "ok"


def sph_errors(problem, sim, boundary) -> dict:
    """``{field: {norm: error}}`` against the problem's reference (module notes)."""
    ref = problem.reference()
    if ref is None:
        return {}
    pos = sim.positions()
    mask = problem.score_mask(pos, boundary, sim.time)
    if not np.any(mask):
        return {f: {n: float("nan") for n in NORMS} for f in SPH_FIELDS}
    exact = ref(pos[mask], sim.time)
    values = sph_field_values(sim, problem)
    return {f: norms(values[f][mask] - getattr(exact, f)) for f in SPH_FIELDS}


def l1_only(errors: dict) -> dict:
    """``{field: L1}`` from ``{field: {norm: value}}`` (the ``run`` JSON's ``errors``)."""
    return {f: d["L1"] for f, d in errors.items()}


def sph_profiles(problem, sim, boundary) -> dict:
    """Scored particles' x and fields, sorted by x; ``{}`` unless 1-d with a reference."""
    if problem.dim != 1 or problem.reference() is None:
        return {}
    pos = sim.positions()
    mask = problem.score_mask(pos, boundary, sim.time)
    if not np.any(mask):
        return {}
    x = pos[mask, 0]
    order = np.argsort(x)
    values = sph_field_values(sim)
    return {"x": x[order], **{f: values[f][mask][order] for f in SPH_FIELDS}}


def probe_values(problem, state, initial) -> dict:
    """``problem.probe(state, initial)`` as plain floats (``{}`` when it has none)."""
    return {name: float(value) for name, value in problem.probe(state, initial).items()}


class FinalState:
    """A final SPH state given as arrays, read like a simulation by the scores.

    It has what :func:`sph_errors`, :func:`sph_profiles`, :func:`conservation`
    and the problems' probes read from an ``SPHSimulation``: ``positions()``,
    ``velocities()``, ``internal_energy()``, ``totals()``, ``rho``,
    ``pressure``, ``mass``, ``h``, ``time``, ``n`` and ``dim``.

    Parameters
    ----------
    positions, velocities : array_like, shape (N, dim)
    masses, density, pressure, internal_energy : array_like, shape (N,)
    time : float
    h : array_like, shape (N,), optional
    gravity : array_like, shape (dim,), optional
        A uniform field whose potential energy ``totals`` counts.
    """

    def __init__(self, positions, velocities, masses, density, pressure, internal_energy,
                 time: float, h=None, gravity=None):
        self._pos = np.asarray(positions, dtype=float)
        self._vel = np.asarray(velocities, dtype=float)
        self.n, self.dim = self._pos.shape
        self.mass = np.asarray(masses, dtype=float)
        self.rho = np.asarray(density, dtype=float)
        self.pressure = np.asarray(pressure, dtype=float)
        self._u = np.asarray(internal_energy, dtype=float)
        self.h = np.full(self.n, np.nan) if h is None else np.asarray(h, dtype=float)
        self.time = float(time)
        self.gravity = np.zeros(0) if gravity is None else np.asarray(gravity, dtype=float)

    def positions(self) -> np.ndarray:
        return self._pos

    def velocities(self) -> np.ndarray:
        return self._vel

    def internal_energy(self) -> np.ndarray:
        return self._u

    def totals(self, mask=None) -> dict:
        """Mass, momentum and energy (kinetic + thermal - m g.x) of ``mask``."""
        sel = slice(None) if mask is None else np.asarray(mask, dtype=bool)
        m, v, u = self.mass[sel], self._vel[sel], self._u[sel]
        energy = float(np.sum(0.5 * m * np.sum(v * v, axis=1) + m * u))
        if self.gravity.size:
            energy -= float(np.sum(m * (self._pos[sel] @ self.gravity)))
        return {"mass": float(np.sum(m)), "momentum": np.sum(m[:, None] * v, axis=0),
                "energy": energy}


def conservation(sim, live, start: dict, problem, particles) -> dict:
    """Relative drift of mass, momentum and energy of ``live`` since ``start``."""
    end = sim.totals(live)
    dp_exact, de_exact = problem.boundary_work(particles, sim.time)
    mom_scale = max(float(np.sum(sim.mass[live] * np.linalg.norm(sim.velocities()[live],
                                                                 axis=1))),
                    float(np.linalg.norm(dp_exact)), 1e-300)
    return {
        "mass": abs(end["mass"] - start["mass"]) / start["mass"],
        "momentum": float(np.linalg.norm(end["momentum"] - start["momentum"] - dp_exact))
        / mom_scale,
        "energy": abs(end["energy"] - start["energy"] - de_exact) / abs(start["energy"]),
    }


def elliptic_errors(grid, u) -> dict:
    """``{"u": {norm: error}}`` against the exact continuous solution, or ``{}``."""
    if grid.exact is None:
        return {}
    diff = u - grid.exact
    if grid.bc == "dirichlet":
        diff = diff[(slice(1, -1),) * grid.dim]
    return {"u": norms(diff)}


def centre_value(grid, u) -> tuple[float, float] | None:
    """(u, exact u) at the centre node, when the grid has one and an exact solution."""
    if grid.exact is None:
        return None
    n = grid.f.shape[0]
    if grid.bc == "dirichlet" and n % 2 == 1:
        centre = ((n - 1) // 2,) * grid.dim
    elif grid.bc == "periodic" and n % 2 == 0:
        centre = (n // 2,) * grid.dim
    else:
        return None
    return float(u[centre]), float(grid.exact[centre])
