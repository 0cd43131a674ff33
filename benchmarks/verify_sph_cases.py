"""Run the report's SPH verification cases (quick budget) and write their errors as CSV.

Usage: python benchmarks/verify_sph_cases.py OUT.csv  (from the repository root; compare two
such files, or two report data/cases.csv files, with python -m benchmarks.compare_cases).
"""
import sys, os, csv
sys.path.insert(0, os.getcwd())
import numba
numba.set_num_threads(1)
from problems import get_problem
from reports.report import SPH_RESOLUTIONS, SPH_FORMULATIONS, TORO_FORMULATIONS
from reports.runners.sph import run_scene, scheme_for
from reports.scoring import sph_errors
out = sys.argv[1]
rows = []
for name, res in SPH_RESOLUTIONS.items():
    forms = SPH_FORMULATIONS if name == "sod" else TORO_FORMULATIONS
    p = get_problem(name)
    for f in forms:
        for n in res[0]:
            run = run_scene(p, scheme_for(p, f, "cubic-spline"), n)
            errs = sph_errors(p, run.sim, run.particles.boundary)
            row = {"problem": name, "method": f, "resolution": n, "status": run.status, "steps": run.sim.steps,
                   "h_evals": 0}
            for fld, d in errs.items():
                for k, v in d.items():
                    row[f"{fld}_{k}"] = v
            for k, v in run.conservation.items():
                row[f"conservation_{k}"] = v
            rows.append(row)
            print(name, f, n, run.status, row.get("density_L1"), flush=True)
cols = list(rows[0])
with open(out, "w", newline="") as fh:
    w = csv.DictWriter(fh, fieldnames=cols); w.writeheader(); w.writerows(rows)
