"""Dense metrics: estimated z-depth against GT z-depth, beside the stereo error theory.

What is scored, per station, is the left pixels whose GT surface point the right
camera also sees (GT depth in both views agrees), split by their GT surface:

- **Stereo surfaces**, everything but the floor: the headline numbers. The
  dense stage's floor-plane test gives the floor its analytic depth from the
  camera height and the calibrated pose; that measures the calibration, not the
  matching, so the floor is left out of completeness, the error bins and σd,
  and of the comparison with OpenCV, which gets no floor help. A pixel of a
  stereo surface that the floor test claimed still counts as the stage's
  estimate there (usually a wrong one).
- **The floor**, on a line of its own: the share of its pixels with a depth, the
  share within 5 % of GT, and how many of them the floor-plane test gave.

Completeness is the share of a surface's pixels whose estimate is within 5 % of
GT. The disparity error of each pixel, ``f B (1/Z - 1/Z_GT)`` in the rectified
pair, gives the achieved matching noise ``σd`` (1.4826 × its median absolute
value), and the theory curve is ``ΔZ = Z² σd / (B f)``.

Error bins are 1 m of GT depth, pooled over the mission's pairs. In each bin
the RMS depth error is compared with the theory at the reference
``σd = 0.25 px`` pixel by pixel (each pixel with its own pair's ``B f`` and its
own ``Z``): ``RMS(ΔZ_i B_i f_i / (Z_i² σd))``, once over every pixel and once
without the worst 2 % of the bin (a few gross mismatches decide an RMS; the
untrimmed ratio and the share of gross errors are given beside it, so neither
hides). Bins with fewer than `MIN_BIN_PIXELS` pixels are listed but not judged.

OpenCV's StereoSGBM with its default parameters matches the same pairs,
rectified the same way and searched over the same range, and is scored on the
same pixels.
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
    read_mask,
    read_stations,
)

log = logging.getLogger(__name__)

BIN_M = 1.0
WITHIN = 0.05
MAX_Z_CHECK = 15.0  # the theory comparison runs up to this depth
REFERENCE_SIGMA_D = 0.25  # px: the matching noise the RMS is compared at
TRIM = 0.02  # share of each bin's largest errors left out of the trimmed RMS
MIN_BIN_PIXELS = 500  # bins with fewer pixels are reported, not judged
GROSS_PX = 3.0  # a disparity error beyond this is a gross mismatch
FLOOR_Z_M = 0.01  # GT points this close to the floor plane z = 0 are the floor
MIN_STATION_BIN = 50  # per-station bins need this many pixels
MATCHERS = ("colony", "opencv_default")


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


def surface_height(depth_gt: np.ndarray, K: np.ndarray, T_world_cam: np.ndarray) -> np.ndarray:
    """(H, W) world z of each pixel's GT surface point, m; NaN without GT depth."""
    pts, pix = cv.backproject_depth(depth_gt, K, T_world_cam)
    out = np.full(depth_gt.shape, np.nan)
    out[pix[:, 1], pix[:, 0]] = pts[:, 2]
    return out


def floor_surface(height: np.ndarray) -> np.ndarray:
    """(H, W) bool: the floor, a `surface_height` within `FLOOR_Z_M` of 0."""
    return np.abs(np.nan_to_num(height, nan=1.0)) < FLOOR_Z_M


def within_tolerance(depth: np.ndarray, depth_gt: np.ndarray) -> np.ndarray:
    """(H, W) bool: an estimate (> 0) within `WITHIN` of GT, what completeness counts."""
    return (depth > 0) & (np.abs(depth / np.where(depth_gt > 0, depth_gt, 1) - 1) < WITHIN)


def samples(depth, depth_gt, surface, focal, baseline) -> dict:
    """Per estimated pixel of ``surface``: GT depth, depth error and the ratio to the theory.

    Returns:
        ``z_gt`` (N,), ``error_m`` (N,) signed, ``ratio`` (N,) the error over the theory
        ``Z² σd / (B f)`` at the reference σd, ``disparity_error_px`` (N,).
    """
    est = depth[surface].astype(np.float64)
    gt = depth_gt[surface].astype(np.float64)
    has = est > 0
    e, g = est[has], gt[has]
    return {
        "z_gt": g,
        "error_m": e - g,
        "ratio": (e - g) * baseline * focal / (g**2 * REFERENCE_SIGMA_D),
        "disparity_error_px": focal * baseline * (1 / e - 1 / g),
    }


