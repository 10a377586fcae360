"""Calibration metrics: each method's relative pose and matches against ground truth.

On every station the configured calibration (read from ``calib.json`` and
``matches.npz``) is scored beside the methods of ``evaluate.calibration_methods``,
run here on the same images: ours without gating (and without the dense
refinement, so that it compares with the configured method's features-only
estimate), ours without the mount (the stage's own gated matches through the
five-point essential matrix alone, at the prior baseline: what the known camera
height and planar motion buy), OpenCV SIFT + ratio test + RANSAC, and
pycolmap's two-view geometry on the same SIFT matches.

Each method's medians are given twice: over the pairs it calibrated (beside its
success count), and over the pairs *every* method calibrated, where the
methods are compared on the same pairs. Ours rejects an estimate that
contradicts the prior; the others keep theirs, so their own successes include
pairs ours refused.

Errors of a pose ``T`` against GT ``T*`` (both ``T_left_right``):
rotation ``angle(R^T R*)``, translation direction ``angle(t, t*)``, scale
``(|t| / |t*| - 1)`` in percent. Match precision is the share of GT-judged
matches within 2 px of their GT correspondence (`correct_matches`).
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time

import numpy as np

from pipeline import conventions as cv
from pipeline.calibrate import baselines, calibrate_loaded, load_pair, prior_of
from pipeline.calibrate.core import CalibResult
from pipeline.config import Config
from pipeline.evaluate.render import correct_matches
from pipeline.io import gt_depth_path, read_cameras, read_depth, read_json, read_stations
from pipeline.sparse import read_matches
from pipeline.vision.epipolar import essential
from pipeline.vision.features import sift_matches

log = logging.getLogger(__name__)

#: the configured method's key in the metrics
OURS = "colony"
#: the configured method's feature estimate, before the dense refinement
FEATURES_ONLY = "features_only"
LABELS = {
    OURS: "colony (configured)",
    FEATURES_ONLY: "colony, features only (before the dense refinement)",
    "ungated": "colony without gating, features only",
    "five_point": "colony gated matches, five-point pose at the prior scale (no mount in the pose)",
    "opencv_sift": "OpenCV SIFT + RANSAC",
    "pycolmap_sift": "pycolmap two-view (SIFT)",
}


def pose_errors(T: np.ndarray, T_gt: np.ndarray) -> dict:
    """Rotation (deg), translation direction (deg) and scale (%) errors of ``T`` against GT."""
    R = T[:3, :3].T @ T_gt[:3, :3]
    rot = cv.rotation_angle_deg(R)
    t, t_gt = T[:3, 3], T_gt[:3, 3]
    cosang = float(t @ t_gt / max(np.linalg.norm(t) * np.linalg.norm(t_gt), 1e-12))
    return {
        "rotation_error_deg": rot,
        "direction_error_deg": math.degrees(math.acos(float(np.clip(cosang, -1.0, 1.0)))),
        "scale_error_pct": 100.0 * abs(np.linalg.norm(t) / np.linalg.norm(t_gt) - 1.0),
    }


def method_metrics(res: CalibResult, T_gt, depth_l, K, T_l, T_r, seconds: float) -> dict:
    """The numbers of one method on one pair."""
    pl, pr = res.keypoints
    judged, correct = correct_matches(pl, pr, res.matches, depth_l, K, T_l, T_r)
    inl = res.inliers.astype(bool) if len(res.inliers) else np.zeros(len(res.matches), bool)
    out = {
        "status": res.status,
        "reason": res.reason,
        "num_candidates": int(res.num_candidates),
        "num_matches": int(len(res.matches)),
        "num_inliers": int(inl.sum()),
        "inlier_ratio": float(inl.mean()) if len(inl) else None,
        "num_judged": int(judged.sum()),
        "match_precision": float(correct.sum() / judged.sum()) if judged.any() else None,
        "wrong_match_share": float(1 - correct.sum() / judged.sum()) if judged.any() else None,
        "inlier_precision": float((correct & inl).sum() / (judged & inl).sum())
        if (judged & inl).any()
        else None,
        "wrong_inlier_share": float(1 - (correct & inl).sum() / (judged & inl).sum())
        if (judged & inl).any()
        else None,
        "scale_source": res.extra.get("scale_source") if res.T_left_right is not None else None,
        "seconds": seconds,
    }
    if res.T_left_right is not None:
        out.update(pose_errors(res.T_left_right, T_gt))
    return out


def _stored_result(cfg: Config, station_id: str) -> tuple[CalibResult, float]:
    pdir = cfg.pairs_dir / station_id
    calib = read_json(pdir / "calib.json")
    data = read_matches(pdir / "matches.npz")
    T = np.array(calib["T_left_right"]) if calib["status"] == "ok" else None
    res = CalibResult(
        calib["status"],
        calib["reason"],
        T,
        (data["keypoints_left"], data["keypoints_right"]),
        data["matches"],
        data["inliers"].astype(bool),
        calib["num_candidates"],
        {
            "scale_source": calib.get("scale_source"),
            "T_features": calib.get("T_left_right_features"),
            "seconds_dense_refinement": calib["seconds"].get("dense_refinement", 0.0),
        },
    )
    return res, float(calib["seconds"].get("total", 0.0))


def stored_features(cfg: Config, station_id: str) -> tuple[tuple | None, float]:
    """The calibrate stage's (points, descriptors) of both images and their seconds, if stored."""
    pdir = cfg.pairs_dir / station_id
    z = read_matches(pdir / "matches.npz")
    if "descriptors_left" not in z:
        return None, 0.0
    features = (
        (z["keypoints_left"], z["descriptors_left"]),
        (z["keypoints_right"], z["descriptors_right"]),
    )
    seconds = read_json(pdir / "calib.json")["seconds"].get("features", 0.0)
    return features, float(seconds)


