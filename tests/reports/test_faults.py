"""Store and sweep faults: transient errors, retries, strays, rescue, read-only stores,
and pool workers that must not outlive a killed parent."""

import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

import reports.store.cases as cases
from reports import HydroverifyWarning
from reports.store.cases import CaseSpec, run_case_config
from reports.store.store import ResultStore, StoreError
from reports.store.sweep import run_sweep

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
sys.path.insert(0, str(HERE))
from test_sweep import LOG_ENV, _specs, fake_runner  # noqa: E402


def _raising(exc):
    def runner(spec):
        raise exc
    return runner


@pytest.mark.parametrize("exc", [MemoryError(), OSError(28, "No space left on device")])
def test_transient_errors_are_not_cached(tmp_path, monkeypatch, exc):
    monkeypatch.setitem(cases.RUNNERS, "elliptic", _raising(exc))
    spec = CaseSpec("elliptic", "laplace-box", "cg", 9)
    with pytest.warns(HydroverifyWarning, match="not stored"):
        s = run_sweep([spec], tmp_path, workers=1, progress=False)
    assert [t[0] for t in s.transient] == [spec] and not s.ran
    assert ResultStore(tmp_path).keys() == []
    monkeypatch.setitem(cases.RUNNERS, "elliptic", lambda spec: {"record": {
        "status": "ok", "errors": {}}, "arrays": {}})
    again = run_sweep([spec], tmp_path, workers=1, progress=False)
    assert again.ran == [spec]  # computed now, since nothing was cached


def test_a_deterministic_error_is_cached_and_retry_failed_reruns_it(tmp_path, monkeypatch):
    monkeypatch.setitem(cases.RUNNERS, "elliptic", _raising(ZeroDivisionError("bug")))
    spec = CaseSpec("elliptic", "laplace-box", "cg", 9)
    first = run_sweep([spec], tmp_path, workers=1, progress=False)
    assert first.failed == [spec]
    assert ResultStore(tmp_path).get(first.keys[spec]).record["status"].startswith(
        "error: ZeroDivisionError")
    assert run_sweep([spec], tmp_path, workers=1, progress=False).skipped == [spec]
    monkeypatch.setitem(cases.RUNNERS, "elliptic", lambda spec: {"record": {
        "status": "ok", "errors": {}}, "arrays": {}})
    retried = run_sweep([spec], tmp_path, workers=1, progress=False, retry_failed=True)
    assert retried.retried == [spec] and retried.ran == [spec]
    assert ResultStore(tmp_path).get(first.keys[spec]).record["status"] == "ok"
    ok_again = run_sweep([spec], tmp_path, workers=1, progress=False, retry_failed=True)
    assert ok_again.skipped == [spec]  # an ok case is never re-run


def test_a_runner_that_raises_in_process_is_transient(tmp_path):
    specs = [CaseSpec("elliptic", "fake", "a", 10), CaseSpec("elliptic", "fake", "raise", 20)]
    with pytest.warns(HydroverifyWarning, match="failed transiently"):
        s = run_sweep(specs, tmp_path, runner=raising_runner, workers=1, progress=False)
    assert s.ran == [specs[0]] and [t[0] for t in s.transient] == [specs[1]]


def test_interrupt_propagates_and_keeps_the_finished_cases(tmp_path):
    calls = []

    def runner(config):
        calls.append(config["resolution"])
        if len(calls) == 3:
            raise KeyboardInterrupt
        return fake_runner(config)

    specs = _specs(4, methods=("a",))
    with pytest.raises(KeyboardInterrupt):
        run_sweep(specs, tmp_path, runner=runner, workers=1, progress=False)
    assert len(ResultStore(tmp_path).keys()) == 2  # the two finished before it


def test_stray_files_are_skipped_with_a_warning(tmp_path):
    s = run_sweep(_specs(2, methods=("a",)), tmp_path, runner=fake_runner, workers=1,
                  progress=False)
    cases_dir = tmp_path / "cases"
    (cases_dir / "backup.h5").write_bytes(b"x")
    (cases_dir / "notes.txt").write_text("mine")
    (cases_dir / "old").mkdir()
    store = ResultStore(tmp_path)
    with pytest.warns(HydroverifyWarning, match="not a case file") as caught:
        good, bad = store.load_all()
    assert len(caught) == 3 and len(good) == 2 and not bad
    again = run_sweep(_specs(2, methods=("a",)), store, runner=fake_runner, workers=1,
                      progress=False)
    assert sorted(again.keys.values()) == sorted(s.keys.values()) and len(again.skipped) == 2


