"""Run the report's SPH verification cases (quick budget) and write their errors as CSV.

Usage, from the repository root (one numba thread)::

    python -m benchmarks.verify_sph_cases OUT.csv

Sod with the four formulations and Toro 1-5 with two, at the quick
resolutions of ``hydroverify report``, scored as the report scores them.
Compare two such files (or two report ``data/cases.csv`` files) with
``python -m benchmarks.compare_cases BEFORE.csv AFTER.csv``.
"""

from __future__ import annotations

import csv
import sys


def main(argv=None) -> int:
    """Run the cases and write the CSV named by the first argument."""
    import numba

    from problems import get_problem
    from reports.report import SPH_FORMULATIONS, SPH_RESOLUTIONS, TORO_FORMULATIONS
    from reports.runners.sph import run_scene, scheme_for
    from reports.scoring import sph_errors

    argv = sys.argv[1:] if argv is None else argv
    numba.set_num_threads(1)
    rows = []
    for name, res in SPH_RESOLUTIONS.items():
        problem = get_problem(name)
        for form in SPH_FORMULATIONS if name == "sod" else TORO_FORMULATIONS:
            for n in res[0]:
                run = run_scene(problem, scheme_for(problem, form, "cubic-spline"), n)
                row = {"problem": name, "method": form, "resolution": n,
                       "status": run.status, "steps": run.sim.steps}
                for field, norms in sph_errors(problem, run.sim,
                                               run.particles.boundary).items():
                    row.update({f"{field}_{k}": v for k, v in norms.items()})
                row.update({f"conservation_{k}": v for k, v in run.conservation.items()})
                rows.append(row)
                print(name, form, n, run.status, row.get("density_L1"), flush=True)
    with open(argv[0], "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
