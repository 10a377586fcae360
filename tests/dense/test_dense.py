"""Dense stereo on synthetic pairs with known disparity and depth."""

import dataclasses
import math

import cv2
import numpy as np
import pytest

from pipeline import cli
from pipeline import config as config_mod
from pipeline import conventions as cv
from pipeline.calibrate import pose
from pipeline.dense.planes import plane_scale, sweep_planes
from pipeline.dense.stereo import fill_background
from pipeline.io import write_image
from pipeline.vision.floor import floor_homography
from pipeline.vision.planes import plane_homography
from pipeline.vision.rectify import depth_in_left, epipole_check, rectify, rectify_images
from pipeline.vision.stereo import MIN_PARALLAX_PX, disparity, search_range

PARAMS = config_mod.from_dict({"run": "t"}).dense
W, H = 320, 240
K = cv.intrinsics_from_fov(W, H, math.radians(60))


def _texture(rng, n=1024, blur=1.2):
    t = cv2.GaussianBlur(rng.uniform(0, 255, (n, n)).astype(np.float32), (0, 0), blur)
    return cv2.normalize(t, None, 0, 255, cv2.NORM_MINMAX)


def _view_of_plane(texture, T_left_cam, normal, dist, extent=4.0):
    """A camera (pose in the left frame) looking at the textured plane n.X = dist (left frame)."""
    rays = cv.pixel_rays(K, W, H) @ T_left_cam[:3, :3].T
    c = T_left_cam[:3, 3]
    lam = (dist - c @ normal) / (rays @ normal)
    X = c + lam[..., None] * rays
    # texture coordinates: two axes in the plane
    a = np.cross(normal, [0.0, 1.0, 0.0])
    a /= np.linalg.norm(a)
    b = np.cross(normal, a)
    n = texture.shape[0]
    mx = ((X @ a) / extent + 0.5) * n
    my = ((X @ b) / extent + 0.5) * n
    img = cv2.remap(texture, mx.astype(np.float32), my.astype(np.float32), cv2.INTER_LINEAR)
    return img.astype(np.uint8), X[..., 2] / 1.0


def test_sgbm_recovers_a_known_disparity_ramp():
    rng = np.random.default_rng(0)
    tex = _texture(rng, 512)
    left = tex[:H, 100 : 100 + W].astype(np.uint8)
    # right pixel x sees left pixel x + d, with d = 20 + 0.05 x_left
    xl_of_xr = (np.arange(W) + 20) / 0.95
    mapx = np.broadcast_to(xl_of_xr[None, :] + 100, (H, W)).astype(np.float32)
    mapy = np.broadcast_to(np.arange(H)[:, None], (H, W)).astype(np.float32)
    right = cv2.remap(tex, mapx, mapy, cv2.INTER_LINEAR).astype(np.uint8)
    d = disparity(left, right, 0, 64, PARAMS)
    truth = 20 + 0.05 * np.arange(W)[None, :].repeat(H, 0)
    ok = np.isfinite(d)
    assert ok[:, 80:].mean() > 0.9  # left of x = d the right image cannot see the scene
    err = np.abs(d - truth)[:, 80:][ok[:, 80:]]
    assert np.median(err) < 0.15 and np.percentile(err, 95) < 0.5


def test_wls_filtering_runs_with_a_search_range_wider_than_half_the_image():
    """WLS works on the padded maps (its valid area is as wide as the search range)."""
    rng = np.random.default_rng(0)
    tex = _texture(rng, 512)
    left = tex[:H, 100 : 100 + W].astype(np.uint8)
    right = tex[:H, 120 : 120 + W].astype(np.uint8)  # right pixel x sees left pixel x + 20
    params = dataclasses.replace(PARAMS, wls=True)
    d = disparity(left, right, -96, 256, params)
    ok = np.isfinite(d[:, 40:])
    assert ok.mean() > 0.8
    assert np.median(np.abs(d[:, 40:][ok] - 20)) < 0.2


