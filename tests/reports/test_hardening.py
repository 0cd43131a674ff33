"""Bad input a new user tries: refused up front with one line and exit 2, nothing lost."""

import resource
import tempfile

import pytest

import reports.resources as resources
from problems import get_problem
from reports.cli import main
from reports.runners.sph import run_case


@pytest.fixture
def a_file(tmp_path):
    path = tmp_path / "a_file"
    path.write_text("not a folder")
    return path


def _one_line(capsys, fragment):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and fragment in err[0], err


@pytest.mark.parametrize("command", [
    ["run", "sod", "--resolution", "16"],
    ["converge", "sod", "--resolutions", "16"],
    ["work-precision", "laplace-box", "--n", "17"],
    ["report", "--no-contact"],
    ["contact", "--scenes", "square"],
])
@pytest.mark.parametrize("where, fragment", [("file", "is a file"),
                                             ("under", "lies under the file")])
def test_out_is_checked_before_any_work(a_file, capsys, command, where, fragment):
    out = a_file if where == "file" else a_file / "sub"
    assert main([*command, "--out", str(out)]) == 2
    _one_line(capsys, fragment)


def test_unwritable_out_is_refused(tmp_path, capsys, monkeypatch):
    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", refuse)  # root writes anywhere: simulate
    assert main(["run", "sod", "--resolution", "16", "--out", str(tmp_path / "o")]) == 2
    _one_line(capsys, "not writable (Permission denied)")


@pytest.mark.parametrize("argv, fragment", [
    (["run", "sod", "--resolution", "9223372036854775800"], "needs about"),
    (["run", "sod-3d", "--resolution", "200000"], "needs about"),
    (["converge", "sod", "--resolutions", "16,9223372036854775800"], "needs about"),
    (["converge", "laplace-box", "--resolutions", "1000001"], "needs about"),
    (["exact", "kelvin-helmholtz"], "no exact profile"),
    (["exact", "sod", "--points", "100000000000"], "--points"),
])
def test_huge_sizes_and_missing_references_are_refused(capsys, argv, fragment):
    assert main(argv) == 2
    _one_line(capsys, fragment)


def test_address_space_limit_is_respected(monkeypatch):
    """Under ``ulimit -v 4G`` a run that fits the machine but not the limit is refused."""
    sod3d = get_problem("sod-3d")
    need, _ = resources.sph_bytes(sod3d, 4000)
    assert 4 * 2**30 < need < resources.available_bytes()  # fits the machine
    resources.check_sph_memory(sod3d, 4000)
    monkeypatch.setattr(resource, "getrlimit", lambda which: (4 * 2**30, 4 * 2**30))
    with pytest.raises(ValueError, match=r"needs about .* is available here"):
        resources.check_sph_memory(sod3d, 4000)


def test_particle_estimate_is_conservative():
    for name, res in (("sod", 640), ("sod-2d", 64), ("kelvin-helmholtz", 64)):
        problem = get_problem(name)
        actual = problem.initial_state(res).n
        estimate = resources.estimate_particles(problem, res)
        assert actual <= estimate <= 2 * actual, (name, actual, estimate)


@pytest.mark.parametrize("kwargs, fragment", [
    ({"problem": "sod", "bogus_option": 1}, "unknown option(s) bogus_option"),
    ({"problem": None}, "catalogue Problem or its name"),
    ({"problem": "laplace-box"}, "not an SPH problem"),
    ({"problem": "sod", "resolution": -8}, "resolution"),
    ({"problem": "nope"}, "unknown problem"),
])
def test_run_case_misuse_is_a_value_error(kwargs, fragment):
    with pytest.raises(ValueError, match=fragment.replace("(", r"\(").replace(")", r"\)")):
        run_case(**kwargs)
