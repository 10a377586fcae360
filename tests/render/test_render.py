"""The render stage against the GT mesh: depth, projection, left/right consistency, files."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pipeline import conventions as cv
from pipeline.evaluate.render import MeshDistance, round_trip_errors
from pipeline.io import gt_depth_path, read_cameras, read_image, read_json, read_ply_mesh
from pipeline.render.mitsuba_backend import image_seed

from ..conftest import TINY


@pytest.fixture(scope="module")
def mesh(tiny_run, tiny_cfg):
    return read_ply_mesh(tiny_run / tiny_cfg.world_dir / "mesh.ply")


def _station(tiny_run, tiny_cfg, sid):
    sdir = tiny_run / tiny_cfg.renders_dir / sid
    cams = read_cameras(sdir, truth=True)
    depth = {s: np.load(gt_depth_path(sdir, s)) for s in ("left", "right")}
    return sdir, cams, depth


@pytest.mark.parametrize("sid", ["s00", "s01"])
def test_backprojected_gt_depth_lies_on_the_mesh(tiny_run, tiny_cfg, mesh, sid):
    _, cams, depth = _station(tiny_run, tiny_cfg, sid)
    distance = MeshDistance(*mesh)
    for side in ("left", "right"):
        K, T = np.array(cams[side]["K"]), np.array(cams[side]["T_world_cam"])
        assert (depth[side] > 0).mean() > 0.99  # a closed building: every ray hits something
        points, _ = cv.backproject_depth(depth[side], K, T)
        d = distance(points)
        assert (d < 0.01).mean() >= 0.99, f"{sid}/{side}: only {(d < 0.01).mean():.4f} within 1 cm"


def test_furniture_corner_projects_where_it_is_rendered(tiny_run, tiny_cfg):
    """Furniture top corners projected with K and T_world_cam land on their rendered depth."""
    world = read_json(tiny_run / tiny_cfg.world_dir / "world.json")
    checked = 0
    for sid in ("s00", "s01"):
        _, cams, depth = _station(tiny_run, tiny_cfg, sid)
        for side in ("left", "right"):
            K, T = np.array(cams[side]["K"]), np.array(cams[side]["T_world_cam"])
            h, w = depth[side].shape
            for f in world["furniture"]:
                wd, dd, hh = f["size"]
                c, s = np.cos(f["yaw"]), np.sin(f["yaw"])
                u, n = np.array([c, s]), np.array([-s, c])
                for a in (-1, 1):
                    # the front top corners face the room
                    xy = np.array(f["center"]) + a * u * wd / 2 + n * dd / 2
                    corner = np.array([[*xy, hh]])
                    uv, z = cv.project_points(corner, K, T)
                    iu, iv = np.round(uv[0]).astype(int)
                    if not (2 <= iu < w - 2 and 2 <= iv < h - 2) or z[0] <= 0:
                        continue
                    patch = depth[side][iv - 1 : iv + 2, iu - 1 : iu + 2]
                    if np.abs(patch - z[0]).min() > 0.2:
                        continue  # occluded by something nearer
                    # The GT surface seen in the 3x3 pixels around the projection passes
                    # within a few pixel footprints of the corner.
                    rays = cv.pixel_rays(K, w, h)[iv - 1 : iv + 2, iu - 1 : iu + 2].reshape(-1, 3)
                    pts = rays * patch.reshape(-1, 1)
                    pts = pts @ T[:3, :3].T + T[:3, 3]
                    footprint = z[0] / K[0, 0]
                    gap = np.linalg.norm(pts - corner, axis=1).min()
                    assert gap < 3 * footprint, (sid, side, f["id"], gap, footprint)
                    checked += 1
    assert checked >= 2


@pytest.mark.parametrize("sid", ["s00", "s01"])
def test_left_right_gt_depth_reproject_consistently(tiny_run, tiny_cfg, sid):
    _, cams, depth = _station(tiny_run, tiny_cfg, sid)
    K = np.array(cams["left"]["K"])
    TL, TR = np.array(cams["left"]["T_world_cam"]), np.array(cams["right"]["T_world_cam"])
    err = round_trip_errors(depth["left"], K, TL, depth["right"], TR)
    assert len(err) > 0.5 * depth["left"].size  # the pair overlaps
    assert np.median(err) < 0.5
    assert (err < 1.0).mean() > 0.85


def test_cameras_json_follows_the_contract(tiny_run, tiny_cfg):
    sdir, cams, depth = _station(tiny_run, tiny_cfg, "s00")
    raw = json.loads((sdir / "cameras.json").read_text())
    gt = json.loads((sdir / "cameras_gt.json").read_text())
    assert raw["schema"] == 1 and raw["station"] == "s00" == gt["station"]
    for side in ("left", "right"):
        rec = raw[side]
        # what the robots know, and the ground truth apart, laid out the same way
        assert set(rec) == {"robot", "K", "width", "height", "T_world_cam_prior"}
        assert set(gt[side]) == {"robot", "K", "width", "height", "T_world_cam"}
        assert (rec["width"], rec["height"]) == (160, 120)
        assert np.array(gt[side]["T_world_cam"]).shape == (4, 4)
        assert depth[side].dtype == np.float32 and depth[side].shape == (120, 160)
        img = read_image(sdir / f"{side}.png")
        assert img.shape == (120, 160, 3)
        assert 20 < img.mean() < 235  # exposed, neither black nor blown out
    assert raw["left"]["robot"] != raw["right"]["robot"]
    assert set(raw["prior_bounds"]) == {"dtheta_max", "dT_max"}
    assert raw["prior_bounds"]["dT_max"] > 0


def _same_files(a, b, station):
    for name in ("left.png", "right.png"):
        x, y = read_image(a / station / name), read_image(b / station / name)
        diff = np.abs(x.astype(int) - y.astype(int))
        assert diff.max() == 0, f"{station}/{name}: {(diff > 0).mean():.1%} of pixels differ"
    for name in ("left_depth_gt.npy", "right_depth_gt.npy"):
        assert np.array_equal(np.load(a / station / name), np.load(b / station / name)), name


def _plan_only(tiny_run, tiny_cfg, dst):
    shutil.copytree(tiny_run / tiny_cfg.world_dir, dst / tiny_cfg.world_dir)
    shutil.copytree(tiny_run / tiny_cfg.plan_dir, dst / tiny_cfg.plan_dir)


def test_a_render_does_not_depend_on_threads_order_or_what_the_process_did(
    tiny_run, tiny_cfg, in_tmp
):
    """One thread, the stations the other way round, in a process that rendered before."""
    from pipeline import render

    _plan_only(tiny_run, tiny_cfg, in_tmp)
    try:
        for st in reversed(tiny_cfg.plan.stations):
            render.run(tiny_cfg, st.id, threads=1)
    finally:
        import drjit as dr

        dr.set_thread_count(os.cpu_count())
    for st in tiny_cfg.plan.stations:
        _same_files(tiny_run / tiny_cfg.renders_dir, in_tmp / tiny_cfg.renders_dir, st.id)


def test_the_cli_renders_the_same_pixels_as_the_library_under_other_thread_settings(
    tiny_run, tiny_cfg, in_tmp
):
    _plan_only(tiny_run, tiny_cfg, in_tmp)
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    colony = Path(sys.executable).parent / "colony"
    for threads in ("3", "1"):
        proc = subprocess.run(
            [
                str(colony),
                "render",
                "--config",
                str(TINY),
                "--station",
                "s01",
                "--threads",
                threads,
            ],
            capture_output=True,
            text=True,
            env=env,
        )
        assert proc.returncode == 0, proc.stderr[-2000:]
        _same_files(tiny_run / tiny_cfg.renders_dir, in_tmp / tiny_cfg.renders_dir, "s01")


def test_every_image_has_its_own_fixed_seed():
    seeds = {image_seed(0, s, side) for s in ("s01", "s10", "s02") for side in ("left", "right")}
    assert len(seeds) == 6  # anagram station ids and the two sides all differ
    assert image_seed(0, "s01", "left") == 2333720756  # a fixed hash, not Python's hash()
    assert image_seed(1, "s01", "left") != image_seed(0, "s01", "left")


def test_the_denoiser_brings_few_samples_nearer_the_converged_image(tiny_run, tiny_cfg):
    """render.denoiser oidn at 4 spp against 256 spp: nearer than the noisy 4 spp image
    (s02's left view, grey-level RMS from 256 spp, measured: 7.3 noisy, 2.9 denoised;
    256 spp is 0.8 from 1024 spp),
    the same for every thread count, and the GT depth untouched."""
    from pipeline.io import read_json
    from pipeline.render.mitsuba_backend import Renderer, linear_to_srgb8
    from pipeline.render.stage import load_station, rooms_at, scene_dict

    cwd = os.getcwd()
    os.chdir(tiny_run)
    try:
        camera, station = load_station(tiny_cfg, "s02")
        world = read_json(tiny_cfg.world_dir / "world.json")
        rooms = rooms_at(world, [station[s]["pose"][:2] for s in ("left", "right")])
        scene = scene_dict(world, tiny_cfg.world_dir, focus_rooms=rooms)
    finally:
        os.chdir(cwd)
    K = np.array(camera["K"])
    w, h = camera["width"], camera["height"]
    hfov = float(np.degrees(cv.hfov_from_intrinsics(K, w)))
    T = np.array(station["left"]["T_world_cam"])
    rc = tiny_cfg.render

    def grey(img):
        return linear_to_srgb8(img, rc.exposure).astype(float).mean(axis=2)

    plain = Renderer(scene, rc.variant, rc.max_depth, rc.sampler, 2)
    reference = grey(plain.rgb(T, hfov, w, h, 256, rc.near_clip, seed=11))
    noisy = grey(plain.rgb(T, hfov, w, h, 4, rc.near_clip, seed=3))
    out = {}
    for threads in (2, 1):
        oidn = Renderer(scene, rc.variant, rc.max_depth, rc.sampler, threads, denoiser="oidn")
        out[threads] = oidn.rgb(T, hfov, w, h, 4, rc.near_clip, seed=3)
        assert np.array_equal(
            oidn.z_depth(T, K, hfov, w, h, rc.near_clip),
            plain.z_depth(T, K, hfov, w, h, rc.near_clip),
        )
    import drjit as dr

    dr.set_thread_count(os.cpu_count())
    np.testing.assert_array_equal(out[1], out[2])

    def rms(a):
        return float(np.sqrt(np.mean((a - reference) ** 2)))

    assert rms(grey(out[2])) < 0.7 * rms(noisy)
    with pytest.raises(ValueError, match="denoiser"):
        Renderer(scene, rc.variant, rc.max_depth, rc.sampler, 2, denoiser="optix")
