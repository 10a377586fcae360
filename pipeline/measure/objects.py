"""Objects of interest in the map: what stands on the floor apart from the walls.

The map's points between ``object_min_height_m`` above the floor and the top (under the
ceiling), farther than ``object_wall_clearance_m`` from every wall face of the floor
plan, are rastered in the building's own axes (the floor plan's dominant angle: the
walls', which furniture stands along) at ``object_resolution_m``. Cells with points,
closed over ``object_close_m`` gaps (a piece's faces seen apart), are cut into connected
regions; each region of ``object_min_points`` points or more is an object. Its box is
axis-aligned in the building's axes: width and depth from the 1st to the 99th percentile
of its points along each axis, height their 99th percentile. A region that reaches the
top is part of a wall the floor plan missed, not an object.
"""

from __future__ import annotations

import cv2
import numpy as np

from pipeline.config import MeasureConfig

#: a region whose points reach this close to the top is structure, not an object, m
TOP_MARGIN_M = 0.05


def wall_distance(xy: np.ndarray, walls: np.ndarray) -> np.ndarray:
    """Each point's distance (N,) to the nearest wall face ``[x1, y1, x2, y2]`` (M, 4)."""
    d = np.full(len(xy), np.inf)
    for x1, y1, x2, y2 in walls:
        a, ab = np.array([x1, y1]), np.array([x2 - x1, y2 - y1])
        t = np.clip((xy - a) @ ab / max(float(ab @ ab), 1e-12), 0.0, 1.0)
        d = np.minimum(d, np.linalg.norm(xy - (a + t[:, None] * ab), axis=1))
    return d


def find_objects(
    points: np.ndarray, walls: np.ndarray, angle_deg: float, top_m: float, p: MeasureConfig
) -> list[dict]:
    """The objects standing in the map (see the module's docstring), largest first.

    Args:
        points: (N, 3) map points, world frame (floor at z = 0).
        walls: (M, 4) the floor plan's wall faces.
        angle_deg: the building's axis (the floor plan's dominant angle), degrees.
        top_m: points at or above this height are left out (under the ceiling), m.
        p: the measure section.

    Returns:
        per object ``center`` (x, y), ``size`` (along the axis, across it, height),
        ``yaw`` (the axis, rad), ``footprint`` (four corners) and ``points``.
    """
    keep = (points[:, 2] > p.object_min_height_m) & (points[:, 2] < top_m)
    pts = points[keep]
    if len(walls):
        pts = pts[wall_distance(pts[:, :2], np.asarray(walls, float)) > p.object_wall_clearance_m]
    if len(pts) < p.object_min_points:
        return []
    yaw = np.radians(angle_deg)
    axes = np.array([[np.cos(yaw), np.sin(yaw)], [-np.sin(yaw), np.cos(yaw)]])
    local = pts[:, :2] @ axes.T  # along the axis, across it
    res = p.object_resolution_m
    origin = local.min(axis=0) - 2 * res
    ij = np.floor((local - origin) / res).astype(int)
    grid = np.zeros(ij.max(axis=0)[::-1] + 3, np.uint8)
    grid[ij[:, 1], ij[:, 0]] = 1
    size = 2 * int(round(p.object_close_m / (2 * res))) + 1
    grid = cv2.morphologyEx(grid, cv2.MORPH_CLOSE, np.ones((size, size), np.uint8))
    _, labels = cv2.connectedComponents(grid, connectivity=8)
    label = labels[ij[:, 1], ij[:, 0]]
    found = []
    for k in np.unique(label[label > 0]):
        mine = label == k
        if mine.sum() < p.object_min_points:
            continue
        height = float(np.percentile(pts[mine, 2], 99))
        if height >= top_m - TOP_MARGIN_M:
            continue
        lo, hi = np.percentile(local[mine], 1, axis=0), np.percentile(local[mine], 99, axis=0)
        corners = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])
        found.append(
            {
                "center": ((lo + hi) / 2) @ axes,
                "size": [float(hi[0] - lo[0]), float(hi[1] - lo[1]), height],
                "yaw": float(yaw),
                "footprint": corners @ axes,
                "points": int(mine.sum()),
            }
        )
    found.sort(key=lambda o: -o["points"])
    return [{"id": f"o{i}", **o} for i, o in enumerate(found)]
