"""The stability side of the CLI: custom Riemann states, block steps, radial exact profiles."""

import csv
import io
import json

import pytest

from reports.cli import main


def test_run_custom_riemann_states(capsys):
    rc = main(["run", "riemann", "--left", "1,0,1000", "--right", "1,0,0.01", "--gamma", "1.4",
               "--resolution", "40", "--no-snapshot", "--json"])
    record = json.loads(capsys.readouterr().out)
    assert rc == 0 and record["status"] == "ok"
    # The left rarefaction head (c_L = sqrt(1400)) reaches x = 0 first.
    assert record["t_end"] == pytest.approx(0.8 * 0.5 / 1400 ** 0.5, rel=1e-12)
    assert record["errors"]["density"] < 1.0


def test_run_sedov_reports_the_shock_radius(capsys):
    rc = main(["run", "sedov-2d", "--resolution", "16", "--t-end", "0.02", "--no-snapshot",
               "--json", "--set", "energy=1.5", "--gamma", "1.4"])
    record = json.loads(capsys.readouterr().out)
    assert record["status"] == "ok"
    assert {"shock_radius", "peak_density", "density"} <= set(record["errors"])
    assert set(record["acceptance"]["bounds"]) == {"shock_radius", "peak_density",
                                                   "energy_drift"}
    assert record["verdict"] in ("ok", "inaccurate")
    assert rc == (0 if record["verdict"] == "ok" else 1)
    assert record["force_evaluations"] == record["n_particles"] * (record["steps"] + 1)


def test_run_block_steps_counts_force_evaluations(capsys):
    rc = main(["run", "sedov-2d", "--resolution", "16", "--t-end", "0.02", "--no-snapshot",
               "--json", "--block-steps", "--limiter", "4"])
    record = json.loads(capsys.readouterr().out)
    assert record["status"] == "ok", record
    assert record["scheme"]["block_steps"] == {"limiter": 4.0, "wakeup": True, "max_depth": 40}
    assert 0 < record["force_evaluations"] < record["n_particles"] * (record["steps"] + 1)
    assert rc in (0, 1)


@pytest.mark.parametrize("name", ["sedov-3d", "noh-2d", "gresho"])
def test_exact_radial_profile_csv(name, capsys):
    assert main(["exact", name, "--time", "0.05", "--points", "21"]) == 0
    rows = list(csv.reader(io.StringIO(capsys.readouterr().out)))
    assert rows[0][:4] == ["r", "density", "velocity", "pressure"]
    assert len(rows) == 22 and float(rows[1][0]) == 0.0


@pytest.mark.parametrize("argv, fragment", [
    (["run", "riemann", "--left", "0,0,1"], "density must be > 0"),
    (["run", "riemann", "--right", "1,0,-1"], "pressure must be >= 0"),
    (["run", "riemann", "--left", "nan,0,1"], "finite"),
    (["run", "riemann", "--left", "1,0"], "RHO,U,P"),
    (["run", "riemann", "--left", "1,a,1"], "RHO,U,P"),
    (["run", "riemann", "--gamma", "1"], "gamma"),
    (["run", "riemann", "--gamma", "inf"], "gamma"),
    (["run", "riemann", "--dim", "4"], "dim"),
    (["run", "sod", "--dim", "2"], "--dim applies"),
    (["run", "sedov-2d", "--left", "1,0,1"], "Riemann problems"),
    (["run", "sedov-2d", "--set", "energy=0"], "energy"),
    (["run", "sedov-2d", "--set", "energy=-1"], "energy"),
    (["run", "sedov-2d", "--set", "energy"], "NAME=VALUE"),
    (["run", "sedov-2d", "--set", "colour=1"], "unknown option"),
    (["run", "sedov-2d", "--gamma", "2"], "gamma"),
    (["run", "noh-2d", "--set", "u0=-1"], "u0"),
    (["run", "sod", "--resolution", "40", "--t-end", "0.5"], "wave leaves the domain"),
    (["run", "riemann", "--left", "1,0,1", "--right", "1e-3,0,1", "--resolution", "100"],
     "no whole particle layer"),
    (["run", "sedov-2d", "--limiter", "4"], "need --block-steps"),
    (["run", "sedov-2d", "--no-wakeup"], "need --block-steps"),
    (["run", "sedov-2d", "--block-steps", "--limiter", "1"], "limiter"),
    (["run", "sedov-2d", "--block-steps", "--limiter", "x"], "limiter"),
    (["run", "sedov-2d", "--block-steps", "--limiter", "none"], "wake-up needs the limiter"),
    (["run", "sedov-2d", "--block-steps", "--max-depth", "0"], "max_depth"),
    (["exact", "sedov-3d", "--time", "0"], "t = 0"),
    (["stability", "--parts", "pairing"], "unknown part"),
])
def test_bad_input_is_one_line_exit_2(argv, fragment, capsys):
    with pytest.raises(SystemExit) as exc:
        raise SystemExit(main(argv + (["--no-snapshot"] if argv[0] == "run" else [])))
    assert exc.value.code == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    assert fragment in lines[0]
