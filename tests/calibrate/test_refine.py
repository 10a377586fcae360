"""Dense epipolar refinement of the relative pose, on a ray-cast textured room."""

import math

import cv2
import numpy as np

from pipeline import config as config_mod
from pipeline import conventions as cv
from pipeline.calibrate import pose
from pipeline.calibrate.refine import refine_dense

STEREO = config_mod.from_dict({"run": "t"}).calibrate.refine_stereo
W, H = 320, 240
K = cv.intrinsics_from_fov(W, H, math.radians(60))
HEIGHT, PITCH = 0.4, math.radians(5.0)
MOUNT = pose.Mount(HEIGHT, PITCH)
#: the room: (point on the plane, normal, two in-plane texture axes) in the world, z up
PLANES = [
    ((0, 0, 0.0), (0, 0, 1), (1, 0, 0), (0, 1, 0)),  # floor
    ((0, 0, 2.6), (0, 0, -1), (1, 0, 0), (0, 1, 0)),  # ceiling
    ((6.0, 0, 0), (-1, 0, 0), (0, 1, 0), (0, 0, 1)),  # far wall
    ((0, 2.5, 0), (0, -1, 0), (1, 0, 0), (0, 0, 1)),  # left wall
    ((0, -2.5, 0), (0, 1, 0), (1, 0, 0), (0, 0, 1)),  # right wall
    ((3.0, 0, 0), (-1, 0, 0), (0, 1, 0), (0, 0, 1)),  # a cabinet's front, bounded below
]
CABINET = (-0.6, 0.2, 0.0, 1.2)  # y and z extent of the last plane


def _render(rng_textures, T_world_cam):
    """Grey image and z-depth of the room, 2 x 2 samples per pixel."""
    img = np.zeros((H, W), np.float64)
    depth = np.full((H, W), np.inf)
    c = T_world_cam[:3, 3]
    for du in (-0.25, 0.25):
        for dv in (-0.25, 0.25):
            v, u = np.mgrid[0:H, 0:W].astype(np.float64)
            rays = np.stack([u + du, v + dv, np.ones_like(u)], -1) @ np.linalg.inv(K).T
            rays_w = rays @ T_world_cam[:3, :3].T
            best = np.full((H, W), np.inf)
            value = np.zeros((H, W))
            for i, (p, n, a, b) in enumerate(PLANES):
                p, n, a, b = (np.asarray(x, np.float64) for x in (p, n, a, b))
                with np.errstate(divide="ignore", invalid="ignore"):
                    lam = ((p - c) @ n) / (rays_w @ n)
                X = c + lam[..., None] * rays_w
                hit = np.isfinite(lam) & (lam > 0)
                if i == len(PLANES) - 1:
                    y0, y1, z0, z1 = CABINET
                    hit &= (X[..., 1] > y0) & (X[..., 1] < y1) & (X[..., 2] > z0) & (X[..., 2] < z1)
                closer = hit & (lam < best)
                tex = rng_textures[i]
                n_tex = tex.shape[0]
                mx = ((X @ a) / 8.0 % 1.0) * n_tex
                my = ((X @ b) / 8.0 % 1.0) * n_tex
                sample = cv2.remap(
                    tex, mx.astype(np.float32), my.astype(np.float32), cv2.INTER_LINEAR
                )
                value = np.where(closer, sample, value)
                best = np.where(closer, lam, best)
            img += value / 4
            depth = np.minimum(depth, best)  # the ray parameter is the z-depth (rays have z = 1)
    return np.clip(img, 0, 255).astype(np.uint8), depth


def _textures(rng):
    out = []
    for _ in PLANES:
        t = cv2.GaussianBlur(rng.uniform(0, 255, (1024, 1024)).astype(np.float32), (0, 0), 2.0)
        out.append(cv2.normalize(t, None, 20, 235, cv2.NORM_MINMAX))
    return out


def _errors_deg(T, T_gt):
    e, g = (pose.robot_offset(x, HEIGHT, PITCH) for x in (T, T_gt))
    heading = math.degrees(cv.wrap_angle(e[2] - g[2]))
    direction = math.degrees(cv.wrap_angle(math.atan2(e[1], e[0]) - math.atan2(g[1], g[0])))
    return heading, direction


