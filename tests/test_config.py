"""Schema validation: defaults, and errors that name the key."""

import dataclasses
import subprocess
import sys

import pytest
import yaml

from pipeline import config as config_mod
from pipeline.config import ConfigError

from .conftest import TINY


def _tiny():
    return yaml.safe_load(TINY.read_text())


def test_defaults_are_filled_from_the_schema():
    cfg = config_mod.from_dict({"run": "x"})
    assert cfg.world.num_rooms == 4
    assert cfg.camera.width == 640 and cfg.camera.hfov_deg == 60.0
    assert cfg.render.variant == "auto"
    assert cfg.plan.bound_sigma == 3.0


def test_shipped_configs_validate():
    for name in ("tiny", "default"):
        cfg = config_mod.load(config_mod.REPO_ROOT / "configs" / f"{name}.yaml")
        assert cfg.run == name


@pytest.mark.parametrize(
    "edit, key",
    [
        (lambda d: d["world"].update(num_rooms=0), "world.num_rooms"),
        (lambda d: d["camera"].update(width="wide"), "camera.width"),
        (lambda d: d["render"].update(spps=4), "render"),
        (lambda d: d["plan"]["stations"][0]["left"].pop("x"), "plan.stations[0].left"),
        (lambda d: d["world"].update(room_width=[5.0, 4.0]), "world.room_width"),
        (lambda d: d["world"].update(ceiling_height="high"), "world.ceiling_height"),
        (lambda d: d["world"].update(wall_thickness=[0.3, 0.1]), "world.wall_thickness"),
        (
            lambda d: d["world"].update(ceiling_height=[2.4, 4.0], door_height=[2.0, 2.4]),
            "world.door_height",
        ),
        (
            lambda d: d.update(
                world={"ceiling_height": [2.4, 3.0]}, floorplan={"band_m": [2.2, 2.5]}
            ),
            "floorplan.band_m",
        ),
        (lambda d: d.update(floorplan={"door_band_m": "automatic"}), "floorplan.door_band_m"),
        (lambda d: d["plan"].update(robots=[{"id": "r0", "x": 1.0}]), "plan.robots[0]"),
        (lambda d: d["world"].update(clutter_per_room=[3, 1]), "world.clutter_per_room"),
        (lambda d: d["plan"]["stations"][1].update(id="s00"), "plan.stations"),
        (lambda d: d.pop("run"), "<top level>"),
        (lambda d: d["plan"].update(objective="time"), "plan.objective"),
        (lambda d: d["plan"].update(makespan_weight=1.5), "plan.makespan_weight"),
        (
            lambda d: d.update(floorplan={"obstacle_band_m": [1.0, 0.5]}),
            "floorplan.obstacle_band_m",
        ),
        (lambda d: d.update(floorplan={"robot_radius_m": 0.3}), "floorplan.robot_radius_m"),
    ],
)
def test_schema_errors_name_the_key(edit, key):
    data = _tiny()
    edit(data)
    with pytest.raises(ConfigError) as err:
        config_mod.from_dict(data, "bad.yaml")
    assert f"bad.yaml: {key}" in str(err.value)


def test_unknown_key_is_named():
    data = _tiny()
    data["render"]["spps"] = 4
    with pytest.raises(ConfigError, match="spps"):
        config_mod.from_dict(data)


def test_cli_reports_a_bad_config_and_exits_non_zero(tmp_path):
    data = _tiny()
    data["world"]["num_rooms"] = -3
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(data))
    proc = subprocess.run(
        [sys.executable, "-m", "pipeline.cli", "world", "--config", str(bad)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert proc.returncode == 2
    assert "world.num_rooms" in proc.stderr and "minimum" in proc.stderr
    assert not (tmp_path / "results").exists()  # nothing written


def test_missing_config_file_is_named(tmp_path):
    with pytest.raises(ConfigError, match="nope.yaml: config file not found"):
        config_mod.load(tmp_path / "nope.yaml")


def test_the_old_sweep_section_is_refused_with_where_it_went(tmp_path):
    data = yaml.safe_load(TINY.read_text())
    data["sweep"] = {"failed_robots": [[]]}
    path = tmp_path / "old.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(config_mod.ConfigError, match="sweep: the failure sweep is a study now"):
        config_mod.load(path)


def test_a_moved_key_is_refused_with_where_it_went(tmp_path):
    data = yaml.safe_load(TINY.read_text())
    data["dense"] = {"require_refined_pose": False}
    with pytest.raises(ConfigError, match="dense.require_refined_pose: it is calibrate.require"):
        config_mod.from_dict(data, "old.yaml")


def test_the_refinement_matches_with_its_own_settings_not_the_dense_sections():
    """calibrate.refine_stereo: the dense matcher's keys and schema defaults (but its window,
    which stayed at 5 when dense's went to 7), whatever the mission's dense section says;
    only the matcher's keys, typed and checked like dense's."""
    cfg = config_mod.from_dict({"run": "t", "dense": {"block_size": 9, "mode": "sgbm"}})
    refine = cfg.calibrate.refine_stereo
    assert (refine.block_size, refine.mode) == (5, "hh")  # the schema's, not the mission's
    assert refine.interpolation == "linear" and refine.rectify_alpha == "auto"
    own = config_mod.from_dict(
        {"run": "t", "calibrate": {"refine_stereo": {"block_size": 3, "lr_max_diff": None}}}
    )
    assert own.calibrate.refine_stereo.block_size == 3 and own.dense.block_size == 7
    assert own.calibrate.refine_stereo.lr_max_diff is None and own.dense.lr_max_diff == 1.0
    for bad, message in (
        ({"block_size": "7"}, "calibrate.refine_stereo.block_size: '7' is not of type"),
        ({"stretch": []}, "'stretch' was unexpected"),  # a dense-stage key, not the matcher's
    ):
        with pytest.raises(ConfigError, match=message):
            config_mod.from_dict({"run": "t", "calibrate": {"refine_stereo": bad}})
    stage = config_mod.stage_config(config_mod.validate({"run": "t"}), "calibrate")
    assert "dense" not in stage and stage["calibrate"]["refine_stereo"]["mode"] == "hh"
    # the schema's list of the matcher's keys is the dataclass's, each one of dense's
    schema = config_mod.load_schema()["properties"]
    listed = schema["calibrate"]["properties"]["refine_stereo"]["properties"]
    fields = [f.name for f in dataclasses.fields(config_mod.MatcherConfig)]
    assert list(listed) == fields and set(fields) < set(schema["dense"]["properties"])
