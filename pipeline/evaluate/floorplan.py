"""Floor-plan metrics: the estimated wall faces and rooms against the GT plan.

- Walls: both sets of segments are sampled every ``STEP`` metres. Precision is
  the share of the estimated wall length within the tolerance of a GT wall face,
  recall the share of the GT wall length within the tolerance of an estimated
  one, F1 their harmonic mean (at 5, 10 and 20 cm). The Chamfer distance is the
  mean of the two mean nearest-segment distances.
- Doors: an estimated door is correct when its centre lies within
  ``DOOR_TOLERANCE_M`` of a GT door's centre (one to one); precision and recall.
- Rooms: each GT room is matched to the estimated room it overlaps most
  (greedily, best pair first, one to one); IoU per GT room (0 when unmatched),
  and their mean.
- Traversability (`traversable_metrics`): the map's grid of where a robot may drive
  against the GT occupancy (obstacles grown by the robot radius), and routes
  planned on it between each robot's captures, checked against the GT.
"""

from __future__ import annotations

import numpy as np
from shapely.geometry import Polygon

from pipeline import conventions as cv
from pipeline.config import Config
from pipeline.evaluate.plan import route_collisions
from pipeline.io import read_json, read_occupancy
from pipeline.vision.routes import GridCosts, string_pull

STEP = 0.02
DOOR_TOLERANCE_M = 0.5
TOLERANCES_M = (0.05, 0.10, 0.20)
ROUTE_END_M = 0.1  # a route's ends left out of its check: half the robot's default radius


def sample_segments(segments, step: float = STEP) -> tuple[np.ndarray, np.ndarray]:
    """Points every ``step`` along the segments (M, 2) and the length each stands for (M,)."""
    pts, w = [], []
    for x1, y1, x2, y2 in segments:
        a, b = np.array([x1, y1]), np.array([x2, y2])
        length = float(np.linalg.norm(b - a))
        n = max(1, int(np.ceil(length / step)))
        t = (np.arange(n) + 0.5) / n
        pts.append(a + t[:, None] * (b - a))
        w.append(np.full(n, length / n))
    if not pts:
        return np.zeros((0, 2)), np.zeros(0)
    return np.concatenate(pts), np.concatenate(w)


def distance_to_segments(points: np.ndarray, segments) -> np.ndarray:
    """(N,) distance of each 2-D point to the nearest segment (inf when there are none)."""
    if len(segments) == 0:
        return np.full(len(points), np.inf)
    seg = np.asarray(segments, float)
    a, b = seg[:, :2], seg[:, 2:]
    ab = b - a
    L2 = np.maximum(np.sum(ab**2, axis=1), 1e-12)
    best = np.full(len(points), np.inf)
    for start in range(0, len(points), 4096):
        p = points[start : start + 4096, None, :]
        t = np.clip(np.sum((p - a) * ab, axis=2) / L2, 0, 1)
        d = np.linalg.norm(p - (a + t[..., None] * ab), axis=2)
        best[start : start + 4096] = d.min(axis=1)
    return best


def wall_metrics(estimated, gt) -> dict:
    """Precision, recall and F1 of the wall faces at each tolerance, and the Chamfer distance."""
    pe, we = sample_segments(estimated)
    pg, wg = sample_segments(gt)
    de, dg = distance_to_segments(pe, gt), distance_to_segments(pg, estimated)
    rows = []
    for tol in TOLERANCES_M:
        precision = float(np.sum(we * (de < tol)) / we.sum()) if len(we) else 0.0
        recall = float(np.sum(wg * (dg < tol)) / wg.sum()) if len(wg) else 0.0
        f1 = 2 * precision * recall / (precision + recall) if precision + recall else 0.0
        rows.append({"tolerance_m": tol, "precision": precision, "recall": recall, "f1": f1})
    chamfer = (
        0.5 * (np.sum(we * de) / we.sum() + np.sum(wg * dg) / wg.sum())
        if len(we) and len(wg)
        else None
    )
    return {
        "estimated_length_m": float(we.sum()),
        "gt_length_m": float(wg.sum()),
        "tolerances": rows,
        "chamfer_m": float(chamfer) if chamfer is not None else None,
    }