def test_the_left_right_check_rejects_what_the_two_views_disagree_on():
    import dataclasses

    rng = np.random.default_rng(1)
    a = cv2.GaussianBlur(rng.uniform(0, 255, (H, W)).astype(np.uint8), (0, 0), 1)
    b = cv2.GaussianBlur(rng.uniform(0, 255, (H, W)).astype(np.uint8), (0, 0), 1)
    # unrelated images: SGBM still returns disparities, the check throws most of them out
    unchecked = disparity(a, b, 0, 64, dataclasses.replace(PARAMS, lr_max_diff=1e9, min_zncc=-1))
    checked = disparity(a, b, 0, 64, dataclasses.replace(PARAMS, min_zncc=-1))
    assert np.isfinite(checked).mean() < 0.05
    assert np.isfinite(checked).mean() < 0.5 * np.isfinite(unchecked).mean()
    # null: no right-to-left match at all, so also none of the pixels it has no match for go
    none = disparity(a, b, 0, 64, dataclasses.replace(PARAMS, lr_max_diff=None, min_zncc=-1))
    assert np.isfinite(none).mean() > 2 * np.isfinite(checked).mean()
    assert np.isfinite(none)[np.isfinite(unchecked)].all()


def test_the_zncc_check_rejects_matches_that_do_not_look_alike():
    import dataclasses

    rng = np.random.default_rng(1)
    tex = _texture(rng, 512).astype(np.uint8)
    left = tex[:H, 40 : 40 + W]
    right = tex[:H, 40 + 24 : 40 + 24 + W].copy()  # constant disparity 24
    noise = cv2.GaussianBlur(rng.uniform(0, 255, (H, W)).astype(np.uint8), (0, 0), 1)
    right[:, W // 2 :] = noise[:, W // 2 :]  # nothing to match there
    # only the ZNCC check is left to reject the noise
    no_lr = dataclasses.replace(
        PARAMS, lr_max_diff=1e9, uniqueness_ratio=0, speckle_window=0, edge_jump_px=0
    )
    unchecked = disparity(left, right, 0, 48, dataclasses.replace(no_lr, min_zncc=-1))
    checked = disparity(left, right, 0, 48, dataclasses.replace(no_lr, min_zncc=0.5))
    # the left pixels whose match lies in the noise (x - 24 >= W/2, a margin for the window)
    noise = np.s_[:, W // 2 + 24 + 8 :]
    clean = np.s_[:, 40 : W // 2 - 8]
    assert np.isfinite(unchecked[noise]).mean() > 0.3  # SGBM "matches" noise
    assert np.isfinite(checked[noise]).mean() < 0.1
    assert np.isfinite(checked[clean]).mean() > 0.95
    assert np.nanmedian(np.abs(checked[clean] - 24)) < 0.1


def _verged_plane_pair():
    """A textured plane 3 m off, seen by a 0.6 m pair toed in by 6 deg: (left, right, the
    left's GT z-depth, the right camera's pose)."""
    tex = _texture(np.random.default_rng(2))
    T = pose.planar_relative_pose(0.0, -0.6, math.radians(6), 0.4, 0.0)
    normal, dist = np.array([0.15, 0.0, 1.0]), 3.0
    normal /= np.linalg.norm(normal)
    left, z_true = _view_of_plane(tex, np.eye(4), normal, dist)
    right, _ = _view_of_plane(tex, T, normal, dist)
    return left, right, z_true, T


def _plane_depth(rect, rl, rr, z_true):
    """The left's depth from the rectified pair, searched over the plane's disparities (as
    the sparse stage would give their range)."""
    pts = cv.backproject_depth(z_true.astype(np.float32), K)[0]
    dd = cv.rectified_disparity(pts, rect.R1, rect.P1, rect.P2)
    lo = int(np.floor(dd.min())) - 16
    disp = disparity(rl, rr, lo, 16 * int(np.ceil((dd.max() + 16 - lo) / 16)), PARAMS)
    return depth_in_left(rect, disp, K, W, H)


def test_verged_pair_gives_the_plane_depth_in_the_left_camera():
    left, right, z_true, T = _verged_plane_pair()
    rect, why = rectify(K, W, H, T, 0.5, 40.0)
    assert why is None
    rl, rr = rectify_images(rect, left, right)
    depth = _plane_depth(rect, rl, rr, z_true)
    valid = depth > 0
    assert valid.mean() > 0.6
    rel = np.abs(depth[valid] / z_true[valid] - 1)
    assert np.median(rel) < 0.005 and np.percentile(rel, 95) < 0.02


def test_nothing_lies_at_or_beyond_infinity():
    """A verged pair's disparity at infinity is dcx, not 0: the search stops short of it,
    and a disparity within MIN_PARALLAX_PX of it gives no depth (a search padded past it
    returned points kilometres away whose truth was 0.5 m)."""
    _, _, _, T = _verged_plane_pair()
    rect, _ = rectify(K, W, H, T, 0.5, 40.0)
    assert rect.dcx < -20  # toed in: far points have negative disparities
    far_scene = rect.dcx + np.array([3.0, 4.0, 60.0])  # sparse points from 3 px of parallax
    lo, n = search_range(far_scene, np.zeros(0), PARAMS, rect.dcx)
    assert lo == math.ceil(rect.dcx + MIN_PARALLAX_PX) and lo + n > far_scene.max()
    near_scene = rect.dcx + np.array([40.0, 60.0])  # the margin stays where it fits
    assert search_range(near_scene, np.zeros(0), PARAMS, rect.dcx)[0] < rect.dcx + 40 - 15
    for parallax, some_depth in ((-5.0, False), (0.0, False), (1.9, False), (2.1, True)):
        depth = depth_in_left(rect, np.full((H, W), rect.dcx + parallax, np.float32), K, W, H)
        assert (depth > 0).any() == some_depth, parallax
    depth = depth_in_left(rect, np.full((H, W), rect.dcx + 2.1, np.float32), K, W, H)
    assert depth.max() < rect.focal * rect.baseline / 2.1 * 1.5  # z-depth of ~2 px parallax
    # a scene all beyond infinity (a wrong pose): nothing to search
    assert search_range(rect.dcx - np.array([40.0, 60.0]), np.zeros(0), PARAMS, rect.dcx)[1] == 0
    # left and right swapped: its disparities would run below infinity's; refused
    swapped, why = rectify(K, W, H, np.linalg.inv(T), 0.5, 40.0)
    assert swapped is None and "swapped" in why


@pytest.mark.parametrize("interpolation", ["nearest", "cubic", "lanczos4"])
def test_a_set_alpha_and_interpolation_still_give_the_plane_depth(interpolation):
    """dense.rectify_alpha and dense.interpolation (the paper's §7 study): a fixed alpha is
    the rectification's, and every resampling keeps the verged plane's depth."""
    left, right, z_true, T = _verged_plane_pair()
    auto, _ = rectify(K, W, H, T, 0.5, 40.0)
    rect, why = rectify(K, W, H, T, 0.5, 40.0, alpha=1.0)
    assert why is None and rect.alpha == 1.0 and auto.alpha != 1.0
    assert rect.coverage >= auto.coverage and rect.focal < auto.focal  # all kept, zoomed out
    rl, rr = rectify_images(rect, left, right, interpolation)
    linear = rectify_images(rect, left, right)[0]
    assert 0 < np.abs(rl.astype(float) - linear).mean() < 12  # grey levels, a noisy texture
    if interpolation == "nearest":  # a source pixel's value, never a blend
        assert set(np.unique(rl)) <= set(np.unique(left)) | {0}
    depth = _plane_depth(rect, rl, rr, z_true)
    valid = depth > 0
    assert valid.mean() > 0.5
    assert np.median(np.abs(depth[valid] / z_true[valid] - 1)) < 0.01


def test_forward_motion_is_refused_with_a_reason():
    T = np.eye(4)
    T[2, 3] = 1.0  # right camera straight ahead of the left: epipole at the image centre
    assert "epipole" in epipole_check(K, W, H, T, 0.5)
    rect, why = rectify(K, W, H, T, 0.5, 40.0)
    assert rect is None and "epipole" in why


def test_standalone_cli_writes_disparity_with_nan_for_invalid(tmp_path):
    rng = np.random.default_rng(3)
    tex = _texture(rng, 512).astype(np.uint8)
    write_image(tmp_path / "l.png", tex[:H, 40 : 40 + W])
    write_image(tmp_path / "r.png", tex[:H, 40 + 24 : 40 + 24 + W])  # constant disparity 24
    out = tmp_path / "out"
    args = ["dense", "--left", str(tmp_path / "l.png"), "--right", str(tmp_path / "r.png")]
    assert (
        cli.main([*args, "--min-disparity", "0", "--num-disparities", "48", "--out", str(out)]) == 0
    )
    d = np.load(out / "disparity.npy")
    assert d.dtype == np.float32 and d.shape == (H, W)
    matched = cv2.imread(str(out / "matched.png"), cv2.IMREAD_GRAYSCALE) == 255
    assert (~matched[:, :20]).mean() > 0.99  # no right pixel sees the left border
    assert np.nanmedian(d) == pytest.approx(24.0, abs=0.1)
    # the stand-alone mode fills what it rejected, from the background: here the same plane,
    # within the 3x3 matcher's own error on this texture (its matches: 99 % within 1 px)
    border = np.abs(d[:, :20] - 24.0)
    assert np.isfinite(d).all() and np.median(border) < 0.5 and border.max() < 1.5


def test_background_filling_gives_an_occlusion_the_surface_behind():
    disp = np.full((20, 60), 10.0, np.float32)
    disp[:, 20:30] = 30.0  # a near object
    disp[:, 30:36] = np.nan  # beside it, background the other camera does not see
    disp[:, :3] = np.nan  # the left border
    disp[5, 40] = np.nan  # an isolated rejection
    filled = fill_background(disp)
    assert np.allclose(filled[:, 30:36], 10.0)  # not the object's 30
    assert np.allclose(filled[:, :3], 10.0) and filled[5, 40] == pytest.approx(10.0)
    assert np.array_equal(filled[:, 20:30], disp[:, 20:30])  # matched pixels keep their value
    assert np.isnan(fill_background(np.full((4, 8), np.nan, np.float32))).all()


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--min-disparity", "0", "--num-disparities", "50"], "multiple of 16"),
        (["--min-disparity", "0"], "needs --left"),
    ],
)
def test_standalone_cli_rejects_bad_input(tmp_path, capsys, extra, message):
    write_image(tmp_path / "l.png", np.zeros((H, W, 3), np.uint8))
    write_image(tmp_path / "r.png", np.zeros((H, W, 3), np.uint8))
    out = tmp_path / "out"
    args = ["dense", "--left", str(tmp_path / "l.png"), "--right", str(tmp_path / "r.png")]
    assert cli.main([*args, *extra, "--out", str(out)]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_standalone_cli_rejects_images_of_different_size(tmp_path, capsys):
    write_image(tmp_path / "l.png", np.zeros((H, W, 3), np.uint8))
    write_image(tmp_path / "r.png", np.zeros((H, W + 2, 3), np.uint8))
    args = ["dense", "--left", str(tmp_path / "l.png"), "--right", str(tmp_path / "r.png")]
    rc = cli.main(
        [*args, "--min-disparity", "0", "--num-disparities", "16", "--out", str(tmp_path / "o")]
    )
    assert rc == 2 and "differ in size" in capsys.readouterr().err


def test_points_below_the_floor_are_flagged():
    from pipeline.dense import below_floor

    left = cv.robot_to_camera_pose(0, 0, 0, 0.4, 0.0)
    up = left[:3, :3].T @ np.array([0, 0, 1.0])
    rays = cv.pixel_rays(K, W, H)
    z_floor = 0.4 / -(rays @ up)  # depth where each downward ray meets the floor
    depth = np.full((H, W), 2.0, np.float32)
    row = H - 1  # bottom row: the floor is nearer than 2 m there
    assert below_floor(depth, K, up, 0.4)[row].all()
    depth[row] = z_floor[row] * 1.01  # 1 % beyond the floor: within the 3 cm tolerance
    assert not below_floor(depth, K, up, 0.4)[row].any()
    assert not below_floor(depth, K, up, 0.4)[: H // 2].any()  # upward rays never go below


def _floor_and_brick_wall(baseline, height=0.4, wall_z=2.0):
    """A level pair (right camera ``baseline`` to the right) over a textured floor, facing
    a brick wall, whose courses run along the baseline: (left, right, the left's GT
    z-depth, the left's wall pixels)."""
    rng = np.random.default_rng(3)
    floor_tex = _texture(rng)
    # bricks: 16-texel courses, a joint every 40 texels, staggered by half a brick
    rows, cols = np.mgrid[0:1024, 0:1024]
    course = rows // 16
    joint = (cols + 20 * (course % 2)) % 40 < 4
    bricks = np.where((rows % 16 < 4) | joint, 60.0, 200.0)
    wall_tex = cv2.GaussianBlur(
        (bricks + 0.2 * (_texture(rng) - 128)).astype(np.float32), (0, 0), 1
    )

    def view(x):
        rays = cv.pixel_rays(K, W, H)
        to_floor = np.where(rays[..., 1] > 1e-9, height / np.maximum(rays[..., 1], 1e-9), np.inf)
        to_wall = wall_z / rays[..., 2]
        wall = to_wall < to_floor
        X = np.array([x, 0.0, 0.0]) + np.minimum(to_wall, to_floor)[..., None] * rays
        u = ((X[..., 0] / 4.0 + 0.5) * 1024).astype(np.float32)
        on_floor = cv2.remap(
            floor_tex, u, (X[..., 2] / 4.0 * 1024).astype(np.float32), cv2.INTER_LINEAR
        )
        on_wall = cv2.remap(
            wall_tex, u, ((X[..., 1] + 1.5) / 4.0 * 1024).astype(np.float32), cv2.INTER_LINEAR
        )
        return np.where(wall, on_wall, on_floor).clip(0, 255).astype(np.uint8), X[..., 2], wall

    left, z_true, wall = view(0.0)
    right = view(baseline)[0]
    return left, right, z_true, wall


def test_the_floor_test_claims_no_wall_whose_courses_run_along_the_baseline(monkeypatch):
    """Under the floor's warp such a wall still correlates a few pixels of disparity off
    (baselines mission, 0.1 m pair: the floor's depth given to a side wall 30 % too far);
    the floor's score must peak at the floor's disparity."""
    from pipeline.dense import floor as floor_mod

    B = 0.1
    left, right, z_true, wall = _floor_and_brick_wall(B)
    T = np.eye(4)
    T[0, 3] = B
    up = np.array([0.0, -1.0, 0.0])  # a level camera: y points down

    def claims():
        z = floor_mod.floor_depth(left, right, K, T, up, 0.4, 0.6)
        wrong = (z > 0) & wall & (np.abs(z / z_true - 1) > 0.05)
        return (z > 0)[~wall].mean(), wrong.sum()

    floor_share, wrong = claims()
    monkeypatch.setattr(floor_mod, "PEAK_SHIFT_PX", 0.0)  # no peak test: agreement alone
    wrong_before = claims()[1]
    # measured: 989 px against 3539 of the wall's 56 000; the floor 0.843 against 0.912,
    # the rows of floor half a window from the wall, which now fails the test
    assert wrong_before > 0.05 * wall.sum() and wrong < 0.35 * wrong_before
    assert floor_share > 0.8


def test_dense_stage_writes_its_files_and_fails_after_a_failed_calibration(
    tiny_run, tmp_path, monkeypatch
):
    from ..conftest import TINY, copy_run

    copy_run(tiny_run, tmp_path)
    monkeypatch.chdir(tmp_path)
    sdir = tmp_path / "renders" / "tiny" / "s01"
    for side in ("left", "right"):
        write_image(sdir / f"{side}.png", np.full((120, 160, 3), 128, np.uint8))
    for sid in ("s00", "s01"):
        for stage in ("calibrate", "sparse", "dense"):
            assert cli.main([stage, "--config", str(TINY), "--station", sid]) == 0
    from pipeline.io import read_json

    pdir = tmp_path / "results" / "tiny" / "pairs"
    ok = read_json(pdir / "s00" / "dense.json")
    assert ok["status"] == "ok" and ok["disparity_range_px"]["num"] % 16 == 0
    depth = np.load(pdir / "s00" / "depth.npy")
    assert depth.dtype == np.float32 and depth.shape == (120, 160)
    mask = cv2.imread(str(pdir / "s00" / "mask.png"), cv2.IMREAD_GRAYSCALE)
    assert set(np.unique(mask)) <= {0, 128, 255}
    assert ((mask > 0) == (depth > 0)).all()
    failed = read_json(pdir / "s01" / "dense.json")
    assert failed["status"] == "failed" and failed["reason"].startswith("calibration failed")
    assert not np.load(pdir / "s01" / "depth.npy").any()


def test_hole_rims_drop_the_rim_of_large_holes_only():
    from pipeline.vision.stereo import hole_rims

    valid = np.ones((40, 60), bool)
    valid[10:20, 20:30] = False  # a 100-pixel hole
    valid[30, 5] = False  # an isolated rejection
    rim = hole_rims(valid, 50, (2, 1))
    ys, xs = np.nonzero(rim)
    # two columns either side along the rows, one row above and below across them
    assert xs.min() == 18 and xs.max() == 31 and ys.min() == 9 and ys.max() == 20
    assert rim.sum() == 14 * 12 - 100
    assert not rim[29:32, 3:8].any()  # a small hole keeps its rim
    assert not hole_rims(valid, 50, (0, 0)).any()


def test_hole_rims_remove_the_foreground_smeared_past_a_depth_edge():
    """A near plane's right edge against a far one beyond the search range (a doorway)."""
    rng = np.random.default_rng(3)
    tex = _texture(rng, 512).astype(np.uint8)
    far = _texture(np.random.default_rng(4), 512).astype(np.uint8)
    d_near, d_far, edge = 40, 4, 160
    left = far[:H, 100 : 100 + W].copy()
    right = far[:H, 100 + d_far : 100 + d_far + W].copy()
    left[:, :edge] = tex[:H, 100 : 100 + edge]
    right[:, : edge - d_near] = tex[:H, 100 + d_near : 100 + edge]
    truth = np.where(np.arange(W) < edge, d_near, d_far)[None, :].repeat(H, 0)

    def gross(d):
        ok = np.isfinite(d)
        return int((ok & (np.abs(d - truth) > 3)).sum())

    # measured: 1648 -> 712 at the default window (7), 569 -> 137 at 5 (the rims are in
    # pixels, so a larger window's wider smear keeps more of itself)
    for block, share in ((PARAMS.block_size, 0.5), (5, 0.35)):
        params = dataclasses.replace(PARAMS, block_size=block)
        # the search range holds only the near plane: the far side is a hole, as at a doorway
        kept = disparity(left, right, 24, 32, params)
        no_rim = disparity(left, right, 24, 32, dataclasses.replace(params, hole_rim_px=(0, 0)))
        assert gross(no_rim) > 0  # SGBM smears the near disparity past the edge
        assert gross(kept) < share * gross(no_rim), block
        assert np.isfinite(kept[:, 60 : edge - 10]).mean() > 0.9  # the near plane stays


def _wall_pair(seed=5):
    """A 1-m pair beside a textured wall seen at a grazing angle (the corridor case)."""
    rng = np.random.default_rng(seed)
    tex = _texture(rng, 2048, blur=5.0)  # 3-cm grain: no aliasing down the wall
    T = pose.planar_relative_pose(0.0, -1.0, math.radians(4), 0.4, 0.0)
    normal = np.array([1.0, 0.0, 0.25])
    normal /= np.linalg.norm(normal)
    dist = 2.0  # the right camera 1 m from the wall, the left 2 m
    left, z = _view_of_plane(tex, np.eye(4), normal, dist, extent=12.0)
    right, _ = _view_of_plane(tex, T, normal, dist, extent=12.0)
    on_wall = (z > 0.3) & (z < 12.0)
    return left, right, T, normal, np.where(on_wall, z, 0.0), on_wall


def _sweep_wall(matched_normal=None):
    """The sweep of `_wall_pair`, SGBM having matched a strip of it (of another plane if
    ``matched_normal``: a direction a little off, as SGBM's normals of a grazing wall are).
    """
    left, right, T, normal, z_true, on_wall = _wall_pair()
    up = np.array([0.0, -1.0, 0.0])  # OpenCV camera: y down
    strip = z_true.copy()
    if matched_normal is not None:
        rays = cv.pixel_rays(K, W, H)
        strip = 2.0 / (rays @ matched_normal)
    matched = np.zeros_like(z_true)
    matched[100:140, :] = strip[100:140, :]
    free = matched == 0
    depth, info = sweep_planes(left, right, K, T, up, matched, free, 0.7, 15.0)
    assert not (depth[~free] > 0).any()  # only free pixels are claimed
    wall = free & on_wall
    claimed = wall & (depth > 0)
    rel = np.abs(depth[claimed] / z_true[claimed] - 1)
    # stereo's own limit: the relative error of a 0.25 px disparity error at that depth
    theory = z_true[claimed] * 0.25 / (K[0, 0] * np.linalg.norm(T[:3, 3]))
    walls = [p for d in info["directions"] if d["name"] != "ceiling" for p in d["planes"]]
    return claimed.sum() / wall.sum(), rel, rel / theory, normal, walls


def test_plane_sweep_gives_the_depth_of_a_wall_seen_at_a_grazing_angle():
    share, rel, over_theory, _, _ = _sweep_wall()
    assert share > 0.6  # measured 0.75 (seeds 5 to 7)
    assert np.median(rel) < 0.002  # 0.0007
    assert np.percentile(over_theory, 99) < 3  # 2.1: within stereo's limit
    assert np.mean(rel > 0.05) < 0.005  # 0


def test_plane_sweep_refits_a_wall_direction_that_is_a_little_off():
    """SGBM's strip gives a direction 1.5 degrees off; the refit turns it back."""
    _, _, _, normal, _ = _sweep_wall()
    turn = math.radians(1.5)
    c, s = math.cos(turn), math.sin(turn)
    off = np.array([c * normal[0] + s * normal[2], 0.0, -s * normal[0] + c * normal[2]])
    share, rel, over_theory, normal, walls = _sweep_wall(off)
    assert share > 0.6  # measured 0.74
    assert np.percentile(over_theory, 99) < 3  # 2.2
    angles = [math.degrees(math.acos(min(1.0, abs(np.dot(p["normal"], normal))))) for p in walls]
    assert min(angles) < 0.3  # measured 0.16; without the refits 3.5


def test_depth_edges_are_matched_neighbours_off_the_plane_at_another_depth():
    """Beside a claim on a wall: the same wall matched further down it (a grazing view),
    a perpendicular wall at a corner, an object before the wall; only the last is an edge.
    """
    from pipeline.dense.planes import _beside_depth_edge

    rays = cv.pixel_rays(K, W, H)
    wall = np.array([1.0, 0.0, 0.25]) / np.linalg.norm([1.0, 0.0, 0.25])
    z_wall = 2.0 / (rays @ wall)  # the wall n . X = 2 m
    z_wall = np.where(z_wall > 0, z_wall, 0.0)
    claim = np.zeros((H, W), bool)
    best_depth = np.zeros((H, W))
    y, x = 120, 100
    claim[y, x] = True
    best_depth[y, x] = z_wall[y, x]
    best_plane = np.zeros((H, W), int)
    candidates = [(None, None, None, wall)]

    def edge(matched):
        return _beside_depth_edge(claim, candidates, best_plane, best_depth, matched, rays, 5)[y, x]

    along = np.zeros((H, W))
    along[y, x + 5] = z_wall[y, x + 5]  # same wall, 5 px on: depth differs by > 5 %
    assert abs(along[y, x + 5] / z_wall[y, x] - 1) > 0.05
    assert not edge(along)
    corner = np.zeros((H, W))
    corner[y, x + 3] = z_wall[y, x] * 1.01  # another plane, about the claim's depth
    assert not edge(corner)
    before = np.zeros((H, W))
    before[y + 4, x] = 0.8 * z_wall[y + 4, x]  # a table's rim before the wall
    assert edge(before)
    assert not edge(np.zeros((H, W)))


def test_a_claim_seen_through_a_narrow_gap_in_a_nearer_surface_is_hidden():
    """A far plane's claim between matched pixels of a nearer wall 15 px apart is a thin
    object's (hard mission s02: a table leg at 2.5 m claimed on a wall 8.4 m away, 651 px);
    through a doorway 60 px wide, 10 % behind (a bookcase's back), or with the nearer
    surface on one side only, it stands.
    """
    from pipeline.dense.planes import GAP_MARGIN, GAP_PX, _behind_both_sides

    y, x = 120, 100

    def hidden(before, after, behind=2.5, sides=(3.0, 3.2), axis=1):
        """The claim at ``x``, ``behind`` times the far side's depth, with the nearer
        surface ``before`` px before it and ``after`` px after it (0: none that side)."""
        matched = np.zeros((H, W))
        lo, hi = x - before, x + after
        if axis == 1:
            matched[:, : lo + 1] = sides[0] if before else 0.0
            matched[:, hi:] = sides[1] if after else 0.0
        else:
            matched[: lo + 1, :] = sides[0] if before else 0.0
            matched[hi:, :] = sides[1] if after else 0.0
        depth = np.zeros((H, W))
        at = (y, x) if axis == 1 else (x, y)
        depth[at] = max(sides) * behind
        return _behind_both_sides(depth, matched)[at]

    assert hidden(7, 8)  # the leg
    assert hidden(7, 8, axis=0)  # a rail: the gap along the column
    assert hidden(GAP_PX, GAP_PX) and not hidden(GAP_PX + 1, 5) and not hidden(5, GAP_PX + 1)
    assert not hidden(30, 30)  # a doorway
    assert not hidden(7, 8, behind=1.1)  # the back of a bookcase between its boards
    assert hidden(7, 8, behind=1 + GAP_MARGIN + 0.01)
    assert not hidden(7, 8, behind=1 + GAP_MARGIN - 0.01)
    # far beyond one side, 5 % beyond the other: the far wall's edge
    assert not hidden(7, 8, behind=1.05, sides=(3.0, 7.0))
    assert not hidden(7, 0) and not hidden(0, 8)  # the nearer surface on one side only
    # an image narrower than the gap: nothing matched in the row is no side
    small = np.zeros((5, 10))
    claim = np.zeros((5, 10))
    claim[2, 5] = 8.0
    assert not _behind_both_sides(claim, small).any()


def test_plane_sweep_claims_nothing_where_the_views_disagree():
    left, _, T, _, z_true, _ = _wall_pair()
    other = _texture(np.random.default_rng(99), 512)[:H, :W].astype(np.uint8)
    matched = np.zeros_like(z_true)
    matched[100:140, :] = z_true[100:140, :]
    up = np.array([0.0, -1.0, 0.0])
    depth, info = sweep_planes(left, other, K, T, up, matched, matched == 0, 0.7, 15.0)
    assert (depth > 0).mean() < 0.002


def test_plane_homography_maps_points_of_its_plane_and_gives_their_scale():
    T = pose.planar_relative_pose(0.0, -1.0, math.radians(10), 0.4, 0.0)
    normal = np.array([0.6, 0.0, 0.8])
    offset = 3.0
    Hm = plane_homography(K, T, normal, offset)
    # points of the plane, seen by the left camera, projected into both
    rays = cv.pixel_rays(K, W, H)[::40, ::40].reshape(-1, 3)
    pts = rays * (offset / (rays @ normal))[:, None]
    uv_l, _ = cv.project_points(pts, K, np.eye(4))
    uv_r, _ = cv.project_points(pts, K, T)
    mapped = np.c_[uv_l, np.ones(len(uv_l))] @ Hm.T
    assert np.allclose(mapped[:, :2] / mapped[:, 2:], uv_r, atol=1e-6)
    # the floor homography is the plane up . X = -height
    up = np.array([0.0, -1.0, 0.0])
    assert np.allclose(floor_homography(K, T, up, 0.4), plane_homography(K, T, up, -0.4))
    # a pure zoom by 2 has scale 2 everywhere
    zoom = np.diag([2.0, 2.0, 1.0])
    assert plane_scale(zoom, (0, 0, W, H), np.ones((H, W), bool)) == pytest.approx(2.0)


def test_dense_stage_refuses_a_calibration_without_its_floor_plane(
    tiny_run, tmp_path, monkeypatch, capsys
):
    """The floor test takes the floor the calibration found, never the nominal mount."""
    import json

    from ..conftest import TINY, copy_run

    copy_run(tiny_run, tmp_path)
    monkeypatch.chdir(tmp_path)
    for stage in ("calibrate", "sparse"):
        assert cli.main([stage, "--config", str(TINY), "--station", "s00"]) == 0
    path = tmp_path / "results" / "tiny" / "pairs" / "s00" / "calib.json"
    calib = json.loads(path.read_text())
    assert calib["floor_plane"]["source"] == "mount"  # exact mounts: the nominal floor
    del calib["floor_plane"]
    path.write_text(json.dumps(calib))
    assert cli.main(["dense", "--config", str(TINY), "--station", "s00"]) == 2
    assert "floor_plane" in capsys.readouterr().err
    assert not (path.parent / "dense.json").exists()
