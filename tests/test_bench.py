"""make bench: a run's stage times beside the previous record's; the market's objectives."""

import json

from bench import stage_times


def _bench(root, rule, seconds, station=None, rss="120.5"):
    folder = root / "results" / "r" / "benchmarks" / (rule if station else "")
    folder.mkdir(parents=True, exist_ok=True)
    name = f"{station}.tsv" if station else f"{rule}.tsv"
    (folder / name).write_text(
        "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"
        f"{seconds}\t0:00:01\t{rss}\t1\t1\t1\t0\t0\t50\t{seconds / 2}\n"
    )


def test_each_stage_sums_its_jobs_beside_the_previous_figure(in_tmp):
    _bench(in_tmp, "render", 10.0, "s00")
    _bench(in_tmp, "render", 14.0, "s01", rss="300")
    _bench(in_tmp, "world", 3.0, rss="-")
    previous = in_tmp / "stages.json"
    previous.write_text(
        json.dumps(
            {"schema": 1, "stages": {"commit": "abc", "stages": {"render": {"wall_s": 30.0}}}}
        )
    )
    rec = stage_times.measure("r", previous)
    render = rec["stages"]["render"]
    assert render == {"jobs": 2, "wall_s": 24.0, "cpu_s": 12.0, "max_rss_mb": 300.0}
    assert rec["stages"]["world"]["max_rss_mb"] == 0.0  # no memory figure: none
    assert rec["previous"]["commit"] == "abc"
    md = stage_times.table(rec)
    assert "| render | 2 | 24 | 30 | -6 s (-20%) | 12 | 300 |" in md
    assert "| world | 1 | 3 | – | – |" in md
    assert "previous" not in stage_times.measure("r", in_tmp / "none.json")


def test_the_market_benchmark_scores_every_objective_against_its_optimum(monkeypatch):
    from bench import market_bench

    monkeypatch.setattr(market_bench, "EXACT_SIZES", ((5, 2),))
    monkeypatch.setattr(market_bench, "EXACT_SEEDS", range(3))
    monkeypatch.setattr(market_bench, "NEAR_SIZES", ())
    rows = market_bench.objectives()
    assert [r["objective"] for r in rows] == ["distance", "makespan", "weighted"]
    for r in rows:
        assert r["reference"] == "exact" and r["seeds"] == 3
        assert 1.0 - 1e-9 <= r["market_over_reference_median"] <= r["market_over_reference_max"]
    table = market_bench.objectives_table(rows)
    assert table.count("| exact |") == 3
