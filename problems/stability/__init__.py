"""The stability family: stiff and extreme SPH scenes with exact solutions.

* :mod:`.sedov` -- ``sedov-2d``, ``sedov-3d`` (Sedov-Taylor point blast);
* :mod:`.noh` -- ``noh-2d``, ``noh-3d`` (Noh implosion);
* :mod:`.gresho` -- ``gresho`` (Gresho-Chan vortex);
* :mod:`.extreme` -- strong shocks (pressure ratios 1e6, 1e10), the u = -+20
  vacuum expansion, the cold collision, the 1e3 contact, and the custom
  ``riemann`` problem;
* :mod:`.common` -- lattices, radial references, profiles, the shock locator.

The exact solutions live in :mod:`reference.sedov`, :mod:`reference.noh`,
:mod:`reference.gresho` and :mod:`reference.riemann`.
"""

from problems.stability.extreme import PROBLEMS as _EXTREME
from problems.stability.gresho import PROBLEMS as _GRESHO
from problems.stability.noh import PROBLEMS as _NOH
from problems.stability.sedov import PROBLEMS as _SEDOV

PROBLEMS = {**_SEDOV, **_NOH, **_GRESHO, **_EXTREME}

__all__ = ["PROBLEMS"]
