"""The stability study through the sweep and the store, rendered from the stored cases."""

import pytest

from reports.report import build_report
from reports.stability.study import Budget, StabilityStudy, parse_variant

TINY = Budget(table=(("vacuum-u20", 40, ("density-energy", "density-entropy"),
                      ("cubic-spline",)),),
              gresho=(8, 10), gresho_runs=(("density-energy", "cubic-spline"),),
              block=(("sedov-2d", 16),), note="a tiny budget")
SHORT = (("sedov-2d", 0.02), ("gresho", 0.02))


def test_variants_parse_and_refuse():
    assert parse_variant("pressure-energy") == ("pressure-energy", "global")
    assert parse_variant("density-energy+block+limiter") == ("density-energy", "block+limiter")
    for bad in ("magic", "density-energy+sometimes", "density-energy+"):
        with pytest.raises(ValueError, match="unknown stability variant"):
            parse_variant(bad)
    with pytest.raises(ValueError, match="budget"):
        StabilityStudy(budget="huge")


def test_quick_budget_lists_the_catalogue():
    specs = StabilityStudy().specs()
    problems = {s.problem for s in specs}
    assert {"sedov-2d", "sedov-3d", "noh-2d", "gresho", "strong-shock-1e6",
            "strong-shock-1e10", "near-vacuum", "vacuum-u20", "cold-collision",
            "contact-1e3"} <= problems
    block = [s.method for s in StabilityStudy().block_specs()]
    assert block == ["density-energy", "density-energy+block",
                     "density-energy+block+limiter-no-wakeup", "density-energy+block+limiter"]
    assert len(specs) == len(set(specs))


def test_study_runs_and_renders(tmp_path, one_numba_thread):
    study = StabilityStudy(budget=TINY, t_end=SHORT)
    md = build_report([study], tmp_path, workers=1, progress=False).read_text()
    assert "## Stability: stiff and extreme SPH scenes" in md and "a tiny budget" in md
    rows = {tuple(c.strip() for c in line.split("|")[1:5]): line for line in md.splitlines()
            if line.startswith("| vacuum-u20 |")}
    # u = -+20 expands faster than the Courant step can follow: a named failure in 1 step
    assert "negative-pressure" in rows[("vacuum-u20", "density-energy", "cubic-spline", "40")]
    assert "| ok |" in rows[("vacuum-u20", "density-entropy", "cubic-spline", "40")]
    assert "Gresho-Chan vortex" in md and "velocity L1" in md
    assert "block+limiter" in md and "vs global" in md
    for png in ("stability-vacuum-u20.png", "stability-block-sedov-2d-16.png"):
        assert (tmp_path / "plots" / png).read_bytes()[:4] == b"\x89PNG"
    again = build_report([study], tmp_path, workers=1, progress=False).read_text()
    assert "0 run now" in again
