"""The floorplan stage's driver (what it does: `pipeline.floorplan`)."""

from __future__ import annotations

import logging
import math
import time
from pathlib import Path

import numpy as np

from pipeline.config import Config
from pipeline.floorplan import traversable as tv
from pipeline.floorplan.heights import MIN_CEILING_M, bands, map_heights
from pipeline.floorplan.walls import (
    combine_bands,
    corners,
    dominant_angle,
    doors_between,
    end_caps,
    find_doors,
    find_faces,
    merge_door_faces,
    refine_angle,
    rooms_from_walls,
    unseen_gaps,
)
from pipeline.io import (
    InputError,
    read_json,
    read_ply_vertices,
    staged_outputs,
    write_image,
    write_json,
    write_occupancy,
)

log = logging.getLogger(__name__)

#: a wall seen only below the door tops must be at least this long, m
MIN_LOW_BAND_WALL = 1.0


def occupancy(xy: np.ndarray, resolution: float) -> tuple[np.ndarray, np.ndarray]:
    """(grid of point counts (H, W), origin (x, y) of cell (0, 0)) of 2-D points.

    The grid spans the cells that hold two points or more, and a cell round them: a
    lone point far off (a pixel matched at nearly zero disparity lands kilometres
    away) does not stretch it, and is left out.
    """
    if len(xy) == 0:
        return np.zeros((1, 1), np.int32), np.zeros(2)
    cells = np.floor(np.asarray(xy, dtype=np.float64) / resolution).astype(np.int64)
    keys, counts = np.unique(cells, axis=0, return_counts=True)
    if (counts >= 2).any():
        keys = keys[counts >= 2]
    lo, hi = keys.min(axis=0) - 1, keys.max(axis=0) + 1
    ij = cells - lo
    inside = ((ij >= 0) & (ij <= hi - lo)).all(axis=1)
    grid = np.zeros((hi - lo + 1)[::-1], np.int32)
    np.add.at(grid, (ij[inside, 1], ij[inside, 0]), 1)
    return grid, lo * resolution


def plan_svg(plan: dict, margin: float = 0.5, scale: float = 50.0) -> str:
    """The floor plan as SVG (y up, 50 px per metre): rooms filled, walls black, doors orange."""
    pts = [p for r in plan["rooms"] for p in r["polygon"]]
    pts += [p for x1, y1, x2, y2 in plan["walls"] + plan["doors"] for p in ((x1, y1), (x2, y2))]
    if not pts:
        return '<svg xmlns="http://www.w3.org/2000/svg" width="10" height="10"/>\n'
    arr = np.asarray(pts, float)
    x0, y0 = arr.min(axis=0) - margin
    x1, y1 = arr.max(axis=0) + margin
    width, height = (x1 - x0) * scale, (y1 - y0) * scale

    def px(x, y):
        return (x - x0) * scale, (y1 - y) * scale

    def line(seg, style):
        (ax, ay), (bx, by) = px(*seg[:2]), px(*seg[2:])
        return f'<line x1="{ax:.1f}" y1="{ay:.1f}" x2="{bx:.1f}" y2="{by:.1f}" {style}/>'

    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" height="{height:.0f}" '
        f'viewBox="0 0 {width:.0f} {height:.0f}">',
        f'<rect width="{width:.0f}" height="{height:.0f}" fill="white"/>',
    ]
    for r in plan["rooms"]:
        poly = " ".join("{:.1f},{:.1f}".format(*px(*p)) for p in r["polygon"])
        cx, cy = px(*np.mean(r["polygon"], axis=0))
        out.append(f'<polygon points="{poly}" fill="#e3f2fd"><title>{r["id"]}</title></polygon>')
        out.append(
            f'<text x="{cx:.1f}" y="{cy:.1f}" font-size="12" text-anchor="middle" '
            f'fill="#555">{r["id"]}</text>'
        )
    out += [line(w, 'stroke="black" stroke-width="3"') for w in plan["walls"]]
    door = 'stroke="#ef6c00" stroke-width="3" stroke-dasharray="6,4"'
    out += [line(d, door) for d in plan["doors"]]
    out.append("</svg>")
    return "\n".join(out) + "\n"


