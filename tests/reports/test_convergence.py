"""Observed orders, fitted order, Richardson extrapolation and GCI; table output.

Published examples reproduced to their quoted digits:

* NASA Glenn, NPARC Alliance, "Examining Spatial (Grid) Convergence"
  (www.grc.nasa.gov/www/wind/valid/tutorial/spatconv.html): spacings 1, 2, 4,
  f = 0.970500, 0.968540, 0.961780; quoted p = 1.786170, f(h=0) = 0.971300,
  GCI_12 = 0.103083 %, GCI_23 = 0.356249 %.
* Celik, Ghia, Roache, Freitas, Coleman & Raad (2008), "Procedure for
  estimation and reporting of uncertainty due to discretization in CFD
  applications", J. Fluids Eng. 130, 078001, Table 1, first column
  (N = 18000, 8000, 4500 cells in 2-d; phi = 6.063, 5.972, 5.863): quoted
  p = 1.53, phi_ext = 6.1685, e_a = 1.5 %, e_ext = 1.7 %, GCI_fine = 2.2 %.
"""

import csv
import io
import math

import pytest

from reports.render.convergence import (
    Table,
    convergence_table,
    fitted_order,
    gci,
    gci_table,
    observed_orders,
)


def test_nasa_grid_convergence_example():
    g = gci([1.0, 2.0, 4.0], [0.970500, 0.968540, 0.961780])
    assert round(g.order, 6) == 1.786170
    assert round(g.extrapolated, 6) == 0.971300
    assert round(100 * g.gci_fine, 6) == 0.103083
    assert round(100 * g.gci_coarse, 6) == 0.356249
    # the ratio implied by the quoted numbers, 0.356249 / (2^1.786170 * 0.103083),
    # is known to the propagated rounding of their last digits (about 6.6e-6)
    implied = 0.356249 / (2**1.786170 * 0.103083)
    assert g.asymptotic_ratio == pytest.approx(implied, abs=7e-6)
    assert g.convergence == "monotonic"


def test_celik_2008_table1_first_column():
    h = [(1.0 / n) ** 0.5 for n in (18000, 8000, 4500)]  # 2-d: h = (1/N)^(1/2)
    g = gci(h, [6.063, 5.972, 5.863])
    assert round(g.r21, 3) == 1.5 and round(g.r32, 3) == 1.333
    assert round(g.order, 2) == 1.53
    assert round(g.extrapolated, 4) == 6.1685
    assert round(100 * g.relative_error, 1) == 1.5
    assert round(100 * g.extrapolated_relative_error, 1) == 1.7
    assert round(100 * g.gci_fine, 1) == 2.2


@pytest.mark.parametrize("p", [0.5, 1.0, 2.0, 3.7])
def test_exact_order_on_power_law(p):
    h = [0.2 / 2**k for k in range(5)]
    e = [3.3 * x**p for x in h]
    orders = observed_orders(h, e)
    assert orders[0] is None
    assert all(abs(q - p) < 1e-12 for q in orders[1:])
    assert abs(fitted_order(h, e) - p) < 1e-12


@pytest.mark.parametrize("p", [1.0, 2.0, 2.5])
def test_gci_recovers_order_and_limit_with_unequal_ratios(p):
    h = [0.01, 0.017, 0.031]
    f = [4.0 + 0.7 * x**p for x in h]
    g = gci(h, f)
    assert g.order == pytest.approx(p, abs=1e-9)
    assert g.extrapolated == pytest.approx(4.0, abs=1e-11)
    # exact power law: GCI_23 = r21^p GCI_12 up to the 1/f normalisation
    assert g.asymptotic_ratio == pytest.approx(f[0] / f[1], rel=1e-9)


def test_error_norm_gci_extrapolates_to_zero():
    h = [0.01, 0.02, 0.04]
    g = gci(h, [2.0 * x**2 for x in h])
    assert g.order == pytest.approx(2.0, abs=1e-12)
    assert abs(g.extrapolated) < 1e-16


def test_oscillatory_and_degenerate():
    g = gci([1, 2, 4], [1.0, 1.1, 0.95])
    assert g.convergence == "oscillatory"
    g = gci([1, 2, 4], [1.0, 1.0, 1.2])
    assert g.convergence == "indeterminate" and math.isnan(g.order)


@pytest.mark.parametrize("h, f", [([1, 2], [1, 2]), ([2, 1, 4], [1, 2, 3]),
                                  ([1, 2, -4], [1, 2, 3]), ([1, 2, 4], [1, float("nan"), 3])])
