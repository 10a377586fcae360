"""Studies: variants of missions in one workflow, jobs that agree shared, then compared."""

import json
import re
from html import escape
from pathlib import Path

import pytest
import yaml

from pipeline import config as config_mod
from pipeline import study
from pipeline.io import read_json, write_json

from .conftest import REPO, TINY


def _study(tmp_path, **spec):
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump({"study": "s", "missions": [str(TINY)], **spec}))
    return path


def test_a_grid_gives_every_combination_in_every_building(tmp_path):
    s = study.load_file(
        _study(
            tmp_path,
            world_seeds=[7, 8],
            grid={"dense.block_size": [3, 5], "dense.mode": ["hh", "sgbm"]},
        )
    )
    assert s.params == ("dense.block_size", "dense.mode")
    assert len(s.variants) == 8
    first = s.variants[0]
    assert first.run == "s-w7-00" and first.building == "tiny-w7"
    assert first.settings == {"dense.block_size": 3, "dense.mode": "hh"}
    assert [v.settings["dense.mode"] for v in s.variants[:4]] == ["hh", "sgbm", "hh", "sgbm"]
    last = s.variants[-1].effective
    assert last["run"] == "s-w8-03" and last["world"]["seed"] == 8
    assert last["dense"]["block_size"] == 5 and last["dense"]["mode"] == "sgbm"
    # everything else is the mission's own
    tiny = config_mod.validate(yaml.safe_load(TINY.read_text()))
    assert last["camera"] == tiny["camera"] and last["targets"] == tiny["targets"]


def test_named_variants_over_several_missions(tmp_path, monkeypatch):
    other = tmp_path / "other.yaml"
    other.write_text(yaml.safe_dump({**yaml.safe_load(TINY.read_text()), "run": "other"}))
    path = tmp_path / "s.yaml"
    path.write_text(
        yaml.safe_dump(
            {
                "study": "s",
                "missions": [str(TINY), str(other)],
                "variants": [{"name": "lost", "failures.robots": [{"robot": "r0", "time": 5}]}],
            }
        )
    )
    runs = [v.run for v in study.load_file(path).variants]
    assert runs == ["s-tiny-lost", "s-other-lost"]
    # a folder of missions is every mission in it (paths from the working directory)
    monkeypatch.chdir(REPO)
    stereo = study.load_file("configs/studies/stereo.yaml")
    worlds = sorted(str(p) for p in Path("configs/worlds").glob("*.yaml"))
    assert sorted({v.mission for v in stereo.variants}) == worlds
    assert len(stereo.variants) == len(worlds) * 15 and stereo.variants[0].settings == {}
    assert {v.run for v in stereo.variants} >= {"stereo-corridor_101-defaults"}


def test_every_shipped_study_loads(monkeypatch):
    """Each configs/studies file expands to variants, each a valid mission (loading
    validates every variant's config and refuses unknown keys)."""
    monkeypatch.chdir(REPO)
    for path in sorted(Path("configs/studies").glob("*.yaml")):
        assert study.load_file(str(path)).variants, path
    variants = study.load_file("configs/studies/speed.yaml").variants
    speed = {v.setting: v.settings for v in variants}
    assert speed["shipped"] == {} and speed["lr_check"]["dense.lr_max_diff"] == 1.0
    assert speed["before"] == {
        "render.max_depth": 4,
        "dense.lr_max_diff": 1.0,
        "calibrate.refine_stereo.lr_max_diff": 1.0,
    }


@pytest.mark.parametrize(
    "spec, message",
    [
        ({"grid": {"dense.block_sise": [3]}}, "dense.block_sise: no such config key"),
        ({"grid": {"dense.mode": ["bogus"]}}, "variant s-00: dense.mode"),
        ({"grid": {"dense.mode": []}}, "grid.dense.mode"),
        ({"missions": ["nowhere.yaml"]}, "missions: nowhere.yaml: no such file"),
        (
            {"grid": {"dense.mode": ["hh"]}, "variants": [{"dense.mode": "hh"}]},
            "give grid or variants, not both",
        ),
        ({"grid": {"run": ["a", "b"]}}, "run: a study does not set it"),
        ({"world_seeds": [1, 2], "grid": {"world.seed": [3]}}, "world.seed: set by world_seeds"),
        ({"variants": [{"name": "a"}, {"name": "a"}]}, "two settings named alike"),
        ({"colour": 1}, "Additional properties"),
    ],
)
def test_a_bad_study_is_refused_naming_what_is_wrong(tmp_path, spec, message):
    with pytest.raises(config_mod.ConfigError, match=message.replace(".", r"\.")):
        study.load_file(_study(tmp_path, **spec))


