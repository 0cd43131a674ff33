"""``benchmarks/conftest.py`` times benchmarks in one process even though the
suite's ``addopts`` distribute tests over every core (pytest-xdist): without
it pytest-benchmark disables timing under xdist, and refuses
``--benchmark-only`` outright."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

CONFTEST = Path(__file__).resolve().parents[1] / "benchmarks" / "conftest.py"

BENCH = '''
def test_sum(benchmark):
    assert benchmark(sum, range(100)) == 4950
'''


def _run(tmp_path, with_conftest):
    if with_conftest:
        shutil.copy(CONFTEST, tmp_path / "conftest.py")
    (tmp_path / "test_bench.py").write_text(BENCH)
    # Not this suite's own worker variables: pytest-benchmark reads them.
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST_XDIST")}
    out = subprocess.run(
        [sys.executable, "-m", "pytest", str(tmp_path / "test_bench.py"), "-n", "2",
         "--benchmark-only", "-p", "no:cacheprovider", "-q", "--rootdir", str(tmp_path)],
        capture_output=True, text=True, cwd=tmp_path, env=env, timeout=120)
    return out.returncode, out.stdout + out.stderr


@pytest.mark.parametrize("with_conftest", [True, False])
def test_benchmarks_are_timed_only_with_the_conftest(tmp_path, with_conftest):
    rc, out = _run(tmp_path, with_conftest)
    # The control (no conftest) shows that the check can fail: under xdist
    # pytest-benchmark disables timing and exits 4 on --benchmark-only.
    assert (rc == 0) == with_conftest, out
    assert ("benchmark: 1 tests" in out) == with_conftest, out
    assert ("automatically disabled" in out) == (not with_conftest), out
