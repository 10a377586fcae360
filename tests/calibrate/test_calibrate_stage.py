"""The calibrate and sparse stages by hand, their failure modes, and the comparison methods."""

import json
import math
import shutil

import numpy as np
import pytest

from pipeline import cli
from pipeline import config as config_mod
from pipeline import conventions as cv
from pipeline.calibrate import pose, references
from pipeline.evaluate.calibrate import pose_errors
from pipeline.io import read_json, write_image

from ..conftest import TINY, copy_run
from .test_pose import K, _scene


def test_stages_write_the_contract_files(tiny_run, tmp_path, monkeypatch):
    copy_run(tiny_run, tmp_path)
    monkeypatch.chdir(tmp_path)
    assert cli.main(["calibrate", "--config", str(TINY), "--station", "s00"]) == 0
    assert cli.main(["sparse", "--config", str(TINY), "--station", "s00"]) == 0
    pdir = tmp_path / "results" / "tiny" / "pairs" / "s00"
    calib = read_json(pdir / "calib.json")
    assert calib["status"] == "ok" and calib["reason"] is None and calib["gated"] is True
    assert np.array(calib["T_left_right"]).shape == (4, 4)
    assert calib["scale_source"] in ("ground_plane", "prior")
    assert calib["num_candidates"] > calib["num_matches"] >= calib["num_inliers"] >= 30
    with np.load(pdir / "matches.npz") as z:
        assert z["matches"].shape == (calib["num_matches"], 2)
        assert z["inliers"].sum() == calib["num_inliers"]
    sparse = read_json(pdir / "sparse.json")
    assert sparse["status"] == "ok" and sparse["num_points"] > 0
    assert sparse["disparity_px"]["min"] <= sparse["disparity_px"]["max"]
    for name in ("features.png", "gating.png", "sparse.ply", "sparse_depth.png"):
        assert (pdir / name).is_file()


def test_a_textureless_station_fails_downstream_with_its_reason(tiny_run, tmp_path, monkeypatch):
    copy_run(tiny_run, tmp_path)
    monkeypatch.chdir(tmp_path)
    sdir = tmp_path / "renders" / "tiny" / "s01"
    for side in ("left", "right"):
        write_image(sdir / f"{side}.png", np.full((120, 160, 3), 128, np.uint8))
    assert cli.main(["calibrate", "--config", str(TINY), "--station", "s01"]) == 0
    assert cli.main(["sparse", "--config", str(TINY), "--station", "s01"]) == 0
    pdir = tmp_path / "results" / "tiny" / "pairs" / "s01"
    calib = read_json(pdir / "calib.json")
    assert calib["status"] == "failed" and calib["T_left_right"] is None
    assert "features" in calib["reason"]
    sparse = read_json(pdir / "sparse.json")
    assert sparse["status"] == "failed" and sparse["reason"].startswith("calibration failed")


def test_missing_renders_are_bad_input_and_leave_nothing(tiny_run, tmp_path, monkeypatch, capsys):
    copy_run(tiny_run, tmp_path)
    monkeypatch.chdir(tmp_path)
    shutil.rmtree(tmp_path / "renders" / "tiny" / "s00")
    assert cli.main(["calibrate", "--config", str(TINY), "--station", "s00"]) == 2
    assert "cameras.json" in capsys.readouterr().err
    assert not (tmp_path / "results" / "tiny" / "pairs" / "s00").exists()
    assert cli.main(["sparse", "--config", str(TINY), "--station", "s00"]) == 2


@pytest.mark.parametrize("method", [references.opencv_sift, references.pycolmap_sift])
def test_comparison_methods_recover_a_known_pose(method):
    rng = np.random.default_rng(4)
    T_lr, _, ml, mr, _, bad = _scene(rng, noise_px=0.3)
    m = np.arange(len(ml))
    grey = np.zeros((480, 640), np.uint8)  # only its size is used with given matches
    res = method(grey, grey, K, T_lr, sift=(ml, mr, np.c_[m, m]))
    assert res.status == "ok", res.reason
    err = pose_errors(res.T_left_right, T_lr)
    assert err["rotation_error_deg"] < 0.3 and err["direction_error_deg"] < 2.0
    assert err["scale_error_pct"] < 1e-6  # scale from the (here exact) prior
    assert res.inliers[~bad].mean() > 0.9 and res.inliers[bad].mean() < 0.1


