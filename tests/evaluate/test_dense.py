"""The dense metrics on cases with a known answer: surfaces apart, bins against theory."""

import math

import numpy as np
import pytest

from pipeline import conventions as cv
from pipeline.evaluate.dense import (
    REFERENCE_SIGMA_D,
    error_bins,
    floor_metrics,
    floor_surface,
    samples,
    surface_height,
    surface_metrics,
)

W, H = 160, 120
K = cv.intrinsics_from_fov(W, H, math.radians(60))


def test_the_floor_is_told_from_the_other_surfaces_by_its_gt_height():
    T = cv.robot_to_camera_pose(0.0, 0.0, 0.0, 0.4, 0.0)  # level camera 0.4 m up
    rays = cv.pixel_rays(K, W, H)
    down = -(rays @ (T[:3, :3].T @ np.array([0.0, 0.0, 1.0])))  # ray's downward component
    depth = np.where(down > 1e-6, 0.4 / np.maximum(down, 1e-6), 0.0)  # the floor plane
    depth = np.where((depth > 0) & (depth < 5.0), depth, 5.0).astype(np.float32)  # else a wall
    floor = floor_surface(surface_height(depth, K, T))
    rows = np.flatnonzero(floor.any(axis=1))
    assert rows.min() > H / 2 and floor[rows.min() + 2 :].all()  # below the horizon only
    assert not floor[: H // 2].any()


def test_surface_height_is_the_gt_points_world_z():
    T = cv.robot_to_camera_pose(1.0, 2.0, 0.3, 0.4, math.radians(10))  # pitched up 10 deg
    rays = cv.pixel_rays(K, W, H)
    up = rays @ (T[:3, :3].T @ np.array([0.0, 0.0, 1.0]))  # each ray's rise per unit z-depth
    depth = np.where(up > 1e-3, (2.8 - 0.4) / np.maximum(up, 1e-3), 0.0)  # a ceiling at 2.8 m
    depth = np.where(depth < 50, depth, 0).astype(np.float32)
    z = surface_height(depth, K, T)
    seen = depth > 0
    assert seen.mean() > 0.3 and np.isnan(z[~seen]).all()
    assert np.allclose(z[seen], 2.8, atol=1e-4)


def test_trimmed_rms_over_theory_reads_one_for_noise_at_the_reference_sigma():
    rng = np.random.default_rng(0)
    gt = np.full((H, W), 3.5, np.float32)
    focal, baseline = float(K[0, 0]), 1.0
    sigma_z = 3.5**2 * REFERENCE_SIGMA_D / (baseline * focal)
    est = gt + rng.normal(0, sigma_z, gt.shape).astype(np.float32)
    gross = rng.random(gt.shape) < 0.01
    est[gross] = 1.0  # 1 % of gross mismatches
    surface = np.ones_like(gt, bool)
    m, s = surface_metrics(est, gt, surface, focal, baseline)
    assert m["completeness"] == pytest.approx(0.99, abs=0.003)
    assert m["gross_share"] == pytest.approx(gross.mean(), abs=1e-9)
    assert m["sigma_d_px"] == pytest.approx(REFERENCE_SIGMA_D, rel=0.05)
    (b,) = error_bins(s, 1, focal, baseline)
    assert b["z_m"] == 3.5 and b["count"] == gt.size
    assert b["rms_over_theory_trimmed"] == pytest.approx(0.93, abs=0.05)  # 2 % of tails cut
    assert b["rms_over_theory"] > 10  # the mismatches decide the untrimmed RMS
    assert b["theory_m"] == pytest.approx(sigma_z)


def test_pixels_of_other_pairs_are_judged_by_their_own_baseline():
    gt = np.full((4, 4), 2.5, np.float32)
    focal = 500.0
    for baseline in (0.5, 2.0):
        err = 2.5**2 * REFERENCE_SIGMA_D / (baseline * focal)  # one theory sigma
        s = samples(gt + np.float32(err), gt, np.ones_like(gt, bool), focal, baseline)
        assert np.allclose(s["ratio"], 1.0, rtol=1e-3)


def test_the_floor_line_counts_what_the_plane_test_gave():
    gt = np.full((10, 10), 2.0, np.float32)
    floor = np.zeros_like(gt, bool)
    floor[5:] = True
    depth = gt.copy()
    depth[9] = 0.0  # the last floor row has no depth
    depth[8] = 3.0  # and one is 50 % off
    plane = np.zeros_like(floor)
    plane[5:7] = True
    m = floor_metrics(depth, gt, floor, plane)
    assert m["pixels"] == 50 and m["estimated_share"] == pytest.approx(0.8)
    assert m["within_5pct"] == pytest.approx(0.6)
    assert m["floor_plane_share"] == pytest.approx(0.4) and m["floor_plane_within_5pct"] == 1.0
