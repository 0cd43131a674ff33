"""Probes and growth scores shared by the seeded-mode scenes (KH, its null test, RT).

A seeded-mode scene records, at every output time, the McNally et al.
(2012) mode amplitude M (unsigned), the signed projection of v_y on the
seed's phase (:func:`~problems.diagnostics.mode_projection`) and the
largest speed. Its growth is fitted by :func:`~problems.diagnostics.growth_fit`
on the series the scene names (``fit_series``) after ``fit_start`` and below
``linear_limit`` and compared with the compressible linear rate of the
exact initial profile; a series that does not rise by a factor e is ``no
growth`` and carries no rate.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from problems.base import Problem, resolution_int
from problems.contact.common import output_times
from problems.diagnostics import GROWTH, growth_fit, mode_amplitude, mode_projection


@functools.cache
def linear_rate(problem) -> float:
    """The compressible linear growth rate (cached: a 1024-cell eigenproblem)."""
    return problem.linear_growth().rate


def check_fit_parameters(problem) -> None:
    """fit_start >= 0 and linear_limit > 0, or ValueError naming the problem."""
    if not (math.isfinite(problem.fit_start) and problem.fit_start >= 0):
        raise ValueError(f"{problem.name}: fit_start must be >= 0; got {problem.fit_start!r}")
    if not (math.isfinite(problem.linear_limit) and problem.linear_limit > 0):
        raise ValueError(f"{problem.name}: linear_limit must be > 0; got "
                         f"{problem.linear_limit!r}")


class SeededMode(Problem):
    """Probes and scores of a seeded-mode scene (module notes).

    Subclasses define ``wavenumber``, ``interfaces``, ``seed_phase`` ("sin"
    or "cos"), ``fit_series``, ``fit_start``, ``linear_limit``,
    ``output_step``, ``snapshot_times`` and ``linear_growth``.
    """

    def check_resolution(self, resolution) -> int:
        """N >= 8 particles per unit length in the light fluid."""
        return resolution_int(resolution, minimum=8)

    def probe_plan(self) -> tuple[np.ndarray, list]:
        t = output_times(self.t_end, self.output_step)
        return t, sorted(set(self.snapshot_times(t)))

    def probe(self, sim, initial) -> dict:
        """Mode amplitude, signed projection and the largest speed of the live gas."""
        live = ~initial.boundary
        pos = sim.positions()[live]
        vy = sim.velocities()[live, 1]
        vol = (sim.mass / sim.rho)[live]
        period = 1.0 if initial.periodic[1] else None
        args = (pos, vy, vol, self.wavenumber, self.interfaces, period)
        speed = np.linalg.norm(sim.velocities()[live], axis=1)
        return {"amplitude": mode_amplitude(*args),
                "projection": mode_projection(*args, phase=self.seed_phase),
                "max_speed": float(np.max(speed))}

    def growth_scores(self, times, series) -> dict:
        """The growth fit of ``fit_series`` against linear theory (module notes)."""
        fit = growth_fit(times, series.get(self.fit_series, []), self.fit_start,
                         self.linear_limit)
        linear = linear_rate(self)
        grew = fit["status"] == GROWTH
        return {"fit": fit["status"], "fit_reason": fit["reason"],
                "growth_rate": fit["rate"] if grew else math.nan,
                "linear_rate": linear,
                "growth_ratio": fit["rate"] / linear if grew else math.nan,
                "fit_window": fit["window"], "fit_points": fit["points"],
                "fit_growth_factor": math.exp(fit["growth"]) if math.isfinite(fit["growth"])
                else math.nan,
                "fit_intercept": fit["intercept"], "growth_fit_r2": fit["r2"],
                "fit_series": self.fit_series}

    def probe_scores(self, times, series, snapshots, kernel, resolution, completed) -> dict:
        """The growth scores and the final amplitude."""
        amp = series.get("amplitude", [])
        return {**self.growth_scores(times, series),
                "amplitude_end": float(amp[-1]) if len(amp) else math.nan}
