"""Cooperative calibration of a rendered pair (the tiny mission's 160x120, 4 spp images)."""

import math

import cv2
import numpy as np

from pipeline import conventions as cv
from pipeline.calibrate.core import CalibParams, calibrate_pair
from pipeline.calibrate.gating import up_in_camera
from pipeline.io import read_json


def _rot_err_deg(Ra, Rb):
    return math.degrees(math.acos(np.clip((np.trace(Ra.T @ Rb) - 1) / 2, -1, 1)))


def test_gated_invariant_matching_recovers_the_relative_pose(tiny_run, tiny_cfg):
    sdir = tiny_run / tiny_cfg.renders_dir / "s00"
    cams = read_json(sdir / "cameras.json")
    K = np.array(cams["left"]["K"])
    gt = cv.relative_pose(
        np.array(cams["left"]["T_world_cam"]), np.array(cams["right"]["T_world_cam"])
    )
    Tl_prior = np.array(cams["left"]["T_world_cam_prior"])
    prior = cv.relative_pose(Tl_prior, np.array(cams["right"]["T_world_cam_prior"]))
    grey = [cv2.imread(str(sdir / f"{s}.png"), cv2.IMREAD_GRAYSCALE) for s in ("left", "right")]
    mount = (tiny_cfg.camera.mount_height, tiny_cfg.camera.pitch)
    res = calibrate_pair(
        *grey, K, prior, up_in_camera(Tl_prior), cams["prior_bounds"], mount, CalibParams()
    )
    assert res.status == "ok", res.reason
    assert _rot_err_deg(res.T_left_right[:3, :3], gt[:3, :3]) < 1.0
    t, t_gt = res.T_left_right[:3, 3], gt[:3, 3]
    assert math.degrees(math.acos(t @ t_gt / np.linalg.norm(t) / np.linalg.norm(t_gt))) < 2.0
    assert res.inliers.sum() >= 30


def test_a_textureless_pair_fails_with_a_reason(tiny_cfg):
    flat = np.full((120, 160), 128, np.uint8)
    K = cv.intrinsics_from_fov(160, 120, math.radians(60))
    T = cv.relative_pose(
        cv.robot_to_camera_pose(0, 0, 0, 0.4, 0.1), cv.robot_to_camera_pose(0, -1, 0, 0.4, 0.1)
    )
    res = calibrate_pair(
        flat,
        flat,
        K,
        T,
        np.array([0, -1.0, 0]),
        {"dtheta_max": 0.05, "dT_max": 0.2},
        (0.4, 0.1),
        CalibParams(),
    )
    assert res.status == "failed" and res.T_left_right is None
    assert "features" in res.reason or "matches" in res.reason
