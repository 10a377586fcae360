"""The failure sweep: variants of a mission losing robots, run and compared."""

import pytest
import yaml

from pipeline import config as config_mod
from pipeline import sweep
from pipeline.io import read_json

from .conftest import REPO


def test_the_failures_config_makes_one_valid_variant_per_entry(tmp_path):
    cfg = config_mod.load(REPO / "configs" / "failures.yaml")
    variants = sweep.variant_configs(cfg)
    assert [n for n, _ in variants] == ["failures-0failed", "failures-1failed", "failures-2failed"]
    for (name, data), robots in zip(variants, cfg.sweep.failed_robots, strict=True):
        assert "sweep" not in data
        assert [f["robot"] for f in data["failures"]["robots"]] == list(robots)
        assert data["failures"]["cameras"] == [
            dict(c)
            for c in yaml.safe_load((REPO / "configs" / "failures.yaml").read_text())["failures"][
                "cameras"
            ]
        ]
        (tmp_path / f"{name}.yaml").write_text(yaml.safe_dump(data))
        config_mod.load(tmp_path / f"{name}.yaml")


def test_a_sweep_without_variants_is_named():
    cfg = config_mod.load(REPO / "configs" / "tiny_auction.yaml")
    with pytest.raises(config_mod.ConfigError, match="sweep.failed_robots"):
        sweep.variant_configs(cfg)


def test_a_small_sweep_runs_every_variant_and_draws_the_curve(auction_sweep):
    work, page = auction_sweep
    rows = read_json(work / "results" / "tsweep" / "metrics" / "sweep.json")["variants"]
    assert [r["num_failed"] for r in rows] == [0, 1]
    for r in rows:
        assert (work / "reports" / r["run"] / "index.html").is_file()
        assert 0 <= r["map_completeness_10cm"] <= 1 and r["tasks_done"] == r["tasks"]
    plan = read_json(work / "results" / "tsweep-1failed" / "plan" / "plan.json")
    assert {r["id"]: r["failed_at"] for r in plan["robots"]}["r2"] == 20.0
    assert all(r["failed_at"] is None for r in plan["robots"] if r["id"] != "r2")
    html = page.read_text()
    assert "sweep.png" in html and (page.parent / "sweep.png").is_file()
    assert 'href="../tsweep-1failed/index.html"' in html
