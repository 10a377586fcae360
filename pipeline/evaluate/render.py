"""Render metrics: GT depth against the GT mesh, and what the images hold.

Left/right consistency, image statistics, texture adequacy (SIFT keypoints and
matches) and render times.
"""

from __future__ import annotations

import logging

import cv2
import numpy as np

from pipeline import conventions as cv
from pipeline.config import Config
from pipeline.io import (
    gt_depth_path,
    read_cameras,
    read_depth,
    read_image,
    read_ply_mesh,
    read_stations,
)
from pipeline.vision.features import sift_matches

log = logging.getLogger(__name__)

PERCENTILES = (50, 90, 99)
MATCH_TOLERANCE_PX = 2.0  # a match is correct when GT puts it this close


class MeshDistance:
    """Unsigned distance from points to a triangle mesh (Open3D ``RaycastingScene``)."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray):
        import open3d as o3d

        self._o3d = o3d
        self.scene = o3d.t.geometry.RaycastingScene()
        self.scene.add_triangles(
            o3d.core.Tensor(np.asarray(vertices, dtype=np.float32)),
            o3d.core.Tensor(np.asarray(faces, dtype=np.uint32)),
        )

    def __call__(self, points: np.ndarray) -> np.ndarray:
        """(N,) distances of (N, 3) points, metres."""
        q = self._o3d.core.Tensor(np.asarray(points, dtype=np.float32))
        return self.scene.compute_distance(q).numpy().astype(np.float64)


def backprojection_check(
    depth: np.ndarray,
    K: np.ndarray,
    T_world_cam: np.ndarray,
    distance,
    tolerance: float,
    max_points: int,
    rng: np.random.Generator,
) -> dict:
    """Lift GT depth pixels to the world and measure their distance to the GT mesh."""
    points, _ = cv.backproject_depth(depth, K, T_world_cam)
    if len(points) > max_points:
        points = points[rng.choice(len(points), max_points, replace=False)]
    d = distance(points) if len(points) else np.zeros(0)
    out = {"num_points": int(len(points)), "valid_fraction": float((depth > 0).mean())}
    for p in PERCENTILES:
        out[f"dist_p{p}_m"] = float(np.percentile(d, p)) if len(d) else None
    out["dist_max_m"] = float(d.max()) if len(d) else None
    out["within_tolerance"] = float((d < tolerance).mean()) if len(d) else 0.0
    out["tolerance_m"] = tolerance
    return out


def round_trip_errors(
    depth_a: np.ndarray, K: np.ndarray, T_a: np.ndarray, depth_b: np.ndarray, T_b: np.ndarray
) -> np.ndarray:
    """Round-trip reprojection error of camera a's GT depth through camera b's.

    Each valid pixel of a is lifted with its depth, projected into b, snapped to
    b's nearest pixel, lifted with b's depth and projected back into a. Points
    seen by both cameras come back to within about a pixel; occluded ones do not.

    Returns:
        (N,) errors in pixels for the pixels of a that land inside b's image.
    """
    h, w = depth_b.shape
    points, pix = cv.backproject_depth(depth_a, K, T_a)
    uv, z = cv.project_points(points, K, T_b)
    q = np.round(uv).astype(np.int64)
    inside = (z > 0) & (q[:, 0] >= 0) & (q[:, 0] < w) & (q[:, 1] >= 0) & (q[:, 1] < h)
    q, pix = q[inside], pix[inside]
    zb = depth_b[q[:, 1], q[:, 0]].astype(np.float64)
    ok = zb > 0
    q, pix, zb = q[ok], pix[ok], zb[ok]
    rays = cv.pixel_rays(K, w, h)[q[:, 1], q[:, 0]]
    Xb = (rays * zb[:, None]) @ T_b[:3, :3].T + T_b[:3, 3]
    back, _ = cv.project_points(Xb, K, T_a)
    return np.linalg.norm(back - pix, axis=1)


def image_stats(rgb: np.ndarray) -> dict:
    """Exposure and contrast of an 8-bit RGB image."""
    grey = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
    return {
        "mean": float(grey.mean()),
        "std": float(grey.std()),
        "saturated_fraction": float((rgb >= 250).any(axis=2).mean()),
        "dark_fraction": float((grey <= 5).mean()),
    }


def correct_matches(
    pl: np.ndarray,
    pr: np.ndarray,
    matches: np.ndarray,
    depth_l: np.ndarray,
    K: np.ndarray,
    T_l: np.ndarray,
    T_r: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Which matches GT can judge, and which of those are right.

    A match is judged when the left GT depth at its (nearest) pixel is valid; it
    is correct when that 3-D point projects into the right image within
    ``MATCH_TOLERANCE_PX`` of the matched right feature.

    Returns:
        (judged (K,) bool, correct (K,) bool).
    """
    if len(matches) == 0:
        return np.zeros(0, bool), np.zeros(0, bool)
    h, w = depth_l.shape
    uv_l = pl[matches[:, 0]]
    iu, iv = cv.nearest_pixel(uv_l, depth_l.shape)
    z = depth_l[iv, iu].astype(np.float64)
    judged = z > 0
    rays = cv.pixel_rays(K, w, h)[iv, iu]
    X = (rays * z[:, None]) @ T_l[:3, :3].T + T_l[:3, 3]
    uv_r, _ = cv.project_points(X, K, T_r)
    err = np.linalg.norm(uv_r - pr[matches[:, 1]], axis=1)
    return judged, judged & (err < MATCH_TOLERANCE_PX)


