"""Views of the map from new viewpoints: splatting, resampling, the viewpoints, scores."""

import numpy as np
import pytest

from pipeline import config as config_mod
from pipeline import conventions as cv
from pipeline.evaluate.view import view_scores
from pipeline.view import auto_viewpoints, resample, splat

K = np.array([[100.0, 0, 39.5], [0, 100.0, 29.5], [0, 0, 1]])
W, H = 80, 60


def _wall(z, colour_of, step=0.005, half=2.0):
    """Points of a wall facing a camera at the origin (OpenCV frame = world here), z m away."""
    xs, ys = np.meshgrid(np.arange(-half, half, step), np.arange(-half, half, step))
    pts = np.column_stack([xs.ravel(), ys.ravel(), np.full(xs.size, z)])
    return pts, colour_of(pts), np.full(len(pts), step)


def test_a_wall_splats_whole_at_its_depth_and_hides_what_is_behind():
    far, far_c, far_s = _wall(4.0, lambda p: np.tile([0, 0, 255], (len(p), 1)), step=0.02)
    near, near_c, near_s = _wall(2.0, lambda p: np.tile([255, 0, 0], (len(p), 1)), half=0.3)
    pts, col, sp = (np.concatenate(x) for x in ((far, near), (far_c, near_c), (far_s, near_s)))
    rgb, depth = splat(pts, col.astype(np.uint8), sp, K, np.eye(4), W, H)
    assert (depth > 0).all()  # sparse points, cracks closed
    centre = (slice(25, 35), slice(35, 45))  # the near square covers +-15 px around the centre
    assert np.allclose(depth[centre], 2.0, atol=0.01) and (rgb[centre] == [255, 0, 0]).all()
    assert np.allclose(depth[:5, :5], 4.0, atol=0.01) and (rgb[:5, :5] == [0, 0, 255]).all()


def test_resampling_takes_the_colours_of_the_view_that_saw_them():
    rng = np.random.default_rng(0)
    image = rng.integers(0, 256, (H, W, 3), dtype=np.uint8)
    depth = np.full((H, W), 3.0, np.float32)
    source = {"K": K, "T_world_cam": np.eye(4), "image": image, "depth": depth}
    fallback = np.zeros((H, W, 3), np.uint8)
    out = resample(depth, K, np.eye(4), [source], fallback)
    assert np.abs(out.astype(int) - image).max() <= 1
    # a source whose depth disagrees (another surface in front) gives nothing: fallback stays
    hidden = {**source, "depth": np.full((H, W), 1.0, np.float32)}
    assert (resample(depth, K, np.eye(4), [hidden], fallback) == 0).all()


def test_scores_rise_with_the_render_and_count_only_covered_pixels():
    rng = np.random.default_rng(1)
    gt = np.clip(rng.normal(128, 40, (H, W, 3)), 0, 255).astype(np.uint8)
    gt_depth = np.full((H, W), 2.0, np.float32)
    same = view_scores(gt, gt_depth, gt, gt_depth)
    assert same["covered_share"] == 1.0 and same["ssim"] == pytest.approx(1.0)
    assert same["psnr_db"] > 100 and same["depth_error_median_m"] == 0.0
    shifted = view_scores(np.roll(gt, 2, axis=1), gt_depth + 0.01, gt, gt_depth)
    assert shifted["ssim"] < 0.5 and shifted["psnr_db"] < 20
    assert shifted["depth_error_median_m"] == pytest.approx(0.01, abs=1e-6)
    half = gt_depth.copy()
    half[:, : W // 2] = 0
    holed = view_scores(gt, half, gt, gt_depth)
    assert holed["covered_share"] == 0.5 and holed["ssim"] == pytest.approx(1.0)


def test_auto_viewpoints_stand_in_the_spaces_with_stations_away_from_their_walls():
    cfg = config_mod.from_dict({"run": "v", "view": {"count": 8, "wall_clearance_m": 0.5}})
    world = {
        "rooms": [
            {"id": "a", "rect": [0.0, 0.0, 4.0, 3.0]},
            {"id": "b", "rect": [5.0, 0.0, 9.0, 3.0]},  # no station: no viewpoint
        ]
    }
    stations = [{"left": {"pose_prior": [1.0, 1.0, 0.0]}, "right": {"pose_prior": [2, 1, 0]}}]
    views = auto_viewpoints(cfg, world, stations)
    assert len(views) == 8 and views == auto_viewpoints(cfg, world, stations)  # seeded
    for v in views:
        assert 0.5 <= v["x"] <= 3.5 and 0.5 <= v["y"] <= 2.5
    assert [v["z"] for v in views[:2]] == [0.4, 1.6] and [v["pitch_deg"] for v in views[:2]] == [
        5.0,
        -10.0,
    ]
    T = cv.robot_to_camera_pose(1.0, 1.0, 0.0, 1.6, np.radians(-10.0))
    assert T[2, 3] == pytest.approx(1.6) and T[2, 2] < 0  # an eye looking a little down


def test_what_shows_through_a_near_surfaces_gaps_is_dropped():
    # a near wall whose points lie 3 px apart but splat 1 px wide (a surface seen more
    # obliquely than it was captured), over a dense far wall
    far, far_c, far_s = _wall(4.0, lambda p: np.tile([0, 0, 255], (len(p), 1)), step=0.02)
    near, near_c, _ = _wall(2.0, lambda p: np.tile([255, 0, 0], (len(p), 1)), step=0.06, half=0.5)
    near_s = np.full(len(near), 0.005)
    pts, col, sp = (np.concatenate(x) for x in ((far, near), (far_c, near_c), (far_s, near_s)))
    _, depth = splat(pts, col.astype(np.uint8), sp, K, np.eye(4), W, H)
    inside = depth[10:50, 20:60]  # the near wall covers +-25 px around the centre
    assert not np.any(inside > 3.0)  # no far depth between the near wall's points
    assert np.allclose(depth[:3, :3], 4.0, atol=0.01)  # beside it, the far wall stays