def test_pose_errors_of_a_known_perturbation():
    T = pose.planar_relative_pose(0.0, -1.0, 0.0, 0.4, 0.0)
    turn = np.eye(4)
    turn[:3, :3] = cv.robot_to_camera_pose(0, 0, math.radians(2), 0, 0)[:3, :3] @ np.linalg.inv(
        cv.robot_to_camera_pose(0, 0, 0, 0, 0)[:3, :3]
    )
    T2 = T.copy()
    T2[:3, :3] = T[:3, :3] @ turn[:3, :3]
    T2[:3, 3] *= 1.1
    err = pose_errors(T2, T)
    assert err["rotation_error_deg"] == pytest.approx(2.0, abs=1e-9)
    assert err["direction_error_deg"] == pytest.approx(0.0, abs=1e-6)
    assert err["scale_error_pct"] == pytest.approx(10.0)


def test_the_ungated_comparison_reuses_the_stage_features_to_the_same_result(
    tiny_run, tmp_path, monkeypatch
):
    from pipeline.calibrate import load_pair
    from pipeline.calibrate.compare import run_method, stored_features

    copy_run(tiny_run, tmp_path)
    monkeypatch.chdir(tmp_path)
    cfg = config_mod.load(TINY)
    assert cli.main(["calibrate", "--config", str(TINY), "--station", "s00"]) == 0
    features, seconds = stored_features(cfg.pairs_dir / "s00")
    assert features is not None and seconds > 0
    pair = load_pair(cfg, "s00")
    fresh, reused = (
        run_method("ungated", cfg, pair),
        run_method("ungated", cfg, pair, None, features),
    )
    assert fresh.status == reused.status and len(fresh.matches) == len(reused.matches)
    if fresh.status == "ok":
        assert np.allclose(fresh.T_left_right, reused.T_left_right, atol=1e-9)


def test_the_five_point_row_takes_the_stage_matches_and_the_prior_baseline():
    from pipeline.calibrate.compare import five_point
    from pipeline.calibrate.core import CalibResult

    rng = np.random.default_rng(5)
    T_lr, _, ml, mr, _, bad = _scene(rng, noise_px=0.3)
    m = np.arange(len(ml))
    stage = CalibResult("ok", None, T_lr, (ml, mr), np.c_[m, m], np.ones(len(m), bool), len(m))
    prior = T_lr.copy()
    prior[:3, 3] *= 1.03  # the robots believe a 3 % longer baseline
    res = five_point(stage, K, prior, config_mod.from_dict({"run": "t"}).calibrate)
    assert res.status == "ok" and res.extra["scale_source"] == "prior"
    err = pose_errors(res.T_left_right, T_lr)
    assert err["rotation_error_deg"] < 0.3 and err["direction_error_deg"] < 2.0
    assert err["scale_error_pct"] == pytest.approx(3.0, abs=1e-6)
    assert res.inliers[bad].mean() < 0.1


def test_methods_are_also_compared_on_the_pairs_all_of_them_calibrated():
    from pipeline.evaluate.calibrate import common_pairs, summarise

    def ok(rot):
        return {
            "status": "ok",
            "rotation_error_deg": rot,
            "direction_error_deg": rot,
            "scale_error_pct": rot,
        }

    failed = {"status": "failed"}
    stations = [  # ours refuses s1, which the baseline gets badly wrong
        {"id": "s0", "methods": {"colony": ok(0.01), "opencv_sift": ok(0.2)}},
        {"id": "s1", "methods": {"colony": failed, "opencv_sift": ok(5.0)}},
        {"id": "s2", "methods": {"colony": ok(0.03), "opencv_sift": failed}},
    ]
    assert common_pairs(stations) == ["s0"]
    summary = summarise(stations)
    assert summary["opencv_sift"]["ok"] == 2
    assert summary["opencv_sift"]["rotation_error_deg_median"] == pytest.approx(2.6)
    assert summary["opencv_sift"]["rotation_error_deg_common_median"] == pytest.approx(0.2)
    assert summary["colony"]["rotation_error_deg_common_median"] == pytest.approx(0.01)


