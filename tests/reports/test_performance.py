"""The report's performance section: step-cost records, their JSON, the plot and table."""

from __future__ import annotations

import json

import pytest

from reports import performance as perf
from reports.render.performance import performance_section


def _record(n, threads, us):
    return perf.StepCost(2, "cubic-spline", 1.2, n, threads, 5, us, 1.5 * us, 20.0,
                         50.0 * us, 75.0 * us, 1, 24.0, 1.02, 0.5, 2.0)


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


def _cost(n, threads, us_wall, ns_wall, load=0.5, cores=2.0):
    return perf.StepCost(2, "cubic-spline", 1.2, n, threads, 5, us_wall, us_wall, 20.0,
                         ns_wall, ns_wall, 1, 24.0, 1.02, load, cores)


def test_target_verdicts_judge_each_check_from_the_records():
    records = [_cost(4096, 1, 1.5, 30.0), _cost(65536, 1, 3.0, 60.0),
               _cost(65536, 2, 1.5, 30.0), _cost(4096, 2, 1.0, 20.0)]
    verdicts = {v["target"].split(": ", 1)[1]: v for v in perf.target_verdicts(records)}
    ns = verdicts["<= 40 ns per neighbour (serial, every N)"]
    assert (ns["verdict"], ns["value"]) == ("missed", 60.0)  # the worst N decides
    flat = verdicts["serial cost flat within 1.5x over N"]
    assert (flat["verdict"], flat["value"]) == ("missed", 2.0)
    speed = verdicts[">= 1.8x on two threads at N >= 64k"]
    assert (speed["verdict"], speed["value"]) == ("met", 2.0)  # 4096 is below 64k
    assert not any("note" in v for v in verdicts.values())


def test_target_verdicts_say_what_was_not_measured_and_under_load():
    records = [_cost(4096, 1, 1.0, 35.0, load=3.1), _cost(16384, 1, 1.2, 38.0),
               _cost(16384, 2, 0.7, 20.0)]
    verdicts = perf.target_verdicts(records)
    by = {v["target"].split(": ", 1)[1]: v for v in verdicts}
    assert by["<= 40 ns per neighbour (serial, every N)"]["verdict"] == "met"
    assert by["serial cost flat within 1.5x over N"]["verdict"] == "met"
    assert by[">= 1.8x on two threads at N >= 64k"]["verdict"] == "not measured"
    assert all(v["note"] == "measured under load" for v in verdicts)
    from reports.render.performance import targets_markdown

    md = targets_markdown(records)
    assert "**not measured**" in md and "load average above the cores" in md


def test_benchmark_json_without_cores_still_reads(tmp_path):
    old = _record(4096, 1, 1.0).as_dict()
    del old["cores"]
    (tmp_path / "bench.json").write_text(json.dumps({"benchmarks": [{"extra_info": old}]}))
    (r,) = perf.read_json(tmp_path / "bench.json")
    assert r.n == 4096 and r.cores != r.cores  # nan: not recorded
