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


def _tiny_pair(tiny_run, tiny_cfg):
    """The tiny mission's s00: the arguments of `calibrate_pair` before ``params``, and GT."""
    sdir = tiny_run / tiny_cfg.renders_dir / "s00"
    cams = read_cameras(sdir, truth=True)
    gt = cv.relative_pose(
        np.array(cams["left"]["T_world_cam"]), np.array(cams["right"]["T_world_cam"])
    )
    Tl_prior = np.array(cams["left"]["T_world_cam_prior"])
    prior = cv.relative_pose(Tl_prior, np.array(cams["right"]["T_world_cam_prior"]))
    grey = [cv2.imread(str(sdir / f"{s}.png"), cv2.IMREAD_GRAYSCALE) for s in ("left", "right")]
    mount = pose.Mount(tiny_cfg.camera.mount_height, tiny_cfg.camera.pitch)
    K = np.array(cams["left"]["K"])
    return (*grey, K, prior, up_in_camera(Tl_prior), cams["prior_bounds"], mount), gt


def test_gated_invariant_matching_recovers_the_relative_pose(tiny_run, tiny_cfg):
    args, gt = _tiny_pair(tiny_run, tiny_cfg)
    res = calibrate_pair(*args, tiny_cfg.calibrate)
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
        pose.Mount(0.4, 0.1),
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


def test_a_pair_the_invariants_fail_gets_a_second_try_with_sift(tiny_run, tiny_cfg, monkeypatch):
    """Invariants that find too few points (as brick defeats their ratio test): SIFT then
    calibrates the pair through the same gating and checks, and the result says so; without
    a fallback the pair fails with the invariants' reason."""
    from pipeline.calibrate import core

    args, gt = _tiny_pair(tiny_run, tiny_cfg)
    few = core.harris_points
    monkeypatch.setattr(core, "harris_points", lambda g, num: tuple(a[:5] for a in few(g, num)))
    assert tiny_cfg.calibrate.descriptor == "invariants" and tiny_cfg.calibrate.fallback == "sift"
    params = dataclasses.replace(tiny_cfg.calibrate, min_inliers=12)  # 160x120: few SIFT points
    res = calibrate_pair(*args, params)
    assert res.status == "ok", res.reason
    assert res.extra["descriptor"] == "sift"
    assert "too few features (5 left" in res.extra["fallback_from"]["reason"]
    assert res.extra["fallback_from"]["descriptor"] == "invariants"
    assert _rot_err_deg(res.T_left_right[:3, :3], gt[:3, :3]) < 2.0
    assert len(res.keypoints[0]) > 5  # the SIFT points, matching res.matches
    no_fallback = dataclasses.replace(params, fallback=None)
    res = calibrate_pair(*args, no_fallback)
    assert res.status == "failed" and res.reason.startswith("too few features (5 left")


def test_an_estimate_off_the_mounts_fails_the_check():
    """The right camera's height over the left and its tilt, against sqrt(2) x slack x the
    bounds: 2 cm up or 3 degrees of tilt fails 5 mm and 1 degree bounds, the planar pose
    passes, and the reason names the numbers."""
    from pipeline.calibrate.core import mount_check

    mount = pose.Mount(0.4, math.radians(10), tilt_max=math.radians(1.0), dz_max=0.005)
    T = pose.planar_relative_pose(0.1, -1.0, math.radians(5), 0.4, math.radians(10))
    up = up_in_camera(cv.robot_to_camera_pose(0, 0, 0, 0.4, math.radians(10)))
    dz, tilt, reason = mount_check(T, up, up, mount, 1.5)
    assert reason is None and abs(dz) < 1e-9 and tilt < 1e-6
    lifted = T.copy()
    lifted[:3, 3] += 0.02 * up
    dz, _, reason = mount_check(lifted, up, up, mount, 1.5)
    assert dz == pytest.approx(0.02) and "+20.0 mm above the left" in reason
    lifted[:3, 3] -= 0.01 * up  # 1 cm: within 1.5 x sqrt(2) x 5 mm
    assert mount_check(lifted, up, up, mount, 1.5)[2] is None
    horizontal = np.cross(up, T[:3, 2])
    for deg, fails in ((3.0, True), (1.5, False)):
        tilted = T.copy()
        tilted[:3, :3] = (
            cv2.Rodrigues(horizontal / np.linalg.norm(horizontal) * math.radians(deg))[0]
            @ T[:3, :3]
        )
        _, tilt, reason = mount_check(tilted, up, up, mount, 1.5)
        assert math.degrees(tilt) == pytest.approx(deg, abs=1e-6)
        assert (reason is not None) == fails, reason


def test_a_pose_the_dense_refinement_cannot_confirm_fails_the_pair(tiny_run, tiny_cfg, monkeypatch):
    """Features alone pin the heading to tenths of a degree (corridor_102 s12: 1.16 deg off,
    branched_105 s29: 0.6 deg): where the refinement is on and cannot run, the pair fails."""
    from pipeline.calibrate import core

    args, _ = _tiny_pair(tiny_run, tiny_cfg)
    record = {"applied": False, "reason": "too few matched, textured pixels (43 < 300)"}
    monkeypatch.setattr(core.refine, "refine_dense", lambda *a, **k: (a[3], dict(record)))
    params = dataclasses.replace(tiny_cfg.calibrate, fallback=None, require_refined_pose=True)
    res = calibrate_pair(*args, params)
    assert res.status == "failed" and res.T_left_right is None
    assert res.reason == (
        "the dense refinement could not confirm the pose (too few matched, textured pixels "
        "(43 < 300))"
    )
    assert calibrate_pair(*args, dataclasses.replace(params, dense_refine=False)).status == "ok"
    lenient = dataclasses.replace(params, require_refined_pose=False)  # tiny's own
    assert calibrate_pair(*args, lenient).status == "ok"