def test_a_mission_file_is_not_a_study_and_a_broken_mission_is_named(tmp_path):
    with pytest.raises(config_mod.ConfigError, match="not a study file"):
        study.load_file(TINY)
    broken = tmp_path / "broken.yaml"
    broken.write_text("run: [unclosed\n")
    with pytest.raises(config_mod.ConfigError, match="missions: .*broken.yaml: not YAML"):
        study.load_file(_study(tmp_path, missions=[str(broken)]))


def test_each_variant_records_its_value_of_every_varied_key(tmp_path):
    """Set, or the mission's own; a key without a schema default reads its typed default."""
    s = study.load_file(
        _study(tmp_path, variants=[{"name": "base"}, {"name": "oidn", "render.denoiser": "oidn"}])
    )
    record = study.variants_record(s, study.sources(s.runs, {}))
    values = [v["param_values"] for v in record["variants"]]
    assert values == [{"render.denoiser": "none"}, {"render.denoiser": "oidn"}]


READS = {
    "world": [],
    "plan": ["world"],
    "render": ["plan", "world"],
    "calibrate": ["render"],
    "dense": ["calibrate", "render"],
    "integrate": ["dense"],
}


def test_jobs_are_shared_where_their_sections_and_inputs_agree(tmp_path):
    runs = study.load_file(
        _study(tmp_path, world_seeds=[7, 8], grid={"integrate.visual": [True, False]})
    ).runs
    by_run = study.sources(runs, READS)
    a, b, c, d = runs  # seed 7: a, b; seed 8: c, d
    assert by_run[b] == {**{r: a for r in READS}, "integrate": b}  # its setting: its own
    assert by_run[c] == {r: c for r in READS}  # another building: nothing in common
    assert by_run[d]["dense"] == c
    # the calibration's refinement has a matcher of its own (calibrate.refine_stereo): a
    # dense setting renders and calibrates once
    runs = study.load_file(_study(tmp_path, grid={"dense.block_size": [5, 7]})).runs
    by_run = study.sources(runs, READS)
    a, b = runs
    assert [by_run[b][r] for r in READS] == [a, a, a, a, b, b]
    runs = study.load_file(
        _study(tmp_path, grid={"calibrate.refine_stereo.block_size": [5, 7]})
    ).runs
    by_run = study.sources(runs, READS)
    a, b = runs
    assert [by_run[b][r] for r in READS] == [a, a, a, b, b, b]


def test_a_study_runs_its_variants_in_one_workflow_sharing_what_agrees(auction_study):
    work, spec, page = auction_study
    results = work / "results"
    record = read_json(results / "tstudy" / "variants.json")
    lost = next(v for v in record["variants"] if v["setting"] == "1lost")
    # the failures are planned: the world is the only stage the two variants share
    assert set(lost["shared_from"]) == {"world"}  # its evaluation is its own
    assert set(lost["shared_from"].values()) == {"tstudy-0lost"}
    log = (results / "tstudy-1lost" / "logs" / "world.log").read_text()
    assert log == "shared: copied from run tstudy-0lost\n"
    for name in ("world.json", "mesh.ply", "textures"):
        a, b = (results / run / "world" / name for run in ("tstudy-0lost", "tstudy-1lost"))
        if a.is_dir():
            assert sorted(p.name for p in a.iterdir()) == sorted(p.name for p in b.iterdir())
        else:
            assert a.read_bytes() == b.read_bytes()
    plan = read_json(results / "tstudy-1lost" / "plan" / "plan.json")
    assert {r["id"]: r["failed_at"] for r in plan["robots"]}["r2"] == 20.0
    assert all(r["failed_at"] is None for r in plan["robots"] if r["id"] != "r2")
    metrics = read_json(results / "tstudy" / "metrics" / "study.json")
    assert [r["run"] for r in metrics["variants"]] == ["tstudy-0lost", "tstudy-1lost"]
    cost = metrics["cost"]
    assert cost["jobs"]["world"] == {"run": 1, "copied": 1}
    assert cost["jobs"]["plan"] == {"run": 2, "copied": 0}
    assert 0 < cost["job_seconds_run"] < cost["job_seconds_unshared"]
    table = metrics["by_parameter"]["failures.robots"]
    assert [g["settings"] for g in table.values()] == [["0lost"], ["1lost"]]
    done = {r["setting"]: r["values"]["tasks_done"] for r in metrics["variants"]}
    assert done == {"0lost": 1.0, "1lost": 1.0}  # the market re-bid r2's tasks
    assert metrics["best"]["tasks_done"]["tied"] == ["1lost"]
    html = page.read_text()
    for run in ("tstudy-0lost", "tstudy-1lost"):
        assert f'href="../{run}/index.html"' in html
        assert (work / "reports" / run / "index.html").is_file()
    assert "param_failures.robots.png" in html
    assert (page.parent / "param_failures.robots.png").stat().st_size > 0
    assert escape(json.dumps([{"robot": "r2", "time": 20.0}])) in html  # the setting's value
    # each variant's map against the whole building, one round each (neither explores)
    (building,) = metrics["exploration"].values()
    assert [len(v["rounds"]) for v in building] == [1, 1]
    assert all(0 < v["wall_completeness_10cm"] <= 1 and v["over_oracle"] is None for v in building)
    assert "exploration.png" in html and (page.parent / "exploration.png").stat().st_size > 0


