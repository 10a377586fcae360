"""Pose-prior gating: true correspondences always pass; the region shrinks to the epipolar line."""

import math

import numpy as np
import pytest

from pipeline import conventions as cv
from pipeline.calibrate import gating
from pipeline.vision.floor import up_in_camera

K = cv.intrinsics_from_fov(640, 480, math.radians(60))


def _pair(rng, baseline=1.0):
    yaw = rng.uniform(-np.pi, np.pi)
    left = cv.robot_to_camera_pose(0.0, 0.0, yaw, 0.4, math.radians(5))
    side = np.array([math.sin(yaw), -math.cos(yaw)])
    conv = rng.uniform(-0.1, 0.1)
    right = cv.robot_to_camera_pose(*(baseline * side), yaw + 0.05 + conv, 0.4, math.radians(5))
    return left, right


def _perturb(T_world_right, dtheta, dT_xy):
    """Move a camera by a planar offset and turn it about the vertical through its centre."""
    x, y, yaw = cv.camera_to_robot_pose(T_world_right)
    T = T_world_right.copy()
    c, s = math.cos(dtheta), math.sin(dtheta)
    Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    T[:3, :3] = Rz @ T[:3, :3]
    T[:2, 3] += dT_xy
    return T


@pytest.mark.parametrize("seed", range(6))
def test_true_correspondences_are_inside_the_region_whenever_gt_is_within_bounds(seed):
    rng = np.random.default_rng(seed)
    left, right = _pair(rng)
    dtheta_max, dT_max = math.radians(rng.uniform(0.5, 6)), rng.uniform(0.02, 0.5)
    # the prior is GT moved by an error inside the bounds, up to the boundary
    ang = rng.uniform(0, 2 * np.pi)
    err_T = rng.uniform(0.0, 1.0) * dT_max * np.array([math.cos(ang), math.sin(ang)])
    prior_right = _perturb(right, rng.uniform(-1, 1) * dtheta_max, err_T)
    T_lr_prior = cv.relative_pose(left, prior_right)
    # points in front of both cameras
    pts = []
    while len(pts) < 300:
        p = left[:3, 3] + left[:3, :3] @ np.array(
            [rng.uniform(-3, 3), rng.uniform(-1.5, 0.4), rng.uniform(1.5, 12)]
        )
        pts.append(p)
    pts = np.array(pts)
    ml, zl = cv.project_points(pts, K, left)
    mr, zr = cv.project_points(pts, K, right)
    keep = (zl > 0) & (zr > 0)
    inside = gating.inside_region(
        ml[keep], mr[keep], K, T_lr_prior, up_in_camera(left), dtheta_max, dT_max
    )
    assert np.diag(inside).all()
    assert inside.mean() < 0.9  # and the region does exclude most other candidates


def test_region_shrinks_to_a_band_around_the_prior_epipolar_line():
    rng = np.random.default_rng(1)
    left, right = _pair(rng)
    T_lr = cv.relative_pose(left, right)
    up = up_in_camera(left)
    m = np.array([300.0, 250.0])
    line = gating.epipolar_line(m, K, T_lr)
    v, u = np.mgrid[0:480:4, 0:640:4]
    pix = np.stack([u.ravel(), v.ravel()], axis=1).astype(float)
    dist = np.abs(pix @ line[:2] + line[2])
    areas = []
    for bound in (1e-5, 1e-3, 1e-2, 5e-2):
        inside = gating.inside_region(m[None], pix, K, T_lr, up, bound, bound)[0]
        areas.append(inside.mean())
        if bound == 1e-5:
            assert inside.any() and dist[inside].max() < 2.0  # within the 4-px sampling of the line
    assert all(a <= b for a, b in zip(areas, areas[1:], strict=False))
    assert areas[-1] > 3 * areas[0]


def test_region_mask_has_the_image_shape():
    rng = np.random.default_rng(2)
    left, right = _pair(rng)
    mask = gating.region_mask(
        np.array([320.0, 240.0]),
        K,
        (480, 640),
        cv.relative_pose(left, right),
        up_in_camera(left),
        0.02,
        0.05,
        stride=10,
    )
    assert mask.shape == (48, 64) and mask.any() and not mask.all()


def _tilt(T_world_cam, tilt, dz=0.0):
    """The camera turned by ``tilt`` (rad, about world x and y) about its robot's contact point."""
    x, y = T_world_cam[0, 3], T_world_cam[1, 3]
    a, b = tilt
    R = cv.robot_to_camera_pose(0, 0, 0, 0, 0, tilt=(a, b))[:3, :3] @ np.linalg.inv(
        cv.robot_to_camera_pose(0, 0, 0, 0, 0)[:3, :3]
    )
    T = T_world_cam.copy()
    T[:3, :3] = R @ T[:3, :3]
    T[:3, 3] = np.array([x, y, 0.0]) + R @ np.array([0.0, 0.0, T_world_cam[2, 3] + dz])
    return T


@pytest.mark.parametrize("seed", range(6))
def test_the_region_widens_for_cameras_tilted_off_their_mounts(seed):
    """Both cameras tilted and the right one higher, each up to its bounds: true matches pass,
    which the planar region alone does not guarantee."""
    rng = np.random.default_rng(seed)
    left, right = _pair(rng)
    dtheta_max, dT_max = math.radians(rng.uniform(0.5, 3)), rng.uniform(0.02, 0.2)
    tilt_max, dz_max = math.radians(rng.uniform(0.5, 2.0)), rng.uniform(0.0, 0.03)

    def tilt():
        ang = rng.uniform(0, 2 * np.pi)
        return tuple(tilt_max * rng.uniform(0.5, 1.0) * np.array([math.cos(ang), math.sin(ang)]))

    left_t = _tilt(left, tilt(), rng.uniform(-1, 1) * dz_max)
    right_t = _tilt(right, tilt(), rng.uniform(-1, 1) * dz_max)
    ang = rng.uniform(0, 2 * np.pi)
    err_T = rng.uniform(0.0, 1.0) * dT_max * np.array([math.cos(ang), math.sin(ang)])
    prior_right = _perturb(right, rng.uniform(-1, 1) * dtheta_max, err_T)
    T_lr_prior = cv.relative_pose(left, prior_right)  # what the robots believe: nominal mounts
    pts = (
        left[:3, 3]
        + np.c_[rng.uniform(-3, 3, 400), rng.uniform(-1.5, 0.4, 400), rng.uniform(1.5, 12, 400)]
        @ left[:3, :3].T
    )
    ml, zl = cv.project_points(pts, K, left_t)
    mr, zr = cv.project_points(pts, K, right_t)
    keep = (zl > 0) & (zr > 0)
    up = up_in_camera(left)
    inside = gating.inside_region(
        ml[keep],
        mr[keep],
        K,
        T_lr_prior,
        up,
        dtheta_max,
        dT_max,
        tilt_max=tilt_max,
        dz_max=dz_max,
    )
    assert np.diag(inside).all()
    assert inside.mean() < 0.9
    planar = gating.inside_region(ml[keep], mr[keep], K, T_lr_prior, up, dtheta_max, dT_max)
    assert planar.sum() < inside.sum()