def room_metrics(estimated: list[dict], gt: list[dict]) -> dict:
    """IoU of every GT room with its one-to-one best-overlapping estimated room."""
    E = [Polygon(r["polygon"]).buffer(0) for r in estimated]
    G = [Polygon(r["polygon"]).buffer(0) for r in gt]
    pairs = []
    for i, g in enumerate(G):
        for j, e in enumerate(E):
            inter = g.intersection(e).area
            if inter > 0:
                pairs.append((inter / g.union(e).area, i, j))
    pairs.sort(reverse=True)
    used_g, used_e, iou = set(), set(), {}
    for v, i, j in pairs:
        if i not in used_g and j not in used_e:
            used_g.add(i)
            used_e.add(j)
            iou[i] = (v, j)
    rows = [
        {
            "gt_room": gt[i]["id"],
            "estimated_room": estimated[iou[i][1]]["id"] if i in iou else None,
            "iou": float(iou[i][0]) if i in iou else 0.0,
        }
        for i in range(len(G))
    ]
    return {
        "num_estimated": len(E),
        "num_gt": len(G),
        "rooms": rows,
        "mean_iou": float(np.mean([r["iou"] for r in rows])) if rows else None,
    }


def door_metrics(estimated, gt) -> dict:
    """Precision and recall of the doors by their centres."""
    ce = np.array([[0.5 * (a + c), 0.5 * (b + d)] for a, b, c, d in estimated]).reshape(-1, 2)
    cg = np.array([[0.5 * (a + c), 0.5 * (b + d)] for a, b, c, d in gt]).reshape(-1, 2)
    pairs = sorted(
        (float(np.linalg.norm(ce[i] - cg[j])), i, j) for i in range(len(ce)) for j in range(len(cg))
    )
    used_e, used_g = set(), set()
    for dist, i, j in pairs:
        if dist < DOOR_TOLERANCE_M and i not in used_e and j not in used_g:
            used_e.add(i)
            used_g.add(j)
    return {
        "num_estimated": len(ce),
        "num_gt": len(cg),
        "correct": len(used_e),
        "precision": len(used_e) / len(ce) if len(ce) else None,
        "recall": len(used_g) / len(cg) if len(cg) else None,
    }


def height_metrics(heights: dict | None, world: dict) -> dict:
    """The ceiling and door tops the floor plan read from the map, against the world's."""
    out = {}
    for key, gt_key in (("ceiling_m", "ceiling_height"), ("door_top_m", "door_height")):
        est = (heights or {}).get(key)
        out[key] = est
        out[f"{key[:-2]}_gt_m"] = world[gt_key]
        out[f"{key[:-2]}_error_m"] = None if est is None else est - world[gt_key]
    out["ceiling_source"] = (heights or {}).get("ceiling_source")
    return out