def test_the_study_is_up_to_date_once_run(auction_study):
    """Nothing reruns: the shared jobs' copies, the variants' and the study's own jobs."""
    import subprocess
    import sys

    work, spec, _ = auction_study
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(REPO / "Snakefile")]
    cmd += ["--workflow-profile", str(REPO / "workflow" / "profiles" / "default")]
    cmd += ["--cores", "2", "--configfile", str(spec), "--dry-run", "--quiet", "rules"]
    proc = subprocess.run(cmd, cwd=work, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "Nothing to be done" in proc.stdout + proc.stderr


def test_the_cli_refuses_a_bad_study_before_running(in_tmp, capsys):
    from pipeline import cli

    bad = _study(in_tmp, grid={"dense.nope": [1]})
    assert cli.main(["study", "--config", str(bad)]) == 2
    assert "dense.nope: no such config key" in capsys.readouterr().err
    assert not (in_tmp / "results").exists()


def test_a_study_of_a_later_stage_shares_the_earlier_stages_jobs(tmp_path):
    """The workflow's own graph of the rules (not a hand-written one): a floor-plan
    setting's second variant copies the world and the plan (the checkpoint's stations
    are its source's), and the evaluations stay each variant's own."""
    import subprocess
    import sys

    spec = _study(tmp_path, grid={"floorplan.max_gap_m": [0.3, 0.5]})
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(REPO / "Snakefile")]
    cmd += ["--workflow-profile", str(REPO / "workflow" / "profiles" / "default")]
    cmd += ["--cores", "2", "--configfile", str(spec), "--dry-run"]
    proc = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    stats = dict(re.findall(r"^(\w+)\s+(\d+)$", proc.stdout, re.M))
    assert stats["world"] == stats["share_world"] == stats["plan"] == stats["share_plan"] == "1"
    assert stats["evaluate_world"] == stats["evaluate_plan"] == "2"
    assert "share_evaluate_world" not in stats


def test_exploring_variants_are_scored_over_the_oracle_planned_one(tmp_path):
    def variant(run, knowledge, rounds):
        (tmp_path / run / "metrics").mkdir(parents=True)
        rows = [
            {"round": k, "driven_m": d, "wall_completeness_10cm": c}
            for k, (d, c) in enumerate(rounds)
        ]
        write_json(
            tmp_path / run / "metrics" / "explore.json",
            {
                "status": "ok",
                "knowledge": knowledge,
                "rounds": rows,
                "stop": None,
                "wall_completeness_10cm": rows[-1]["wall_completeness_10cm"],
                "wall_f1_10cm": 0.9,
                "driven_m": rows[-1]["driven_m"],
            },
        )
        return {"run": run, "status": "ok", "building": "b", "setting": run}

    rows = [
        variant("oracle", "oracle", [(100.0, 0.8)]),
        variant("explore", "outline", [(120.0, 0.6), (150.0, 0.76)]),
    ]
    curves = study.exploration(tmp_path, rows)
    explore = next(v for v in curves["b"] if v["setting"] == "explore")
    assert explore["over_oracle"]["wall_completeness_10cm"] == pytest.approx(0.95)
    assert explore["over_oracle"]["driven_m"] == pytest.approx(1.5)
    study.draw_exploration(curves, tmp_path / "e.png")
    assert "/ oracle" in study.exploration_html(curves)