@pytest.mark.slow  # spawns a pool (the in-process path is the same handler)
def test_a_runner_that_raises_in_a_pool_is_transient(tmp_path):
    specs = [CaseSpec("elliptic", "fake", "a", 10), CaseSpec("elliptic", "fake", "raise", 20)]
    with pytest.warns(HydroverifyWarning, match="failed transiently"):
        s = run_sweep(specs, tmp_path, runner=raising_runner, workers=2, progress=False)
    assert s.ran == [specs[0]] and [t[0] for t in s.transient] == [specs[1]]
    assert len(ResultStore(tmp_path).keys()) == 1


def raising_runner(config):
    """Module level, so that pool workers can import it."""
    if config["method"] == "raise":
        raise RuntimeError("the runner itself broke")
    return fake_runner(config)


def test_a_result_that_cannot_be_stored_is_rescued(tmp_path, monkeypatch):
    store = ResultStore(tmp_path / "store")
    monkeypatch.setattr(tempfile, "gettempdir", lambda: str(tmp_path / "tmp"))
    real_put = ResultStore.put

    def put(self, *args, **kwargs):
        if self.root == store.root:
            raise OSError(28, "No space left on device")
        return real_put(self, *args, **kwargs)

    monkeypatch.setattr(ResultStore, "put", put)
    with pytest.warns(HydroverifyWarning, match="hydroverify-rescue"):
        s = run_sweep(_specs(1, methods=("a",)), store, runner=fake_runner, workers=1,
                      progress=False)
    (spec, path), = s.rescued
    assert Path(path).is_file() and str(tmp_path / "tmp" / "hydroverify-rescue") in path
    assert ResultStore(tmp_path / "tmp" / "hydroverify-rescue").keys() == [s.keys[spec]]


def test_read_only_store_is_refused_up_front(tmp_path, monkeypatch):
    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    with pytest.raises(StoreError, match="not writable"):
        ResultStore(tmp_path / "store")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_read_only_folder_is_refused(tmp_path):
    (tmp_path / "store" / "cases").mkdir(parents=True)
    (tmp_path / "store" / "cases").chmod(0o555)
    try:
        with pytest.raises(StoreError, match="not writable"):
            ResultStore(tmp_path / "store")
    finally:
        (tmp_path / "store" / "cases").chmod(0o755)


PARENT = """
import sys
sys.path[:0] = [{here!r}, {root!r}]
from test_sweep import fake_runner, _specs
from reports.store.sweep import run_sweep
run_sweep(_specs(2), {store!r}, runner=fake_runner, workers=2, progress=False)
"""


def _children(pid: int) -> set[int]:
    out = set()
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as fh:
                    fields = fh.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.add(int(entry))
    return out


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not os.path.isdir("/proc"), reason="needs /proc")
def test_pool_workers_and_resource_tracker_exit_when_the_parent_is_killed(tmp_path):
    log = tmp_path / "log.txt"
    env = dict(os.environ, **{LOG_ENV: str(log), "HYDROVERIFY_FAKE_SLEEP": "60"})
    script = PARENT.format(here=str(HERE), root=str(ROOT), store=str(tmp_path / "store"))
    parent = subprocess.Popen([sys.executable, "-c", script], env=env)
    try:
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline:
            if log.exists() and log.read_text().count("start") >= 2:
                break
            assert parent.poll() is None, "the sweep ended early"
            time.sleep(0.05)
        children = _children(parent.pid)
        workers = {int(line.split()[-1]) for line in log.read_text().splitlines()}
        assert workers <= children and len(workers) == 2
        assert len(children) >= 3  # the two workers and the resource tracker
        parent.send_signal(signal.SIGKILL)
        parent.wait(timeout=10)
        deadline = time.monotonic() + 15
        while time.monotonic() < deadline and any(_alive(p) for p in children):
            time.sleep(0.1)
        assert not [p for p in children if _alive(p)], "processes outlived their parent"
    finally:
        if parent.poll() is None:
            parent.kill()
        for pid in _children(parent.pid):
            os.kill(pid, signal.SIGKILL)


def test_run_case_config_marks_only_environment_failures_transient(monkeypatch):
    monkeypatch.setitem(cases.RUNNERS, "elliptic", _raising(MemoryError()))
    out = run_case_config(CaseSpec("elliptic", "laplace-box", "cg", 9).config())
    assert out["transient"] and out["record"]["status"].startswith("error: MemoryError")
    monkeypatch.setitem(cases.RUNNERS, "elliptic", _raising(ValueError("bad")))
    out = run_case_config(CaseSpec("elliptic", "laplace-box", "cg", 9).config())
    assert "transient" not in out
