"""The contact study: SPH formulations compared at contact discontinuities.

:mod:`.study` declares the cases and runs one (through the SPH runner),
:mod:`.arrangements` builds the scenes on lattices or cached glasses,
:mod:`.lattice` runs the lattice diagnostics (static mode, null test),
:mod:`.selection` records how the default configuration was chosen,
:mod:`.render` renders the section from stored cases, :mod:`.plots` draws
it, :mod:`.summary` gives its JSON.
"""

from reports.contact.arrangements import ARRANGEMENTS
from reports.contact.study import (
    DEFAULT_ARRANGEMENT,
    DEFAULT_ETA,
    DEFAULT_KERNEL,
    DEFAULT_RESOLUTION,
    KERNEL,
    SCENES,
    VARIANTS,
    ContactStudy,
    resolutions_for,
)

__all__ = ["ContactStudy", "DEFAULT_RESOLUTION", "DEFAULT_KERNEL", "DEFAULT_ETA",
           "DEFAULT_ARRANGEMENT", "ARRANGEMENTS", "KERNEL", "SCENES", "VARIANTS",
           "resolutions_for"]
