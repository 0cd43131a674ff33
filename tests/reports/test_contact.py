"""Contact diagnostics and the contact report: every entry completes or names its failure."""

import math

import numpy as np
import pytest

from problems.diagnostics import (
    GROWTH,
    NO_GROWTH,
    density_grid,
    fit_growth_rate,
    growth_fit,
    mode_amplitude,
    mode_projection,
    pressure_blip,
    self_convergence,
    threshold_shape,
)
from solvers.sph import simulation as sim_mod
from tests.threads import numba_threads

NAMED_STATUSES = {sim_mod.OK, sim_mod.NAN, sim_mod.NEGATIVE_PRESSURE, sim_mod.NEGATIVE_ENERGY,
                  sim_mod.TIMESTEP_COLLAPSE, sim_mod.H_FAILURE, sim_mod.BOX_TOO_SMALL,
                  sim_mod.MAX_STEPS}


def test_growth_fit_recovers_an_exponential():
    t = np.linspace(0, 2, 41)
    a = 0.01 * np.exp(2.5 * t)
    a[t > 1.0] = a[t <= 1.0][-1]  # saturation outside the window
    fit = fit_growth_rate(t, a, (0.2, 0.9))
    assert fit["rate"] == pytest.approx(2.5, rel=1e-10)
    assert math.isnan(fit_growth_rate(t, a, (5.0, 6.0))["rate"])


def test_growth_fit_takes_the_rising_window_after_the_transient():
    t = np.round(np.arange(0, 2.0001, 0.05), 10)
    # a transient falling to 0.6 of the seed by t = 0.4, then growth at rate 2.5
    a = np.where(t < 0.4, 0.01 * (1.0 - t), 0.006 * np.exp(2.5 * (t - 0.4)))
    fit = growth_fit(t, a, t_start=0.3, linear_limit=0.1)
    assert fit["status"] == GROWTH
    assert fit["rate"] == pytest.approx(2.5, rel=1e-9)
    lo, hi = fit["window"]
    assert lo == pytest.approx(0.4) and a[t <= hi + 1e-12].max() < 0.1  # before saturation


def test_growth_fit_is_not_fooled_by_a_lattice_oscillation():
    """0.01 |cos 2.43 t| (the cubic-spline lattice of issue 9) rises from its zeros by any
    factor, but never from above half the seed: no growth."""
    t = np.round(np.arange(0, 2.0001, 0.05), 10)
    a = 0.01 * np.abs(np.cos(2.43 * t))
    fit = growth_fit(t, a, t_start=0.2, linear_limit=0.1)
    assert fit["status"] == NO_GROWTH and math.isnan(fit["rate"])
    assert fit_growth_rate(t, a, (0.7, 1.25))["rate"] > 2.0  # a plain window fit is fooled


def test_growth_below_a_factor_e_is_no_growth():
    t = np.round(np.arange(0, 2.0001, 0.05), 10)
    slow = 0.01 * np.exp(0.4 * t)  # a factor e^0.68 over [0.3, 2]
    fit = growth_fit(t, slow, t_start=0.3, linear_limit=0.1)
    assert fit["status"] == NO_GROWTH and "< e" in fit["reason"]
    assert math.isnan(fit["rate"]) and fit["window"] == [0.3, 2.0]


def test_signed_projection_changes_sign_with_the_phase():
    n = 64
    x, y = np.meshgrid((np.arange(n) + 0.5) / n, (np.arange(n) + 0.5) / n, indexing="ij")
    pos = np.column_stack((x.ravel(), y.ravel()))
    vol = np.full(n * n, 1.0 / n**2)
    for sign in (1.0, -1.0):
        vy = sign * 0.02 * np.cos(4 * np.pi * pos[:, 0])
        assert mode_projection(pos, vy, vol, 4 * np.pi, (0.5,), None) == pytest.approx(
            sign * 0.02, rel=1e-10)
        assert mode_amplitude(pos, vy, vol, 4 * np.pi, (0.5,), None) == pytest.approx(0.02)


