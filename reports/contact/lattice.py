"""Lattice diagnostics of the contact study: the static mode test and the null test.

Two references, reported for the configuration (kernel, eta, arrangement)
the study runs, in the ``null-test`` case
(``CaseSpec("contact", "kelvin-helmholtz-null", "null-test", N, ...)``):

* **omega^2 of the static transverse mode**
  (:func:`problems.arrangements.modes.mode_omega2`), k = 4 pi, displacement
  along y: ``omega2`` on the null test's arrangement (the uniform fluid: the
  issue's definition, resolution-independent on the rows), and
  ``omega2_kh_scene`` on the KH scene's own arrangement (at rest) projected
  with the KH mode diagnostic's weights exp(-k |y - y_I|): what the KH mode
  feels at the interfaces. With density-energy it includes the spurious
  surface tension of a density-smoothed contact (a relaxed glass gives the
  same: 3.54 against 3.56 for the rows, wendland-c6 at eta 2.4, N = 32), so
  it is also measured with pressure-energy (``omega2_kh_scene_pressure``),
  whose smooth pressure has none of it. The criterion for the default configuration is
  |omega2| <= OMEGA2_FRACTION sigma^2_KH (``sigma2_kh``, ``sigma2_rt`` are the
  squared compressible linear rates).
* **the null test**: ``kelvin-helmholtz-null`` (the KH seed in a uniform
  fluid at rest, an exact steady state) run with density-energy to t = 2;
  ``null_test_max_deviation`` = max |M(t)/M(0) - 1|, ``null_test`` pass or
  fail at ``NULL_TOLERANCE``.

The ``omega2-scan`` case measures omega^2 of the uniform rows for every
kernel and eta of ``SCAN`` (static tests only, at ``SCAN_RESOLUTION``):
the table from which the default configuration is chosen
(:mod:`reports.contact.selection`).
"""

from __future__ import annotations

import math

import numpy as np

OMEGA2_FRACTION = 0.05
"""Largest |omega^2_lattice| / sigma^2_KH of an acceptable configuration."""
SCAN = {"cubic-spline": (1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.2, 2.4),
        "quartic": (1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.2, 2.4),
        "quintic": (1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.2, 2.4),
        "wendland-c2": (1.2, 1.4, 1.6, 1.8, 2.0, 2.2, 2.4, 2.6),
        "wendland-c4": (1.2, 1.4, 1.6, 1.8, 2.0, 2.2, 2.4, 2.6),
        "wendland-c6": (1.2, 1.4, 1.6, 1.8, 2.0, 2.2, 2.4, 2.6)}
"""Kernels and etas of the omega^2 scan."""
SCAN_RESOLUTION = 32
"""N of the scan (omega^2 of the uniform rows does not change with N: 5.97, 5.90,
5.89 for the cubic spline at eta 1.2 and N = 32, 64, 128)."""


def kh_mode_weights(problem, positions) -> np.ndarray:
    """exp(-k |y - y_I|), the KH mode diagnostic's weights (periodic y)."""
    y = np.asarray(positions)[:, 1]
    d = np.min([np.minimum(np.abs(y - yi), 1.0 - np.abs(y - yi)) for yi in problem.interfaces],
               axis=0)
    return np.exp(-problem.wavenumber * d)


def squared_rates() -> dict:
    """sigma^2 of the KH and RT linear modes (compressible)."""
    from problems import get_problem
    from problems.contact.seeded import linear_rate

    return {"sigma2_kh": linear_rate(get_problem("kelvin-helmholtz")) ** 2,
            "sigma2_rt": linear_rate(get_problem("rayleigh-taylor")) ** 2}


