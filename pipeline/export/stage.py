"""The export stage's driver (what it writes: `pipeline.export`)."""

from __future__ import annotations

import logging
import shutil
from pathlib import Path

import numpy as np

from pipeline import conventions as cv
from pipeline.config import Config
from pipeline.io import (
    InputError,
    read_json,
    read_ply_points,
    read_stations,
    staged_outputs,
    write_json,
)

log = logging.getLogger(__name__)

FORMATS = ("colmap", "tum", "geojson")
TUM_HEADER = "# timestamp tx ty tz qx qy qz qw"


class Unavailable(Exception):
    """A format's input failed upstream: the format is reported failed, not written."""


def map_views(map_dir: Path) -> dict[str, np.ndarray]:
    """The optimised ``T_world_cam`` of each view in the map (``s03/left`` ...).

    Raises:
        Unavailable: integrate did not give a map.
    """
    info = read_json(map_dir / "integrate.json")
    if info["status"] != "ok":
        raise Unavailable(f"integrate {info['status']}: {info['reason']}")
    return {
        name: np.array(T, float) for name, T in read_json(map_dir / "poses.json")["views"].items()
    }


def _sparse_points(pair_dir: Path) -> dict | None:
    """A station's sparse points (left camera frame), pixels and colours; None if it failed."""
    if read_json(pair_dir / "sparse.json")["status"] != "ok":
        return None
    data = np.load(pair_dir / "sparse.npz")
    _, colours = read_ply_points(pair_dir / "sparse.ply")
    if len(colours) != len(data["points"]):
        raise InputError(f"{pair_dir}: sparse.ply and sparse.npz hold different points")
    return {k: data[k] for k in ("points", "uv_left", "uv_right")} | {"colours": colours}


def colmap_model(cfg: Config, views: dict[str, np.ndarray], out: Path) -> dict:
    """Write the COLMAP model of the map's views and sparse points, and its images, to ``out``.

    Returns:
        what it holds: counts, and the mean reprojection error (px) of its points at the
        optimised poses.
    """
    import pycolmap

    shift = cv.COLMAP_PIXEL_SHIFT
    rec = pycolmap.Reconstruction()
    camera_ids: dict[tuple, int] = {}
    stations = sorted({name.split("/")[0] for name in views})
    for sid in stations:
        cams = read_json(cfg.renders_dir / sid / "cameras.json")
        sparse = _sparse_points(cfg.pairs_dir / sid)
        both = f"{sid}/left" in views and f"{sid}/right" in views
        image_ids = {}
        for side in ("left", "right"):
            name = f"{sid}/{side}"
            if name not in views:
                continue
            cam = cams[side]
            K = np.array(cam["K"], float)
            params = [K[0, 0], K[1, 1], K[0, 2] + shift, K[1, 2] + shift]
            key = (cam["robot"], cam["width"], cam["height"], *params)
            if key not in camera_ids:  # one camera per robot (per robot and K, if K varied)
                camera = pycolmap.Camera(
                    camera_id=len(camera_ids) + 1,
                    model="PINHOLE",
                    width=cam["width"],
                    height=cam["height"],
                    params=params,
                )
                rec.add_camera_with_trivial_rig(camera)
                camera_ids[key] = camera.camera_id
            src = cfg.renders_dir / sid / f"{side}.png"
            if not src.is_file():
                raise InputError(f"{src}: image not found (its view is in the map)")
            (out / "images" / sid).mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, out / "images" / sid / f"{side}.png")
            uv = sparse[f"uv_{side}"] + shift if both and sparse else np.zeros((0, 2))
            image_ids[side] = rec.num_images() + 1
            image = pycolmap.Image(
                name=f"{name}.png",
                keypoints=uv,
                camera_id=camera_ids[key],
                image_id=image_ids[side],
            )
            cam_from_world = cv.invert_pose(views[name])[:3]
            rec.add_image_with_trivial_frame(image, pycolmap.Rigid3d(cam_from_world))
        if sparse is None or not both:
            continue
        # each of the station's points is seen by its two views, keypoint i in both
        T = views[f"{sid}/left"]
        X = sparse["points"] @ T[:3, :3].T + T[:3, 3]
        for i, (x, colour) in enumerate(zip(X, sparse["colours"], strict=True)):
            track = pycolmap.Track()
            track.add_element(image_ids["left"], i)
            track.add_element(image_ids["right"], i)
            rec.add_point3D(x, track, colour)
    rec.update_point_3d_errors()
    (out / "sparse" / "0").mkdir(parents=True)
    rec.write(str(out / "sparse" / "0"))
    return {
        "cameras": rec.num_cameras(),
        "images": rec.num_reg_images(),
        "points3D": rec.num_points3D(),
        "mean_reprojection_error_px": float(rec.compute_mean_reprojection_error()),
    }


def tum_lines(poses: list[tuple[float, np.ndarray]]) -> list[str]:
    """TUM trajectory lines (``timestamp tx ty tz qx qy qz qw``) of timed ``T_world_cam``."""
    from scipy.spatial.transform import Rotation

    lines = [TUM_HEADER]
    for t, T in sorted(poses, key=lambda p: p[0]):
        q = Rotation.from_matrix(T[:3, :3]).as_quat(canonical=True)  # x, y, z, w; w >= 0
        lines.append(" ".join(f"{v:.9g}" for v in (t, *T[:3, 3], *q)))
    return lines