def test_self_convergence_order_of_synthetic_curves():
    t = np.linspace(0, 1, 11)
    curves = {n: np.sin(t) + (1.0 / n) ** 2 * np.cos(t) for n in (16, 32, 64)}
    conv = self_convergence(curves)
    assert conv["orders"][0] == pytest.approx(2.0, rel=1e-10)


def test_mode_amplitude_of_a_phase_shifted_seed_on_a_grid():
    n = 64
    x, y = np.meshgrid((np.arange(n) + 0.5) / n, (np.arange(n) + 0.5) / n, indexing="ij")
    pos = np.column_stack((x.ravel(), y.ravel()))
    vy = 0.03 * np.cos(4 * np.pi * pos[:, 0] + 0.7)
    amp = mode_amplitude(pos, vy, np.full(n * n, 1.0 / n**2), 4 * np.pi, (0.25, 0.75))
    assert amp == pytest.approx(0.03, rel=1e-10)


def test_threshold_shape_of_a_square_and_a_disc():
    cells = 200
    c = (np.arange(cells) + 0.5) / cells
    x, y = np.meshgrid(c, c, indexing="ij")
    square = np.where((abs(x - 0.5) < 0.25) & (abs(y - 0.5) < 0.25), 4.0, 1.0)
    s = threshold_shape(square, 2.5)
    assert s["area"] == pytest.approx(0.25, rel=1e-12)
    assert s["perimeter"] == pytest.approx(2.0, rel=0.01)  # marching squares cut the corners
    assert s["squareness"] > 0.95
    # a smooth disc (a binary one gives a staircase contour, longer than the circle)
    r = np.hypot(x - 0.5, y - 0.5)
    disc = 1.0 + 1.5 * (1.0 - np.tanh((r - math.sqrt(0.25 / math.pi)) / 0.01))
    assert abs(threshold_shape(disc, 2.5)["squareness"]) < 0.05


def test_overlap_is_the_intersection_over_union_with_the_exact_square():
    cells = 200
    c = (np.arange(cells) + 0.5) / cells
    x, y = np.meshgrid(c, c, indexing="ij")
    exact = (abs(x - 0.5) < 0.25) & (abs(y - 0.5) < 0.25)
    assert threshold_shape(np.where(exact, 4.0, 1.0), 2.5, exact)["overlap"] == 1.0
    shifted = np.where((abs(x - 0.55) < 0.25) & (abs(y - 0.5) < 0.25), 4.0, 1.0)
    # |R & Q| = 0.45 * 0.5, |R | Q| = 0.5 - 0.225
    assert threshold_shape(shifted, 2.5, exact)["overlap"] == pytest.approx(
        0.225 / 0.275, abs=0.005)
    # the disc of the square's area: the square minus four circular segments
    rad, half = math.sqrt(0.25 / math.pi), 0.25
    segment = rad ** 2 * math.acos(half / rad) - half * math.sqrt(rad ** 2 - half ** 2)
    inter = 0.25 - 4 * segment
    disc = np.where(np.hypot(x - 0.5, y - 0.5) < rad, 4.0, 1.0)
    assert threshold_shape(disc, 2.5, exact)["overlap"] == pytest.approx(
        inter / (0.5 - inter), abs=0.005)
    far = np.where((abs(x - 0.1) < 0.05) & (abs(y - 0.1) < 0.05), 4.0, 1.0)
    assert threshold_shape(far, 2.5, exact)["overlap"] == 0.0
    with pytest.raises(ValueError, match="exact region has shape"):
        threshold_shape(disc, 2.5, exact[:10])


def test_density_grid_of_a_uniform_lattice():
    n = 32
    c = (np.arange(n) + 0.5) / n
    x, y = np.meshgrid(c, c, indexing="ij")
    pos = np.column_stack((x.ravel(), y.ravel()))
    rho = density_grid(pos, np.full(n * n, 1.0 / n**2), np.full(n * n, 1.2 / n), "cubic-spline", 64)
    assert np.allclose(rho, 1.0, rtol=2e-3)  # lattice sums of the cubic spline at eta 1.2