def _trimmed_rms(x: np.ndarray) -> float:
    keep = max(1, int(np.ceil((1 - TRIM) * len(x))))
    return float(np.sqrt(np.mean(np.sort(x**2)[:keep])))


def error_bins(s: dict, min_pixels: int, focal: float, baseline: float) -> list[dict]:
    """1-m GT-depth bins of pooled `samples`: RMS (all, trimmed), median, theory ratio, gross share.

    ``focal`` and ``baseline`` give the bin-centre theory in metres (for plots); the
    ratios use each pixel's own pair.
    """
    z, err, ratio, dd = s["z_gt"], s["error_m"], s["ratio"], s["disparity_error_px"]
    bins = []
    if not len(z):
        return bins
    for lo in np.arange(0.0, min(z.max(), MAX_Z_CHECK) + BIN_M, BIN_M):
        sel = (z >= lo) & (z < lo + BIN_M)
        n = int(sel.sum())
        if n < min_pixels or lo >= MAX_Z_CHECK:
            continue
        zc = lo + 0.5 * BIN_M
        bins.append(
            {
                "z_m": zc,
                "count": n,
                "rms_error_m": float(np.sqrt(np.mean(err[sel] ** 2))),
                "rms_error_trimmed_m": _trimmed_rms(err[sel]),
                "median_abs_error_m": float(np.median(np.abs(err[sel]))),
                "theory_m": float(zc**2 * REFERENCE_SIGMA_D / (baseline * focal)),
                "rms_over_theory": float(np.sqrt(np.mean(ratio[sel] ** 2))),
                "rms_over_theory_trimmed": _trimmed_rms(ratio[sel]),
                "gross_share": float(np.mean(np.abs(dd[sel]) > GROSS_PX)),
                "judged": n >= MIN_BIN_PIXELS,
            }
        )
    return bins


def _concat(parts: list[dict]) -> dict:
    keys = ("z_gt", "error_m", "ratio", "disparity_error_px")
    if not parts:
        return {k: np.zeros(0) for k in keys}
    return {k: np.concatenate([p[k] for p in parts]) for k in keys}


def surface_metrics(depth, depth_gt, surface, focal, baseline, stereo=None) -> tuple[dict, dict]:
    """Completeness, error bins and σd of one depth map over one surface mask.

    ``stereo`` marks the pixels whose depth came from matching (not the floor test);
    only they measure the matching noise σd.

    Returns:
        (metrics, `samples` of the estimated pixels for pooling).
    """
    est = depth[surface]
    gt = depth_gt[surface].astype(np.float64)
    has = est > 0
    rel = np.abs(est / gt - 1)
    good = within_tolerance(depth, depth_gt)[surface]
    s = samples(depth, depth_gt, surface, focal, baseline)
    from_stereo = (stereo if stereo is not None else depth > 0)[surface][has]
    dd = s["disparity_error_px"][from_stereo]
    sigma_d = float(1.4826 * np.median(np.abs(dd))) if len(dd) else None
    out = {
        "pixels": int(surface.sum()),
        "estimated_pixels": int(has.sum()),
        "good_pixels": int(good.sum()),
        "completeness": float(good.mean()) if len(good) else None,
        "density": float(has.mean()) if len(has) else None,
        "median_rel_error_pct": float(100 * np.median(rel[has])) if has.any() else None,
        "gross_share": float(np.mean(np.abs(s["disparity_error_px"]) > GROSS_PX))
        if has.any()
        else None,
        "sigma_d_px": sigma_d,
        "bins": error_bins(s, MIN_STATION_BIN, focal, baseline),
    }
    return out, s


def floor_metrics(depth, depth_gt, floor, from_plane) -> dict:
    """The floor's own line: pixels with a depth, within 5 %, and what the floor test gave."""
    est = depth[floor]
    has = est > 0
    rel = np.abs(est / depth_gt[floor] - 1)
    plane = from_plane[floor] & has
    return {
        "pixels": int(floor.sum()),
        "estimated_share": float(has.mean()) if floor.any() else None,
        "within_5pct": float((has & (rel < WITHIN)).mean()) if floor.any() else None,
        "floor_plane_share": float(plane.mean()) if floor.any() else None,
        "floor_plane_within_5pct": float((rel[plane] < WITHIN).mean()) if plane.any() else None,
        "floor_plane_median_rel_error_pct": float(100 * np.median(rel[plane]))
        if plane.any()
        else None,
    }