def tum_trajectories(cfg: Config, views: dict[str, np.ndarray]) -> tuple[dict[str, dict], str]:
    """Per robot, the TUM lines of its optimised and its odometry trajectories; the clock.

    A robot's views are those of its tour that were captured; the optimised trajectory has
    the ones the map holds, the odometry one all of them (each view's prior pose). The
    timestamp is the capture's mission time, or, for hand-placed stations (no schedule),
    the station's place in the tour.
    """
    plan = read_json(cfg.plan_dir / "plan.json")
    stations = {s["id"]: s for s in read_stations(cfg.plan_dir)["stations"]}
    timed = plan["mode"] != "manual"
    out = {}
    for robot, tour in plan["tours"].items():
        odometry, optimised = [], []
        for i, task in enumerate(tour):
            sid, _, side = task.partition("/")
            station = stations.get(sid)
            if station is None or (timed and station.get("capture_time") is None):
                continue  # not a station (a city), or never captured
            side = side or next(s for s in ("left", "right") if station[s]["robot"] == robot)
            t = float(station["capture_time"]) if timed else float(i)
            odometry.append((t, np.array(station[side]["T_world_cam_prior"], float)))
            if f"{sid}/{side}" in views:
                optimised.append((t, views[f"{sid}/{side}"]))
        if odometry:
            out[robot] = {"odometry": tum_lines(odometry), "optimised": tum_lines(optimised)}
    return out, "mission time, s" if timed else "the station's place in the tour"


def floorplan_geojson(plan: dict) -> dict:
    """The floor plan (docs/DESIGN.md's form) as a GeoJSON FeatureCollection (world metres)."""
    from shapely.geometry import LineString, Polygon, mapping
    from shapely.geometry.polygon import orient

    features = []
    for kind in ("walls", "doors"):
        for i, (x1, y1, x2, y2) in enumerate(plan[kind]):
            features.append(
                {
                    "type": "Feature",
                    "geometry": mapping(LineString([(x1, y1), (x2, y2)])),
                    "properties": {"kind": kind[:-1], "id": f"{kind[:-1]}{i}"},
                }
            )
    for room in plan["rooms"]:
        polygon = orient(Polygon(room["polygon"]), 1.0)  # RFC 7946: exterior anticlockwise
        features.append(
            {
                "type": "Feature",
                "geometry": mapping(polygon),
                "properties": {"kind": "room", "id": room["id"], "area_m2": polygon.area},
            }
        )
    return {
        "type": "FeatureCollection",
        "frame": "colony's world frame: x, y in metres (not longitude, latitude)",
        "features": features,
    }


def _geojson(cfg: Config, out: Path) -> dict:
    plan = read_json(cfg.floorplan_dir / "floorplan.json")
    if plan["status"] != "ok":
        raise Unavailable(f"floorplan {plan['status']}: {plan['reason']}")
    collection = floorplan_geojson(plan)
    write_json(out / "floorplan.geojson", collection)
    return {
        "walls": len(plan["walls"]),
        "doors": len(plan["doors"]),
        "rooms": len(plan["rooms"]),
    }


def run(cfg: Config, formats: tuple[str, ...] = FORMATS) -> Path:
    """Write the chosen formats to ``results/<run>/export/``; returns that folder.

    A format whose input failed upstream is recorded as failed in ``export.json`` and
    writes nothing; the others are written.
    """
    unknown = [f for f in formats if f not in FORMATS]
    if unknown:
        raise InputError(f"--format: unknown {unknown}; expected some of {list(FORMATS)}")
    out_dir = cfg.folder("export")
    rec: dict = {"formats": {}}
    with staged_outputs(out_dir, replace_dir=True) as tmp:
        for fmt in formats:
            try:
                if fmt == "colmap":
                    done = colmap_model(cfg, map_views(cfg.map_dir), tmp / "colmap")
                elif fmt == "tum":
                    trajectories, clock = tum_trajectories(cfg, map_views(cfg.map_dir))
                    for robot, lines in trajectories.items():
                        for kind, text in lines.items():
                            path = tmp / "tum" / f"{robot}_{kind}.txt"
                            path.parent.mkdir(parents=True, exist_ok=True)
                            path.write_text("\n".join(text) + "\n")
                    done = {
                        "robots": sorted(trajectories),
                        "timestamps": clock,
                        "poses": {r: len(t["optimised"]) - 1 for r, t in trajectories.items()},
                    }
                else:
                    done = _geojson(cfg, tmp)
            except Unavailable as exc:  # raised before the format wrote anything
                rec["formats"][fmt] = {"status": "failed", "reason": str(exc)}
                log.warning("export %s: failed: %s", fmt, exc)
                continue
            rec["formats"][fmt] = {"status": "ok", "reason": None, **done}
            log.info("export %s: %s", fmt, done)
        write_json(tmp / "export.json", rec)
    return out_dir
