"""The render stage's driver (what it does: `pipeline.render`)."""

from __future__ import annotations

import logging
import time
from pathlib import Path

import numpy as np

from pipeline import conventions as cv
from pipeline.config import Config
from pipeline.io import (
    InputError,
    gt_depth_path,
    read_json,
    read_stations,
    staged_outputs,
    write_cameras,
    write_depth,
    write_image,
)
from pipeline.render import sensor
from pipeline.render.mitsuba_backend import (
    Renderer,
    image_seed,
    linear_to_srgb8,
    rooms_at,
    scene_dict,
)

log = logging.getLogger(__name__)

SIDES = ("left", "right")


def load_station(cfg: Config, station_id: str) -> tuple[dict, dict]:
    """The camera record and the station record (GT poses included) of ``station_id``.

    Raises:
        InputError: the plan has no such station.
    """
    plan = read_stations(cfg.plan_dir, truth=True)
    for st in plan["stations"]:
        if st["id"] == station_id:
            return plan["camera"], st
    known = ", ".join(s["id"] for s in plan["stations"]) or "none"
    raise InputError(
        f"station {station_id!r} is not in {cfg.plan_dir / 'stations.json'} (stations: {known})"
    )


def cameras_record(camera: dict, station: dict, render_info: dict) -> dict:
    """A station's camera record, GT poses included (`write_cameras` splits it)."""
    rec = {"station": station["id"]}
    for side in SIDES:
        vp = station[side]
        rec[side] = {
            "robot": vp["robot"],
            "K": camera["K"],
            "width": camera["width"],
            "height": camera["height"],
            "T_world_cam": vp["T_world_cam"],
            "T_world_cam_prior": vp["T_world_cam_prior"],
        }
    rec["prior_bounds"] = station["prior_bounds"]
    rec["render"] = render_info
    return rec


def run(cfg: Config, station_id: str, threads: int | None = None) -> Path:
    """Render one station; returns its output directory.

    Args:
        cfg: the run config.
        station_id: a station of ``stations.json``.
        threads: Dr.Jit worker threads (None: one per core). The pixels do not depend on it.
    """
    camera, station = load_station(cfg, station_id)
    world = read_json(cfg.world_dir / "world.json")
    rcfg = cfg.render
    t0 = time.perf_counter()
    rooms = rooms_at(world, [station[s]["pose"][:2] for s in SIDES])
    scene = scene_dict(world, cfg.world_dir, focus_rooms=rooms)
    renderer = Renderer(scene, rcfg.variant, rcfg.max_depth, rcfg.sampler, threads, rcfg.denoiser)
    load_s = time.perf_counter() - t0
    K = np.array(camera["K"])
    w, h = camera["width"], camera["height"]
    hfov_deg = float(np.degrees(cv.hfov_from_intrinsics(K, w)))
    out_dir = cfg.renders_dir / station_id
    seconds = {}
    faults = {f.robot: f for f in cfg.failures.cameras}
    degraded: dict = {}
    with staged_outputs(out_dir, replace_dir=True) as tmp:
        for i, side in enumerate(SIDES):
            T = np.array(station[side]["T_world_cam"])
            t1 = time.perf_counter()
            seed = image_seed(rcfg.seed, station_id, side)  # independent noise per image
            rgb = renderer.rgb(T, hfov_deg, w, h, rcfg.spp, rcfg.near_clip, seed=seed)
            depth = renderer.z_depth(T, K, hfov_deg, w, h, rcfg.near_clip)
            fault = faults.get(station[side]["robot"])
            if fault is None:
                img = linear_to_srgb8(rgb, rcfg.exposure)
            else:  # the robot's camera is degraded (failures.cameras)
                t_capture = float(station.get("capture_time") or 0.0)
                rgb = sensor.degrade_linear(rgb, fault, t_capture)
                img = sensor.degrade_8bit(linear_to_srgb8(rgb, rcfg.exposure), fault, seed)
                degraded[side] = sensor.describe(fault, t_capture)
            write_image(tmp / f"{side}.png", img)
            write_depth(gt_depth_path(tmp, side), depth)
            seconds[side] = time.perf_counter() - t1
            done = i + 1
            left = (len(SIDES) - done) * (sum(seconds.values()) / done)
            log.info(
                "render %s: image %d/%d (%s) in %.1f s, %.1f s left",
                station_id,
                done,
                len(SIDES),
                side,
                seconds[side],
                left,
            )
        info = {
            "variant": renderer.variant,
            "spp": rcfg.spp,
            "denoiser": rcfg.denoiser,
            "sampler": rcfg.sampler,
            "light_focus_rooms": sorted(rooms),
            "max_depth": rcfg.max_depth,
            "exposure": rcfg.exposure,
            "near_clip": rcfg.near_clip,
            "scene_load_seconds": load_s,
            "seconds": seconds,
            "degraded": degraded,  # per side: the camera faults applied (failures.cameras)
        }
        write_cameras(tmp, cameras_record(camera, station, info))
    return out_dir


def render_views(cfg: Config, viewpoints_dir: Path, threads: int | None = None) -> Path:
    """Render the GT scene at the view stage's viewpoints (``viewpoints_dir/viewpoints.json``).

    Writes ``renders/<run>/views/<id>/gt.png`` and ``depth_gt.npy`` per viewpoint, with
    the mission's renderer settings (samples, denoiser, exposure), so the GT image is what
    a robot's camera there would have captured; returns that folder.
    """
    record = read_json(Path(viewpoints_dir) / "viewpoints.json")
    world = read_json(cfg.world_dir / "world.json")
    rcfg = cfg.render
    cam = record["camera"]
    K, w, h = np.array(cam["K"], float), cam["width"], cam["height"]
    hfov_deg = float(np.degrees(cv.hfov_from_intrinsics(K, w)))
    rooms = rooms_at(world, [(v["x"], v["y"]) for v in record["views"]])
    scene = scene_dict(world, cfg.world_dir, focus_rooms=rooms)
    renderer = Renderer(scene, rcfg.variant, rcfg.max_depth, rcfg.sampler, threads, rcfg.denoiser)
    out_dir = cfg.renders_dir / "views"
    with staged_outputs(out_dir, replace_dir=True) as tmp:
        for v in record["views"]:
            t0 = time.perf_counter()
            T = np.array(v["T_world_cam"], float)
            seed = image_seed(rcfg.seed, "views", v["id"])
            rgb = renderer.rgb(T, hfov_deg, w, h, rcfg.spp, rcfg.near_clip, seed=seed)
            write_image(tmp / v["id"] / "gt.png", linear_to_srgb8(rgb, rcfg.exposure))
            depth = renderer.z_depth(T, K, hfov_deg, w, h, rcfg.near_clip)
            write_depth(tmp / v["id"] / "depth_gt.npy", depth)
            log.info("render view %s in %.1f s", v["id"], time.perf_counter() - t0)
    return out_dir
