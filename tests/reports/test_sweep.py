"""Sweeps: declaration (code and TOML), skip on re-run, SIGKILL resume, pool and Dask."""

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from reports import HydroverifyWarning
from reports.store.cases import CaseSpec
from reports.store.store import ResultStore
from reports.store.sweep import expand, load_toml, run_sweep

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
LOG_ENV = "HYDROVERIFY_FAKE_LOG"
PINNED_VERSION = "test-pinned"  # the kill test's two processes must agree on the keys


def fake_runner(config):
    """A cheap stand-in for a solver run: error 0.5 h^2, logs start and end."""
    log = os.environ.get(LOG_ENV)
    tag = f"{config['problem']}/{config['method']}/{config['resolution']}"
    if log:
        with open(log, "a") as fh:
            fh.write(f"start {tag} {os.getpid()}\n")
    time.sleep(float(os.environ.get("HYDROVERIFY_FAKE_SLEEP", "0")))
    h = 1.0 / config["resolution"]
    record = {"status": "ok" if config["method"] != "broken" else "nan",
              "wall_seconds": 1e-3 * config["resolution"], "h": h, "pid": os.getpid(),
              "errors": {"u": {"L1": 0.5 * h**2, "L2": 0.7 * h**2, "Linf": h**2}}}
    if log:
        with open(log, "a") as fh:
            fh.write(f"end {tag} {os.getpid()}\n")
    return {"record": record, "arrays": {}}


def _specs(n=6, methods=("a", "b")):
    return [CaseSpec("elliptic", "fake", m, 10 * (k + 1)) for m in methods for k in range(n)]


def test_expand_is_a_cartesian_product():
    specs = expand({"kind": "sph", "problems": ["sod", "toro-1"],
                    "formulations": ["density-energy", "pressure-entropy"],
                    "resolutions": [80, 160], "kernels": ["cubic-spline", "wendland-c2"]})
    assert len(specs) == 16 and len(set(specs)) == 16
    tol = expand({"kind": "elliptic", "problem": "laplace-box", "methods": ["cg"],
                  "resolutions": [65], "tolerances": [1e-4, 1e-8]})
    assert [s.tol for s in tol] == [1e-4, 1e-8] and tol[0].stop == "residual"
    with pytest.raises(ValueError, match="unknown sweep key"):
        expand({"kind": "sph", "problems": ["sod"], "methods": ["x"], "resolutions": [8],
                "resolution": 3})
    with pytest.raises(ValueError, match="needs 'resolutions'"):
        expand({"kind": "sph", "problems": ["sod"], "methods": ["x"]})
    with pytest.raises(ValueError, match="unknown case kind"):
        expand({"kind": "fluid", "problems": ["sod"], "methods": ["x"], "resolutions": [8]})


def test_load_toml(tmp_path):
    path = tmp_path / "sweep.toml"
    path.write_text(textwrap.dedent("""
        [[sweep]]
        kind = "sph"
        problems = ["sod"]
        formulations = ["density-energy"]
        resolutions = [80, 160]

        [[sweep]]
        kind = "elliptic"
        problems = ["laplace-box"]
        methods = ["cg", "multigrid"]
        resolutions = [33]
        tolerances = [1e-6]
    """))
    specs = load_toml(path)
    assert len(specs) == 4
    assert specs[0] == CaseSpec("sph", "sod", "density-energy", 80, kernel="cubic-spline")
    assert specs[-1].method == "multigrid" and specs[-1].tol == 1e-6
    path.write_text("[[sweep]\nkind=")
    with pytest.raises(ValueError, match="invalid TOML"):
        load_toml(path)


def test_rerun_skips_finished_cases(tmp_path, monkeypatch):
    log = tmp_path / "log.txt"
    monkeypatch.setenv(LOG_ENV, str(log))
    specs = _specs(3, methods=("a", "broken"))
    first = run_sweep(specs, tmp_path / "store", runner=fake_runner, workers=1, progress=False)
    assert len(first.ran) == 6 and len(first.failed) == 3 and not first.skipped
    starts = log.read_text().count("start")
    second = run_sweep(specs, tmp_path / "store", runner=fake_runner, workers=1,
                       progress=False)
    assert len(second.skipped) == 6 and not second.ran
    assert log.read_text().count("start") == starts
    cases, bad = ResultStore(tmp_path / "store").load_all()
    assert len(cases) == 6 and not bad
    assert {c.record["status"] for c in cases} == {"ok", "nan"}  # failures are stored too
    assert all(c.provenance["git_commit"] and c.provenance["machine"] for c in cases)


def test_corrupt_case_is_run_again(tmp_path):
    specs = _specs(2, methods=("a",))
    s = run_sweep(specs, tmp_path, runner=fake_runner, workers=1, progress=False)
    path = ResultStore(tmp_path).path(s.keys[specs[0]])
    path.write_bytes(path.read_bytes()[:100])
    with pytest.warns(HydroverifyWarning, match="corrupt or truncated"):
        again = run_sweep(specs, tmp_path, runner=fake_runner, workers=1, progress=False)
    assert again.corrupt == [(specs[0], str(path))] and again.ran == [specs[0]]
    assert ResultStore(tmp_path).has(s.keys[specs[0]])


