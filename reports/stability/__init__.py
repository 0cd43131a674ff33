"""The stability study (``hydroverify report``'s stability section; ``hydroverify stability``).

:class:`StabilityStudy` (cases, budgets, the case runner) in :mod:`.study`,
the section in :mod:`.render`, the profile plots in :mod:`.plots`.
"""

from reports.stability.study import BUDGETS, StabilityStudy, run_stability_case

__all__ = ["BUDGETS", "StabilityStudy", "run_stability_case"]