def match_precision(pl, pr, matches, depth_l, K, T_l, T_r) -> tuple[float | None, int]:
    """Share of GT-judged matches within 2 px of their GT correspondence, and their number."""
    judged, correct = correct_matches(pl, pr, matches, depth_l, K, T_l, T_r)
    if not judged.any():
        return None, 0
    return float(correct.sum() / judged.sum()), int(correct.sum())


def station_metrics(cfg: Config, station: dict, distance, rng: np.random.Generator) -> dict:
    """All render metrics of one station."""
    sdir = cfg.renders_dir / station["id"]
    cams = read_cameras(sdir, truth=True)
    ecfg = cfg.evaluate
    views, depth, grey = {}, {}, {}
    K = np.array(cams["left"]["K"])
    T = {s: np.array(cams[s]["T_world_cam"]) for s in ("left", "right")}
    for side in ("left", "right"):
        rgb = read_image(sdir / f"{side}.png")
        depth[side] = read_depth(gt_depth_path(sdir, side))
        grey[side] = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
        valid = depth[side][depth[side] > 0]
        views[side] = {
            "image": str(sdir / f"{side}.png"),
            "depth": str(gt_depth_path(sdir, side)),
            "robot": cams[side]["robot"],
            **image_stats(rgb),
            "depth_min_m": float(valid.min()) if len(valid) else None,
            "depth_median_m": float(np.median(valid)) if len(valid) else None,
            "depth_max_m": float(valid.max()) if len(valid) else None,
            "backprojection": backprojection_check(
                depth[side],
                K,
                T[side],
                distance,
                ecfg.mesh_tolerance,
                ecfg.max_backprojected_points,
                rng,
            ),
            "render_seconds": cams["render"]["seconds"][side],
        }
    rt = round_trip_errors(depth["left"], K, T["left"], depth["right"], T["right"])
    pl, pr, matches = sift_matches(grey["left"], grey["right"])
    precision, n_correct = match_precision(pl, pr, matches, depth["left"], K, T["left"], T["right"])
    views["left"]["sift_keypoints"] = int(len(pl))
    views["right"]["sift_keypoints"] = int(len(pr))
    baseline = float(np.linalg.norm(T["right"][:3, 3] - T["left"][:3, 3]))
    return {
        "id": station["id"],
        "robots": station["robots"],
        "baseline_m": baseline,
        "poses": {s: station[s]["pose"] for s in ("left", "right")},
        "poses_prior": {s: station[s]["pose_prior"] for s in ("left", "right")},
        "left": views["left"],
        "right": views["right"],
        "round_trip_median_px": float(np.median(rt)) if len(rt) else None,
        "round_trip_within_1px": float((rt < 1.0).mean()) if len(rt) else 0.0,
        "overlap_fraction": float(len(rt) / max((depth["left"] > 0).sum(), 1)),
        "sift_ratio_matches": int(len(matches)),
        "sift_match_precision": precision,
        "sift_correct_matches": n_correct,
        "variant": cams["render"]["variant"],
        "spp": cams["render"]["spp"],
        "degraded": cams["render"].get("degraded", {}),  # camera faults applied, per side
    }


def render_metrics(cfg: Config) -> dict:
    """Metrics of every rendered station of the plan."""
    plan = read_stations(cfg.plan_dir, truth=True)
    vertices, faces = read_ply_mesh(cfg.world_dir / "mesh.ply")
    distance = MeshDistance(vertices, faces)
    rng = np.random.default_rng(0)
    stations = [station_metrics(cfg, st, distance, rng) for st in plan["stations"]]
    images = [st[s] for st in stations for s in ("left", "right")]
    seconds = [v["render_seconds"] for v in images]

    def _median(key):
        return float(np.median([v[key] for v in images])) if images else None

    return {
        "num_stations": len(stations),
        "num_images": len(images),
        "backprojection_within_tolerance_min": min(
            (v["backprojection"]["within_tolerance"] for v in images), default=None
        ),
        "backprojection_dist_p99_max_m": max(
            (v["backprojection"]["dist_p99_m"] or 0.0 for v in images), default=None
        ),
        "round_trip_within_1px_median": float(
            np.median([s["round_trip_within_1px"] for s in stations])
        )
        if stations
        else None,
        "sift_keypoints_median": _median("sift_keypoints"),
        "sift_ratio_matches_median": float(np.median([s["sift_ratio_matches"] for s in stations]))
        if stations
        else None,
        "image_mean_median": _median("mean"),
        "saturated_fraction_max": max((v["saturated_fraction"] for v in images), default=None),
        "render_seconds_per_image_mean": float(np.mean(seconds)) if seconds else None,
        "render_seconds_total": float(np.sum(seconds)),
        "camera": plan["camera"],
        "stations": stations,
    }
