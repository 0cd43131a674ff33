"""Benchmarks time one process at a time.

The suite's ``addopts`` distribute tests over every core (pytest-xdist); two
workers timing loops side by side on a 2-core machine would measure each
other, and pytest-benchmark refuses to time under xdist (it disables timing,
and exits with a usage error on ``--benchmark-only``). So whenever benchmarks
are enabled this switches the distribution off before xdist and
pytest-benchmark configure themselves (both are ``trylast``).
"""

import pytest


@pytest.hookimpl(tryfirst=True)
def pytest_configure(config):
    benchmarking = not config.getoption("benchmark_skip", True) or config.getoption(
        "benchmark_only", False)
    if benchmarking and getattr(config.option, "dist", "no") != "no":
        config.option.dist = "no"
        config.option.tx = []
        config.option.numprocesses = 0
