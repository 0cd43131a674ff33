"""How the default contact configuration was chosen: a recorded measurement.

The rule (``RULE``): among the kernels and etas of the omega^2 scan
(:data:`reports.contact.lattice.SCAN`, uniform rows, k = 4 pi), keep those with
|omega^2_lattice| <= 0.05 sigma^2_KH (0.40); of those, keep the ones whose
null test (``kelvin-helmholtz-null``, density-energy, t = 2) stays within
half its tolerance, 5 % (a margin, since the test's deviation is not
linear in omega^2: the lattice response to the seed's 25 % shear strain is
nonlinear); choose the one with the fewest neighbours (the cheapest).

``NULL_TESTS`` records the null tests measured for the candidates (command:
``python -m reports.contact.selection --resolution 32 --null``; the
report re-measures the chosen configuration's null test every time). The
static omega^2 of every candidate is re-measured by the report's
``omega2-scan`` case, so the table it shows is live; :func:`choose` applies
the rule to it and to these null tests.
"""

from __future__ import annotations

import argparse
import math

from reports.contact.lattice import OMEGA2_FRACTION

NULL_MARGIN = 0.5
"""A candidate's null-test deviation must be <= NULL_MARGIN * NULL_TOLERANCE."""
RULE = ("the cheapest (fewest neighbours) kernel and eta of the scan with |omega^2_lattice| "
        f"<= {OMEGA2_FRACTION:g} sigma^2_KH whose null test stays within "
        f"{NULL_MARGIN:g} of its tolerance")
NULL_TESTS = {
    # (kernel, eta): (N, max |M/M0 - 1| over t <= 2, sampled every 0.1); density-energy,
    # rows, t_end 2. Measured 2026-12-16 (the deviations do not depend on the load).
    ("cubic-spline", 1.2): (32, 0.89),  # |cos 2.43 t|: the amplitude nearly vanishes
    ("quartic", 1.2): (32, 1.39),       # grows: omega^2 < 0
    ("quartic", 1.8): (32, 0.33),
    ("quintic", 1.6): (32, 0.54),
    ("quintic", 1.8): (64, 0.03),
    ("quintic", 2.0): (32, 0.09),
    ("wendland-c4", 2.0): (32, 0.26),
    ("wendland-c4", 2.2): (64, 0.06),
    ("wendland-c6", 2.0): (32, 0.40),
    ("wendland-c6", 2.2): (64, 0.11),
    ("wendland-c6", 2.4): (64, 0.05),
    ("wendland-c6", 2.6): (32, 0.05),
}

GLASS_OMEGA2 = {
    # (kernel, eta): (N, omega^2 of a relaxed glass, of the rows); uniform fluid, k = 4 pi.
    ("cubic-spline", 1.2): (32, 15.8, 5.97),
    ("quintic", 1.0): (32, 2.10, 0.64),
    ("wendland-c4", 2.0): (32, 0.885, 0.019),
    ("wendland-c6", 2.4): (32, 0.393, 0.0095),
}
"""Measured with the glass of :mod:`problems.arrangements.glass` (noise < 1e-3 but for
the cubic spline, which stalls at 3.2e-3): glasses resist the transverse mode more."""


def glass_note() -> str:
    """One sentence on why the default arrangement is the lattice (``GLASS_OMEGA2``)."""
    parts = [f"{k} at eta {e:g}: {g:.3g} against {r:.3g}"
             for (k, e), (_, g, r) in GLASS_OMEGA2.items()]
    return ("A relaxed glass resists the transverse mode more than the rows do (omega^2 "
            "of glass against rows, N = 32: " + "; ".join(parts) + "), so the default "
            "arrangement is the lattice.")


def choose(scan: list, sigma2_kh: float, null_tests: dict = NULL_TESTS,
           tolerance: float = 0.1) -> tuple:
    """Apply ``RULE`` to the scan rows; returns ((kernel, eta) or None, reasons).

    ``reasons`` maps (kernel, eta) -> why a scanned candidate was kept or dropped.
    """
    reasons, kept = {}, []
    bound = OMEGA2_FRACTION * sigma2_kh
    for row in scan:
        key = (row["kernel"], float(row["eta"]))
        w2 = row["omega2"]
        if not (isinstance(w2, float) and math.isfinite(w2)) or abs(w2) > bound:
            reasons[key] = f"|omega^2| = {abs(w2):.3g} > {bound:.3g}"
            continue
        null = null_tests.get(key)
        if null is None:
            reasons[key] = "omega^2 ok; null test not measured"
            continue
        if null[1] > NULL_MARGIN * tolerance:
            reasons[key] = f"omega^2 ok; null test {null[1]:.2g} > {NULL_MARGIN * tolerance:g}"
            continue
        reasons[key] = f"omega^2 ok; null test {null[1]:.2g} (N = {null[0]})"
        kept.append((row["neighbours"], key))
    return (min(kept)[1] if kept else None), reasons


def main(argv=None) -> int:
    """Re-measure: the scan, and with ``--null`` the null test of every acceptable candidate."""
    from problems import get_problem
    from reports.contact.lattice import omega2_scan, squared_rates
    from reports.runners.sph import run_scene, scheme_for

    parser = argparse.ArgumentParser(prog="python -m reports.contact.selection")
    parser.add_argument("--resolution", type=int, default=32)
    parser.add_argument("--null", action="store_true", help="also run the null tests")
    args = parser.parse_args(argv)
    sigma2 = squared_rates()["sigma2_kh"]
    scan = omega2_scan(args.resolution)
    for row in scan:
        line = f"{row['kernel']:12s} eta {row['eta']:.2f}  omega2 {row['omega2']:9.4f}"
        if args.null and abs(row["omega2"]) <= OMEGA2_FRACTION * sigma2:
            null = get_problem("kelvin-helmholtz-null")
            scheme = scheme_for(null, "density-energy", row["kernel"], eta=row["eta"])
            run = run_scene(null, scheme, args.resolution, probe=True)
            scores = null.probe_scores(run.times, run.series, {}, row["kernel"],
                                       args.resolution, run.status == "ok")
            line += f"  null test {scores['null_test_max_deviation']:.3f} ({run.status})"
        print(line, flush=True)
    print("choice:", choose(scan, sigma2)[0])
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