def test_pressure_blip_picks_the_contact_neighbourhood():
    x = np.linspace(0, 1, 101)
    p = np.full_like(x, 2.0)
    p[50] = 2.4
    p[0] = 9.0  # far away: ignored
    assert pressure_blip(x, p, np.full_like(x, 0.01), 0.5, 2.0) == pytest.approx(0.2)


def test_a_case_that_raises_is_a_named_error():
    from reports.store.cases import CaseSpec, run_case_config

    spec = CaseSpec("contact", "square", "no-such-variant", 16)
    out = run_case_config(spec.config())
    assert out["record"]["status"].startswith("error: ValueError")
    assert "no-such-variant" in out["record"]["status"]


SHORT = (("kelvin-helmholtz", 0.1), ("rayleigh-taylor", 0.2), ("rayleigh-taylor-viscous", 0.2),
         ("square", 0.1), ("square-moving", 0.1), ("sod", 0.05), ("kelvin-helmholtz-null", 0.1))
SMALL = {"resolution": 12, "kernel": "cubic-spline", "eta": 1.2, "scan_resolution": 16}
"""A configuration whose support fits every box at N = 12 (the default needs N >= 24)."""


@pytest.fixture(scope="module")
def short_study(tmp_path_factory):
    """Every scene x variant, briefly, plus the lattice cases, run once into a store."""

    from reports.contact import ContactStudy
    from reports.store.store import ResultStore
    from reports.studies import run_studies

    with numba_threads(1):
        out = tmp_path_factory.mktemp("contact")
        study = ContactStudy(t_end=SHORT, convergence=False, **SMALL)
        store = ResultStore(out / "store")
        summary, [(_, cases)] = run_studies([study], store, workers=1, progress=False)
        text = study.section(cases, out)
    return study, store, cases, out, text


def test_every_study_entry_completes_or_names_its_failure(short_study):
    from reports.contact import SCENES, VARIANTS
    from reports.contact.study import LATTICE_METHODS, StoredRun
    from reports.studies import run_studies

    study, store, cases, tmp_path, text = short_study
    runs = [StoredRun.from_case(c) for c in cases if c.config["method"] not in LATTICE_METHODS]
    assert {(r.problem, r.variant) for r in runs} == {(s, v) for s in SCENES for v in VARIANTS}
    for run in runs:
        assert run.status in NAMED_STATUSES or run.status.startswith("error: ")
        assert run.status == "ok" or run.message or run.status.startswith("error: ")
        if run.status == "ok":
            assert run.record["time_reached"] == pytest.approx(dict(SHORT)[run.problem])
            assert run.record["scheme"]["kernel"] == "cubic-spline"
            assert run.record["scheme"]["eta"] == 1.2
    assert "| square | L1_density_end |" in text and "run time [s]" in text
    rows = [line for line in text.splitlines() if line.startswith("|")]
    table = [r for r in rows if r.startswith("| square | ") or r.startswith("| sod | ")]
    assert table and len({row.count("|") for row in table}) == 1, "a row breaks the table"
    pngs = sorted((tmp_path / "plots").glob("contact-*.png"))
    assert pngs and all(p.read_bytes()[:4] == b"\x89PNG" for p in pngs)
    assert (tmp_path / "plots" / "contact-null-test.png").exists()
    assert (tmp_path / "plots" / "contact-square-l1.png").exists()
    # the table quotes the stored runs
    run = next(r for r in runs if r.problem == "square" and r.variant == "pressure-energy")
    l1 = run.record["scores"]["L1_density_end"]
    assert l1 == run.series["L1_density"][-1]
    assert f"{l1:.4g}" in text
    series = run.series["L1_density"]
    assert run.record["scores"]["L1_density_max"] == max(series)
    assert min(series) <= run.record["scores"]["L1_density_mean"] <= max(series)
    # stored, so a second pass runs nothing and renders the same table
    again, [(_, cases2)] = run_studies([study], store, workers=1, progress=False)
    assert not again.ran and len(again.skipped) == len(cases)
    assert [c.record for c in cases2] == [c.record for c in cases]


