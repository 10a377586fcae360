"""Triangulation, its uncertainty and the rectified disparity on synthetic pairs (known answers)."""

import math

import numpy as np
import pytest

from pipeline import conventions as cv
from pipeline.calibrate import pose
from pipeline.config import SparseConfig
from pipeline.sparse import sparse_points

K = cv.intrinsics_from_fov(640, 480, math.radians(60))
F = K[0, 0]
PARAMS = SparseConfig(max_reprojection_px=1.5, min_angle_deg=1.0, disparity_sigma_px=0.5)


def _parallel_pair(baseline=1.0):
    """Right camera ``baseline`` metres along the left camera's +x, same orientation."""
    T = np.eye(4)
    T[0, 3] = baseline
    return T


def _points(rng, n, z=(2.0, 6.0)):
    zz = rng.uniform(*z, n)
    u = rng.uniform(50, 590, n)
    v = rng.uniform(50, 430, n)
    rays = np.c_[u, v, np.ones(n)] @ np.linalg.inv(K).T
    return rays * zz[:, None]


def _project(X, T_left_right):
    T_rl = cv.invert_pose(T_left_right)
    xl = X @ K.T
    Xr = X @ T_rl[:3, :3].T + T_rl[:3, 3]
    xr = Xr @ K.T
    return xl[:, :2] / xl[:, 2:], xr[:, :2] / xr[:, 2:]


def test_refined_triangulation_is_exact_without_noise_and_rejects_outliers():
    rng = np.random.default_rng(0)
    T = pose.planar_relative_pose(0.1, -1.0, math.radians(5), 0.4, math.radians(5))
    X = _points(rng, 300)
    ml, mr = _project(X, T)
    keep_in_view = (mr[:, 0] > 0) & (mr[:, 0] < 640)
    X, ml, mr = X[keep_in_view], ml[keep_in_view], mr[keep_in_view]
    mr_bad = mr.copy()
    mr_bad[:10, 1] += 8.0  # off the epipolar line: cannot be triangulated consistently
    pts, rejected = sparse_points(ml, mr_bad, K, T, PARAMS)
    assert rejected["reprojection"] == 10
    assert len(pts["points"]) == len(X) - 10
    np.testing.assert_allclose(pts["points"], X[10:], atol=1e-6)
    assert pts["reprojection_px"].max() < 1e-6


def test_depth_uncertainty_matches_the_stereo_formula_and_the_errors():
    rng = np.random.default_rng(1)
    B = 1.0
    T = _parallel_pair(B)
    X = _points(rng, 2000, z=(2.0, 5.0))
    ml, mr = _project(X, T)
    ok = (mr[:, 0] > 0) & (mr[:, 0] < 640)
    X, ml, mr = X[ok], ml[ok], mr[ok]
    sigma_px = PARAMS.disparity_sigma_px / math.sqrt(2)
    nl = ml + rng.normal(0, sigma_px, ml.shape)
    nr = mr + rng.normal(0, sigma_px, mr.shape)
    pts, _ = sparse_points(nl, nr, K, T, SparseConfig(10.0, 0.0, PARAMS.disparity_sigma_px))
    z = X[:, 2]
    theory = z**2 * PARAMS.disparity_sigma_px / (B * F)
    # the stated uncertainty is the textbook one for a rectified pair ...
    np.testing.assert_allclose(pts["sigma_z"], theory, rtol=0.05)
    # ... and it describes the actual errors: normalised errors have unit spread
    normalised = (pts["points"][:, 2] - z) / pts["sigma_z"]
    assert np.std(normalised) == pytest.approx(1.0, abs=0.08)


def test_narrow_triangulation_angles_are_rejected():
    T = _parallel_pair(0.05)
    X = np.array([[0.0, 0.0, 10.0], [0.0, 0.0, 1.0]])  # 0.29 deg and 2.9 deg
    ml, mr = _project(X, T)
    pts, rejected = sparse_points(ml, mr, K, T, PARAMS)
    assert rejected["triangulation_angle"] == 1
    np.testing.assert_allclose(pts["points"], X[1:], atol=1e-6)


def test_rectified_disparity_is_f_b_over_z_for_a_parallel_pair():
    T = _parallel_pair(0.8)
    R1, R2, P1, P2 = cv.stereo_rectification(K, 640, 480, T)
    X = np.array([[0.3, -0.2, 2.0], [-1.0, 0.5, 5.0]])
    d = cv.rectified_disparity(X, R1, P1, P2)
    np.testing.assert_allclose(d, P1[0, 0] * 0.8 / X[:, 2], rtol=1e-6)


def test_rectified_disparity_agrees_with_the_rectified_images_of_a_verged_pair():
    T = pose.planar_relative_pose(0.0, -1.0, math.radians(8), 0.4, math.radians(5))
    R1, R2, P1, P2 = cv.stereo_rectification(K, 640, 480, T)
    rng = np.random.default_rng(2)
    X = _points(rng, 50)
    T_rl = cv.invert_pose(T)
    Xr = X @ T_rl[:3, :3].T + T_rl[:3, 3]
    # project each camera's own points through its rectified camera (P[:, :3]: its K)
    pl = (X @ R1.T) @ P1[:, :3].T
    pr = (Xr @ R2.T) @ P2[:, :3].T
    ul, vl = pl[:, 0] / pl[:, 2], pl[:, 1] / pl[:, 2]
    ur, vr = pr[:, 0] / pr[:, 2], pr[:, 1] / pr[:, 2]
    np.testing.assert_allclose(vl, vr, atol=1e-6)  # rows line up
    np.testing.assert_allclose(cv.rectified_disparity(X, R1, P1, P2), ul - ur, atol=1e-6)
