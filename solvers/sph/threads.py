"""Which thread count an SPH step runs on: serial for small runs, else the faster.

Serial and threaded steps give bit-identical results (every compiled loop
forms its sums in an order that does not depend on the thread count), so
choosing between them by measured speed never changes a number.
"""

from __future__ import annotations

import time
from contextlib import contextmanager

import numba

SERIAL_BELOW = 4_000
"""Runs with fewer particles always step on one numba thread (handing a loop to
the threads costs more than it saves there). Measured with the thread pool on
the 2-core AMD machine (cubic spline, eta 1.2, wall time serial / 2 threads):
0.81 at 576 particles and 1.09 at 1024 in 2-d, 0.71 at 1000 and 1.33 at 4000
in 1-d, 1.29 at 1000 in 3-d; above it the stepper's trials choose."""
THREAD_TRIAL_STEPS = 3
THREAD_RECHECK_STEPS = 200


class ThreadChoice:
    """Mix-in of :class:`solvers.sph.simulation.SPHSimulation`: the thread choice.

    Uses the stepper's ``n``, ``steps``, ``serial_below`` and
    ``thread_choice`` ("auto", "threads" or "serial").
    """

    n: int
    steps: int
    serial_below: int
    thread_choice: str
    _serial_faster: bool = False
    _trial: dict | None = None

    @contextmanager
    def _threads(self):
        """One numba thread below ``serial_below`` particles, or where measured faster.

        At ``serial_below`` particles and more, the stepper times blocks of
        ``THREAD_TRIAL_STEPS`` steps on one thread and on all of them (wall
        clock) and keeps the faster, measuring again every
        ``THREAD_RECHECK_STEPS`` steps: on a machine whose cores are busy
        with other work the threads lose. Serial and threaded steps give
        bit-identical results, so the choice never changes a number.
        ``thread_choice`` = "threads" or "serial" fixes it instead ("auto").
        """
        before = numba.get_num_threads()
        auto = self.thread_choice == "auto" and self.n >= self.serial_below
        serial = before > 1 and (self.n < self.serial_below or self.thread_choice == "serial"
                                 or (auto and self._serial_now()))
        if serial:
            numba.set_num_threads(1)
        t0 = time.perf_counter()
        try:
            yield
        finally:
            if serial:
                numba.set_num_threads(before)
            if before > 1 and auto:
                self._record_step_time(serial, time.perf_counter() - t0)

    def _serial_now(self) -> bool:
        """Whether this step runs serially (the trial schedule, then the faster)."""
        phase = self.steps % THREAD_RECHECK_STEPS
        if phase < 2 * THREAD_TRIAL_STEPS:
            return phase < THREAD_TRIAL_STEPS  # trial: serial block, then threaded
        return self._serial_faster

    def _record_step_time(self, serial: bool, seconds: float) -> None:
        phase = self.steps % THREAD_RECHECK_STEPS
        if phase == 0:
            self._trial = {True: [], False: []}
        if phase <= 2 * THREAD_TRIAL_STEPS and self._trial is not None:
            self._trial[serial].append(seconds)
            if phase == 2 * THREAD_TRIAL_STEPS and all(self._trial.values()):
                self._serial_faster = min(self._trial[True]) < min(self._trial[False])
