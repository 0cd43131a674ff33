"""External solvers in the sweeps: contract, validation, store keys, CLI."""

import os
import textwrap
from pathlib import Path

import pytest

import reports.external as external
from problems import get_problem
from reports.cli import main
from reports.store.cases import CaseSpec, run_case_config
from reports.store.store import ResultStore
from reports.store.sweep import load_toml

HERE = Path(__file__).resolve().parent
MOD = "tests.reports.external_solvers"


def _cases(out):
    cases, bad = ResultStore(Path(out) / "store").load_all()
    assert not bad
    return {(c.config["method"], c.config["resolution"]): c for c in cases}


@pytest.fixture
def no_repeats(monkeypatch):
    """Time each run once: these tests compare errors, not timings."""
    import reports.runners.elliptic
    import reports.runners.sph

    for module in (reports.runners.sph, reports.runners.elliptic, external):
        monkeypatch.setattr(module, "SHORT_RUN_SECONDS", 0.0)


def test_external_sph_scheme_matches_ours_in_converge(tmp_path, no_repeats):
    """The converge study of the CLI (rendering left out: it is ours, tested elsewhere)."""
    from reports.cli.studies import study_for
    from reports.studies import run_studies

    target = f"{MOD}:sph_scheme"
    study = study_for("sod", f"density-energy,{target}", "16,32", None, None, "convergence")
    assert study.methods == ("density-energy", target)
    _, [(_, found)] = run_studies([study], ResultStore(tmp_path / "store"), workers=1,
                                  progress=False)
    assert len(found) == 4
    cases = _cases(tmp_path)
    for n in (16, 32):
        ours, theirs = cases[("density-energy", n)], cases[(target, n)]
        assert theirs.record["status"] == "ok" and theirs.record["external"] == target
        assert theirs.record["errors"] == ours.record["errors"]  # the same computation
        assert theirs.record["conservation"] == pytest.approx(ours.record["conservation"])
        assert theirs.config["external"].startswith(target + "@")
        assert "external" not in ours.config  # our keys are unchanged


def test_oracle_scores_zero_and_bad_answers_are_named(tmp_path):
    spec = CaseSpec("sph", "sod", "oracle", 16, external=external.resolve(
        f"{MOD}:oracle_scheme", "sph"))
    out = run_case_config(spec.config())["record"]
    assert out["status"] == "ok"
    assert all(d["Linf"] == 0.0 for d in out["errors"].values())
    bad = CaseSpec("sph", "sod", "bad", 16, external=external.resolve(f"{MOD}:bad_scheme",
                                                                     "sph"))
    rec = run_case_config(bad.config())["record"]
    assert rec["status"].startswith("error: ValueError: external scheme 'bad' returned "
                                    "'density' of shape (31,)")


@pytest.mark.parametrize("workers", [
    "1", pytest.param("2", marks=pytest.mark.slow)])  # 2: pool workers import it by name
def test_external_elliptic_solver_in_work_precision(tmp_path, capsys, no_repeats, workers):
    rc = main(["work-precision", "laplace-box", "--methods",
               f"cg,{MOD}:elliptic_solver,{HERE / 'external_solvers.py'}:array_solver",
               "--n", "17", "--tolerances", "1e-6", "--out", str(tmp_path), "--workers",
               workers, "--no-progress"])
    assert rc == 0, capsys.readouterr().err
    cases = _cases(tmp_path)
    ours, theirs = cases[("cg", 17)], cases[(f"{MOD}:elliptic_solver", 17)]
    assert theirs.record["true_error_max"] == pytest.approx(ours.record["true_error_max"],
                                                            rel=1e-12, abs=1e-15)
    assert theirs.record["iterations"] == ours.record["iterations"]
    arr = cases[(f"{HERE / 'external_solvers.py'}:array_solver", 17)]
    assert arr.record["status"] == "ok" and arr.record["true_error_max"] < 1e-5


def test_entry_points_and_toml_name_externals(tmp_path, monkeypatch):
    monkeypatch.setattr(external, "entry_points",
                        lambda kind: {"myscheme": f"{MOD}:oracle_scheme"} if kind == "sph"
                        else {})
    path = tmp_path / "sweep.toml"
    path.write_text(textwrap.dedent("""
        [[sweep]]
        kind = "sph"
        problems = ["sod"]
        formulations = ["density-energy", "myscheme"]
        resolutions = [16]
    """))
    ours, theirs = load_toml(path)
    assert ours.external is None
    assert theirs.method == "myscheme" and theirs.external.startswith(f"{MOD}:oracle_scheme@")


def test_source_hash_follows_the_file(tmp_path, monkeypatch):
    module = tmp_path / "user_scheme.py"
    module.write_text("def run(**kw):\n    return {}\n")
    first = external.resolve(f"{module}:run", "sph")
    module.write_text("def run(**kw):\n    return {'changed': 1}\n")
    os.utime(module, (1, 1))
    monkeypatch.delitem(external.sys.modules, next(
        k for k in list(external.sys.modules) if k.startswith("hydroverify_external_")))
    assert external.resolve(f"{module}:run", "sph") != first


@pytest.mark.parametrize("argv, fragment", [
    (["converge", "sod", "--formulations", "nope", "--resolutions", "16"],
     "unknown formulation 'nope'"),
    (["converge", "sod", "--formulations", "no_such_module_xyz:run", "--resolutions", "16"],
     "cannot import 'no_such_module_xyz'"),
    (["converge", "sod", "--formulations", f"{MOD}:missing", "--resolutions", "16"],
     "has no function 'missing'"),
    (["converge", "sod", "--formulations", "/nonexistent/x.py:run", "--resolutions", "16"],
     "no such file"),
    (["report", "--sweep", "x.toml", "--sph-scheme", f"{MOD}:sph_scheme"], "sweep file"),
])
def test_bad_external_names_are_one_line_errors(tmp_path, capsys, argv, fragment):
    assert main([*argv, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and fragment in err[0]


def test_report_adds_externals_to_the_default_studies():
    from reports.cli.report import with_externals
    from reports.report import default_studies

    studies, _ = default_studies(contact=False, stability=False)
    extended = with_externals(studies, f"{MOD}:sph_scheme", f"{MOD}:elliptic_solver")
    assert len(extended) == len(studies)
    for before, after in zip(studies, extended):
        if before.kind == "stiff":  # the stiff-cases table: ours and PyAMG only
            assert after is before
            continue
        added = f"{MOD}:sph_scheme" if before.kind == "sph" else f"{MOD}:elliptic_solver"
        assert after.methods == (*before.methods, added)
        assert all(s.external for s in after.specs() if s.method == added)
    assert get_problem("sod").is_particle_problem
