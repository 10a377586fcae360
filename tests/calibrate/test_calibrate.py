"""Cooperative calibration of a rendered pair (the tiny mission's 160x120, 4 spp images)."""

import dataclasses
import math

import cv2
import numpy as np
import pytest

from pipeline import conventions as cv
from pipeline.calibrate import pose
from pipeline.calibrate.core import calibrate_pair
from pipeline.io import read_cameras
from pipeline.vision.floor import up_in_camera


def _rot_err_deg(Ra, Rb):
    return math.degrees(math.acos(np.clip((np.trace(Ra.T @ Rb) - 1) / 2, -1, 1)))


def test_gated_invariant_matching_recovers_the_relative_pose(tiny_run, tiny_cfg):
    sdir = tiny_run / tiny_cfg.renders_dir / "s00"
    cams = read_cameras(sdir, truth=True)
    K = np.array(cams["left"]["K"])
    gt = cv.relative_pose(
        np.array(cams["left"]["T_world_cam"]), np.array(cams["right"]["T_world_cam"])
    )
    Tl_prior = np.array(cams["left"]["T_world_cam_prior"])
    prior = cv.relative_pose(Tl_prior, np.array(cams["right"]["T_world_cam_prior"]))
    grey = [cv2.imread(str(sdir / f"{s}.png"), cv2.IMREAD_GRAYSCALE) for s in ("left", "right")]
    mount = pose.Mount(tiny_cfg.camera.mount_height, tiny_cfg.camera.pitch)
    res = calibrate_pair(
        *grey, K, prior, up_in_camera(Tl_prior), cams["prior_bounds"], mount, tiny_cfg.calibrate
    )
    assert res.status == "ok", res.reason
    # 160x120 px at 4 spp, and the renders' noise differs from run to run (Dr.Jit's LLVM
    # back end is not bit-reproducible): about 2 px of rotation. The default mission's
    # 640x480 renders reach 0.02 deg (README).
    assert _rot_err_deg(res.T_left_right[:3, :3], gt[:3, :3]) < 2.0
    t, t_gt = res.T_left_right[:3, 3], gt[:3, 3]
    assert math.degrees(math.acos(t @ t_gt / np.linalg.norm(t) / np.linalg.norm(t_gt))) < 3.0
    assert res.inliers.sum() >= 30
    # metric scale from the floor sweep, not the prior's baseline (0.1 % at 640x480, a few % here)
    assert res.extra["scale_source"] == "ground_plane"
    assert np.linalg.norm(t) == pytest.approx(np.linalg.norm(t_gt), rel=0.05)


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
        tiny_cfg.calibrate,
    )
    assert res.status == "failed" and res.T_left_right is None
    assert "features" in res.reason or "matches" in res.reason


def test_an_estimate_outside_the_prior_bounds_fails_the_pair(tiny_run, tiny_cfg):
    """A prior 10 degrees off the truth with 1 degree bounds: the pair fails instead of passing on.

    Without gating the matches see the true geometry, which the prior contradicts.
    """
    sdir = tiny_run / tiny_cfg.renders_dir / "s00"
    cams = read_cameras(sdir, truth=True)
    K = np.array(cams["left"]["K"])
    Tl = np.array(cams["left"]["T_world_cam"])
    Tr = np.array(cams["right"]["T_world_cam"])
    turn = np.eye(4)
    turn[:3, :3] = cv2.Rodrigues(up_in_camera(Tl) * math.radians(10))[0]
    prior = cv.relative_pose(Tl, Tr) @ turn
    grey = [cv2.imread(str(sdir / f"{s}.png"), cv2.IMREAD_GRAYSCALE) for s in ("left", "right")]
    mount = pose.Mount(tiny_cfg.camera.mount_height, tiny_cfg.camera.pitch)
    bounds = {"dtheta_max": math.radians(1.0), "dT_max": 0.05}
    params = dataclasses.replace(tiny_cfg.calibrate, gated=False, min_inliers=12)
    res = calibrate_pair(*grey, K, prior, up_in_camera(Tl), bounds, mount, params)
    assert res.status == "failed" and res.T_left_right is None
    assert "contradicts the prior" in res.reason
