"""HDF5 snapshot writer: round trip, SWIFT layout, old layout, atomic replacement."""

import json
import os

import h5py
import numpy as np
import pytest

from reports.store import snapshot, swift_layout
from reports.store.snapshot import read_snapshot, write_snapshot


def _fields(n, dim, seed=0):
    rng = np.random.default_rng(seed)
    return dict(
        positions=rng.uniform(-1.0, 1.0, (n, dim)),
        velocities=rng.normal(size=(n, dim)),
        masses=rng.uniform(0.5, 1.5, n),
        h=rng.uniform(0.01, 0.1, n),
        density=rng.uniform(0.1, 2.0, n),
        internal_energy=rng.uniform(0.5, 3.0, n),
        pressure=rng.uniform(0.1, 1.0, n),
    )


def _write(path, n=37, dim=2, **overrides):
    kwargs = dict(
        _fields(n, dim), time=0.2, box_size=[2.0] * dim, dim=dim,
        scores={"errors": {"L1-density": 0.0031, "L1-pressure": float("nan")},
                "status": "ok", "steps": 412},
        config={"problem": "sod-2d", "resolution": 64, "kernel": "cubic-spline",
                "scheme": {"alpha": 1.0, "balsara": True, "eta": 1.2},
                "domain": [-0.5, 0.5], "note": None},
        versions={"hydroverify": "0.1.0", "numpy": np.__version__},
        source_hash="0.1.0+src.test",
    )
    kwargs.update(overrides)
    return write_snapshot(path, **kwargs), kwargs


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_round_trip(tmp_path, dim):
    path, kw = _write(tmp_path / "snap.hdf5", dim=dim, box_lo=[-1.0] * dim,
                      extra_datasets={"Extra": np.arange(37.0)})
    snap = read_snapshot(path)
    p = snap["particles"]
    assert snap["layout"] == "hydroverify-swift-1" and snap["dim"] == dim
    # coordinates come back in the problem's frame (the shift subtracted)
    np.testing.assert_allclose(p["Coordinates"], kw["positions"], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(p["Velocities"], kw["velocities"])
    for name, key in (("Masses", "masses"), ("SmoothingLengths", "h"),
                      ("Densities", "density"), ("InternalEnergies", "internal_energy"),
                      ("Pressures", "pressure")):
        np.testing.assert_array_equal(p[name], kw[key])
    np.testing.assert_array_equal(p["ParticleIDs"], np.arange(37))
    np.testing.assert_array_equal(p["Extra"], np.arange(37.0))
    assert "Entropies" not in p  # written only by formulations that evolve it
    assert snap["config"] == kw["config"]
    assert snap["versions"] == kw["versions"]
    assert snap["scores"]["errors"]["L1-density"] == 0.0031
    assert np.isnan(snap["scores"]["errors"]["L1-pressure"])
    assert snap["scores"]["status"] == "ok"
    assert snap["time"] == 0.2


def test_coordinates_in_box_with_shift_recorded(tmp_path):
    path, kw = _write(tmp_path / "s.hdf5", dim=1, box_size=[2.0], box_lo=[-1.0])
    with h5py.File(path, "r") as f:
        coords = f["PartType0/Coordinates"][()]
        vel = f["PartType0/Velocities"][()]
        header = dict(f["Header"].attrs)
    assert coords.shape == (37, 3) and vel.shape == (37, 3)
    np.testing.assert_array_equal(header["BoxSize"], [2.0, 2.0, 2.0])
    np.testing.assert_array_equal(header["Shift"], [1.0, 1.0, 1.0])  # padded: mid-plane
    np.testing.assert_allclose(coords[:, 0], kw["positions"][:, 0] + 1.0, atol=1e-15)
    assert np.all(coords >= 0) and np.all(coords < header["BoxSize"])
    assert np.all(coords[:, 1:] == 1.0) and np.all(vel[:, 1:] == 0.0)


def test_periodic_axes_wrap_and_open_axes_grow(tmp_path):
    pos = np.array([[-0.5, 0.0], [0.49999999999999994, -1e-17], [0.7, 0.5], [0.0, 0.25]])
    fields = dict(positions=pos, velocities=np.zeros((4, 2)), masses=np.ones(4),
                  h=np.ones(4), density=np.ones(4), internal_energy=np.ones(4),
                  pressure=np.ones(4))
    path, _ = _write(tmp_path / "s.hdf5", n=4, dim=2, **fields, box_size=[1.0, 0.5],
                     box_lo=[-0.5, 0.0], periodic=[False, True])
    with h5py.File(path, "r") as f:
        coords = f["PartType0/Coordinates"][()]
        box = f["Header"].attrs["BoxSize"]
    assert box[0] >= 1.2 and box[1] == 0.5  # open x grew to hold x = 0.7
    assert np.all(coords >= 0) and np.all(coords < box)
    assert coords[1, 1] == 0.0 and coords[2, 1] == 0.0  # -1e-17 and 0.5 wrap to 0


def test_swift_groups_and_unit_attributes(tmp_path):
    path, _ = _write(tmp_path / "s.hdf5", n=53, dim=2, gamma=1.4,
                     scheme={"formulation": "pressure-entropy", "kernel": "quintic",
                             "eta": 1.1, "alpha": 0.8, "beta": 2.0, "courant": 0.2},
                     entropy=np.ones(53), source_hash="0.1.0+src.abc")
    with h5py.File(path, "r") as f:
        assert {"Header", "Units", "InternalCodeUnits", "Cosmology", "Parameters",
                "Policy", "Code", "HydroScheme", "SubgridScheme", "PartType0"} <= set(f)
        header = dict(f["Header"].attrs)
        hydro = dict(f["HydroScheme"].attrs)
        code = dict(f["Code"].attrs)
        assert header["Code"] == b"SWIFT" and list(header["Dimension"]) == [3]
        assert list(header["NumPart_ThisFile"][:1]) == [53]
        assert f["Cosmology"].attrs["Cosmological run"][0] == 0
        assert int(f["Policy"].attrs["cosmological integration"]) == 0
        assert f["Parameters"].attrs["InitialConditions:periodic"] == b"0"
        for key in swift_layout.UNIT_KEYS:
            assert list(f["Units"].attrs[key]) == [1.0]
        rho = f["PartType0/Densities"].attrs
        assert (rho["U_M exponent"][0], rho["U_L exponent"][0]) == (1.0, -2.0)  # 2-d
        ent = f["PartType0/Entropies"].attrs
        assert ent["U_M exponent"][0] == pytest.approx(1 - 1.4)
        assert ent["U_L exponent"][0] == pytest.approx(2 - 2 + 2 * 1.4)
        assert f["PartType0/ParticleIDs"].dtype == np.uint64
    assert hydro["Formulation"] == b"pressure-entropy" and hydro["Kernel function"] == b"quintic"
    assert hydro["Kernel eta"][0] == 1.1 and hydro["Adiabatic index"][0] == 1.4
    assert hydro["Alpha viscosity"][0] == 0.8 and hydro["Beta viscosity"][0] == 2.0
    assert hydro["Dimension"][0] == 2 and hydro["Evolved thermodynamic variable"] == b"entropy"
    assert code["Code"] == b"hydroverify" and code["Source hash"] == b"0.1.0+src.abc"


def test_reads_the_old_gadget_layout(tmp_path):
    """Files written before the SWIFT layout still read, names mapped."""
    path = tmp_path / "old.hdf5"
    with h5py.File(path, "w") as f:
        h = f.create_group("Header")
        h.attrs.update({"Time": 0.2, "Dimension": 1, "BoxSize": 1.0,
                        "NumPart_ThisFile": np.array([3, 0, 0, 0, 0, 0], np.uint32),
                        "NumFilesPerSnapshot": 1, "Redshift": 0.0})
        g = f.create_group("PartType0")
        g["Coordinates"] = np.array([[-0.4, 0, 0], [0.0, 0, 0], [0.3, 0, 0]])
        g["Velocities"] = np.zeros((3, 3))
        for name, value in (("Masses", 1.0), ("SmoothingLength", 0.1), ("Density", 2.0),
                            ("InternalEnergy", 3.0), ("Pressure", 4.0)):
            g[name] = np.full(3, value)
        for name, value in (("Scores", {"status": "ok"}), ("Config", {"problem": "sod"}),
                            ("Versions", {})):
            f.create_group(name).attrs["json"] = json.dumps(value)
    snap = read_snapshot(path)
    assert snap["layout"] == "hydroverify-gadget" and snap["dim"] == 1
    np.testing.assert_array_equal(snap["particles"]["Coordinates"], [[-0.4], [0.0], [0.3]])
    assert snap["particles"]["Densities"][0] == 2.0
    assert snap["particles"]["SmoothingLengths"][0] == 0.1
    assert snap["config"] == {"problem": "sod"}


def test_flat_config_attributes_and_json(tmp_path):
    path, kw = _write(tmp_path / "s.hdf5")
    with h5py.File(path, "r") as f:
        cfg = f["Config"].attrs
        assert json.loads(cfg["json"]) == kw["config"]
        assert cfg["problem"] == "sod-2d" and cfg["resolution"] == 64
        assert cfg["scheme/alpha"] == 1.0 and bool(cfg["scheme/balsara"]) is True
        np.testing.assert_array_equal(cfg["domain"], [-0.5, 0.5])
        assert f["Scores"].attrs["errors/L1-density"] == 0.0031


def test_large_config_goes_to_dataset(tmp_path):
    big = {"table": list(range(20000)), "name": "x" * 70000}
    path, _ = _write(tmp_path / "s.hdf5", config=big)
    assert read_snapshot(path)["config"] == big


def test_given_ids_and_numpy_values_in_dicts(tmp_path):
    ids = np.arange(37, dtype=np.int64)[::-1] + 100
    path, _ = _write(tmp_path / "s.hdf5", ids=ids,
                     scores={"l1": np.float64(0.5), "profile": np.array([1.0, 2.0])})
    snap = read_snapshot(path)
    np.testing.assert_array_equal(snap["particles"]["ParticleIDs"], ids)
    assert snap["scores"] == {"l1": 0.5, "profile": [1.0, 2.0]}


def test_nan_fields_are_written(tmp_path):
    fields = _fields(5, 1)
    fields["density"][2] = np.nan
    fields["positions"][3, 0] = np.nan  # a blown-up run's state is still written
    path, _ = _write(tmp_path / "s.hdf5", n=5, dim=1, **fields)
    snap = read_snapshot(path)
    assert np.isnan(snap["particles"]["Densities"][2])
    assert np.isnan(snap["particles"]["Coordinates"][3, 0])


@pytest.mark.parametrize("override, match", [
    ({"dim": 4}, "dim"),
    ({"positions": np.zeros((37, 3))}, "positions"),
    ({"masses": np.ones(3)}, "Masses"),
    ({"periodic": [True]}, "periodic"),
    ({"box_lo": [0.0, np.nan]}, "box_lo"),
    ({"velocities": np.zeros((37, 1))}, "velocities"),
    ({"box_size": [1.0, -1.0]}, "box_size"),
    ({"ids": np.arange(36)}, "ids"),
    ({"config": {"f": object()}}, "config"),
    ({"scores": [1, 2]}, "scores"),
    ({"extra_datasets": {"Masses": np.ones(37)}}, "clashes"),
    ({"extra_datasets": {"A": np.ones(3)}}, "first axis"),
])
def test_invalid_input_raises_and_writes_nothing(tmp_path, override, match):
    with pytest.raises(ValueError, match=match):
        _write(tmp_path / "s.hdf5", **override)
    assert os.listdir(tmp_path) == []


def test_failure_mid_write_keeps_old_file_and_leaves_no_temporary(tmp_path, monkeypatch):
    target = tmp_path / "snap.hdf5"
    _write(target, scores={"generation": 1})
    before = target.read_bytes()

    calls = []
    real = snapshot._flatten

    def failing_flatten(tree, prefix=""):
        # Fail after the header and the particle datasets are already written.
        calls.append(prefix)
        raise OSError("simulated disk failure")
        yield from real(tree, prefix)  # pragma: no cover

    monkeypatch.setattr(snapshot, "_flatten", failing_flatten)
    with pytest.raises(OSError, match="simulated"):
        _write(target, scores={"generation": 2})
    assert calls, "the failure must happen inside the write"
    assert target.read_bytes() == before
    assert read_snapshot(target)["scores"] == {"generation": 1}
    assert sorted(os.listdir(tmp_path)) == ["snap.hdf5"]


def test_failure_on_unwritable_dataset_leaves_no_file(tmp_path):
    target = tmp_path / "new.hdf5"
    with pytest.raises(TypeError):  # h5py cannot store object arrays
        _write(target, extra_datasets={"Bad": np.array([object()] * 37, dtype=object)})
    assert os.listdir(tmp_path) == []


def test_replace_is_atomic_rename(tmp_path, monkeypatch):
    """The target only ever appears through os.replace of a complete temporary file."""
    target = tmp_path / "snap.hdf5"
    seen = []
    real_replace = os.replace

    def spy(src, dst):
        with h5py.File(src, "r") as f:  # the temporary is complete before the rename
            seen.append((os.path.dirname(src), int(f["Header"].attrs["NumPart_Total"][0])))
        assert not os.path.exists(dst)
        real_replace(src, dst)

    monkeypatch.setattr(snapshot.os, "replace", spy)
    _write(target)
    assert seen == [(str(tmp_path), 37)]
    assert os.listdir(tmp_path) == ["snap.hdf5"]
