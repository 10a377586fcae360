"""Dense metrics: estimated z-depth against GT z-depth, beside the stereo error theory.

Per station, over the left pixels whose GT surface point the right camera also
sees (GT depth in both views agrees), the share whose estimate is within 5 % of
GT (completeness), and the error of the stereo pixels by depth bin (median
|error|, RMS; the floor-plane pixels are scored apart, they measure the
calibration rather than the matching). The
disparity error of each pixel, ``f B (1/Z - 1/Z_GT)`` in the rectified pair,
gives the achieved matching noise ``σd`` (1.4826 × its median absolute value),
and the theory curve is ``ΔZ = Z² σd / (B f)``.

The same pairs, rectified the same way and searched over the same range, are
also matched by OpenCV's StereoSGBM with its default parameters, for reference.
"""

from __future__ import annotations

import logging
import time

import cv2
import numpy as np

from pipeline import conventions as cv
from pipeline.config import Config
from pipeline.dense.rectify import depth_in_left, rectify, rectify_images
from pipeline.io import read_depth, read_image, read_json

log = logging.getLogger(__name__)

BIN_M = 1.0
WITHIN = 0.05
MAX_Z_CHECK = 15.0  # the theory comparison runs up to this depth
REFERENCE_SIGMA_D = 0.25  # px: the matching noise the RMS is also compared at (issue 5)


def visible_in_both(depth_l, depth_r, K, T_l, T_r, tol=0.02) -> np.ndarray:
    """(H, W) bool: left pixels with GT depth whose surface point the right camera sees."""
    h, w = depth_l.shape
    pts, pix = cv.backproject_depth(depth_l, K, T_l)
    uv, z = cv.project_points(pts, K, T_r)
    q = np.round(uv).astype(np.int64)
    inside = (z > 0) & (q[:, 0] >= 0) & (q[:, 0] < w) & (q[:, 1] >= 0) & (q[:, 1] < h)
    zr = np.zeros(len(z))
    zr[inside] = depth_r[q[inside, 1], q[inside, 0]]
    seen = inside & (zr > 0) & (np.abs(zr / np.where(z > 0, z, 1) - 1) < tol)
    out = np.zeros((h, w), bool)
    out[pix[seen, 1], pix[seen, 0]] = True
    return out


def depth_metrics(depth, depth_gt, visible, focal, baseline, stereo=None) -> dict:
    """Completeness, error bins and the achieved σd of one depth map.

    ``stereo`` marks the pixels whose depth came from matching (not the floor-plane
    test); only they measure the matching noise σd.
    """
    est = depth[visible].astype(np.float64)
    gt = depth_gt[visible].astype(np.float64)
    from_stereo = (stereo if stereo is not None else depth > 0)[visible]
    has = est > 0
    rel = np.abs(est / gt - 1)
    good = has & (rel < WITHIN)
    m = has & from_stereo
    # error bins and σd describe the matching: stereo pixels only
    e, g = est[m], gt[m]
    err = e - g
    floor = has & ~from_stereo
    dd = focal * baseline * (1 / e - 1 / g)
    sigma_d = float(1.4826 * np.median(np.abs(dd))) if len(dd) else None
    bins = []
    if len(g):
        for lo in np.arange(0.0, g.max() + BIN_M, BIN_M):
            sel = (g >= lo) & (g < lo + BIN_M)
            if sel.sum() < 50:
                continue
            zc = lo + 0.5 * BIN_M
            bins.append(
                {
                    "z_m": zc,
                    "count": int(sel.sum()),
                    "median_abs_error_m": float(np.median(np.abs(err[sel]))),
                    "rms_error_m": float(np.sqrt(np.mean(err[sel] ** 2))),
                    "theory_m": float(zc**2 * sigma_d / (baseline * focal)) if sigma_d else None,
                }
            )
    return {
        "visible_pixels": int(visible.sum()),
        "estimated_pixels": int(has.sum()),
        "completeness": float(good.mean()) if len(good) else None,
        "density": float(has.mean()) if len(has) else None,
        "stereo_share": float(m.sum() / has.sum()) if has.any() else None,
        "floor_plane_median_rel_error_pct": float(100 * np.median(rel[floor]))
        if floor.any()
        else None,
        "floor_plane_within_5pct": float(good[floor].mean()) if floor.any() else None,
        "median_rel_error_pct": float(100 * np.median(rel[has])) if has.any() else None,
        "sigma_d_px": sigma_d,
        "bins": bins,
    }


def opencv_default(cfg: Config, station_id: str, info: dict):
    """OpenCV StereoSGBM with its default parameters on the dense stage's rectified pair and range.

    Returns:
        (left z-depth (H, W), seconds of matching).
    """
    sdir = cfg.renders_dir / station_id
    cams = read_json(sdir / "cameras.json")
    K = np.array(cams["left"]["K"])
    w, h = cams["left"]["width"], cams["left"]["height"]
    calib = read_json(cfg.pairs_dir / station_id / "calib.json")
    rect, _ = rectify(
        K,
        w,
        h,
        np.array(calib["T_left_right"]),
        cfg.dense.max_epipole_margin,
        cfg.dense.max_rectify_rotation_deg,
    )
    grey = [
        cv2.cvtColor(read_image(sdir / f"{s}.png"), cv2.COLOR_RGB2GRAY) for s in ("left", "right")
    ]
    rl, rr = rectify_images(rect, *grey)
    lo, num = info["disparity_range_px"]["min"], info["disparity_range_px"]["num"]
    t0 = time.perf_counter()
    raw = cv2.StereoSGBM_create(minDisparity=lo, numDisparities=num).compute(rl, rr)
    seconds = time.perf_counter() - t0
    disp = np.where(raw > (lo - 1) * 16, raw.astype(np.float32) / 16.0, np.nan)
    return depth_in_left(rect, disp, K, w, h), seconds


