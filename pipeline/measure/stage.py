"""The measure stage's driver (what it does: `pipeline.measure`)."""

from __future__ import annotations

import logging
import time
from pathlib import Path

import numpy as np

from pipeline.config import Config
from pipeline.io import (
    FLOOR_MASK_VALUE,
    InputError,
    read_depth,
    read_json,
    read_map_scales,
    read_mask,
    read_ply_points,
    staged_outputs,
    write_json,
)
from pipeline.measure.objects import find_objects
from pipeline.vision.measuring import pair_distances, rectification_of

log = logging.getLogger(__name__)

#: a 3-D point is measured at the map's nearest point within this distance, m
SNAP_M = 0.1
#: the map's noise at a point: the spread of its points within this radius off their plane, m
NOISE_RADIUS_M = 0.05


def object_top(cfg: Config, plan: dict) -> float | None:
    """The height objects are cut below: the config's, or 0.3 m under the map's ceiling.

    None: auto, and the floor plan found no ceiling.
    """
    top = cfg.measure.object_max_height_m
    if top != "auto":
        return float(top)
    ceiling = (plan.get("heights") or {}).get("ceiling_m")
    return None if ceiling is None else float(ceiling) - 0.3


def run(cfg: Config) -> Path:
    """Find and measure the objects standing in the map; writes ``measure/objects.json``."""
    t0 = time.perf_counter()
    plan = read_json(cfg.floorplan_dir / "floorplan.json")
    rec: dict = {"status": "ok", "reason": None, "objects": []}
    if plan["status"] != "ok":
        status = "skipped" if plan["status"] == "skipped" else "failed"
        rec.update(status=status, reason=f"floorplan {plan['status']}: {plan['reason']}")
    elif object_top(cfg, plan) is None:
        rec.update(
            status="failed",
            reason="the floor plan found no ceiling height to cut objects below: set "
            "measure.object_max_height_m",
        )
    else:
        top = object_top(cfg, plan)
        points, _ = read_ply_points(cfg.map_dir / "global.ply", colours=False)
        walls = np.asarray(plan["walls"], float).reshape(-1, 4)
        angle = plan.get("dominant_angle_deg") or 0.0
        rec["objects"] = find_objects(points, walls, angle, top, cfg.measure)
        rec.update(top_m=top, axis_deg=angle, num_objects=len(rec["objects"]))
    rec["seconds"] = time.perf_counter() - t0
    with staged_outputs(cfg.folder("measure")) as tmp:
        write_json(tmp / "objects.json", rec)
    if rec["status"] == "ok":
        log.info("measure: %d objects", len(rec["objects"]))
    else:
        log.warning("measure: failed: %s", rec["reason"])
    return cfg.folder("measure")


def _view_depth(cfg: Config, view: str) -> dict:
    """A left view's depth map and what measuring in it needs.

    Its floor-plane pixels, K, rectified geometry, the map's scale of its pair and its
    optimised pose (None: not in the map).
    """
    sid, _, side = view.partition("/")
    if side != "left":
        raise InputError(f"--view {view}: depth maps are the left camera's; give {sid}/left")
    pdir = cfg.pairs_dir / sid
    if not (pdir / "dense.json").is_file():
        raise InputError(f"--view {view}: no dense result in {pdir}")
    dense = read_json(pdir / "dense.json")
    if dense["status"] != "ok":
        raise InputError(f"--view {view}: the station has no depth: {dense['reason']}")
    cam = read_json(cfg.renders_dir / sid / "cameras.json")["left"]
    K = np.array(cam["K"], float)
    T_lr = np.array(read_json(pdir / "calib.json")["T_left_right"], float)
    out = {
        "depth": read_depth(pdir / "depth.npy"),
        "floor": read_mask(pdir / "mask.png") == FLOOR_MASK_VALUE,
        "K": K,
        "rectification": rectification_of(dense, T_lr, K, cam["width"], cam["height"]),
        "scale": 1.0,
        "pose": None,
    }
    if (cfg.map_dir / "integrate.json").is_file():
        info = read_json(cfg.map_dir / "integrate.json")
        out["scale"] = float(read_map_scales(cfg.map_dir).get(sid, 1.0))
        views = read_json(cfg.map_dir / "poses.json")["views"] if info["status"] == "ok" else {}
        out["pose"] = np.array(views[view], float) if view in views else None
    return out


def measure_pixels(cfg: Config, view: str, pixels: np.ndarray) -> dict:
    """The distance between two pixels' points in a left view's depth map, with its std.

    The depth map is the pair's; the map may scale the pair (integrate's pair scales), and
    the points, distance and std are given at the map's scale. A pixel whose depth came
    from the floor-plane test has no stereo std, so the distance then has none.

    Raises:
        InputError: the view has no depth map, or a pixel has no depth.
    """
    v = _view_depth(cfg, view)
    d, sigma, p1, p2 = pair_distances(
        v["depth"],
        v["K"],
        v["rectification"],
        cfg.measure.disparity_sigma_px,
        pixels[:1],
        pixels[1:],
    )
    pts = np.vstack([p1, p2])
    for uv, p in zip(pixels, pts, strict=True):
        if not np.isfinite(p).all():
            raise InputError(f"--pixels: {view} has no depth at ({uv[0]:g}, {uv[1]:g})")
    iu, iv = np.rint(pixels).astype(int).T
    sources = ["floor plane" if v["floor"][b, a] else "stereo" for a, b in zip(iu, iv, strict=True)]
    s = v["scale"]
    out = {
        "view": view,
        "pixels": pixels,
        "sources": sources,
        "pair_scale": s,
        "points_camera": pts * s,
        "distance_m": float(d[0] * s),
        "sigma_m": float(sigma[0] * s) if sources == ["stereo", "stereo"] else None,
    }
    if v["pose"] is not None:
        out["points_world"] = (pts * s) @ v["pose"][:3, :3].T + v["pose"][:3, 3]
    return out


def measure_points(cfg: Config, points: np.ndarray) -> dict:
    """The distance between the map's points nearest two 3-D points, with its std.

    Each point's std is the map's own noise there: the RMS distance of the map points
    within 5 cm from their fitted plane.

    Raises:
        InputError: no map point lies within 0.1 m of a point.
    """
    from scipy.spatial import cKDTree

    cloud, _ = read_ply_points(cfg.map_dir / "global.ply", colours=False)
    if not len(cloud):
        raise InputError(f"{cfg.map_dir / 'global.ply'}: the map has no points")
    tree = cKDTree(cloud)
    dist, idx = tree.query(points)
    snapped, noise = cloud[idx], []
    for p, d, q in zip(points, dist, snapped, strict=True):
        if d > SNAP_M:
            raise InputError(f"--points: no map point within {SNAP_M} m of {tuple(p)} ({d:.2f} m)")
        near = cloud[tree.query_ball_point(q, NOISE_RADIUS_M)]
        spread = np.linalg.svd(near - near.mean(0), compute_uv=False) if len(near) >= 3 else [0]
        noise.append(float(spread[-1] / np.sqrt(max(len(near), 1))))
    return {
        "points": points,
        "map_points": snapped,
        "snap_m": dist,
        "noise_m": noise,
        "distance_m": float(np.linalg.norm(snapped[0] - snapped[1])),
        "sigma_m": float(np.hypot(*noise)),
    }