def height_bands(points: np.ndarray, normals: np.ndarray, params) -> dict:
    """The wall and door bands (m): the config's, or from the map's heights where ``auto``.

    Returns:
        ``{"band_m", "door_band_m", "bands_from", "heights"}``; a band is None when it
        is ``auto`` and the map shows no ceiling; ``bands_from`` says, per band, "map"
        or "config".
    """
    measured = map_heights(points, normals)
    found = bands(measured)
    chosen, source = {}, {}
    for i, key in enumerate(("band_m", "door_band_m")):
        given = getattr(params, key)
        chosen[key] = (found[i] if found else None) if given == "auto" else tuple(given)
        source[key] = "map" if given == "auto" else "config"
    return {**chosen, "bands_from": source, "heights": measured}


def extract(points: np.ndarray, normals: np.ndarray, params, cameras=None, origins=None) -> dict:
    """Walls, doors and rooms of a world-frame map (points and normals (N, 3)).

    ``cameras``: the map's camera centres (N, 3) or (N, 2), world; with them, the room
    raster also closes the unseen ends of the spaces they stood in (`end_caps`).
    ``origins``: per point (N, 2), the camera that saw it, world x-y; with them, a gap in
    a wall is seen through only where a sight line crosses it (`unseen_gaps`).
    """
    chosen = height_bands(points, normals, params)
    band_m, door_band_m = chosen["band_m"], chosen["door_band_m"]
    info = {
        "band_m": list(band_m) if band_m else None,
        "door_band_m": list(door_band_m) if door_band_m else None,
        "bands_from": chosen["bands_from"],
        "heights": chosen["heights"],
    }
    failed = {"walls": [], "doors": [], "rooms": [], "status": "failed"}
    if band_m is None or door_band_m is None:
        return {
            **failed,
            "reason": "the map shows no ceiling (no cluster of downward-facing points, and "
            f"its walls do not reach {MIN_CEILING_M} m) to place floorplan.band_m or "
            "door_band_m 'auto' under; give them in metres",
            **info,
        }
    z = points[:, 2]
    band = (z >= band_m[0]) & (z <= band_m[1])
    low = (z >= door_band_m[0]) & (z <= door_band_m[1])
    info.update(band_points=int(band.sum()), door_band_points=int(low.sum()))
    xy, nxy = points[band, :2], normals[band, :2]
    if len(xy) < params.min_points:
        return {
            **failed,
            "reason": f"{len(xy)} map points in the wall band {list(band_m)} m "
            f"(fewer than floorplan.min_points = {params.min_points})",
            **info,
        }
    low_xy, low_n = points[low, :2], normals[low, :2]
    low_origins = None if origins is None else np.asarray(origins, float)[low, :2]

    def faces_at(theta):
        args = (theta, params.min_points, params.max_gap_m, params.min_wall_length_m)
        high = find_faces(xy, nxy, *args)
        return high, find_faces(low_xy, low_n, *args)

    theta = dominant_angle(nxy)
    high, _ = faces_at(theta)
    refined = refine_angle(xy, high)
    if np.isfinite(refined):
        theta = refined
    high, low_faces = faces_at(theta)
    faces = combine_bands(high, low_faces, params.max_gap_m, MIN_LOW_BAND_WALL)
    walls, doors, closed = [], doors_between(faces, low_xy, params.door_behind_m), []
    for f in faces:
        closed.append(f.segment())
        s = f.s0
        for d0, d1 in find_doors(f, low_xy, params.door_behind_m):
            doors.append(f.segment(d0, d1))
            if d0 - s >= params.min_wall_length_m:
                walls.append(f.segment(s, d0))
            s = d1
        if f.s1 - s >= params.min_wall_length_m:
            walls.append(f.segment(s, f.s1))
    closed += doors  # a door closes its room for the room raster
    if params.close_unseen_gaps:
        closed += unseen_gaps(faces, low_xy, params.door_behind_m, low_origins)
        if cameras is not None and len(cameras):
            cams = np.asarray(cameras, float)[:, :2]
            closed += end_caps(faces, low_xy, params.door_behind_m, cams)
            closed += corners(faces, high, cams)
    doors = merge_door_faces(doors)
    polygons, raster = rooms_from_walls(closed, params.resolution_m, params.min_room_area_m2)
    rooms = [{"id": f"room{i}", "polygon": p.round(4).tolist()} for i, p in enumerate(polygons)]
    info.update(
        dominant_angle_deg=math.degrees(theta),
        num_faces=len(faces),
        num_faces_high_band=len(high),
        room_raster=raster,
    )
    return {"walls": walls, "doors": doors, "rooms": rooms, "status": "ok", "reason": None, **info}


