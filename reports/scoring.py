"""Scores, defined once for every command that reports them.

SPH (``run``, ``report``, ``converge``, ``work-precision``, ``contact``)
------------------------------------------------------------------------
* :func:`sph_errors`: L1 (mean |q - q_exact|), L2 (root mean square) and L∞
  (max) of density, x velocity, pressure and specific internal energy over
  the problem's scored particles (``problem.score_mask``) against its exact
  ``reference()``; ``{}`` when the problem has none, NaN when no particle
  is scored. ``hydroverify run`` prints the L1 column.
* :func:`conservation`: relative drift of mass, momentum and energy of the
  live particles, net of the exact work done through the boundaries
  (``problem.boundary_work``).
* :func:`sph_profiles`: the scored particles' fields sorted by x (1-d), for
  profile plots.
* :func:`wave_functionals`: from such a profile, the shock position (where P
  crosses (P* + P_R)/2), the contact position (where rho crosses
  (rho*_L + rho*_R)/2) and the post-shock plateau density (mean rho over the
  middle third between contact and shock) of a Riemann problem with a right
  shock -- functionals with finite limits, for Richardson extrapolation
  and the GCI; ``{}`` for other wave patterns.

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


def sph_field_values(sim) -> dict:
    """The scored fields of every particle of a simulation."""
    return {"density": sim.rho, "velocity": sim.velocities()[:, 0],
            "pressure": sim.pressure, "internal_energy": sim.internal_energy()}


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
    values = sph_field_values(sim)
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


def _crossing(x, f, level: float, near: float, half: float) -> float:
    """Where f crosses ``level`` within ``half`` of ``near`` (the crossing nearest it)."""
    sel = np.nonzero((x > near - half) & (x < near + half))[0]
    if sel.size < 2:
        return float("nan")
    xs, d = x[sel], f[sel] - level
    idx = np.nonzero(np.sign(d[:-1]) * np.sign(d[1:]) <= 0)[0]
    if idx.size == 0:
        return float("nan")
    cand = [xs[i] + (xs[i + 1] - xs[i]) * d[i] / (d[i] - d[i + 1]) if d[i] != d[i + 1]
            else xs[i] for i in idx]
    return float(min(cand, key=lambda c: abs(c - near)))


def wave_functionals(problem, arrays: dict, t: float) -> dict:
    """``{name: (value, exact)}`` of the wave functionals (module notes)."""
    from problems.riemann import RiemannProblem

    if not isinstance(problem, RiemannProblem) or problem.dim != 1 \
            or not {"x", "density", "pressure"} <= set(arrays):
        return {}
    solver = problem.exact_solver()
    if solver.vacuum or solver.right_wave.kind != "shock" or not t > 0:
        return {}
    x = np.asarray(arrays["x"], dtype=float)
    rho, p = np.asarray(arrays["density"], dtype=float), np.asarray(arrays["pressure"], float)
    x_c = problem.x0 + solver.u_star * t
    x_s = problem.x0 + solver.right_wave.speed * t
    half = 0.5 * (x_s - x_c)
    third = (x_s - x_c) / 3.0
    plateau = (x > x_c + third) & (x < x_s - third)
    return {
        "shock position": (_crossing(x, p, 0.5 * (solver.p_star + solver.right[2]), x_s, half),
                           x_s),
        "contact position": (_crossing(x, rho, 0.5 * (solver.rho_star_left
                                                      + solver.rho_star_right), x_c, half),
                             x_c),
        "plateau density": (float(np.mean(rho[plateau])) if plateau.any() else float("nan"),
                            solver.rho_star_right),
    }