def five_point(stage: CalibResult, K: np.ndarray, prior: np.ndarray, params) -> CalibResult:
    """The stage's gated matches through the essential matrix alone, at the prior baseline.

    No planar refinement, no floor sweep, no dense refinement and no check against the
    prior's bounds: the textbook five-point pose of the same matches, as a user without
    the mount's height and pitch would get it.
    """
    (pl, pr), m = stage.keypoints, stage.matches
    extra = {"scale_source": "prior"}

    def failed(reason, inl):
        return CalibResult("failed", reason, None, (pl, pr), m, inl, stage.num_candidates, extra)

    if len(m) < params.min_inliers:
        return failed(f"too few matches ({len(m)})", np.zeros(len(m), bool))
    est = essential(pl[m[:, 0]], pr[m[:, 1]], K, params.threshold_px)
    if est is None:
        return failed("essential matrix estimation failed", np.zeros(len(m), bool))
    R, t, inl = est
    if inl.sum() < params.min_inliers:
        return failed(f"too few inliers ({int(inl.sum())})", inl)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, t * np.linalg.norm(prior[:3, 3])
    return CalibResult("ok", None, T, (pl, pr), m, inl, stage.num_candidates, extra)


def run_method(name: str, cfg: Config, pair: dict, sift=None, features=None) -> CalibResult:
    """Run one comparison method on a loaded pair (``features``: the stage's, for ungated)."""
    params = cfg.calibrate
    prior, _ = prior_of(pair["cameras"])
    if name == "ungated":
        # beside the features-only row: the dense refinement would hide what gating does
        ungated = dataclasses.replace(params, gated=False, dense_refine=False)
        return calibrate_loaded(cfg, pair, ungated, features)
    fn = {"opencv_sift": baselines.opencv_sift, "pycolmap_sift": baselines.pycolmap_sift}[name]
    return fn(
        pair["grey"]["left"],
        pair["grey"]["right"],
        pair["K"],
        prior,
        ratio=params.ratio,
        threshold_px=params.threshold_px,
        min_inliers=params.min_inliers,
        sift=sift,
    )


def station_metrics(cfg: Config, station_id: str) -> dict:
    """All methods' metrics on one station."""
    pair = load_pair(cfg, station_id)
    cams = pair["cameras"]
    K = pair["K"]
    truth = read_cameras(cfg.renders_dir / station_id, truth=True)
    T_l, T_r = (np.array(truth[s]["T_world_cam"]) for s in ("left", "right"))
    T_gt = cv.relative_pose(T_l, T_r)
    prior, _ = prior_of(cams)
    depth_l = read_depth(gt_depth_path(cfg.renders_dir / station_id, "left"))
    res, secs = _stored_result(cfg, station_id)
    methods = {OURS: method_metrics(res, T_gt, depth_l, K, T_l, T_r, secs)}
    if res.status == "ok" and res.extra["T_features"] is not None:
        before = dataclasses.replace(res, T_left_right=np.array(res.extra["T_features"]))
        secs_before = secs - res.extra["seconds_dense_refinement"]
        methods[FEATURES_ONLY] = method_metrics(before, T_gt, depth_l, K, T_l, T_r, secs_before)
    # ungated differs from the stage only after the features: reuse them, and count their time
    stage_features, features_seconds = stored_features(cfg, station_id)
    sift, sift_seconds = None, 0.0
    for name in cfg.evaluate.calibration_methods:
        if name == "ungated" and not cfg.calibrate.gated:
            continue  # the configured method already is ungated
        if name == "five_point":  # the stage's matches: no features to compute again
            t0 = time.perf_counter()
            r = five_point(res, K, prior, cfg.calibrate)
            secs = time.perf_counter() - t0 + features_seconds
            methods[name] = method_metrics(r, T_gt, depth_l, K, T_l, T_r, secs)
            continue
        uses_sift = name in ("opencv_sift", "pycolmap_sift")
        if uses_sift and sift is None:  # both SIFT methods share one set of matches
            t0 = time.perf_counter()
            grey = pair["grey"]
            sift = sift_matches(grey["left"], grey["right"], cfg.calibrate.ratio)
            sift_seconds = time.perf_counter() - t0
        t0 = time.perf_counter()
        r = run_method(name, cfg, pair, sift if uses_sift else None, stage_features)
        secs = time.perf_counter() - t0 + (sift_seconds if uses_sift else features_seconds)
        methods[name] = method_metrics(r, T_gt, depth_l, K, T_l, T_r, secs)
    return {
        "id": station_id,
        "baseline_gt_m": float(np.linalg.norm(T_gt[:3, 3])),
        "prior": pose_errors(prior, T_gt),
        "prior_bounds": cams["prior_bounds"],
        "figures": {
            "features": str(cfg.pairs_dir / station_id / "features.png"),
            "gating": str(cfg.pairs_dir / station_id / "gating.png"),
        },
        "methods": methods,
    }


