"""Named outcomes of an SPH run: a failure is a status, never a crash."""

from __future__ import annotations

from dataclasses import dataclass

OK = "ok"
NAN = "nan"
NEGATIVE_PRESSURE = "negative-pressure"
NEGATIVE_ENERGY = "negative-energy"
TIMESTEP_COLLAPSE = "timestep-collapse"
H_FAILURE = "smoothing-length-failure"
BOX_TOO_SMALL = "box-too-small"
MAX_STEPS = "max-steps"

STATUSES = (OK, NAN, NEGATIVE_PRESSURE, NEGATIVE_ENERGY, TIMESTEP_COLLAPSE, H_FAILURE,
            BOX_TOO_SMALL, MAX_STEPS)


@dataclass
class StepReport:
    """Outcome of a run: status, steps taken, time reached, counters."""

    status: str
    steps: int
    time: float
    h_failures: int
    list_rebuilds: int
    message: str = ""