def _refined(yaw_right_deg, heading_error_deg, direction_error_deg, seed=3):
    """Render a pair, spoil its pose, refine it: (refined T, record, GT T, spoiled T)."""
    rng = np.random.default_rng(seed)
    textures = _textures(rng)
    T_l = cv.robot_to_camera_pose(0.0, 0.0, 0.0, HEIGHT, PITCH)
    T_r = cv.robot_to_camera_pose(0.05, -1.0, math.radians(yaw_right_deg), HEIGHT, PITCH)
    left, depth = _render(textures, T_l)
    right, _ = _render(textures, T_r)
    T_gt = cv.relative_pose(T_l, T_r)
    # features: 200 GT correspondences (they only set the disparity range)
    pix = np.c_[rng.integers(20, W - 20, 200), rng.integers(20, H - 20, 200)]
    z = depth[pix[:, 1], pix[:, 0]]
    X = (np.c_[pix, np.ones(200)] @ np.linalg.inv(K).T) * z[:, None]
    m_right, _ = cv.project_points(X, K, T_gt)
    # the feature estimate, off in heading and baseline direction
    dx, dy, dyaw = pose.robot_offset(T_gt, HEIGHT, PITCH)
    B, phi = math.hypot(dx, dy), math.atan2(dy, dx) + math.radians(direction_error_deg)
    T0 = pose.planar_relative_pose(
        B * math.cos(phi),
        B * math.sin(phi),
        dyaw + math.radians(heading_error_deg),
        HEIGHT,
        PITCH,
    )
    start = pose.robot_offset(T0, HEIGHT, PITCH)
    p, rec = refine_dense(
        left,
        right,
        K,
        pose.planar_params(start),
        B,
        pix.astype(float),
        m_right,
        MOUNT,
        start,
        (math.radians(2.0), 0.2),
        STEREO,
        3,
    )
    return pose.rig_pose(p, B, MOUNT), rec, T_gt, T0


def test_dense_refinement_recovers_the_heading_the_features_miss():
    T, rec, T_gt, T0 = _refined(-4.0, 0.05, 0.1)
    assert abs(_errors_deg(T0, T_gt)[0]) > 0.045
    assert rec["applied"] and rec["reason"] is None and rec["pixels"] > 1000
    heading, direction = _errors_deg(T, T_gt)
    assert abs(heading) < 0.01 and abs(direction) < 0.02, (heading, direction)
    # the scale is the floor sweep's business
    assert math.isclose(np.linalg.norm(T[:3, 3]), np.linalg.norm(T0[:3, 3]), rel_tol=1e-9)


def test_dense_refinement_works_on_a_strongly_verged_pair():
    """Toed in by 20 degrees the walls' disparities change by pixels across a window."""
    T, rec, T_gt, _ = _refined(20.0, 0.5, 0.2)
    assert rec["applied"] and rec["reason"] is None, rec
    heading, direction = _errors_deg(T, T_gt)
    assert abs(heading) < 0.05 and abs(direction) < 0.1, (heading, direction)


def test_dense_refinement_of_a_textureless_pair_leaves_the_pose_and_says_why():
    flat = np.full((H, W), 128, np.uint8)
    p0 = pose.planar_params((0.0, -1.0, 0.0))
    pts = np.array([[100.0, 120.0], [200.0, 130.0], [150.0, 100.0]])
    p, rec = refine_dense(
        flat,
        flat,
        K,
        p0,
        1.0,
        pts,
        pts - [60.0, 0.0],
        MOUNT,
        (0.0, -1.0, 0.0),
        (0.05, 0.2),
        STEREO,
        2,
    )
    assert not rec["applied"] and "too few" in rec["reason"]
    np.testing.assert_array_equal(p, p0)


def test_plane_residual_tells_a_slanted_surface_from_a_depth_edge():
    from pipeline.calibrate.refine import WINDOW, _plane_residual

    y, x = np.mgrid[0:60, 0:80].astype(np.float64)
    slanted = 40.0 + 0.4 * x - 0.3 * y  # 7 px across a window, no edge
    stepped = np.where(x < 40, 40.0, 37.0)
    inner = np.s_[WINDOW:-WINDOW, WINDOW:-WINDOW]
    assert _plane_residual(slanted)[inner].max() < 1e-3
    edge_windows = _plane_residual(stepped)[inner][:, 40 - WINDOW - 3 : 40 - WINDOW + 3]
    assert edge_windows.min() > 0.5  # windows straddling the 3 px step