SUMMARY_KEYS = (
    "rotation_error_deg",
    "direction_error_deg",
    "scale_error_pct",
    "num_candidates",
    "num_matches",
    "num_inliers",
    "inlier_ratio",
    "match_precision",
    "wrong_match_share",
    "inlier_precision",
    "wrong_inlier_share",
    "seconds",
)


POSE_KEYS = ("rotation_error_deg", "direction_error_deg", "scale_error_pct")


def common_pairs(stations: list[dict]) -> list[str]:
    """Ids of the stations every method calibrated."""
    names = list(dict.fromkeys(n for st in stations for n in st["methods"]))
    return [
        st["id"]
        for st in stations
        if all(st["methods"].get(n, {}).get("status") == "ok" for n in names)
    ]


def summarise(stations: list[dict]) -> dict:
    """Per method: medians over the pairs it calibrated and over the common pairs, counts."""
    names = list(dict.fromkeys(n for st in stations for n in st["methods"]))
    common = set(common_pairs(stations))
    out = {}
    for name in names:
        rows = [st["methods"][name] for st in stations if name in st["methods"]]
        ok = [r for r in rows if r["status"] == "ok"]
        shared = [st["methods"][name] for st in stations if st["id"] in common]
        summary = {
            "label": LABELS.get(name, name),
            "pairs": len(rows),
            "ok": len(ok),
            "failed": len(rows) - len(ok),
        }
        for key in SUMMARY_KEYS:
            pool = ok if key in POSE_KEYS else rows
            vals = [r[key] for r in pool if r.get(key) is not None]
            summary[f"{key}_median"] = float(np.median(vals)) if vals else None
        for key in POSE_KEYS:  # on the pairs every method calibrated
            vals = [r[key] for r in shared]
            summary[f"{key}_common_median"] = float(np.median(vals)) if vals else None
            summary[f"{key}_common_max"] = float(np.max(vals)) if vals else None
        out[name] = summary
    return out


def calibrate_metrics(cfg: Config, jobs: int = 1) -> dict:
    """Metrics of every station of the plan, ``jobs`` stations at a time (processes)."""
    plan = read_stations(cfg.plan_dir, truth=True)
    ids = [st["id"] for st in plan["stations"]]
    if jobs > 1 and len(ids) > 1:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor
        from functools import partial

        spawn = multiprocessing.get_context("spawn")  # no fork of torch's or OpenCV's threads
        with ProcessPoolExecutor(max_workers=jobs, mp_context=spawn) as pool:
            stations = list(pool.map(partial(station_metrics, cfg), ids))
    else:
        stations = [station_metrics(cfg, sid) for sid in ids]
    for st in stations:
        m = st["methods"]
        log.info(
            "evaluate calibrate %s: %s",
            st["id"],
            ", ".join(
                f"{k} {v['status']}"
                + (f" rot {v['rotation_error_deg']:.3f} deg" if "rotation_error_deg" in v else "")
                for k, v in m.items()
            ),
        )
    summary = summarise(stations)
    ours = summary.get(OURS, {})
    return {
        "num_stations": len(stations),
        "common_pairs": common_pairs(stations),
        "num_ok": ours.get("ok", 0),
        "num_failed": ours.get("failed", 0),
        "rotation_error_deg_median": ours.get("rotation_error_deg_median"),
        "direction_error_deg_median": ours.get("direction_error_deg_median"),
        "scale_error_pct_median": ours.get("scale_error_pct_median"),
        "match_precision_median": ours.get("match_precision_median"),
        "methods": summary,
        "stations": stations,
    }
