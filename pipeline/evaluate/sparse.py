"""Sparse metrics: triangulated depth against GT depth, beside the stereo error theory.

A point's GT depth is the left GT z-depth at its (nearest) left pixel; both live
in the left camera frame, so no alignment enters: the error includes the
calibration's own scale error. The theory curve is the rectified-stereo
``ΔZ = Z² σ_d / (B f)`` with the GT baseline and ``sparse.disparity_sigma_px``.
"""

from __future__ import annotations

import logging

import numpy as np

from pipeline import conventions as cv
from pipeline.config import Config
from pipeline.io import (
    gt_depth_path,
    read_arrays,
    read_cameras,
    read_depth,
    read_json,
    read_stations,
)

log = logging.getLogger(__name__)

BIN_M = 0.5  # width of the depth bins of the error-vs-Z curve
WITHIN = 0.05  # "within 5 % of GT"
MAX_PLOT_POINTS = 4000


def theory_sigma(z: np.ndarray, baseline: float, focal: float, sigma_d: float) -> np.ndarray:
    """Rectified-stereo depth standard deviation ``Z^2 sigma_d / (B f)``."""
    return np.asarray(z) ** 2 * sigma_d / (baseline * focal)


def depth_bins(z_gt: np.ndarray, abs_err: np.ndarray, baseline: float, focal: float, sigma_d):
    """Median |error| and the theory per depth bin."""
    if len(z_gt) == 0:
        return []
    edges = np.arange(0.0, z_gt.max() + BIN_M, BIN_M)
    rows = []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        sel = (z_gt >= lo) & (z_gt < hi)
        if sel.sum() == 0:
            continue
        zc = 0.5 * (lo + hi)
        rows.append(
            {
                "z_m": zc,
                "count": int(sel.sum()),
                "median_abs_error_m": float(np.median(abs_err[sel])),
                # |N(0, s)| has median 0.674 s: compare like with like
                "theory_median_abs_m": float(0.674 * theory_sigma(zc, baseline, focal, sigma_d)),
            }
        )
    return rows


def station_metrics(cfg: Config, station_id: str) -> dict:
    """Depth errors of one station's sparse points."""
    pdir = cfg.pairs_dir / station_id
    info = read_json(pdir / "sparse.json")
    out = {
        "id": station_id,
        "status": info["status"],
        "reason": info["reason"],
        "figure": str(pdir / "sparse_depth.png"),
        "figure_depth_range_m": info["figure_depth_range_m"],
    }
    if info["status"] != "ok":
        return out
    z = read_arrays(pdir / "sparse.npz", ("points", "uv_left", "sigma_z"), "sparse points")
    pts, uv, sigma = z["points"], z["uv_left"], z["sigma_z"]
    cams = read_cameras(cfg.renders_dir / station_id, truth=True)
    depth = read_depth(gt_depth_path(cfg.renders_dir / station_id, "left"))
    K = np.array(cams["left"]["K"])
    baseline = float(
        np.linalg.norm(
            np.array(cams["right"]["T_world_cam"])[:3, 3]
            - np.array(cams["left"]["T_world_cam"])[:3, 3]
        )
    )
    iu, iv = cv.nearest_pixel(uv, depth.shape)
    z_gt = depth[iv, iu].astype(np.float64)
    judged = z_gt > 0
    z_gt, z_est, sigma = z_gt[judged], pts[judged, 2], sigma[judged]
    err = z_est - z_gt
    rel = np.abs(err) / z_gt
    sigma_d = cfg.sparse.disparity_sigma_px
    out.update(
        num_points=int(len(pts)),
        num_judged=int(judged.sum()),
        baseline_gt_m=baseline,
        median_abs_error_m=float(np.median(np.abs(err))) if len(err) else None,
        median_rel_error_pct=float(100 * np.median(rel)) if len(err) else None,
        p90_rel_error_pct=float(100 * np.percentile(rel, 90)) if len(err) else None,
        within_5pct=float((rel < WITHIN).mean()) if len(err) else None,
        median_signed_rel_error_pct=float(100 * np.median(err / z_gt)) if len(err) else None,
        # ~0.67 when the stated uncertainty matches the errors
        median_error_over_sigma=float(np.median(np.abs(err) / sigma)) if len(err) else None,
        bins=depth_bins(z_gt, np.abs(err), baseline, K[0, 0], sigma_d),
        points={"z_gt": z_gt, "error": err, "sigma_z": sigma},
    )
    return out


def sparse_metrics(cfg: Config) -> dict:
    """Metrics of every station of the plan, and the pooled error-vs-Z curve."""
    plan = read_stations(cfg.plan_dir, truth=True)
    stations = [station_metrics(cfg, st["id"]) for st in plan["stations"]]
    ok = [s for s in stations if s["status"] == "ok"]
    z = np.concatenate([s["points"]["z_gt"] for s in ok]) if ok else np.zeros(0)
    e = np.concatenate([s["points"]["error"] for s in ok]) if ok else np.zeros(0)
    cams = plan["camera"]
    baseline = float(np.median([s["baseline_gt_m"] for s in ok])) if ok else None
    rng = np.random.default_rng(0)
    keep = rng.choice(len(z), min(len(z), MAX_PLOT_POINTS), replace=False) if len(z) else []
    for s in ok:  # per-point arrays go to the pooled sample only
        s.pop("points")

    def _median(key):
        vals = [s[key] for s in ok if s.get(key) is not None]
        return float(np.median(vals)) if vals else None

    return {
        "num_stations": len(stations),
        "num_ok": len(ok),
        "num_failed": len(stations) - len(ok),
        "num_points_total": int(sum(s["num_points"] for s in ok)),
        "median_rel_error_pct": float(100 * np.median(np.abs(e) / z)) if len(z) else None,
        "within_5pct": float((np.abs(e) / z < WITHIN).mean()) if len(z) else None,
        "median_error_over_sigma": _median("median_error_over_sigma"),
        "disparity_sigma_px": cfg.sparse.disparity_sigma_px,
        "max_reprojection_px": cfg.sparse.max_reprojection_px,
        "min_angle_deg": cfg.sparse.min_angle_deg,
        "baseline_median_m": baseline,
        "focal_px": float(cams["K"][0][0]),
        "bins": depth_bins(z, np.abs(e), baseline, cams["K"][0][0], cfg.sparse.disparity_sigma_px)
        if baseline
        else [],
        "scatter": {"z_gt": z[keep], "abs_error": np.abs(e[keep])},
        "stations": stations,
    }