def static_omega2(kernel: str, eta: float | None, resolution: int,
                  arrangement: str = "lattice") -> dict:
    """omega2 (null arrangement), omega2_kh_scene(_pressure) (KH arrangement, KH weights)."""
    from problems import get_problem
    from problems.arrangements.modes import mode_omega2
    from reports.contact.arrangements import scene_particles
    from reports.runners.sph import scheme_for

    null, kh = get_problem("kelvin-helmholtz-null"), get_problem("kelvin-helmholtz")
    overrides = {} if eta is None else {"eta": eta}
    scheme = scheme_for(null, "density-energy", kernel, **overrides)
    ps_null, _ = scene_particles(null, resolution, scheme, arrangement)
    ps_kh, _ = scene_particles(kh, resolution, scheme, arrangement)
    weights = kh_mode_weights(kh, ps_kh.positions)
    pressure = scheme_for(kh, "pressure-energy", kernel, **overrides)
    return {"omega2": mode_omega2(ps_null, scheme, null.gamma, null.wavenumber),
            "omega2_kh_scene": mode_omega2(ps_kh, scheme, kh.gamma, kh.wavenumber,
                                           weights=weights),
            "omega2_kh_scene_pressure": mode_omega2(ps_kh, pressure, kh.gamma,
                                                    kh.wavenumber, weights=weights)}


def omega2_scan(resolution: int = SCAN_RESOLUTION) -> list[dict]:
    """omega^2 of the uniform rows for every kernel and eta of ``SCAN``."""
    from problems import get_problem
    from problems.arrangements.modes import mode_omega2
    from reports.runners.sph import scheme_for

    null = get_problem("kelvin-helmholtz-null")
    particles = null.initial_state(resolution)
    rows = []
    for kernel, etas in SCAN.items():
        for eta in etas:
            scheme = scheme_for(null, "density-energy", kernel, eta=eta)
            try:
                w2 = mode_omega2(particles, scheme, null.gamma, null.wavenumber)
            except ValueError:  # the support does not fit the box at this N
                w2 = math.nan
            rows.append({"kernel": kernel, "eta": eta, "omega2": w2,
                         "neighbours": scheme.neighbour_number(2)})
    return rows


def run_lattice_case(spec) -> dict:
    """The ``null-test`` or ``omega2-scan`` case of the contact study (module notes)."""
    from problems import get_problem
    from reports.contact.arrangements import scene_particles
    from reports.runners.sph import run_scene, scheme_for
    from solvers.sph.simulation import OK

    if spec.method == "omega2-scan":
        rows = omega2_scan(spec.resolution)
        return {"record": {"status": OK, "scan": rows, "scores": squared_rates(),
                           "errors": {}}, "arrays": {}}
    problem = get_problem(spec.problem)
    if spec.t_end is not None:
        problem = problem.with_t_end(spec.t_end)
    arrangement = spec.arrangement or "lattice"
    overrides = {} if spec.eta is None else {"eta": spec.eta}
    scheme = scheme_for(problem, "density-energy", spec.kernel, **overrides)
    static = static_omega2(spec.kernel, spec.eta, spec.resolution, arrangement)
    particles, info = scene_particles(problem, spec.resolution, scheme, arrangement)
    run = run_scene(problem, scheme, spec.resolution, probe=True, particles=particles)
    scores = problem.probe_scores(run.times, run.series, run.snapshots, spec.kernel,
                                  spec.resolution, run.status == OK)
    scores.update(static)
    scores.update(squared_rates())
    record = {"status": run.status, "message": run.message, "formulation": "density-energy",
              "wall_seconds": run.wall_seconds, "compile_seconds": run.compile_seconds,
              "n_particles": int(run.sim.n), "steps": int(run.sim.steps),
              "t_end": float(problem.t_end), "time_reached": float(run.sim.time),
              "scheme": scheme.as_dict(), "arrangement": info, "scores": scores,
              "conservation": run.conservation, "errors": {}}
    arrays = {"times": np.asarray(run.times, dtype=float)}
    for name, values in run.series.items():
        arrays[f"series:{name}"] = np.asarray(values, dtype=float)
    return {"record": record, "arrays": arrays}
