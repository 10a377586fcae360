"""Relative pose from matches on synthetic pairs with a known answer."""

import math

import cv2
import numpy as np
import pytest

from pipeline import conventions as cv
from pipeline.calibrate import pose
from pipeline.vision.epipolar import essential
from pipeline.vision.floor import floor_region

K = cv.intrinsics_from_fov(640, 480, math.radians(60))
H, PITCH = 0.4, math.radians(5)


DYAW = math.radians(4)


def _scene(
    rng, n=400, dx=0.1, dy=-1.0, dyaw=DYAW, noise_px=0.3, outliers=0.2, rig=None, floor_share=0.3
):
    """Matches of walls ahead and the floor (``rig``: ``(T_lr, left)``, else a planar pair)."""
    T_lr, left = rig or (
        pose.planar_relative_pose(dx, dy, dyaw, H, PITCH),
        cv.robot_to_camera_pose(0, 0, 0, H, PITCH),
    )
    pts = np.c_[rng.uniform(3, 7, n), rng.uniform(-3, 3, n), rng.uniform(0, 2.5, n)]
    floor = rng.random(n) < floor_share
    pts[floor, 2] = 0.0
    pts[floor, 0] = rng.uniform(1.5, 5, floor.sum())
    ml, zl = cv.project_points(pts, K, left)
    mr, zr = cv.project_points(pts, K, left @ T_lr)
    ok = (zl > 0) & (zr > 0) & (ml[:, 0] > 0) & (ml[:, 0] < 640) & (mr[:, 0] > 0) & (mr[:, 0] < 640)
    ok &= (ml[:, 1] > 0) & (ml[:, 1] < 480) & (mr[:, 1] > 0) & (mr[:, 1] < 480)
    ml, mr, pts = ml[ok], mr[ok], pts[ok]
    ml = ml + rng.normal(0, noise_px, ml.shape)
    mr = mr + rng.normal(0, noise_px, mr.shape)
    bad = rng.random(len(ml)) < outliers
    mr[bad] = rng.uniform([0, 0], [640, 480], (bad.sum(), 2))
    return T_lr, left, ml, mr, pts, bad


def _rot_err_deg(Ra, Rb):
    return math.degrees(math.acos(np.clip((np.trace(Ra.T @ Rb) - 1) / 2, -1, 1)))


def _dir_err_deg(a, b):
    return math.degrees(math.acos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1, 1)))


@pytest.mark.parametrize("seed", range(3))
def test_essential_recovers_rotation_and_direction(seed):
    rng = np.random.default_rng(seed)
    T_lr, _, ml, mr, _, bad = _scene(rng)
    R, t, inl = essential(ml, mr, K)
    assert _rot_err_deg(R, T_lr[:3, :3]) < 0.3
    assert _dir_err_deg(t, T_lr[:3, 3]) < 2.0
    assert inl[~bad].mean() > 0.9 and inl[bad].mean() < 0.1


@pytest.mark.parametrize("seed", range(4))
def test_planar_refinement_recovers_heading_and_direction_from_a_poor_prior(seed):
    rng = np.random.default_rng(seed)
    T_lr, _, ml, mr, _, bad = _scene(rng, noise_px=0.5)
    _, _, inl = essential(ml, mr, K)
    dx, dy, dyaw = pose.robot_offset(T_lr, H, PITCH)
    prior = (dx + 0.05, dy - 0.04, dyaw + math.radians(1.5))  # 3 deg and 1.5 deg off
    p, _ = pose.refine_pose(
        ml[inl], mr[inl], K, pose.Mount(H, PITCH), prior, (math.radians(3), 0.2), 1.005
    )
    assert not p[2:].any()  # exact mounts: the planar model
    T_ref = pose.rig_pose(p, 1.005, pose.Mount(H, PITCH))
    ryaw = p[1]
    # noise-limited: 0.5 px on ~200 matches
    assert _rot_err_deg(T_ref[:3, :3], T_lr[:3, :3]) < 0.25
    assert _dir_err_deg(T_ref[:3, 3], T_lr[:3, 3]) < 0.6
    assert abs(ryaw - dyaw) < abs(prior[2] - dyaw) / 5