def station_metrics(cfg: Config, station_id: str) -> tuple[dict, dict]:
    """Both matchers' metrics on one station, and their pixel samples for pooling."""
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
    cams = read_cameras(sdir, truth=True)
    K = np.array(cams["left"]["K"])
    T_l, T_r = (np.array(cams[s]["T_world_cam"]) for s in ("left", "right"))
    gt_l, gt_r = (read_depth(gt_depth_path(sdir, s)) for s in ("left", "right"))
    visible = visible_in_both(gt_l, gt_r, K, T_l, T_r)
    z = surface_height(gt_l, K, T_l)
    floor = visible & floor_surface(z)
    surfaces = visible & ~floor
    top = read_json(cfg.world_dir / "world.json")["ceiling_height"] - FLOOR_Z_M
    ceiling = surfaces & (np.nan_to_num(z, nan=0.0) > top)
    out["surface_pixels"] = int(surfaces.sum())
    out["ceiling_pixels"] = int(ceiling.sum())
    if info["status"] != "ok":
        return out, {}
    depth = read_depth(pdir / "depth.npy")
    mask = read_mask(pdir / "mask.png")
    stereo, from_plane = mask == 255, (mask > 0) & (mask < 255)
    focal = info["rectification"]["focal_px"]
    baseline_gt = float(np.linalg.norm(T_r[:3, 3] - T_l[:3, 3]))
    pooled = {}
    out["colony"], pooled["colony"] = surface_metrics(
        depth, gt_l, surfaces, focal, baseline_gt, stereo
    )
    out["colony"]["seconds"] = info.get("seconds_matching")
    out["colony"]["missing_on_ceiling"] = int((ceiling & ~within_tolerance(depth, gt_l)).sum())
    out["colony"]["floor_plane_on_other_surfaces"] = int((from_plane & surfaces).sum())
    compared = read_json(pdir / "compare_dense.json")
    d_cv = read_arrays(pdir / "compare_dense.npz", ("depth",), "comparison depth")["depth"]
    secs = compared["seconds"]
    out["opencv_default"], pooled["opencv_default"] = surface_metrics(
        d_cv, gt_l, surfaces, focal, baseline_gt
    )
    out["opencv_default"]["seconds"] = secs
    out["floor"] = {
        "colony": floor_metrics(depth, gt_l, floor, from_plane),
        "opencv_default": floor_metrics(d_cv, gt_l, floor, np.zeros_like(floor)),
    }
    out["visible_pixels"] = int(visible.sum())
    out["floor_share"] = float(floor.sum() / max(visible.sum(), 1))
    out["baseline_gt_m"] = baseline_gt
    out["focal_px"] = focal
    return out, pooled


def _median(values) -> float | None:
    vals = [v for v in values if v is not None]
    return float(np.median(vals)) if vals else None


def matcher_summary(ok: list[dict], pooled: list[dict], key: str, focal, baseline) -> dict:
    """One matcher over the mission: pooled completeness and bins, medians over pairs."""
    rows = [s[key] for s in ok]
    bins = error_bins(_concat([p[key] for p in pooled]), 1, focal, baseline)
    judged = [b for b in bins if b["judged"]]
    trimmed = [b["rms_over_theory_trimmed"] for b in judged]
    good, pix = sum(r["good_pixels"] for r in rows), sum(r["pixels"] for r in rows)
    worst = min(ok, key=lambda s: s[key]["completeness"] or 0.0, default=None)
    return {
        "completeness": good / pix if pix else None,
        "completeness_median": _median(r["completeness"] for r in rows),
        "completeness_min": worst[key]["completeness"] if worst else None,
        "completeness_min_station": worst["id"] if worst else None,
        "density": _median(r["density"] for r in rows),
        "median_rel_error_pct": _median(r["median_rel_error_pct"] for r in rows),
        "gross_share": _median(r["gross_share"] for r in rows),
        "sigma_d_px": _median(r["sigma_d_px"] for r in rows),
        "seconds": _median(r["seconds"] for r in rows),
        "num_judged_bins": len(judged),
        "rms_over_theory_trimmed_max": float(max(trimmed)) if trimmed else None,
        "rms_over_theory_trimmed_median": float(np.median(trimmed)) if trimmed else None,
        "rms_over_theory_max": float(max(b["rms_over_theory"] for b in judged)) if judged else None,
        "rms_over_theory_median": float(np.median([b["rms_over_theory"] for b in judged]))
        if judged
        else None,
        "bins_within_2x": float(np.mean(np.array(trimmed) <= 2.0)) if trimmed else None,
        "bins": bins,
    }


