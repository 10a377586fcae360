"""The view stage's driver (what it does: `pipeline.view`)."""

from __future__ import annotations

import logging
import time
from pathlib import Path

import numpy as np

from pipeline import conventions as cv
from pipeline.config import Config
from pipeline.io import (
    InputError,
    mapped_clouds,
    read_depth,
    read_json,
    read_map_scales,
    read_stations,
    read_view_image,
    staged_outputs,
    write_depth,
    write_image,
    write_json,
)
from pipeline.view.splat import resample, splat

log = logging.getLogger(__name__)


def auto_viewpoints(cfg: Config, world: dict, stations: list[dict]) -> list[dict]:
    """``view.count`` seeded viewpoints in the spaces the stations stand in.

    From the building map the market plans on (``world.json``'s spaces, each a
    rectangle between wall faces): the spaces holding a station's camera, drawn by
    area; a uniform place in one at least ``view.wall_clearance_m`` from its sides, at
    the heights of ``view.heights_m`` in turn with their pitches, looking a uniform way.
    """
    p = cfg.view
    at = [tuple(st[side]["pose_prior"][:2]) for st in stations for side in ("left", "right")]
    spaces = []
    for space in world["rooms"]:
        x0, y0, x1, y1 = space["rect"]
        inner = (x0 + p.wall_clearance_m, y0 + p.wall_clearance_m)
        inner += (x1 - p.wall_clearance_m, y1 - p.wall_clearance_m)
        held = any(x0 <= x <= x1 and y0 <= y <= y1 for x, y in at)
        if held and inner[2] > inner[0] and inner[3] > inner[1]:
            spaces.append(inner)
    if not spaces:
        return []
    area = np.array([(x1 - x0) * (y1 - y0) for x0, y0, x1, y1 in spaces])
    rng = np.random.default_rng(p.seed)
    out = []
    for i in range(p.count):
        x0, y0, x1, y1 = spaces[rng.choice(len(spaces), p=area / area.sum())]
        x, y = rng.uniform([x0, y0], [x1, y1])
        k = i % len(p.heights_m)
        out.append(
            {
                "id": f"v{i:02d}",
                "x": float(x),
                "y": float(y),
                "z": float(p.heights_m[k]),
                "yaw_deg": float(rng.uniform(-180.0, 180.0)),
                "pitch_deg": float(p.pitches_deg[k]),
            }
        )
    return out


def choose(cfg: Config) -> Path:
    """Write the viewpoints, ``results/<run>/viewpoints/viewpoints.json``.

    The config's, or auto's; each with its ``T_world_cam``, and the mission's camera.
    """
    plan = read_stations(cfg.plan_dir)
    camera = plan["camera"]
    if cfg.view.viewpoints == "auto":
        world = read_json(cfg.world_dir / "world.json")
        viewpoints = auto_viewpoints(cfg, world, plan["stations"])
    else:
        viewpoints = [
            {"id": v.id or f"v{i:02d}", **{k: float(getattr(v, k)) for k in POSE_KEYS}}
            for i, v in enumerate(cfg.view.viewpoints)
        ]
    for v in viewpoints:
        v["T_world_cam"] = cv.robot_to_camera_pose(
            v["x"], v["y"], np.radians(v["yaw_deg"]), v["z"], np.radians(v["pitch_deg"])
        )
    camera = {k: camera[k] for k in ("K", "width", "height")}
    reason = None
    if not viewpoints:
        reason = (
            "auto: no space holds a station and is wider than twice view.wall_clearance_m "
            f"({cfg.view.wall_clearance_m} m)"
        )
    record = {"camera": camera, "views": viewpoints, "reason": reason}
    with staged_outputs(cfg.folder("viewpoints"), replace_dir=True) as tmp:
        write_json(tmp / "viewpoints.json", record)
    return cfg.folder("viewpoints")


def map_points(cfg: Config) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """Every mapped station's dense points in the world, their colours and footprints (m)."""
    pts, cols, spacing, stations = [], [], [], []
    for sid, local, world, colours in mapped_clouds(cfg.map_dir, cfg.pairs_dir):
        K = np.array(read_json(cfg.renders_dir / sid / "cameras.json")["left"]["K"], float)
        pts.append(world)
        cols.append(colours)
        spacing.append(local[:, 2] / K[0, 0])
        stations.append(sid)
    return np.concatenate(pts), np.concatenate(cols), np.concatenate(spacing), stations


def source_views(cfg: Config, stations: list[str]) -> list[dict]:
    """The mapped stations' left views: image, depth map (at the map's scale), K and pose."""
    poses = read_json(cfg.map_dir / "poses.json")["views"]
    scales = read_map_scales(cfg.map_dir)
    out = []
    for sid in stations:
        cams = read_json(cfg.renders_dir / sid / "cameras.json")
        out.append(
            {
                "K": np.array(cams["left"]["K"], float),
                "T_world_cam": np.array(poses[f"{sid}/left"], float),
                "image": read_view_image(cfg.renders_dir / sid, "left", cams),
                "depth": read_depth(cfg.pairs_dir / sid / "depth.npy") * scales.get(sid, 1.0),
            }
        )
    return out


def run(cfg: Config) -> Path:
    """Render the map from the chosen viewpoints; returns ``results/<run>/views``."""
    t0 = time.perf_counter()
    path = cfg.folder("viewpoints") / "viewpoints.json"
    if not path.is_file():
        raise InputError(f"{path}: not found; run `colony view --choose` first")
    record = read_json(path)
    cam = record["camera"]
    K, w, h = np.array(cam["K"], float), cam["width"], cam["height"]
    info = read_json(cfg.map_dir / "integrate.json")
    rec: dict = {"status": "ok", "reason": None, "stations": [], "views": []}
    if info["status"] != "ok":
        status = "skipped" if info["status"] == "skipped" else "failed"
        rec.update(status=status, reason=f"integrate {info['status']}: {info['reason']}")
    elif not record["views"]:
        rec.update(status="failed", reason=f"no viewpoint: {record.get('reason')}")
    views = rec["views"]
    with staged_outputs(cfg.folder("views"), replace_dir=True) as tmp:
        if rec["status"] == "ok":
            points, colours, spacing, rec["stations"] = map_points(cfg)
            sources = source_views(cfg, rec["stations"])
        for v in record["views"] if rec["status"] == "ok" else []:
            T = np.array(v["T_world_cam"], float)
            rgb, depth = splat(points, colours, spacing, K, T, w, h)
            rgb = resample(depth, K, T, sources, rgb)
            write_image(tmp / v["id"] / "render.png", rgb)
            write_depth(tmp / v["id"] / "depth.npy", depth)
            views.append({"id": v["id"], "drawn_share": float(np.mean(depth > 0))})
            log.info(
                "view %s: %.0f %% of the pixels drawn", v["id"], 100 * views[-1]["drawn_share"]
            )
        rec["seconds"] = time.perf_counter() - t0
        write_json(tmp / "views.json", rec)
    if rec["status"] != "ok":
        log.warning("view: %s: %s", rec["status"], rec["reason"])
    return cfg.folder("views")


POSE_KEYS = ("x", "y", "z", "yaw_deg", "pitch_deg")