def station_metrics(cfg: Config, station_id: str) -> dict:
    """Both matchers' depth metrics on one station."""
    pdir = cfg.pairs_dir / station_id
    sdir = cfg.renders_dir / station_id
    info = read_json(pdir / "dense.json")
    out = {
        "id": station_id,
        "status": info["status"],
        "reason": info["reason"],
        "preview": str(pdir / "dense_preview.png"),
        "cloud": str(pdir / "dense.ply"),
    }
    if info["status"] != "ok":
        return out
    cams = read_json(sdir / "cameras.json")
    K = np.array(cams["left"]["K"])
    T_l, T_r = (np.array(cams[s]["T_world_cam"]) for s in ("left", "right"))
    gt_l, gt_r = (read_depth(sdir / f"{s}_depth.npy") for s in ("left", "right"))
    visible = visible_in_both(gt_l, gt_r, K, T_l, T_r)
    depth = np.load(pdir / "depth.npy")
    stereo = cv2.imread(str(pdir / "mask.png"), cv2.IMREAD_GRAYSCALE) == 255
    rect_info = info["rectification"]
    baseline_gt = float(np.linalg.norm(T_r[:3, 3] - T_l[:3, 3]))
    out["colony"] = depth_metrics(depth, gt_l, visible, rect_info["focal_px"], baseline_gt, stereo)
    out["colony"]["seconds"] = info.get("seconds_matching")
    d_cv, secs = opencv_default(cfg, station_id, info)
    out["opencv_default"] = depth_metrics(d_cv, gt_l, visible, rect_info["focal_px"], baseline_gt)
    out["opencv_default"]["seconds"] = secs
    out["baseline_gt_m"] = baseline_gt
    out["focal_px"] = rect_info["focal_px"]
    return out


def dense_metrics(cfg: Config) -> dict:
    """Metrics of every station, and pooled medians per matcher."""
    plan = read_json(cfg.plan_dir / "stations.json")
    stations = []
    for st in plan["stations"]:
        stations.append(station_metrics(cfg, st["id"]))
        s = stations[-1]
        if s["status"] == "ok":
            log.info(
                "evaluate dense %s: completeness %.3f (OpenCV default %.3f), sigma_d %.2f px",
                s["id"],
                s["colony"]["completeness"] or 0,
                s["opencv_default"]["completeness"] or 0,
                s["colony"]["sigma_d_px"] or float("nan"),
            )
    ok = [s for s in stations if s["status"] == "ok"]
    summary = {}
    for key in ("colony", "opencv_default"):

        def med(name, key=key):
            vals = [s[key][name] for s in ok if s[key][name] is not None]
            return float(np.median(vals)) if vals else None

        summary[key] = {
            n: med(n)
            for n in (
                "completeness",
                "density",
                "median_rel_error_pct",
                "sigma_d_px",
                "seconds",
                "floor_plane_within_5pct",
            )
        }
    # the stereo RMS per 1-m bin over the theory curve, at each pair's achieved sigma_d and at
    # the reference sigma_d = 0.25 px (bins up to MAX_Z_CHECK)
    at_own, at_ref = [], []
    for st in ok:
        for b in st["colony"]["bins"]:
            if b["z_m"] <= MAX_Z_CHECK and b["theory_m"]:
                at_own.append(b["rms_error_m"] / b["theory_m"])
                ref = b["z_m"] ** 2 * REFERENCE_SIGMA_D / (st["baseline_gt_m"] * st["focal_px"])
                at_ref.append(b["rms_error_m"] / ref)
    return {
        "rms_over_theory_median": float(np.median(at_own)) if at_own else None,
        "rms_over_theory_at_reference_median": float(np.median(at_ref)) if at_ref else None,
        "rms_over_theory_at_reference_quartiles": [
            float(q) for q in np.percentile(at_ref, [25, 75])
        ]
        if at_ref
        else None,
        "rms_over_theory_at_reference_share_within_1p5": float(np.mean(np.array(at_ref) <= 1.5))
        if at_ref
        else None,
        "reference_sigma_d_px": REFERENCE_SIGMA_D,
        "num_depth_bins": len(at_ref),
        "num_stations": len(stations),
        "num_ok": len(ok),
        "num_failed": len(stations) - len(ok),
        "completeness_median": summary["colony"]["completeness"],
        "sigma_d_px_median": summary["colony"]["sigma_d_px"],
        "baseline_median_m": float(np.median([s["baseline_gt_m"] for s in ok])) if ok else None,
        "focal_median_px": float(np.median([s["focal_px"] for s in ok])) if ok else None,
        "matchers": summary,
        "stations": stations,
    }
