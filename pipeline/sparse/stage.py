"""The sparse stage's driver (what it does: `pipeline.sparse`)."""

from __future__ import annotations

import logging
import math
from pathlib import Path

import numpy as np

from pipeline import conventions as cv
from pipeline.config import Config, SparseConfig
from pipeline.io import (
    read_json,
    read_matches,
    read_view_image,
    staged_outputs,
    write_arrays,
    write_image,
    write_json,
    write_ply,
)
from pipeline.sparse import triangulation as tri
from pipeline.sparse.figures import depth_points_figure
from pipeline.vision.colour import colour_range
from pipeline.vision.epipolar import triangulate

log = logging.getLogger(__name__)


def sparse_points(
    m_left: np.ndarray,
    m_right: np.ndarray,
    K: np.ndarray,
    T_left_right: np.ndarray,
    params: SparseConfig,
) -> tuple[dict, dict]:
    """Triangulate, refine and filter matched pixels.

    Returns:
        (per-point arrays of the kept points, rejection counts).
    """
    X = triangulate(m_left, m_right, K, T_left_right)
    X, err, H = tri.refine(X, m_left, m_right, K, T_left_right)
    T_rl = cv.invert_pose(T_left_right)
    z_right = X @ T_rl[2, :3] + T_rl[2, 3]
    angle = np.degrees(tri.triangulation_angle(X, T_left_right))
    behind = ~((X[:, 2] > 0) & (z_right > 0) & np.isfinite(X).all(1))
    reproj = ~behind & (err.max(axis=1) > params.max_reprojection_px)
    narrow = ~behind & ~reproj & (angle < params.min_angle_deg)
    keep = ~(behind | reproj | narrow)
    sigma_px = params.disparity_sigma_px / math.sqrt(2.0)
    sigma = np.full(len(X), np.nan)
    if keep.any():
        sigma[keep] = tri.depth_sigma(H[keep], sigma_px)
    points = {
        "points": X[keep],
        "uv_left": m_left[keep],
        "uv_right": m_right[keep],
        "sigma_z": sigma[keep],
        "angle_deg": angle[keep],
        "reprojection_px": err[keep].max(axis=1),
    }
    rejected = {
        "behind_camera": int(behind.sum()),
        "reprojection": int(reproj.sum()),
        "triangulation_angle": int(narrow.sum()),
    }
    return points, rejected


def _stats(a: np.ndarray, percentiles=(0, 5, 50, 95, 100)) -> dict | None:
    if len(a) == 0:
        return None
    names = {0: "min", 50: "median", 100: "max"}
    return {names.get(p, f"p{p}"): float(np.percentile(a, p)) for p in percentiles}


def run(cfg: Config, station_id: str) -> Path:
    """Triangulate one station; returns its pair directory."""
    pdir = cfg.pairs_dir / station_id
    calib = read_json(pdir / "calib.json")
    data = read_matches(pdir / "matches.npz")
    cams = read_json(cfg.renders_dir / station_id / "cameras.json")
    rgb = read_view_image(cfg.renders_dir / station_id, "left", cams)
    K = np.array(cams["left"]["K"])
    params = cfg.sparse
    rec = {"station": station_id, "status": "ok", "reason": None}
    points = {
        k: np.zeros((0, 3) if k == "points" else (0, 2) if k.startswith("uv") else 0)
        for k in ("points", "uv_left", "uv_right", "sigma_z", "angle_deg", "reprojection_px")
    }
    if calib["status"] != "ok":
        rec.update(status="failed", reason=f"calibration failed: {calib['reason']}")
    else:
        T = np.array(calib["T_left_right"])
        m = data["matches"][data["inliers"].astype(bool)]
        ml, mr = data["keypoints_left"][m[:, 0]], data["keypoints_right"][m[:, 1]]
        points, rejected = sparse_points(ml, mr, K, T, params)
        z = points["points"][:, 2]
        R1, _, P1, P2 = cv.stereo_rectification(K, cams["left"]["width"], cams["left"]["height"], T)
        disp = cv.rectified_disparity(points["points"], R1, P1, P2)
        rec.update(
            num_inliers=int(len(m)),
            num_points=int(len(z)),
            rejected=rejected,
            baseline_m=float(np.linalg.norm(T[:3, 3])),
            scale_source=calib["scale_source"],
            depth_m=_stats(z),
            disparity_px=_stats(disp, (0, 2, 50, 98, 100)),
            sigma_z_median_m=float(np.median(points["sigma_z"])) if len(z) else None,
            reprojection_median_px=float(np.median(points["reprojection_px"])) if len(z) else None,
            angle_median_deg=float(np.median(points["angle_deg"])) if len(z) else None,
            disparity_sigma_px=params.disparity_sigma_px,
        )
        if len(z) == 0:
            rec.update(status="failed", reason="no inlier survived triangulation")
    z = points["points"][:, 2]
    z_range = colour_range(z)
    rec["figure_depth_range_m"] = list(z_range)
    with staged_outputs(pdir) as tmp:
        iu, iv = cv.nearest_pixel(points["uv_left"], rgb.shape)
        colours = rgb[iv, iu]
        write_ply(tmp / "sparse.ply", points["points"], colors=colours)
        write_arrays(tmp / "sparse.npz", points)
        write_image(
            tmp / "sparse_depth.png", depth_points_figure(rgb, points["uv_left"], z, z_range)
        )
        write_json(tmp / "sparse.json", rec)
    if rec["status"] == "ok":
        log.info(
            "sparse %s: %d points, depth %.2f-%.2f m, disparity %.1f-%.1f px",
            station_id,
            rec["num_points"],
            rec["depth_m"]["min"],
            rec["depth_m"]["max"],
            rec["disparity_px"]["min"],
            rec["disparity_px"]["max"],
        )
    else:
        log.warning("sparse %s: failed: %s", station_id, rec["reason"])
    return pdir
