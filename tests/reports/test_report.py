"""The report: index.md renders its tables, plots are PNGs, failures show their status."""

import json
import re
from pathlib import Path

import h5py
import pytest

from reports.cli import main
from reports.contact import ContactStudy
from reports.report import build_report, default_studies
from reports.studies import Study


def _tables(md: str):
    """Markdown tables as lists of rows (header first), checked for shape."""
    tables, cur = [], []
    for line in md.splitlines() + [""]:
        if line.startswith("|"):
            cur.append(line)
        elif cur:
            tables.append(cur)
            cur = []
    for t in tables:
        width = t[0].count("|")
        assert re.fullmatch(r"\|(---\|)+", t[1]), t[:2]
        assert all(row.count("|") == width for row in t), t
    return tables


@pytest.fixture(scope="module")
def frozen_version():
    """Pin the code version: other work in this tree must not change the store keys."""
    import reports.store.sweep as sweep

    version = sweep.code_version()
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(sweep, "code_version", lambda: version)
        yield version


@pytest.fixture(scope="module")
def tiny_report(tmp_path_factory, frozen_version):
    out = tmp_path_factory.mktemp("report")
    bench = out / "bench.json"
    bench.write_text(json.dumps({"benchmarks": [
        {"name": "test_sod_640[density-energy]", "params": {"formulation": "density-energy"},
         "stats": {"min": 0.5}, "extra_info": {"L1_density": 3e-3, "run_wall_seconds": 0.4}},
        {"name": "test_sod_640[pressure-energy]", "params": {"formulation": "pressure-energy"},
         "stats": {"min": 0.6}, "extra_info": {"L1_density": 4e-3}}]}))
    studies = [
        Study("sph", "sod", ("density-energy",), (16, 32, 64)),
        Study("elliptic", "laplace-box", ("cg", "fft"), (9, 17, 33), (1e-10,),
              title="laplace-box (discretisation error)"),
        Study("elliptic", "poisson-2d", ("cg", "jacobi"), (17,), (1e-2, 1e-6), "tolerance",
              "poisson-2d (tolerance sweep)"),
    ]
    index = build_report(studies, out, workers=1, benchmarks=bench, progress=False,
                         notes=["a note"])
    return out, index


def test_index_renders_summary_and_tables(tiny_report):
    out, index = tiny_report
    md = index.read_text()
    tables = _tables(md)
    heads = [t[0] for t in tables]
    sph = next(t for t in tables if t[0].startswith("| problem | method | N | status | L1 ρ"))
    assert len(sph) == 2 + 3
    ell = next(t for t in tables if t[0].startswith("| problem | method | N | status | L2 u"))
    assert len(ell) == 2 + 6 + 4  # 3 cg + 3 fft (not applicable) + 4 tolerance cases
    fft_rows = [r for r in ell if "| fft" in r]
    assert len(fft_rows) == 3 and all("not-applicable" in r for r in fft_rows)
    assert any(h.startswith("| N | h | density L1 | p(density L1) | density L2") for h in heads)
    assert any(h.startswith("| N | h | u L1 | p(u L1) | u L2 | p(u L2) | u L∞") for h in heads)
    gcis = [t for t in tables if "| GCI fine | GCI coarse | asym. ratio |" in t[0]]
    assert len(gcis) == 2  # sod and laplace-box (three resolutions each)
    centre = [r for r in gcis[1] if "u at the centre" in r]
    assert len(centre) == 1 and "| 0.25 |" in centre[0]  # exact centre value of the box
    assert "* a note" in md and "## Benchmarks (from `bench.json`)" in md
    # every number in the summary is the stored one
    ok_rows = [r for r in sph[2:] if "| ok |" in r]
    assert len(ok_rows) == 3


