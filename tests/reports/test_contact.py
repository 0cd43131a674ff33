"""Contact diagnostics and the contact report: every entry completes or names its failure."""

import math

import numpy as np
import pytest

from problems.diagnostics import (
    density_grid,
    fit_growth_rate,
    mode_amplitude,
    pressure_blip,
    self_convergence,
    threshold_shape,
)
from solvers.sph import simulation as sim_mod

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


SHORT = (("kelvin-helmholtz", 0.1), ("rayleigh-taylor", 0.2), ("square", 0.1),
         ("square-moving", 0.1), ("sod", 0.05))


def test_every_study_entry_completes_or_names_its_failure(tmp_path, one_numba_thread):
    from reports.contact import SCENES, VARIANTS, ContactStudy
    from reports.contact.study import StoredRun
    from reports.store.store import ResultStore
    from reports.studies import run_studies

    study = ContactStudy(resolution=8, t_end=SHORT, convergence=False)
    store = ResultStore(tmp_path / "store")
    summary, [(_, cases)] = run_studies([study], store, workers=1, progress=False)
    runs = [StoredRun.from_case(c) for c in cases]
    assert {(r.problem, r.variant) for r in runs} == {(s, v) for s in SCENES for v in VARIANTS}
    for run in runs:
        assert run.status in NAMED_STATUSES or run.status.startswith("error: ")
        assert run.status == "ok" or run.message or run.status.startswith("error: ")
        if run.status == "ok":
            assert run.record["time_reached"] == pytest.approx(dict(SHORT)[run.problem])
    text = study.section(cases, tmp_path)
    assert "| square L1(rho) at t_end |" in text and "run time [s]" in text
    rows = [line for line in text.splitlines() if line.startswith("|")]
    assert len({row.count("|") for row in rows}) == 1, "a row breaks the table"
    pngs = sorted((tmp_path / "plots").glob("contact-*.png"))
    assert pngs and all(p.read_bytes()[:4] == b"\x89PNG" for p in pngs)
    # the table quotes the stored runs
    run = next(r for r in runs if r.problem == "square" and r.variant == "pressure-energy")
    l1 = run.record["scores"]["L1_density_end"]
    assert l1 == run.series["L1_density"][-1]
    assert f"{l1:.4g}" in text
    # stored, so a second pass runs nothing and renders the same table
    again, [(_, cases2)] = run_studies([study], store, workers=1, progress=False)
    assert not again.ran and len(again.skipped) == len(cases)
    assert study.section(cases2, tmp_path) == text


def test_cli_rejects_bad_resolution(capsys):
    from reports.cli import main

    assert main(["contact", "--resolution", "4"]) == 2
    assert "resolution" in capsys.readouterr().err
