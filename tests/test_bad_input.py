"""Bad input across the pipeline: clear errors, non-zero exits, no partial outputs,
and pairs that cannot be processed reported failed while the mission goes on."""

import numpy as np
import yaml

from pipeline import cli
from pipeline import config as config_mod
from pipeline.io import read_image, read_json, read_ply_points, read_ply_scalar, write_image

from .conftest import TINY, copy_run


def test_an_empty_station_list_is_named(in_tmp, capsys):
    cfg = yaml.safe_load(TINY.read_text())
    cfg["plan"]["stations"] = []
    (in_tmp / "c.yaml").write_text(yaml.safe_dump(cfg))
    assert cli.main(["world", "--config", str(in_tmp / "c.yaml")]) == 0
    assert cli.main(["plan", "--config", str(in_tmp / "c.yaml")]) == cli.EXIT_BAD_INPUT
    assert "plan.stations" in capsys.readouterr().err
    assert not (in_tmp / "results" / "tiny" / "plan").exists()


def test_a_corrupt_image_is_named_and_leaves_nothing(tiny_run, tmp_path, monkeypatch, capsys):
    copy_run(tiny_run, tmp_path)
    monkeypatch.chdir(tmp_path)
    bad = tmp_path / "renders" / "tiny" / "s00" / "left.png"
    bad.write_bytes(b"\x89PNG\r\n\x1a\n this is not an image")
    assert cli.main(["calibrate", "--config", str(TINY), "--station", "s00"]) == cli.EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "left.png" in err and "decode" in err
    assert not (tmp_path / "results" / "tiny" / "pairs" / "s00").exists()


def test_an_image_of_another_size_than_its_intrinsics_is_named(
    tiny_run, tmp_path, monkeypatch, capsys
):
    copy_run(tiny_run, tmp_path)
    monkeypatch.chdir(tmp_path)
    sdir, pdir = tmp_path / "renders/tiny/s00", tmp_path / "results/tiny/pairs/s00"
    good = read_image(sdir / "right.png")
    big = np.repeat(np.repeat(good, 2, axis=0), 2, axis=1)  # 320x240 against K for 160x120

    def fails(stage):
        assert cli.main([stage, "--config", str(TINY), "--station", "s00"]) == cli.EXIT_BAD_INPUT
        err = capsys.readouterr().err
        assert "right.png" in err and "320x240" in err and "160x120" in err, err

    write_image(sdir / "right.png", big)
    fails("calibrate")
    assert not pdir.exists()
    write_image(sdir / "right.png", good)  # calibrated on the right image, then swapped
    for stage in ("calibrate", "sparse"):
        assert cli.main([stage, "--config", str(TINY), "--station", "s00"]) == 0
    write_image(sdir / "right.png", big)
    fails("dense")
    assert not (pdir / "depth.npy").exists()


def test_the_mission_goes_on_past_a_pair_that_cannot_be_calibrated(tiny_run, tmp_path, monkeypatch):
    copy_run(tiny_run, tmp_path)
    monkeypatch.chdir(tmp_path)
    for side in ("left", "right"):  # s01 sees nothing but a flat grey
        write_image(
            tmp_path / "renders/tiny/s01" / f"{side}.png", np.full((120, 160, 3), 128, np.uint8)
        )
    ids = [st.id for st in config_mod.load(TINY).plan.stations]
    for stage in ("calibrate", "sparse", "dense"):
        for sid in ids:
            assert cli.main([stage, "--config", str(TINY), "--station", sid]) == 0
    run = tmp_path / "results" / "tiny"
    assert read_json(run / "pairs/s01/dense.json")["status"] == "failed"
    assert cli.main(["integrate", "--config", str(TINY)]) == 0
    assert cli.main(["floorplan", "--config", str(TINY)]) == 0
    info = read_json(run / "map" / "integrate.json")
    assert "s01" in info["stations_failed"] and "features" in info["stations_failed"]["s01"]
    views = read_json(run / "map" / "poses.json")["views"]
    assert not any(v.startswith("s01/") for v in views)
    calibrated = [s for s in ids if read_json(run / f"pairs/{s}/calib.json")["status"] == "ok"]
    assert len(calibrated) >= 2  # the others go on
    assert info["status"] == "ok"
    assert set(views) == {f"{s}/{side}" for s in calibrated for side in ("left", "right")}
    # each map point names the station whose cameras saw it: in front of its left camera
    station = read_ply_scalar(run / "map" / "global.ply", "station")
    points, _ = read_ply_points(run / "map" / "global.ply")
    used = info["stations_in_map"]
    assert len(station) == len(points) and set(np.unique(station)) == set(range(len(used)))
    for k, sid in enumerate(used):
        T = np.linalg.inv(np.array(views[f"{sid}/left"]))
        depth = points[station == k] @ T[2, :3] + T[2, 3]
        assert (depth > 0).mean() > 0.99
    for stage in ("integrate", "floorplan"):
        assert cli.main(["evaluate", "--config", str(TINY), "--stage", stage]) == 0


def test_a_pair_without_overlap_fails_with_its_reason(in_tmp):
    from pipeline import calibrate, plan, render, world
    from pipeline import config as config_mod

    cfg = yaml.safe_load(TINY.read_text())
    # the two robots stand side by side looking in opposite directions
    cfg["plan"]["stations"] = [
        {
            "id": "s00",
            "left": {"robot": "r0", "x": 1.4, "y": 2.9, "yaw_deg": 85},
            "right": {"robot": "r1", "x": 2.4, "y": 2.9, "yaw_deg": -95},
        }
    ]
    (in_tmp / "c.yaml").write_text(yaml.safe_dump(cfg))
    c = config_mod.load(in_tmp / "c.yaml")
    world.run(c)
    plan.run(c)
    render.run(c, "s00")
    calibrate.run(c, "s00")
    calib = read_json(c.pairs_dir / "s00" / "calib.json")
    assert calib["status"] == "failed" and calib["T_left_right"] is None
    assert calib["reason"]