def test_planar_pose_round_trip():
    T = pose.planar_relative_pose(0.3, -0.9, 0.1, H, PITCH)
    assert pose.robot_offset(T, H, PITCH) == pytest.approx((0.3, -0.9, 0.1))


def _floor_view(texture, T_world_cam, rng, size=(320, 240), extent=8.0):
    """A camera's view of a textured floor (texture spans [0, extent]^2 m); noise above it."""
    w, h = size
    Kv = cv.intrinsics_from_fov(w, h, math.radians(60))
    rays = cv.pixel_rays(Kv, w, h) @ T_world_cam[:3, :3].T
    c = T_world_cam[:3, 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = np.where(rays[..., 2] < -1e-6, -c[2] / rays[..., 2], np.nan)
    xy = c[:2] + lam[..., None] * rays[..., :2]
    n = texture.shape[0]
    map_xy = (xy / extent * n).astype(np.float32)
    img = cv2.remap(
        texture, map_xy[..., 0], map_xy[..., 1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT
    )
    sky = ~np.isfinite(lam)
    img[sky] = rng.uniform(0, 255, sky.sum())
    return img.astype(np.uint8), Kv


def test_the_floor_sweep_recovers_the_metric_baseline():
    rng = np.random.default_rng(3)
    texture = cv2.GaussianBlur(rng.uniform(0, 255, (1024, 1024)).astype(np.float32), (0, 0), 2.0)
    texture = cv2.normalize(texture, None, 0, 255, cv2.NORM_MINMAX)
    left = cv.robot_to_camera_pose(1.0, 4.0, 0.0, H, math.radians(-10))
    T_lr = pose.planar_relative_pose(0.05, -0.9, math.radians(3), H, math.radians(-10))
    gl, Kv = _floor_view(texture, left, rng)
    gr, _ = _floor_view(texture, left @ T_lr, rng)
    unit = T_lr.copy()
    unit[:3, 3] /= np.linalg.norm(unit[:3, 3])
    up = left[:3, :3].T @ np.array([0, 0, 1.0])
    base = np.linalg.norm(T_lr[:3, 3])
    res = pose.scale_from_floor_sweep(gl, gr, Kv, unit, up, H, (0.6, 1.5))
    assert res["reason"] is None and res["score"] > 0.8
    assert res["scale"] == pytest.approx(base, rel=0.005)
    # a floor that does not line up (unrelated images) gives no confident peak
    other, _ = _floor_view(texture[::-1].copy(), left @ T_lr, rng)
    miss = pose.scale_from_floor_sweep(gl, other, Kv, unit, up, H, (0.6, 1.5))
    assert miss["scale"] is None or miss["score"] < 0.3


def test_the_floor_region_is_below_the_horizon():
    left = cv.robot_to_camera_pose(0, 0, 0, H, 0.0)
    up = left[:3, :3].T @ np.array([0, 0, 1.0])
    region = floor_region(K, (480, 640), up, H, max_range=6.0)
    assert not region[:240].any()  # level camera: the upper half looks above the horizon
    assert region[-1].all()  # the bottom row sees the floor within 6 m


def test_a_solver_error_is_a_failed_estimate_not_a_crash(monkeypatch):
    """OpenCV's five-point solver raises on some degenerate samples (seen on hard.yaml)."""
    from pipeline.calibrate import references

    def raising(*args, **kwargs):
        raise cv2.error("solvePoly: degenerate")

    monkeypatch.setattr(cv2, "findEssentialMat", raising)
    rng = np.random.default_rng(0)
    _, _, ml, mr, _, _ = _scene(rng)
    assert essential(ml, mr, K) is None
    grey = np.zeros((480, 640), np.uint8)
    m = np.arange(len(ml))
    res = references.opencv_sift(grey, grey, K, np.eye(4), sift=(ml, mr, np.c_[m, m]))
    assert res.status == "failed" and "essential" in res.reason


def _tilted_scene(rng, tilts, dz, n=500, noise_px=0.3):
    """Walls and floor seen by a pair whose cameras are tilted off the nominal mount."""
    p_true = np.array([math.atan2(-1.0, 0.1), DYAW, *tilts, dz])
    base = math.hypot(0.1, -1.0)
    T_lr = pose.rig_pose(p_true, base, pose.Mount(H, PITCH, 1.0, 1.0))
    left = cv.robot_to_camera_pose(0, 0, 0, H, PITCH, tilt=tuple(tilts[:2]))
    _, _, ml, mr, _, _ = _scene(
        rng, n, noise_px=noise_px, outliers=0.0, rig=(T_lr, left), floor_share=0.5
    )
    return T_lr, left, ml, mr, base


@pytest.mark.parametrize("seed", range(3))
def test_the_rig_refinement_recovers_cameras_tilted_off_their_mounts(seed):
    """0.5-1 deg tilts and 1 cm of height: the planar model cannot fit them, the rig can."""
    rng = np.random.default_rng(seed)
    tilts = rng.choice([-1, 1], 4) * rng.uniform(0.5, 1.0, 4) * math.radians(1)
    T_lr, _, ml, mr, base = _tilted_scene(rng, tilts, 0.01)
    prior = (0.1 + 0.03, -1.0 - 0.02, DYAW + math.radians(0.5))
    sigma = (math.radians(3), 0.2)
    mount = pose.Mount(H, PITCH, tilt_max=math.radians(1.5), dz_max=0.03)
    p, _ = pose.refine_pose(ml, mr, K, mount, prior, sigma, base)
    T = pose.rig_pose(p, base, mount)
    exact = pose.Mount(H, PITCH)
    T_planar = pose.rig_pose(pose.refine_pose(ml, mr, K, exact, prior, sigma, base)[0], base, exact)
    rot, rot_planar = (_rot_err_deg(x[:3, :3], T_lr[:3, :3]) for x in (T, T_planar))
    assert rot < 0.15, rot  # feature-limited: 0.3 px on a few hundred matches
    assert _dir_err_deg(T[:3, 3], T_lr[:3, 3]) < 0.3
    assert rot_planar > 20 * rot  # 4-6 deg


def test_the_floor_plane_is_found_where_patches_of_the_floor_line_up():
    rng = np.random.default_rng(3)
    texture = cv2.GaussianBlur(rng.uniform(0, 255, (1024, 1024)).astype(np.float32), (0, 0), 2.0)
    texture = cv2.normalize(texture, None, 0, 255, cv2.NORM_MINMAX)
    pitch = math.radians(-10)
    left = cv.robot_to_camera_pose(1.0, 4.0, 0.0, H, pitch, tilt=np.radians([0.8, -0.6]))
    right = cv.robot_to_camera_pose(
        1.05, 3.1, math.radians(3), H + 0.01, pitch, tilt=np.radians([-0.4, 0.9])
    )
    gl, Kv = _floor_view(texture, left, rng)
    gr, _ = _floor_view(texture, right, rng)
    T_lr = cv.relative_pose(left, right)
    unit = T_lr.copy()
    unit[:3, 3] /= np.linalg.norm(unit[:3, 3])
    up_nominal = cv.robot_to_camera_pose(0, 0, 0, H, pitch)[:3, :3].T @ np.array([0, 0, 1.0])
    up_true = left[:3, :3].T @ np.array([0, 0, 1.0])
    fit = pose.floor_from_sweep(gl, gr, Kv, unit, up_nominal, H, (0.6, 1.5), math.radians(1.5))
    assert fit["reason"] is None and fit["patches"] >= 5
    err = math.degrees(math.acos(min(1.0, fit["up"] @ up_true)))
    off = math.degrees(math.acos(up_nominal @ up_true))
    assert off > 0.9 and err < 0.05, (off, err)
    # with that normal the floor sweep finds the metric baseline
    res = pose.scale_from_floor_sweep(gl, gr, Kv, unit, fit["up"], H, (0.6, 1.5))
    assert res["scale"] == pytest.approx(np.linalg.norm(T_lr[:3, 3]), rel=0.005)
    # unrelated images: no floor
    other, _ = _floor_view(texture[::-1].copy(), right, rng)
    miss = pose.floor_from_sweep(gl, other, Kv, unit, up_nominal, H, (0.6, 1.5), math.radians(1.5))
    assert miss["up"] is None and miss["reason"]
