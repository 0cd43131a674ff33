"""Contact-discontinuity scenes: Kelvin-Helmholtz (and its null test), Rayleigh-Taylor
(inviscid and viscous), the square test.

Modules: :mod:`~problems.contact.kh`, :mod:`~problems.contact.rt`,
:mod:`~problems.contact.square`, :mod:`~problems.contact.seeded` (the probes and
growth scores of the seeded-mode scenes), :mod:`~problems.contact.profiles`
(the smooth base profiles and equal-mass rows), :mod:`~problems.contact.common`
(particle-set assembly).

Every scene builds its particles as a lattice (``initial_state(resolution)``)
or from given equal-mass positions (``initial_state(resolution,
positions=...)``, e.g. a relaxed glass), and says how to relax one
(``relaxation_start``: a random start and the target density).
"""

from problems.contact.common import H_FACTOR
from problems.contact.kh import (
    LINEAR_THEORY_CELLS,
    NULL_TOLERANCE,
    KelvinHelmholtzNullProblem,
    KelvinHelmholtzProblem,
)
from problems.contact.rt import BAND_SPACINGS, RayleighTaylorProblem, rt_catalogue
from problems.contact.square import BULK_VELOCITY, SquareProblem, square_catalogue


def _catalogue() -> dict:
    problems = [KelvinHelmholtzProblem(), KelvinHelmholtzNullProblem(), *rt_catalogue(),
                *square_catalogue()]
    return {p.name: p for p in problems}


PROBLEMS: dict = _catalogue()

__all__ = ["KelvinHelmholtzProblem", "KelvinHelmholtzNullProblem", "RayleighTaylorProblem",
           "SquareProblem", "PROBLEMS", "H_FACTOR", "BAND_SPACINGS", "LINEAR_THEORY_CELLS",
           "BULK_VELOCITY", "NULL_TOLERANCE"]