def sight_origins(
    cfg: Config, integrate: dict, views: dict, station: np.ndarray | None
) -> np.ndarray | None:
    """Per point of ``global.ply``, the x-y of the left camera of the station that saw it.

    ``station``: the map's ``station`` property (an index into integrate.json's
    ``stations_in_map``); None for a map written without it, and then the result is None.
    """
    used = integrate.get("stations_in_map") or []
    if station is None or not used:
        return None
    centres = np.array([np.asarray(views[f"{sid}/left"])[:2, 3] for sid in used])
    if station.max(initial=0) >= len(used):
        raise InputError(
            f"{cfg.map_dir / 'global.ply'}: a point's station {int(station.max())} is not one "
            f"of integrate.json's {len(used)} stations_in_map"
        )
    return centres[station]


def run(cfg: Config) -> Path:
    """Cut the floor plan from the global map; returns the floorplan directory."""
    t0 = time.perf_counter()
    p = cfg.floorplan
    integrate = read_json(cfg.map_dir / "integrate.json")
    vert = read_ply_vertices(cfg.map_dir / "global.ply")
    fields = vert.dtype.names or ()

    def columns(*names):
        return np.stack([vert[n] for n in names], axis=1).astype(np.float64).reshape(-1, 3)

    points = columns("x", "y", "z")
    normals = columns("nx", "ny", "nz") if "nx" in fields else np.zeros_like(points)
    station = np.asarray(vert["station"]) if "station" in fields else None
    if integrate["status"] == "skipped":
        plan = {"walls": [], "doors": [], "rooms": [], "status": "skipped"}
        plan["reason"] = integrate["reason"]
    elif integrate["status"] != "ok":
        plan = {"walls": [], "doors": [], "rooms": [], "status": "failed"}
        plan["reason"] = f"integration failed: {integrate['reason']}"
    else:
        views = read_json(cfg.map_dir / "poses.json")["views"]
        centres = np.array([np.asarray(T)[:2, 3] for T in views.values()]).reshape(-1, 2)
        origins = sight_origins(cfg, integrate, views, station)
        plan = extract(points, normals, p, centres, origins)
    stood = centres if integrate["status"] == "ok" else np.empty((0, 2))
    drive, drive_origin = tv.traversable(
        points,
        stood,
        p.resolution_m,
        p.robot_radius_m,
        p.obstacle_band_m,
        p.floor_tolerance_m,
        p.obstacle_min_points,
    )
    plan = {"schema": 1, **plan}
    band_m = plan.get("band_m")  # None: no band was cut, the raster stays empty
    band = np.zeros(len(points), bool)
    if band_m:
        band = (points[:, 2] >= band_m[0]) & (points[:, 2] <= band_m[1])
    grid, origin = occupancy(points[band, :2], p.resolution_m)
    with staged_outputs(cfg.floorplan_dir) as tmp:
        write_occupancy(tmp / "occupancy.npz", grid, origin, p.resolution_m)
        write_occupancy(tmp / "traversable.npz", drive, drive_origin, p.resolution_m)
        write_image(tmp / "traversable.png", tv.image(drive))
        img = (
            255
            - np.clip(
                grid
                * (255.0 / max(1, np.percentile(grid[grid > 0], 90) if (grid > 0).any() else 1)),
                0,
                255,
            )
        ).astype(np.uint8)
        write_image(tmp / "occupancy.png", np.repeat(img[::-1, :, None], 3, axis=2))
        (tmp / "floorplan.svg").write_text(plan_svg(plan))
        plan["seconds"] = time.perf_counter() - t0
        write_json(tmp / "floorplan.json", plan)
    if plan["status"] == "ok":
        log.info(
            "floorplan: %d wall faces, %d doors, %d rooms (orientation %.1f deg)",
            len(plan["walls"]),
            len(plan["doors"]),
            len(plan["rooms"]),
            plan["dominant_angle_deg"],
        )
    else:
        log.warning("floorplan: %s: %s", plan["status"], plan["reason"])
    return cfg.floorplan_dir
