"""The real readers on real run snapshots: swiftsimio, yt (SWIFT frontend) and pynbody.

Each snapshot kind (1-d, 2-d and 3-d Sod, periodic 2-d Kelvin-Helmholtz)
must load with no extra arguments, with the densities, times and
positions of the run (positions through the recorded ``Header/Shift``)
and every particle inside the domain the reader reports.
"""

import numpy as np
import pytest

from problems import get_problem
from reports.runners.sph import run_scene, scheme_for
from reports.store.snapshot import read_snapshot, write_run_snapshot

# kind -> (problem, formulation, resolution, t_end): small and short.
KINDS = {
    "1d": ("sod", "density-entropy", 16, 0.02),
    "2d": ("sod-2d", "pressure-energy", 8, 0.01),
    "3d": ("sod-3d", "density-energy", 8, 0.004),
    "kh": ("kelvin-helmholtz", "pressure-entropy", 8, 0.02),
}
YT_NUMPY_BUG = np.lib.NumpyVersion(np.__version__) >= "2.4.0"
"""yt 4.4's SWIFT frontend calls float() on SWIFT's length-1 attribute arrays
(Units, Header/Time, Header/Dimension), which numpy >= 2.4 refuses with a
TypeError; it fails the same way on SWIFT's own snapshots."""


@pytest.fixture(scope="module")
def snapshots(tmp_path_factory):
    out = tmp_path_factory.mktemp("snapshots")
    made = {}
    for kind, (name, formulation, resolution, t_end) in KINDS.items():
        problem = get_problem(name).with_t_end(t_end)
        scheme = scheme_for(problem, formulation, "cubic-spline")
        run = run_scene(problem, scheme, resolution)
        assert run.status == "ok", (kind, run.status)
        record = {"problem": name, "formulation": formulation, "kernel": "cubic-spline",
                  "resolution": resolution, "scheme": scheme.as_dict(), "t_end": t_end,
                  "status": run.status}
        path = write_run_snapshot(out, problem, run, record, {"hydroverify": "test"})
        sim = run.sim
        made[kind] = {"path": path, "rho": sim.rho.copy(), "pos": sim.positions().copy(),
                      "time": sim.time, "dim": sim.dim,
                      "shift": read_snapshot(path)["shift"],
                      "entropy": sim.e.copy() if sim.evolve_entropy else None}
    return made


def _check(snap, rho, ids, coords, lo, hi, time):
    order = np.argsort(ids)
    np.testing.assert_array_equal(np.asarray(rho)[order], snap["rho"])
    coords = np.asarray(coords)[order]
    assert np.all(coords >= lo) and np.all(coords < hi), "a particle is outside the domain"
    dim = snap["dim"]
    np.testing.assert_allclose(coords[:, :dim] - snap["shift"][:dim], snap["pos"],
                               rtol=0, atol=1e-12)
    assert float(time) == pytest.approx(snap["time"], rel=1e-15)


@pytest.mark.parametrize("kind", list(KINDS))
def test_swiftsimio_reads_every_kind(snapshots, kind):
    sw = pytest.importorskip("swiftsimio")
    snap = snapshots[kind]
    data = sw.load(snap["path"])
    gas = data.gas
    assert str(gas.densities.units).startswith("g")  # every unit is 1 in cgs
    box = np.asarray(data.metadata.boxsize.value)
    _check(snap, gas.densities.value, gas.particle_ids.value, gas.coordinates.value,
           np.zeros(3), box, data.metadata.time.value)
    assert int(data.metadata.hydro_scheme["Dimension"][0]) == snap["dim"]
    assert data.metadata.cosmology is None
    if snap["entropy"] is not None:  # the evolved entropy, as evolved
        order = np.argsort(gas.particle_ids.value)
        np.testing.assert_array_equal(gas.entropies.value[order], snap["entropy"])


@pytest.mark.parametrize("kind", list(KINDS))
@pytest.mark.xfail(YT_NUMPY_BUG, raises=TypeError, strict=True,
                   reason="yt 4.4's SWIFT frontend float()s length-1 arrays: numpy >= 2.4 "
                          "refuses (SWIFT's own snapshots fail the same way)")
def test_yt_swift_frontend_reads_every_kind(snapshots, kind):
    yt = pytest.importorskip("yt")
    yt.set_log_level(50)
    snap = snapshots[kind]
    ds = yt.load(snap["path"])
    assert type(ds).__name__ == "SwiftDataset"
    assert ds.cosmological_simulation == 0
    assert all(ds.periodicity) == (kind == "kh")
    ad = ds.all_data()
    rho = ad["gas", "density"]
    assert str(rho.units) == "g/cm**3"  # code units are 1 g, 1 cm, 1 s
    _check(snap, rho.d, ad["PartType0", "ParticleIDs"].d, ad["PartType0", "Coordinates"].d,
           ds.domain_left_edge.d, ds.domain_right_edge.d, ds.current_time.d)


@pytest.mark.parametrize("kind", list(KINDS))
def test_pynbody_reads_every_kind(snapshots, kind):
    pynbody = pytest.importorskip("pynbody")
    snap = snapshots[kind]
    sim = pynbody.load(snap["path"])
    assert type(sim).__name__ == "SwiftSnap"
    gas = sim.gas
    box = np.asarray(read_snapshot(snap["path"])["box"])  # pynbody reports none here
    _check(snap, gas["rho"], gas["iord"], gas["pos"], np.zeros(3), box,
           sim.properties["time"].in_units("s"))