def test_local_process_pool(tmp_path, monkeypatch):
    monkeypatch.setenv("HYDROVERIFY_FAKE_SLEEP", "0.3")  # so that both workers get cases
    specs = _specs(3)
    s = run_sweep(specs, tmp_path, runner=fake_runner, workers=2, progress=True)
    cases, _ = ResultStore(tmp_path).load_all()
    assert len(s.ran) == 6 and len(cases) == 6
    assert len({c.record["pid"] for c in cases}) == 2  # two worker processes did the work
    assert os.getpid() not in {c.record["pid"] for c in cases}


KILL_SCRIPT = """
import os, sys
sys.path[:0] = [{here!r}, {root!r}]
from test_sweep import fake_runner, _specs, PINNED_VERSION
import reports.store.sweep
reports.store.sweep.code_version = lambda: PINNED_VERSION
from reports.store.sweep import run_sweep
run_sweep(_specs(6), {store!r}, runner=fake_runner, workers=1, progress=False)
"""


def test_sigkill_mid_sweep_loses_nothing_and_resumes(tmp_path, monkeypatch):
    import reports.store.sweep

    monkeypatch.setattr(reports.store.sweep, "code_version", lambda: PINNED_VERSION)
    store_dir, log = tmp_path / "store", tmp_path / "log.txt"
    env = dict(os.environ, **{LOG_ENV: str(log), "HYDROVERIFY_FAKE_SLEEP": "0.4"})
    script = KILL_SCRIPT.format(here=str(HERE), root=str(ROOT), store=str(store_dir))
    proc = subprocess.Popen([sys.executable, "-c", script], env=env, start_new_session=True)
    cases_dir = store_dir / "cases"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if cases_dir.exists() and len(list(cases_dir.glob("*.h5"))) >= 3:
            break
        assert proc.poll() is None, "the sweep ended before it could be killed"
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)
    assert proc.returncode == -signal.SIGKILL
    before, bad = ResultStore(store_dir).load_all()
    assert not bad and 3 <= len(before) < 12
    finished = {(c.config["method"], c.config["resolution"]): c.record["pid"] for c in before}
    log_first = log.read_text()
    ends_first = [line.split()[1] for line in log_first.splitlines() if line.startswith("end")]
    # every case stored was finished, and at most one finished case was in flight
    assert len(ends_first) - len(before) in (0, 1)

    os.environ[LOG_ENV] = str(log)
    try:
        again = run_sweep(_specs(6), store_dir, runner=fake_runner, workers=1, progress=False)
    finally:
        del os.environ[LOG_ENV]
    rerun = [line.split()[1] for line in log.read_text()[len(log_first):].splitlines()
             if line.startswith("start")]
    assert len(again.skipped) == len(before) and len(again.ran) == 12 - len(before)
    assert not {f"fake/{m}/{n}" for m, n in finished} & set(rerun)  # nothing re-ran
    after, bad = ResultStore(store_dir).load_all()
    assert len(after) == 12 and not bad
    for c in after:  # the finished cases are the same files, from the killed run
        key = (c.config["method"], c.config["resolution"])
        if key in finished:
            assert c.record["pid"] == finished[key]


def test_dask_local_cluster(tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as cluster:
        s = run_sweep(_specs(2), tmp_path, runner=fake_runner,
                      scheduler=cluster.scheduler_address, progress=False)
    cases, _ = ResultStore(tmp_path).load_all()
    assert len(s.ran) == 4 and len(cases) == 4
    assert sorted(c.record["errors"]["u"]["L1"] for c in cases)[0] == pytest.approx(0.5 / 400)
    again = run_sweep(_specs(2), tmp_path, runner=fake_runner, scheduler="tcp://127.0.0.1:1",
                      progress=False)  # nothing to do: no connection is attempted
    assert len(again.skipped) == 4


def test_unreachable_scheduler_is_a_clear_error(tmp_path):
    pytest.importorskip("distributed")
    with pytest.raises(ValueError, match="cannot connect to the Dask scheduler"):
        run_sweep(_specs(1, methods=("a",)), tmp_path, runner=fake_runner,
                  scheduler="tcp://127.0.0.1:9", progress=False, connect_timeout=2)


def test_code_version_covers_every_source_path(monkeypatch):
    """The store key hashes SOURCE_PATHS; a path that no longer exists is an error."""
    import reports.store.cases as cases

    root = Path(cases.__file__).resolve().parents[2]
    assert all((root / p).exists() for p in cases.SOURCE_PATHS)
    assert cases.code_version().split("+src.")[1]
    monkeypatch.setattr(cases, "SOURCE_PATHS", cases.SOURCE_PATHS + ("reports/gone.py",))
    with pytest.raises(RuntimeError, match="reports/gone.py"):
        cases.code_version()