def dense_metrics(cfg: Config) -> dict:
    """Metrics of every station, and the mission's pooled figures per matcher."""
    plan = read_stations(cfg.plan_dir, truth=True)
    stations, pooled = [], []
    for st in plan["stations"]:
        rec, pix = station_metrics(cfg, st["id"])
        stations.append(rec)
        if rec["status"] == "ok":
            pooled.append(pix)
            log.info(
                "evaluate dense %s: completeness %.3f (OpenCV default %.3f), sigma_d %.2f px",
                rec["id"],
                rec["colony"]["completeness"] or 0,
                rec["opencv_default"]["completeness"] or 0,
                rec["colony"]["sigma_d_px"] or float("nan"),
            )
    ok = [s for s in stations if s["status"] == "ok"]
    focal = _median(s["focal_px"] for s in ok)
    baseline = _median(s["baseline_gt_m"] for s in ok)
    matchers = {k: matcher_summary(ok, pooled, k, focal, baseline) for k in MATCHERS}
    floor = {
        key: {
            name: _median(s["floor"][key][name] for s in ok)
            for name in (
                "estimated_share",
                "within_5pct",
                "floor_plane_share",
                "floor_plane_within_5pct",
                "floor_plane_median_rel_error_pct",
            )
        }
        for key in MATCHERS
    }
    # the paper's Figure 3: the pooled bins of each baseline the run has
    by_baseline: dict[float, list[int]] = {}
    for i, s in enumerate(ok):
        by_baseline.setdefault(round(s["baseline_gt_m"], 2), []).append(i)
    baselines = [
        {
            "baseline_m": b,
            "stations": [ok[i]["id"] for i in idx],
            "bins": error_bins(_concat([pooled[i]["colony"] for i in idx]), 1, focal, b),
        }
        for b, idx in sorted(by_baseline.items())
    ]
    ours = matchers["colony"]
    refused = sum(s["surface_pixels"] for s in stations if s["status"] != "ok")
    good = sum(s["colony"]["good_pixels"] for s in ok)
    every = sum(s["surface_pixels"] for s in stations)
    pix = sum(s["colony"]["pixels"] for s in ok)
    ceiling = sum(s["ceiling_pixels"] for s in ok)
    missing_ceiling = sum(s["colony"]["missing_on_ceiling"] for s in ok)
    return {
        "num_stations": len(stations),
        "num_ok": len(ok),
        "num_failed": len(stations) - len(ok),
        "completeness": ours["completeness"],
        "completeness_median": ours["completeness_median"],
        "completeness_min": ours["completeness_min"],
        # the pairs the dense stage (or calibration before it) refused count as missing
        "completeness_all_pairs": good / every if every else None,
        "refused_surface_pixels": refused,
        # how much of what is missing is the ceiling, flat white under its lights
        "missing_on_ceiling_share": missing_ceiling / (pix - good) if pix > good else None,
        "completeness_without_ceiling": (good - (ceiling - missing_ceiling)) / (pix - ceiling)
        if pix > ceiling
        else None,
        "rms_over_theory_trimmed_max": ours["rms_over_theory_trimmed_max"],
        "rms_over_theory_trimmed_median": ours["rms_over_theory_trimmed_median"],
        "rms_over_theory_max": ours["rms_over_theory_max"],
        "rms_over_theory_median": ours["rms_over_theory_median"],
        "num_judged_bins": ours["num_judged_bins"],
        "sigma_d_px_median": ours["sigma_d_px"],
        "floor_within_5pct_median": floor["colony"]["within_5pct"],
        "floor_plane_share_median": floor["colony"]["floor_plane_share"],
        "reference_sigma_d_px": REFERENCE_SIGMA_D,
        "trim_share": TRIM,
        "min_bin_pixels": MIN_BIN_PIXELS,
        "gross_px": GROSS_PX,
        "baseline_median_m": baseline,
        "focal_median_px": focal,
        "matchers": matchers,
        "floor": floor,
        "baselines": baselines,
        "stations": stations,
    }
