"""The SPH side of the CLI: run, list, exact, and one-line errors."""

import csv
import io
import json
import subprocess
import sys
from pathlib import Path

import pytest

from reports.cli import main

ROOT = Path(__file__).resolve().parents[2]
RUN_KEYS = {"problem", "formulation", "kernel", "resolution", "n_particles", "steps",
            "wall_seconds", "compile_seconds", "status", "errors", "conservation"}


def test_run_json(capsys, tmp_path):
    rc = main(["run", "sod", "--resolution", "40", "--t-end", "0.05", "--json",
               "--out", str(tmp_path)])
    out = capsys.readouterr().out
    record = json.loads(out)
    assert rc == 0
    assert RUN_KEYS <= set(record)
    assert record["status"] == "ok"
    assert set(record["errors"]) == {"density", "velocity", "pressure", "internal_energy"}
    assert set(record["conservation"]) == {"mass", "momentum", "energy"}
    assert Path(record["snapshot"]).exists()


def test_run_table(capsys, tmp_path):
    rc = main(["run", "sod", "--formulation", "pressure-entropy", "--resolution", "40",
               "--t-end", "0.02", "--no-snapshot"])
    out = capsys.readouterr().out
    assert rc == 0
    assert "pressure-entropy" in out and "L1 errors" in out and "JIT" in out


def test_list_json(capsys):
    assert main(["list", "--json"]) == 0
    records = json.loads(capsys.readouterr().out)
    by_name = {r["name"]: r for r in records}
    for name in ("sod", "sod-2d", "sod-3d", "gadget2-sod", "toro-1", "toro-5"):
        rec = by_name[name]
        assert {"name", "dim", "gamma", "t_end", "requires", "parameters"} <= set(rec)
        assert "hydro" in rec["requires"]
    assert by_name["gadget2-sod"]["gamma"] == 1.4


def test_exact_csv(capsys):
    assert main(["exact", "sod", "--time", "0.2", "--points", "11"]) == 0
    rows = list(csv.reader(io.StringIO(capsys.readouterr().out)))
    assert rows[0] == ["x", "density", "velocity", "pressure", "internal_energy"]
    assert len(rows) == 12
    assert float(rows[1][1]) == pytest.approx(1.0)  # x = -0.5: undisturbed left
    assert float(rows[-1][1]) == pytest.approx(0.125)


@pytest.mark.parametrize("argv, fragment", [
    (["run", "nope"], "unknown problem"),
    (["run", "sod", "--resolution", "0"], "resolution"),
    (["run", "sod", "--resolution", "-8"], "resolution"),
    (["run", "sod", "--resolution", "40", "--formulation", "magic"], "unknown formulation"),
    (["run", "sod", "--resolution", "40", "--kernel", "box"], "unknown kernel"),
    (["run", "sod", "--resolution", "40", "--t-end", "nan"], "t-end"),
    (["run", "sod", "--resolution", "40", "--t-end", "-1"], "t-end"),
    (["run", "sod", "--resolution", "40", "--eta", "0.1"], "eta"),
    (["run", "laplace-box", "--resolution", "40"], "not an SPH problem"),
    (["run", "sod", "--resolution", "abc"], "invalid int"),
    (["exact", "sod", "--time", "-1"], "time"),
])
def test_bad_input_is_one_line_exit_2(argv, fragment, capsys):
    with pytest.raises(SystemExit) as exc:  # argparse refusals exit from the parser
        raise SystemExit(main(argv))
    assert exc.value.code == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    assert fragment in lines[0]


def test_bad_input_in_a_real_process_is_one_line_without_traceback():
    """The same promise end to end: a fresh interpreter, the real exit status."""
    proc = subprocess.run([sys.executable, "-m", "reports.cli", "run", "sod", "--resolution",
                           "-8"], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "resolution" in lines[0], proc.stderr
    assert "Traceback" not in proc.stderr


@pytest.mark.slow
@pytest.mark.parametrize("k", [1, 2, 3, 4, 5])
def test_toro_cli_json_completes_with_named_status(k):
    proc = subprocess.run([sys.executable, "-m", "reports.cli", "run", f"toro-{k}",
                           "--resolution", "400", "--json", "--no-snapshot"],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)
    record = json.loads(proc.stdout)
    assert record["status"] in {"ok", "nan", "negative-energy", "negative-pressure",
                                "timestep-collapse", "smoothing-length-failure",
                                "box-too-small", "max-steps"}
    assert proc.returncode == (0 if record["status"] == "ok" else 1)


def test_run_validates_formulation_and_resolution_once(monkeypatch, capsys):
    """The walk from the CLI to the compiled loops checks each input in one place, once."""
    import problems.riemann as riemann
    import solvers.sph.scheme as scheme

    calls = {"formulation": 0, "resolution": 0}
    # The memory estimate builds states at other (small) resolutions and reads the
    # default scheme's neighbour number: only checks of the user's values count.
    user = {"formulation": "pressure-energy", "resolution": 40}

    def counting(name, fn):
        def wrapped(*args, **kwargs):
            calls[name] += args[0] == user[name]
            return fn(*args, **kwargs)
        return wrapped

    monkeypatch.setattr(scheme, "get_formulation",
                        counting("formulation", scheme.get_formulation))
    monkeypatch.setattr(riemann, "resolution_int", counting("resolution", riemann.resolution_int))
    assert main(["run", "sod", "--resolution", "40", "--t-end", "0.01", "--no-snapshot",
                 "--formulation", "pressure-energy"]) == 0
    assert calls == {"formulation": 1, "resolution": 1}
