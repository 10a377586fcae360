"""The evaluation missions' table: every mission's key scores, their median and worst."""

import json

import yaml

from pipeline import cli
from pipeline.worlds import COLUMNS

from .conftest import TINY


def _finished(root, run, rotation, wall_f1, ious):
    m = root / "results" / run / "metrics"
    m.mkdir(parents=True)
    metrics = {
        "plan": {
            "num_tasks_done": 10,
            "num_tasks_appeared": 10,
            "team_cost_m": 80.0,
            "makespan_s": 300.0,
        },
        "calibrate": {
            "num_ok": 9,
            "num_stations": 10,
            "rotation_error_deg_median": rotation,
            "direction_error_deg_median": 0.1,
            "scale_error_pct_median": 0.5,
            "floor_up_error_deg_median": 0.04,
        },
        "dense": {
            "completeness": 0.85,
            "completeness_all_pairs": 0.7,
            "rms_over_theory_trimmed_median": 0.9,
        },
        "integrate": {
            "ate_ratio": 0.2,
            "map_f1_10cm": 0.9,
            "map": {"tolerances": [{"tolerance_m": 0.1, "completeness": 0.92}]},
        },
        "floorplan": {
            "wall_f1_10cm": wall_f1,
            "room_mean_iou": sum(ious) / len(ious),
            "rooms": {
                "num_gt": len(ious),
                "rooms": [{"gt_room": f"room{k}", "iou": v} for k, v in enumerate(ious)],
            },
        },
        "summary": {"wall_clock_s": 600.0},
    }
    for stage, data in metrics.items():
        (m / f"{stage}.json").write_text(json.dumps({"schema": 1, **data}))


def _configs(root, runs):
    folder = root / "worlds_cfg"
    folder.mkdir()
    base = yaml.safe_load(TINY.read_text())
    for run in runs:
        (folder / f"{run}.yaml").write_text(yaml.safe_dump({**base, "run": run}))
    return folder


def test_the_table_gives_each_mission_then_the_median_and_the_worst(in_tmp):
    folder = _configs(in_tmp, ["a", "b", "c"])
    _finished(in_tmp, "a", 0.01, 0.90, [0.9, 0.9])
    _finished(in_tmp, "b", 0.08, 0.80, [0.9, 0.2])  # misses rotation, walls, a room
    _finished(in_tmp, "c", 0.03, 0.95, [0.95, 0.9])
    assert cli.main(["worlds", "--configs", str(folder), "--table-only"]) == 0
    table = json.loads((in_tmp / "results" / "worlds" / "table.json").read_text())
    assert [r["run"] for r in table["missions"]] == ["a", "b", "c"]
    agg = table["aggregate"]
    assert agg["rotation_deg"]["median"] == 0.03 and agg["rotation_deg"]["worst"] == 0.08
    assert agg["rotation_deg"]["worst_run"] == "b" and agg["rotation_deg"]["missed"] == ["b"]
    assert agg["wall_f1"]["worst"] == 0.80 and agg["wall_f1"]["missed"] == ["b"]
    assert agg["rooms_found"]["worst"] == 0.5 and agg["rooms_found"]["missed"] == ["b"]
    assert agg["calibrated"]["missed"] == []  # 0.9 meets >= 0.9
    # dense beside its pairs without depth: the share over every pair, no target
    assert agg["dense_all"]["median"] == 0.7 and agg["dense_all"]["missed"] == []
    assert {c["key"] for c in table["columns"]} == {c.key for c in COLUMNS}
    md = (in_tmp / "results" / "worlds" / "table.md").read_text()
    assert "| **median** |" in md and "| **worst** |" in md and "0.080 ✗" in md
    # under the table, each mission's misses, with why where its metrics say
    assert "- **b**: median rotation error (deg) 0.080; wall F1 at 10 cm 0.800" in md
    assert "- **a**" not in md
    page = (in_tmp / "reports" / "worlds" / "index.html").read_text()
    assert 'href="../b/index.html"' in page and 'class="miss"' in page


def test_a_planning_only_mission_has_plan_scores_and_no_others(in_tmp):
    from pipeline.worlds import mission_row

    m = in_tmp / "results" / "p" / "metrics"
    m.mkdir(parents=True)
    skipped = {"status": "skipped", "reason": "the plan has no stereo stations"}
    plan = {"num_tasks_done": 19, "num_tasks_appeared": 20, "team_cost_m": 57.7}
    for stage in ("calibrate", "dense", "integrate", "floorplan"):
        (m / f"{stage}.json").write_text(json.dumps({"schema": 1, **skipped}))
    (m / "plan.json").write_text(json.dumps({"schema": 1, **plan, "makespan_s": 146.0}))
    (m / "summary.json").write_text(json.dumps({"schema": 1, "wall_clock_s": 60.0}))
    values = mission_row(in_tmp / "results" / "p")["values"]
    assert values["tasks_done"] == 0.95
    assert values["driven_m"] == 57.7 and values["makespan_s"] == 146.0
    assert values["calibrated"] is None and values["ate_ratio"] is None
    assert values["wall_f1"] is None and values["rooms_found"] is None


def test_an_unfinished_mission_or_an_empty_folder_is_bad_input(in_tmp, capsys):
    folder = _configs(in_tmp, ["a", "b"])
    _finished(in_tmp, "a", 0.01, 0.9, [0.9])
    assert cli.main(["worlds", "--configs", str(folder), "--table-only"]) == 2
    assert "results/b/metrics/plan.json: not found" in capsys.readouterr().err
    assert not (in_tmp / "results" / "worlds").exists()
    empty = in_tmp / "none"
    empty.mkdir()
    assert cli.main(["worlds", "--configs", str(empty), "--table-only"]) == 2
    assert "no mission configs" in capsys.readouterr().err


def test_a_failed_mission_is_counted_and_the_others_still_run(in_tmp, monkeypatch, capsys):
    from pipeline import study

    folder = _configs(in_tmp, ["a", "b", "c"])
    ran = []

    def workflow(config, cores, what):
        run = yaml.safe_load(open(config))["run"]
        ran.append(run)
        if run == "b":
            raise RuntimeError(f"{what}: the workflow failed:\nError in rule dense:\n  jobid: 3\n")
        _finished(in_tmp, run, 0.01, 0.9, [0.9])

    monkeypatch.setattr(study, "find_snakefile", lambda what: in_tmp / "Snakefile")
    monkeypatch.setattr(study, "run_workflow", workflow)
    assert cli.main(["worlds", "--configs", str(folder)]) == 1
    assert ran == ["a", "b", "c"]
    assert "1 missions failed (b)" in capsys.readouterr().err
    table = json.loads((in_tmp / "results" / "worlds" / "table.json").read_text())
    b = table["missions"][1]
    assert b["status"] == "failed" and b["reason"] == "Error in rule dense"
    assert set(b["values"].values()) == {None}
    agg = table["aggregate"]["calibrated"]
    assert agg["no_value"] == ["b"] and agg["median"] == 0.9 and agg["missed"] == []
    md = (in_tmp / "results" / "worlds" / "table.md").read_text()
    assert "- **b**: the workflow failed: Error in rule dense." in md