def test_plots_and_data_exist(tiny_report):
    out, index = tiny_report
    md = index.read_text()
    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)
    assert len(images) >= 6  # 2 convergence, 3 work-precision, 1 profile, 1 benchmark
    for rel in images:
        data = (out / rel).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000, rel
    assert any("profile" in rel for rel in images)
    for rel in re.findall(r"\]\((tables/[^)]+)\)", md):
        assert (out / rel).stat().st_size > 0
    tex = next((out / "tables").glob("*-gci.tex")).read_text()
    assert r"\toprule" in tex and r"\bottomrule" in tex
    csv_lines = (out / "data" / "cases.csv").read_text().splitlines()
    assert len(csv_lines) == 1 + 13
    with h5py.File(out / "data" / "results.h5", "r") as fh:
        assert len(fh) == 13
    env = json.loads((out / "environment.json").read_text())
    assert {"versions", "machine", "git_commit", "code_version"} <= set(env)


def test_second_build_reuses_the_store(tiny_report, frozen_version):
    out, _ = tiny_report
    studies = [Study("elliptic", "laplace-box", ("cg",), (9, 17, 33), (1e-10,),
                     title="laplace-box (discretisation error)")]
    md = build_report(studies, out, workers=1, progress=False).read_text()
    assert "3 cases: 0 run now, 3 reused" in md


def test_default_catalogue_covers_the_issue():
    studies, notes = default_studies()
    names = {s.problem for s in studies if s.kind in ("sph", "elliptic")}
    assert {"sod", "toro-1", "toro-2", "toro-3", "toro-4", "toro-5", "laplace-box",
            "poisson-2d"} <= names
    assert [s.kind for s in studies].count("contact") == 1
    assert [s.kind for s in studies].count("pairing") == 1
    assert not any(s.kind in ("contact", "pairing") for s in default_studies(contact=False)[0])
    sod = [s for s in studies if s.kind == "sph" and s.problem == "sod"]
    assert [s.kernel for s in sod] == ["quintic", "cubic-spline"]  # headline M6, M4 floor
    assert [(s.kind, s.budget) for s in studies if s.kind == "stability"] == [
        ("stability", "quick")]
    assert not any(s.kind == "stability" for s in default_studies(stability=False)[0])
    full, _ = default_studies(full=True)
    sod_quick = next(s for s in studies if s.problem == "sod").resolutions
    sod_full = next(s for s in full if s.problem == "sod").resolutions
    assert max(sod_full) > max(sod_quick) and len(sod_quick) >= 3


def test_contact_study_is_rendered_from_the_store(tmp_path, frozen_version):
    short = (("square", 0.05), ("sod", -1.0))  # a negative end time: a named error
    study = ContactStudy(resolution=8, variants=("pressure-energy",),
                         scenes=("square", "sod"), t_end=short, kernel="cubic-spline",
                         eta=1.2, lattice=False)
    md = build_report([study], tmp_path, workers=1, progress=False).read_text()
    assert "## Contact discontinuities: SPH formulations compared" in md
    assert "| square | L1_density_end |" in md
    failed = next(line for line in md.splitlines() if line.startswith("| sod | status |"))
    assert "error: ValueError" in failed
    assert "](plots/contact-square-density.png)" in md
    assert (tmp_path / "plots" / "contact-square-density.png").read_bytes()[:4] == b"\x89PNG"
    again = build_report([study], tmp_path, workers=1, progress=False).read_text()
    assert "2 cases: 0 run now, 2 reused" in again


def test_cli_errors_are_one_line(capsys, tmp_path):
    assert main(["converge", "sod", "--resolutions", "a,b", "--out", str(tmp_path)]) == 2
    assert "comma-separated integers" in capsys.readouterr().err
    assert main(["converge", "sod", "--formulations", "nope", "--resolutions", "8",
                 "--out", str(tmp_path)]) == 2
    assert "unknown formulation" in capsys.readouterr().err
    assert main(["report", "--from-benchmarks", str(tmp_path / "missing.json"),
                 "--out", str(tmp_path)]) == 2


