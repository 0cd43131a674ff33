"""hydroverify score: our snapshots, SWIFT- and GADGET-2-style files, and bad input."""

import json

import h5py
import numpy as np
import pytest

from problems import get_problem
from reports.cli import main
from reports.runners.sph import run_case
from reports.score_file import RECORD_KEYS, score_snapshot
from reports.store.snapshot import read_snapshot


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs")
    return {name: run_case(name, "density-energy", res, t_end=t, snapshot_dir=out)
            for name, res, t in (("sod", 16, 0.05), ("kelvin-helmholtz", 8, 0.02))}


def test_our_snapshot_scores_as_the_run(runs, capsys):
    run = runs["sod"]
    rec = score_snapshot(run.snapshot)
    assert rec["problem"] == "sod" and rec["time"] == run.time_reached
    assert set(rec["errors"]) == set(run.errors)
    for field, value in run.errors.items():
        assert rec["errors"][field] == pytest.approx(value, rel=1e-12)
    assert main(["score", run.snapshot, "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert list(printed) == list(RECORD_KEYS)


def test_kh_snapshot_has_its_probe_scores(runs):
    run = runs["kelvin-helmholtz"]
    assert run.probes["amplitude"] > 0
    assert read_snapshot(run.snapshot)["scores"]["probes"] == run.probes
    rec = score_snapshot(run.snapshot)
    assert rec["errors"] == {}  # no exact solution: the probe is its score
    assert rec["probes"]["amplitude"] == pytest.approx(run.probes["amplitude"], rel=1e-12)


def _exact_tube(gamma, n=200, t=0.2):
    """The exact Sod solution on x in [-1, 1) (SWIFT's example box, centred)."""
    x = (np.arange(n) + 0.5) / n * 2.0 - 1.0
    ref = get_problem("sod").with_options(gamma=gamma).reference()(x[:, None], t)
    return x, ref


def _swift_sod(path, gamma=5 / 3, t=0.2):
    x, ref = _exact_tube(gamma, t=t)
    n = x.size
    with h5py.File(path, "w") as f:
        h = f.create_group("Header")
        h.attrs.update({"Code": np.bytes_(b"SWIFT"), "BoxSize": [2.0, 1.0, 1.0],
                        "Dimension": [1], "Time": [t], "Redshift": [0.0],
                        "NumPart_ThisFile": [n, 0, 0, 0, 0, 0, 0],
                        "NumFilesPerSnapshot": [1]})
        f.create_group("Policy")
        f.create_group("Cosmology").attrs["Cosmological run"] = [0]
        hs = f.create_group("HydroScheme")
        hs.attrs.update({"Adiabatic index": [gamma], "Dimension": [1]})
        g = f.create_group("PartType0")
        coords = np.zeros((n, 3))
        coords[:, 0] = x + 1.0  # SWIFT's file frame: [0, 2)
        g["Coordinates"] = coords
        vel = np.zeros((n, 3))
        vel[:, 0] = ref.velocity
        g["Velocities"] = vel
        g["Masses"] = np.full(n, 1.0)
        g["Densities"] = ref.density
        g["InternalEnergies"] = ref.internal_energy
        g["Pressures"] = ref.pressure
        g["SmoothingLengths"] = np.full(n, 0.02)
        g["ParticleIDs"] = np.arange(n)


def test_a_swift_sod_output_scores_with_shift_and_its_gamma(tmp_path):
    path = tmp_path / "sodShock_0001.hdf5"
    _swift_sod(path)
    with pytest.warns(UserWarning, match="gamma 1.66667 from the file"):
        rec = score_snapshot(path, "sod", shift=[-1.0])
    assert rec["layout"] == "swift" and rec["gamma"] == pytest.approx(5 / 3)
    assert rec["n_scored"] == 100  # the problem's domain [-0.5, 0.5): half the box
    assert max(rec["errors"].values()) < 1e-12  # exact samples: zero error
    with pytest.warns(UserWarning):
        unshifted = score_snapshot(path, "sod")
    assert unshifted["errors"]["density"] > 0.1
    wrong = score_snapshot(path, "sod", shift=[-1.0], gamma=1.4)
    assert wrong["errors"]["density"] > 1e-3  # a different reference


def _gadget(path, n=200, parts=1):
    x, ref = _exact_tube(1.4, n=n)
    chunks = np.array_split(np.arange(n), parts)
    for i, idx in enumerate(chunks):
        name = path if parts == 1 else path.with_name(f"snap_000.{i}.hdf5")
        with h5py.File(name, "w") as f:
            h = f.create_group("Header")
            h.attrs.update({"Time": 0.2, "BoxSize": 2.0, "Redshift": 0.0,
                            "NumPart_ThisFile": np.array([idx.size, 0, 0, 0, 0, 0]),
                            "NumFilesPerSnapshot": parts, "ThisFile": i,
                            "MassTable": np.array([0.01, 0, 0, 0, 0, 0])})
            g = f.create_group("PartType0")
            coords = np.zeros((idx.size, 3))
            coords[:, 0] = x[idx]
            g["Coordinates"] = coords
            vel = np.zeros((idx.size, 3))
            vel[:, 0] = ref.velocity[idx]
            g["Velocities"] = vel
            g["Density"] = ref.density[idx]
            g["InternalEnergy"] = ref.internal_energy[idx]
            g["SmoothingLength"] = np.full(idx.size, 0.02)
            g["ParticleIDs"] = idx


def test_a_gadget2_snapshot_without_pressure_or_masses(tmp_path):
    _gadget(tmp_path / "snap_000.hdf5")
    rec = score_snapshot(tmp_path / "snap_000.hdf5", "sod")
    assert rec["layout"] == "gadget" and rec["gamma"] == 1.4
    assert max(rec["errors"].values()) < 1e-12  # pressure from (gamma - 1) rho u
    _gadget(tmp_path / "multi.hdf5", parts=3)
    whole = score_snapshot(tmp_path / "snap_000.1.hdf5", "sod")  # any part reads all
    assert whole["n_particles"] == 200 and whole["errors"] == rec["errors"]


@pytest.mark.parametrize("mutate, argv, fragment", [
    (None, [], "does not say which problem"),
    (lambda f: f["PartType0"].__delitem__("Densities"), ["--problem", "sod"],
     "no Densities"),
    (lambda f: f["Cosmology"].attrs.__setitem__("Cosmological run", [1]),
     ["--problem", "sod"], "cosmological"),
    (None, ["--problem", "sod-2d"], "is 1-d"),
    (None, ["--problem", "laplace-box"], "not an SPH problem"),
    (None, ["--problem", "sod", "--shift", "1,2,3,4"], "--shift"),
    (None, ["--problem", "sod", "--gamma", "nan"], "--gamma"),
])
def test_bad_input_is_one_line_exit_2(tmp_path, capsys, mutate, argv, fragment):
    path = tmp_path / "s.hdf5"
    _swift_sod(path)
    if mutate is not None:
        with h5py.File(path, "r+") as f:
            mutate(f)
    assert main(["score", str(path), *argv]) == 2
    err = [line for line in capsys.readouterr().err.splitlines()
           if not line.startswith("hydroverify: warning")]
    assert len(err) == 1 and fragment in err[0], err