TILTED_STATION = "s00"


def test_cameras_tilted_off_their_mounts_are_calibrated_in_full(tiny_run, tmp_path, monkeypatch):
    """Mount errors and an uneven floor on the tiny mission's first station: the estimate
    follows the tilted cameras. Its 160x120 views show too little floor to fit it (the
    default mission's do: docs/results.md), so the nominal floor is kept, with the reason."""
    import json

    import yaml

    from pipeline.evaluate.calibrate import floor_metrics

    copy_run(tiny_run, tmp_path)
    monkeypatch.chdir(tmp_path)
    cfg = yaml.safe_load(TINY.read_text())
    cfg["camera"]["mount_error"] = {
        "height_std_m": 0.003,
        "pitch_std_deg": 0.5,
        "roll_std_deg": 0.5,
    }
    path = tmp_path / "tilted.yaml"
    path.write_text(yaml.safe_dump(cfg))
    world = tmp_path / "results" / "tiny" / "world" / "world.json"
    world.write_text(json.dumps({**json.loads(world.read_text()), "floor_tilt_std_deg": 0.3}))
    for stage in ("plan", "render", "calibrate"):
        args = [stage, "--config", str(path)] + (
            ["--station", TILTED_STATION] if stage != "plan" else []
        )
        assert cli.main(args) == 0
    bounds = read_json(tmp_path / "results" / "tiny" / "plan" / "stations.json")["stations"][0][
        "prior_bounds"
    ]
    assert bounds["tilt_max"] > 0 and bounds["dz_max"] > 0
    calib = read_json(tmp_path / "results" / "tiny" / "pairs" / TILTED_STATION / "calib.json")
    gt = read_json(tmp_path / "renders" / "tiny" / TILTED_STATION / "cameras_gt.json")
    cams = read_json(tmp_path / "renders" / "tiny" / TILTED_STATION / "cameras.json")
    T_l, T_r = (np.array(gt[s]["T_world_cam"]) for s in ("left", "right"))
    assert calib["status"] == "ok", calib["reason"]
    err = pose_errors(np.array(calib["T_left_right"]), cv.relative_pose(T_l, T_r))
    # the tiny mission's own targets (160x120 images, 4 spp)
    assert err["rotation_error_deg"] < 0.5 and err["direction_error_deg"] < 1.0, err
    floor = floor_metrics(calib, T_l, np.array(cams["left"]["T_world_cam_prior"]))
    assert floor["source"] == "mount" and floor["nominal_up_error_deg"] > 0.1
    assert "patches" in calib["floor_plane"]["reason"]


def test_a_pair_opencvs_defaults_cannot_match_is_a_counted_failure(tiny_run, tmp_path, monkeypatch):
    """The OpenCV SGBM comparison on a search range wider than the image allows (a wide
    baseline at 160 px): OpenCV refuses it, so the comparison says so and gives no depth
    (counted missing), where it used to stop the workflow."""
    copy_run(tiny_run, tmp_path)
    monkeypatch.chdir(tmp_path)
    assert cli.main(["calibrate", "--config", str(TINY), "--station", "s00"]) == 0
    assert cli.main(["sparse", "--config", str(TINY), "--station", "s00"]) == 0
    assert cli.main(["dense", "--config", str(TINY), "--station", "s00"]) == 0
    pdir = tmp_path / "results" / "tiny" / "pairs" / "s00"
    info = read_json(pdir / "dense.json")
    assert info["status"] == "ok"
    info["disparity_range_px"] = {"min": -32, "num": 192}  # past the 160 px image
    (pdir / "dense.json").write_text(json.dumps(info))
    assert cli.main(["compare", "--stage", "dense", "--config", str(TINY), "--station", "s00"]) == 0
    rec = read_json(pdir / "compare_dense.json")
    assert rec["status"] == "failed" and "OpenCV's SGBM refused the pair" in rec["reason"]
    with np.load(pdir / "compare_dense.npz") as z:
        assert z["depth"].shape == (120, 160) and not z["depth"].any()
