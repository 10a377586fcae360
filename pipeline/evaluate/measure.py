"""Measurement metrics: objects against the GT furniture, distances against GT depth's.

- **Objects.** A GT piece is found when an object's footprint overlaps its own by an IoU
  of `MATCH_IOU` or more (each object matches one piece, best overlap first). Over
  the found pieces: the centre's error (top view) and each size error, width and depth
  along the building's axes (the GT piece's sides turned to them) and height.
  ``found_share`` is over every GT piece, seen or not; objects that match no piece are
  counted.
- **Distances.** In each station's left depth map, `PAIRS_PER_STATION` seeded pixel pairs
  with both a stereo estimate and a GT depth: the distance the measure stage gives
  (`pipeline.vision.measuring`, the same code) against the distance between the GT
  points at the same pixels, and how often the error is within twice the stated std.
"""

from __future__ import annotations

import numpy as np

from pipeline.config import Config
from pipeline.io import (
    STEREO_MASK_VALUE,
    gt_depth_path,
    read_depth,
    read_json,
    read_map_scales,
    read_mask,
    read_stations,
)
from pipeline.vision.measuring import pair_distances, pixel_points, rectification_of

#: a GT piece is found by an object whose footprint overlaps its own by this IoU at least
MATCH_IOU = 0.5
PAIRS_PER_STATION = 200


def _footprint(piece: dict):
    """A GT piece's footprint (a shapely polygon)."""
    from shapely.geometry import Polygon

    c, yaw = np.asarray(piece["center"], float), piece["yaw"]
    half = np.asarray(piece["size"][:2], float) / 2
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half
    rot = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
    return Polygon(corners @ rot.T + c)


def _gt_size_along(piece: dict, axis: float) -> np.ndarray:
    """A GT piece's (width, depth, height) along the building's axes."""
    size = np.asarray(piece["size"], float)
    return size[[1, 0, 2]] if abs(np.sin(piece["yaw"] - axis)) > np.sqrt(0.5) else size


def object_metrics(found: dict, furniture: list[dict]) -> dict:
    """Objects against GT furniture (see the module's docstring)."""
    from shapely.geometry import Polygon

    objects = found["objects"]
    pieces = [_footprint(p) for p in furniture]
    pairs = []  # (IoU, object, piece), best overlap first
    for i, o in enumerate(objects):
        mine = Polygon(o["footprint"])
        for j, theirs in enumerate(pieces):
            iou = mine.intersection(theirs).area / max(mine.union(theirs).area, 1e-12)
            if iou >= MATCH_IOU:
                pairs.append((iou, i, j))
    pairs.sort(reverse=True)
    used_o, used_p, rows = set(), set(), []
    for iou, i, j in pairs:
        if i in used_o or j in used_p:
            continue
        used_o.add(i)
        used_p.add(j)
        piece = furniture[j]
        error = np.asarray(objects[i]["size"]) - _gt_size_along(piece, objects[i]["yaw"])
        rows.append(
            {
                "piece": piece["id"],
                "kind": piece["kind"],
                "object": objects[i]["id"],
                "iou": iou,
                "position_error_m": float(
                    np.linalg.norm(np.asarray(objects[i]["center"]) - piece["center"])
                ),
                "size_error_m": error,
            }
        )
    errors = np.abs([r["size_error_m"] for r in rows]).reshape(-1, 3)
    kinds = sorted({p["kind"] for p in furniture})
    return {
        "num_pieces": len(furniture),
        "num_objects": len(objects),
        "num_found": len(rows),
        "found_share": len(rows) / len(furniture) if furniture else None,
        "found_share_by_kind": {
            k: sum(r["kind"] == k for r in rows) / sum(p["kind"] == k for p in furniture)
            for k in kinds
        },
        "unmatched_objects": len(objects) - len(rows),
        "size_error_median_m": float(np.median(errors)) if len(rows) else None,
        "size_error_median_by_axis_m": np.median(errors, axis=0) if len(rows) else None,
        "position_error_median_m": (
            float(np.median([r["position_error_m"] for r in rows])) if rows else None
        ),
        "missed": [p["id"] for j, p in enumerate(furniture) if j not in used_p],
        "matches": rows,
    }


def distance_metrics(cfg: Config) -> dict:
    """Pixel-to-pixel distances in the left depth maps against the GT depth's.

    On the stereo pixels (the floor-plane test's have no stereo std), at the map's scale
    of each pair, as ``colony measure --view`` gives them.
    """
    rng = np.random.default_rng(0)
    errors, sigmas, truths = [], [], []
    scales = read_map_scales(cfg.map_dir)
    for st in read_stations(cfg.plan_dir)["stations"]:
        pdir = cfg.pairs_dir / st["id"]
        if not (pdir / "dense.json").is_file():
            continue
        dense = read_json(pdir / "dense.json")
        if dense["status"] != "ok":
            continue
        depth = read_depth(pdir / "depth.npy")
        stereo = read_mask(pdir / "mask.png") == STEREO_MASK_VALUE
        gt = read_depth(gt_depth_path(cfg.renders_dir / st["id"], "left"))
        cam = read_json(cfg.renders_dir / st["id"] / "cameras.json")["left"]
        K = np.array(cam["K"], float)
        T = np.array(read_json(pdir / "calib.json")["T_left_right"], float)
        rect = rectification_of(dense, T, K, cam["width"], cam["height"])
        v, u = np.nonzero((depth > 0) & stereo & (gt > 0))
        if len(u) < 2:
            continue
        pick = rng.integers(0, len(u), (PAIRS_PER_STATION, 2))
        uv1 = np.stack([u[pick[:, 0]], v[pick[:, 0]]], 1)
        uv2 = np.stack([u[pick[:, 1]], v[pick[:, 1]]], 1)
        sigma_d = cfg.measure.disparity_sigma_px
        d, sigma, _, _ = pair_distances(depth, K, rect, sigma_d, uv1, uv2)
        s = scales.get(st["id"], 1.0)
        d_gt = np.linalg.norm(pixel_points(gt, K, uv1) - pixel_points(gt, K, uv2), axis=1)
        errors.append(d * s - d_gt)
        sigmas.append(sigma * s)
        truths.append(d_gt)
    if not errors:
        return {"num_pairs": 0}
    e, sig, t = (np.concatenate(x) for x in (errors, sigmas, truths))
    keep = (t > 0) & (sig > 0)
    e, sig, t = e[keep], sig[keep], t[keep]
    return {
        "disparity_sigma_px": cfg.measure.disparity_sigma_px,
        "num_pairs": int(len(e)),
        "error_median_m": float(np.median(np.abs(e))),
        "relative_error_median": float(np.median(np.abs(e) / t)),
        "sigma_median_m": float(np.median(sig)),
        "error_over_sigma_median": float(np.median(np.abs(e) / sig)),
        "within_2sigma_share": float(np.mean(np.abs(e) <= 2 * sig)),
    }


def measure_metrics(cfg: Config) -> dict:
    """The measure stage's objects, and distances in the depth maps, against GT."""
    found = read_json(cfg.folder("measure") / "objects.json")
    furniture = read_json(cfg.world_dir / "world.json")["furniture"]
    rec = {"status": found["status"], "reason": found["reason"]}
    if found["status"] == "ok":
        rec.update(object_metrics(found, furniture))
    else:
        rec.update(num_pieces=len(furniture), found_share=None, size_error_median_m=None)
        rec.update(position_error_median_m=None)
    rec["distances"] = distance_metrics(cfg)
    return rec