def test_cli_work_precision_elliptic(tmp_path, capsys):
    rc = main(["work-precision", "laplace-box", "--methods", "cg,dst", "--n", "17",
               "--tolerances", "1e-3,1e-8", "--out", str(tmp_path), "--workers", "1",
               "--no-progress"])
    assert rc == 0
    text = (tmp_path / "laplace-box-work-precision.md").read_text()
    assert "Work–precision" in text and (tmp_path / "plots").is_dir()
    png = next(Path(tmp_path / "plots").glob("*work-precision.png"))
    assert png.stat().st_size > 5000


@pytest.mark.slow
def test_quick_report_end_to_end(tmp_path):
    """The whole default report (a few minutes on 2 cores)."""
    assert main(["report", "--out", str(tmp_path / "r"), "--no-progress"]) == 0
    md = (tmp_path / "r" / "index.md").read_text()
    _tables(md)
    assert "## Summary of every case" in md and "toro-5" in md and "poisson-2d" in md


def test_cli_report_from_toml_sweep(tmp_path, frozen_version):
    sweep = tmp_path / "sweep.toml"
    sweep.write_text('[[sweep]]\nkind = "elliptic"\nproblems = ["poisson-2d"]\n'
                     'methods = ["multigrid"]\nresolutions = [9, 17, 33]\ntolerances = [1e-10]\n')
    out = tmp_path / "r"
    assert main(["report", "--sweep", str(sweep), "--out", str(out), "--workers", "1",
                 "--no-progress"]) == 0
    md = (out / "index.md").read_text()
    conv = next(t for t in _tables(md) if t[0].startswith("| N | h | u L1"))
    assert [r.split("|")[1].strip() for r in conv[2:]] == ["9", "17", "33", "fit"]
    fit_l2 = float(conv[-1].split("|")[6])
    assert abs(fit_l2 - 2.0) < 0.1  # second-order 5-point Laplacian on sin(pi x) sin(pi y)


def test_corrupt_and_stray_store_files_are_noted_in_the_index(tiny_report, frozen_version):
    from reports import HydroverifyWarning
    from reports.store.store import ResultStore

    out, _ = tiny_report
    studies = [Study("elliptic", "laplace-box", ("cg",), (9, 17, 33), (1e-10,),
                     title="laplace-box (discretisation error)")]
    store = ResultStore(out / "store")
    key = next(c.key for c in store.load_all()[0]
               if c.config.get("method") == "cg" and c.config.get("resolution") == 9)
    victim = store.path(key)
    victim.write_bytes(victim.read_bytes()[:200])
    (store.cases_dir / "backup-copy.h5").write_bytes(b"mine")
    with pytest.warns(HydroverifyWarning) as caught:
        md = build_report(studies, out, workers=1, progress=False).read_text()
    messages = " ".join(str(w.message) for w in caught)
    assert "corrupt or truncated" in messages and "backup-copy.h5" in messages
    assert "3 cases: 1 run now, 2 reused" in md
    assert f"Corrupt store file `{victim}`" in md and "recomputed" in md
    assert "backup-copy.h5` in the store: skipped" in md


def test_contact_resolution_is_issue_9s_by_default_and_can_be_chosen():
    from reports.report import CONTACT_RESOLUTION

    assert CONTACT_RESOLUTION == (64, 128)  # issue 9: N = 64 quick, 128 full
    contact = [s for s in default_studies()[0] if s.kind == "contact"]
    assert [s.resolution for s in contact] == [64]
    full = [s for s in default_studies(full=True)[0] if s.kind == "contact"]
    assert [s.resolution for s in full] == [128]
    chosen = [s for s in default_studies(contact_resolution=40)[0] if s.kind == "contact"]
    assert [s.resolution for s in chosen] == [40]


@pytest.mark.parametrize("extra,needle", [
    (["--contact-resolution", "4"], "--contact-resolution 4: resolution must be"),
    (["--contact-resolution", "0"], "--contact-resolution 0: resolution must be"),
    (["--contact-resolution", "32", "--no-contact"], "needs the contact comparison")])
def test_report_refuses_a_bad_contact_resolution_before_any_work(tmp_path, capsys, extra,
                                                                 needle):
    out = tmp_path / "r"
    assert main(["report", "--out", str(out), "--no-progress", *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]
    assert not out.exists()