def test_gci_rejects_bad_input(h, f):
    with pytest.raises(ValueError):
        gci(h, f)


def _series():
    return [{"resolution": n, "h": 1.0 / n,
             "errors": {"density": {"L1": 0.5 / n, "L2": 0.9 / n**0.5, "Linf": 0.3}}}
            for n in (200, 100, 400, 50)]


def test_convergence_table_formats():
    t = convergence_table(_series(), ["density"], caption="sod / density-energy")
    assert [r["N"] for r in t.rows] == [50, 100, 200, 400, "fit"]
    assert t.rows[2]["p(density L1)"] == pytest.approx(1.0)
    assert t.rows[-1]["p(density L2)"] == pytest.approx(0.5)
    assert t.rows[-1]["p(density L∞)"] == pytest.approx(0.0, abs=1e-12)
    md = t.markdown().splitlines()
    assert md[0] == "**sod / density-energy**"
    assert md[2].startswith("| N | h | density L1 | p(density L1) |")
    assert md[3].count("---") == len(t.columns)
    assert len(md) == 4 + 5 and all(line.count("|") == len(t.columns) + 1 for line in md[2:])
    rows = list(csv.reader(io.StringIO(t.csv())))
    assert rows[0] == t.columns and float(rows[1][2]) == 0.01
    tex = t.latex()
    for token in (r"\toprule", r"\midrule", r"\bottomrule", r"\begin{tabular}{lrr"):
        assert token in tex
    assert tex.count(r" \\") == 1 + 5


def test_gci_table_uses_three_finest():
    series = _series()
    t = gci_table(series, {"L1": (lambda s: s["errors"]["density"]["L1"], 0.0)})
    row = t.rows[0]
    assert row["N (fine→coarse)"] == "400, 200, 100"
    assert row["p"] == pytest.approx(1.0, abs=1e-9)
    assert abs(row["extrapolated"]) < 1e-15
    assert "| L1 | 400, 200, 100 |" in t.markdown()
    empty = gci_table(series[:2], {"L1": (lambda s: 1.0, None)})
    assert empty.rows == []


def test_table_missing_values_render():
    t = Table(["a", "b"], [{"a": 1.0, "b": None}, {"a": float("nan"), "b": "failed"}])
    assert "| 1 | – |" in t.markdown() and "| nan | failed |" in t.markdown()


def test_gci_rows_outside_the_asymptotic_range_say_so():
    """An exact first-order series is asymptotic; errors with a floor (the M4 Sod case:
    Richardson extrapolates L1 to 7e-4 with ratio ~0.6, exact limit 0) are not."""
    h = [0.25, 0.5, 1.0]
    clean = gci_table([{"h": x, "resolution": int(4 / x), "v": 2.0 * x} for x in h],
                      {"e": (lambda s: s["v"], 0.0)})
    assert clean.rows[0]["asymptotic"] == "asymptotic"
    floored = [{"h": x, "resolution": int(4 / x), "v": 6e-4 + 1e-3 * x ** 0.7} for x in h]
    row = gci_table(floored, {"e": (lambda s: s["v"], 0.0)}).rows[0]
    assert row["convergence"] == "monotonic"
    assert row["asymptotic"].startswith("not asymptotic") and "limit" in row["asymptotic"]
    ratio = gci_table(floored, {"e": (lambda s: s["v"], None)}).rows[0]  # limit unknown
    assert "ratio 0.805" in ratio["asymptotic"]
    near = [{"h": x, "resolution": int(4 / x), "v": 1.0 + 0.01 * x} for x in h]  # limit 1
    assert gci_table(near, {"f": (lambda s: s["v"], 1.0)}).rows[0]["asymptotic"] == \
        "asymptotic"
    assert "| asymptotic |" in clean.markdown()


def test_wave_functionals_of_the_exact_sod_profile():
    import numpy as np

    from problems import get_problem
    from reports.scoring import wave_functionals

    sod = get_problem("sod")
    x = np.linspace(-0.5, 0.5, 20001)
    exact = sod.reference()(x, 0.2)
    got = wave_functionals(sod, {"x": x, "density": exact.density,
                                 "pressure": exact.pressure}, 0.2)
    assert set(got) == {"shock position", "contact position", "plateau density"}
    for value, limit in got.values():
        assert value == pytest.approx(limit, abs=1e-4)
    assert wave_functionals(get_problem("toro-2"), {"x": x, "density": exact.density,
                                                    "pressure": exact.pressure}, 0.2) == {}