def _length(path: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


def capture_legs(plan: dict, views: dict) -> dict[str, list[tuple[str, str]]]:
    """Per robot, the consecutive pairs of its captures that are in the map."""
    legs = {}
    for robot, tour in plan["tours"].items():
        seen = [v for v in tour if v in views]
        legs[robot] = list(zip(seen[:-1], seen[1:], strict=True))
    return legs


def _trimmed(path: np.ndarray, end_m: float) -> np.ndarray:
    """The polyline less its first and last ``end_m`` metres (empty if it is shorter)."""
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    total = cum[-1]
    if total <= 2 * end_m:
        return np.empty((0, 2))
    keep = path[(cum > end_m) & (cum < total - end_m)]
    ends = [np.interp(d, cum, path[:, k]) for d in (end_m, total - end_m) for k in (0, 1)]
    return np.vstack([ends[:2], keep, ends[2:]])


def traversable_metrics(drive: dict, gt: dict, plan: dict, views: dict) -> dict:
    """The map's traversability grid against the GT occupancy, and routes planned on it.

    ``known_free_share``: GT free cells the map calls free; ``false_free_share``: of
    the map's free cells, those the GT calls occupied (each GT cell judged by the map
    cell holding its centre: the two grids' lattices may be offset by up to half a
    cell). Routes: for every two consecutive captures of a robot (at their positions
    in the map), a shortest path on the map's free cells (`GridCosts`, string-pulled
    as the planner does), checked against the GT (`route_collisions`). The first and
    last `ROUTE_END_M` of a route are left out of that check (``collision_free``):
    there the route starts at the capture's estimated position, and a pose error of a
    few cm puts a camera that stood at the edge of the GT's grown obstacles on them;
    ``collision_free_whole`` checks the routes whole. ``length_over_gt``: a route's
    length over that of the same planner's route on the GT grid, over the
    ``compared`` routes the GT planner also finds (its ends on GT-free cells).
    """
    est = cv.resampled(drive, gt, outside=cv.UNKNOWN)
    gt_free = gt["grid"] == cv.FREE
    est_free = est == cv.FREE
    cell_m2 = gt["resolution"] ** 2
    on_map = GridCosts(drive["grid"], drive["origin"], drive["resolution"])
    on_gt = GridCosts(gt["grid"], gt["origin"], gt["resolution"])
    paths, inner, planned, ratios, legs = {}, {}, 0, [], 0
    for robot, pairs in capture_legs(plan, views).items():
        for a, b in pairs:
            legs += 1
            pa, pb = (np.asarray(views[v])[:2, 3] for v in (a, b))
            try:
                path = string_pull(np.vstack([pa, on_map.path(pa, pb), pb]), on_map)
            except ValueError:  # an end on no free cell, or no way through free cells
                continue
            planned += 1
            paths.setdefault(robot, []).append(path.tolist())
            inner.setdefault(robot, []).append(_trimmed(path, ROUTE_END_M).tolist())
            try:  # the same planner on the GT grid: the route a robot knowing all would take
                best = _length(string_pull(np.vstack([pa, on_gt.path(pa, pb), pb]), on_gt))
            except ValueError:
                continue
            if best > 0:
                ratios.append(_length(path) / best)
    checked, whole = route_collisions(inner, gt), route_collisions(paths, gt)
    return {
        "known_free_share": float((est_free & gt_free).sum() / max(1, gt_free.sum())),
        "false_free_share": float((est_free & ~gt_free).sum() / max(1, est_free.sum())),
        "false_free_m2": float((est_free & ~gt_free).sum() * cell_m2),
        "unknown_share_of_gt_free": float(
            ((est == cv.UNKNOWN) & gt_free).sum() / max(1, gt_free.sum())
        ),
        "routes": {
            "legs": legs,
            "planned": planned,
            "collision_free": checked["legs"] - checked["legs_colliding"],
            "colliding_m": checked["colliding_m"],
            "collisions": checked["collisions"],
            "collision_free_whole": whole["legs"] - whole["legs_colliding"],
            "colliding_m_whole": whole["colliding_m"],
            "compared": len(ratios),
            "length_over_gt_median": float(np.median(ratios)) if ratios else None,
        },
    }


def floorplan_metrics(cfg: Config) -> dict:
    """Wall and room metrics of the floorplan stage."""
    est = read_json(cfg.floorplan_dir / "floorplan.json")
    if est["status"] == "skipped":  # a planning-only mission: no map, nothing to score
        return {"status": "skipped", "reason": est["reason"]}
    gt = read_json(cfg.world_dir / "floorplan_gt.json")
    walls = wall_metrics(est["walls"], gt["walls"])
    f1 = next(r["f1"] for r in walls["tolerances"] if r["tolerance_m"] == 0.10)
    rooms = room_metrics(est["rooms"], gt["rooms"])
    return {
        "heights": height_metrics(est.get("heights"), read_json(cfg.world_dir / "world.json")),
        "band_m": est.get("band_m"),
        "door_band_m": est.get("door_band_m"),
        "bands_from": est.get("bands_from"),
        "status": est["status"],
        "reason": est["reason"],
        "wall_f1_10cm": f1,
        "chamfer_m": walls["chamfer_m"],
        "room_mean_iou": rooms["mean_iou"],
        "num_walls": len(est["walls"]),
        "walls": walls,
        "doors": door_metrics(est["doors"], gt["doors"]),
        "rooms": rooms,
        "traversable": {
            **traversable_metrics(
                read_occupancy(cfg.floorplan_dir / "traversable.npz"),
                read_occupancy(cfg.world_dir / "occupancy.npz"),
                read_json(cfg.plan_dir / "plan.json"),
                read_json(cfg.map_dir / "poses.json")["views"],
            ),
            "grid": str(cfg.floorplan_dir / "traversable.npz"),
        },
        "floorplan": str(cfg.floorplan_dir / "floorplan.json"),
        "svg": str(cfg.floorplan_dir / "floorplan.svg"),
    }
