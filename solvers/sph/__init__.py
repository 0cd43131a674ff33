"""Smoothed particle hydrodynamics: four formulations, one compiled core.

Public API::

    from solvers.sph import SPHSimulation, SchemeConfig, ParticleSet, FORMULATIONS, KERNELS

The names are resolved on first use (PEP 562), so ``import solvers.sph`` or
``from solvers.sph.state import ParticleSet`` does not import numba or the
compiled loops; nothing is compiled until a loop is first called (and then
it is loaded from the on-disk cache when one exists). The module paths
(``solvers.sph.simulation.SPHSimulation``, ...) remain the same objects.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from solvers.sph.formulations import FORMULATIONS, Formulation
    from solvers.sph.kernels import KERNELS, Kernel
    from solvers.sph.scheme import SchemeConfig
    from solvers.sph.simulation import SPHSimulation
    from solvers.sph.state import ParticleSet
    from solvers.sph.status import StepReport

# Public name -> the module that defines it.
_EXPORTS = {
    "SPHSimulation": "simulation",
    "StepReport": "status",
    "SchemeConfig": "scheme",
    "ParticleSet": "state",
    "FORMULATIONS": "formulations",
    "Formulation": "formulations",
    "KERNELS": "kernels",
    "Kernel": "kernels",
}

__all__ = [
    "FORMULATIONS",
    "KERNELS",
    "Formulation",
    "Kernel",
    "ParticleSet",
    "SPHSimulation",
    "SchemeConfig",
    "StepReport",
]


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