def test_lattice_cases_report_omega2_and_the_null_test(short_study):
    study, _, cases, tmp_path, text = short_study
    null = next(c for c in cases if c.config["method"] == "null-test")
    s = null.record["scores"]
    assert null.record["status"] == "ok" and s["null_test"] in ("pass", "fail")
    assert s["sigma2_kh"] == pytest.approx(2.8299**2, rel=1e-3)
    assert math.isfinite(s["omega2"]) and math.isfinite(s["omega2_kh_scene"])
    scan = next(c for c in cases if c.config["method"] == "omega2-scan")
    cubic = next(r for r in scan.record["scan"] if r["kernel"] == "cubic-spline"
                 and r["eta"] == 1.2)
    assert cubic["omega2"] == pytest.approx(6.16, abs=0.01)  # N = 16 (5.97 at 32, issue 9)
    assert "Null test" in text and "omega^2 of the uniform rows against eta" in text
    assert "The default is chosen by measurement" in text


def test_contact_json_has_the_issue_schema(short_study):
    import json

    from reports.contact.summary import contact_json

    study, _, cases, _, _ = short_study
    out = json.loads(json.dumps(contact_json(study, cases), allow_nan=False))
    assert set(out) == {"resolution", "kernel", "eta", "arrangement", "lattice", "variants"}
    assert (out["kernel"], out["eta"], out["arrangement"]) == ("cubic-spline", 1.2, "lattice")
    assert {"omega2", "sigma2_kh", "sigma2_rt", "null_test_max_deviation"} <= set(
        out["lattice"])
    kh = out["variants"]["pressure-energy"]["kelvin-helmholtz"]
    assert {"status", "growth_rate", "linear_rate", "growth_ratio", "fit_window"} <= set(kh)
    sq = out["variants"]["density-energy"]["square"]
    assert {"L1_density_t0", "L1_density_end", "L1_density_mean", "L1_density_max",
            "squareness_end", "overlap_end"} <= set(sq)
    assert 0.0 <= sq["overlap_t0"] <= 1.0


def test_glass_study_cases_use_the_cached_glass(tmp_path, one_numba_thread):
    from reports.contact import ContactStudy
    from reports.store.store import ResultStore
    from reports.studies import run_studies

    study = ContactStudy(resolution=24, variants=("pressure-energy",), scenes=("square",),
                         t_end=(("square", 0.02),), convergence=False, lattice=False,
                         arrangement="glass")
    store = ResultStore(tmp_path / "store")
    _, [(_, cases)] = run_studies([study], store, workers=1, progress=False)
    [case] = cases
    info = case.record["arrangement"]
    assert case.record["status"] == "ok" and info["arrangement"] == "glass"
    assert info["converged"] and (tmp_path / "store" / "arrangements" /
                                  f"{info['key']}.h5").exists()
    assert case.config["arrangement"] == "glass"


@pytest.mark.parametrize("argv,needle", [
    (["--arrangement", "foam"], "unknown arrangement"),
    (["--resolution", "16"], "does not fit"),
    (["--kernel", "wendland-c2", "--eta", "2.5", "--resolution", "24"], "does not fit"),
    (["--kernel", "nope"], "unknown kernel"),
])
def test_contact_bad_input_is_one_line_and_exit_2(argv, needle, capsys, tmp_path):
    from reports.cli import main

    assert main(["contact", "--out", str(tmp_path), *argv]) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1
    assert not (tmp_path / "store").exists()  # said before any work


def test_cli_rejects_bad_resolution(capsys):
    from reports.cli import main

    assert main(["contact", "--resolution", "4"]) == 2
    assert "resolution" in capsys.readouterr().err


def test_run_accepts_the_kernels_the_contact_study_uses(one_numba_thread):
    """The warm-up lattice fits any kernel and eta (it refused wendland-c6 at eta 2)."""
    from problems import get_problem
    from reports.runners.sph import run_case, scheme_for, warm_up

    for dim in (1, 2):
        warm_up(scheme_for(get_problem("kelvin-helmholtz"), "density-energy", "wendland-c6",
                           eta=2.6), dim, 5.0 / 3.0)
    result = run_case(get_problem("kelvin-helmholtz"), "pressure-energy", 16, "wendland-c6",
                      t_end=0.005, eta=2.0)
    assert result.status == "ok" and result.scheme["eta"] == 2.0
