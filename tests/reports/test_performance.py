"""The report's performance section: step-cost records, their JSON, the plot and table."""

from __future__ import annotations

import json

import pytest

from reports import performance as perf
from reports.render.performance import performance_section


def _record(n, threads, us):
    return perf.StepCost(2, "cubic-spline", 1.2, n, threads, 5, us, 1.5 * us, 20.0,
                         50.0 * us, 75.0 * us, 1, 24.0, 1.02, 0.5)


def test_records_round_trip_through_json_and_benchmark_json(tmp_path):
    records = [_record(4096, 1, 1.0), _record(4096, 2, 0.6)]
    path = tmp_path / "cost.json"
    perf.write_json(records, path)
    assert perf.read_json(path) == records
    bench = {"benchmarks": [{"extra_info": {**records[0].as_dict(), "other": 1}},
                            {"extra_info": {"threads": 1}}]}
    (tmp_path / "bench.json").write_text(json.dumps(bench))
    assert perf.read_json(tmp_path / "bench.json") == records[:1]


def test_performance_section_writes_plot_and_tables(tmp_path):
    records = [_record(n, t, 1.0 / t) for n in (4096, 16384) for t in (1, 2)]
    md = performance_section(records, tmp_path, "a test")
    assert "## Performance" in md and "performance-scaling.png" in md
    assert (tmp_path / "plots" / "performance-scaling.png").stat().st_size > 0
    for ext in ("md", "csv", "tex"):
        assert (tmp_path / "tables" / f"performance.{ext}").exists()
    assert md.count("| 2-d cubic-spline η=1.2 |") == 4


@pytest.mark.usefixtures("one_numba_thread")
def test_measure_reports_a_cost_per_particle_step():
    r = perf.measure(2, 16, steps=2)
    assert r.n == 256 and r.steps == 2 and r.threads == 1
    assert r.us_cpu > 0 and r.us_wall > 0 and 10 < r.neighbours < 40
    assert 1.0 <= r.h_evaluations < 3.0
