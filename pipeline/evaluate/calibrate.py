"""Calibration metrics: each method's relative pose and matches against ground truth.

On every station the configured calibration (``calib.json`` and ``matches.npz``) is
scored beside the comparison methods the compare rule ran on the same images
(``compare.json`` and ``compare.npz``, `pipeline.calibrate.compare`): ours without
gating, ours without the mount (five-point pose of the stage's gated matches at the
prior baseline), OpenCV SIFT + ratio test + RANSAC, and pycolmap's two-view geometry
on the same SIFT matches.

Each method's medians are given twice: over the pairs it calibrated (beside its
success count), and over the pairs *every* method calibrated, where the
methods are compared on the same pairs. Ours rejects an estimate that
contradicts the prior; the others keep theirs, so their own successes include
pairs ours refused.

Errors of a pose ``T`` against GT ``T*`` (both ``T_left_right``):
rotation ``angle(R^T R*)``, translation direction ``angle(t, t*)``, scale
``(|t| / |t*| - 1)`` in percent. Match precision is the share of GT-judged
matches within 2 px of their GT correspondence (`correct_matches`). The floor
plane the calibration used (``calib.json`` ``floor_plane``: the nominal mount's, or
fitted where the mounts may tilt) is scored by the angle between its up direction
and the GT up in the left camera, beside the nominal mount's angle.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from pipeline import conventions as cv
from pipeline.config import Config
from pipeline.evaluate.render import correct_matches
from pipeline.io import (
    gt_depth_path,
    read_arrays,
    read_cameras,
    read_depth,
    read_json,
    read_matches,
    read_stations,
)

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


@dataclass(frozen=True)
class Estimate:
    """One method's stored result on one pair, as the evaluation reads it."""

    status: str
    reason: str | None
    T_left_right: np.ndarray | None
    keypoints: tuple[np.ndarray, np.ndarray]
    matches: np.ndarray
    inliers: np.ndarray
    num_candidates: int
    scale_source: str | None


def method_metrics(res: Estimate, T_gt, depth_l, K, T_l, T_r, seconds: float) -> dict:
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
        "scale_source": res.scale_source if res.T_left_right is not None else None,
        "seconds": seconds,
    }
    if res.T_left_right is not None:
        out.update(pose_errors(res.T_left_right, T_gt))
    return out


def _estimate(record: dict, arrays: dict, prefix: str = "", T_key: str = "T_left_right"):
    T = record.get(T_key)
    return Estimate(
        record["status"],
        record["reason"],
        np.array(T) if record["status"] == "ok" and T is not None else None,
        (arrays[f"{prefix}keypoints_left"], arrays[f"{prefix}keypoints_right"]),
        arrays[f"{prefix}matches"],
        arrays[f"{prefix}inliers"].astype(bool),
        record["num_candidates"],
        record.get("scale_source"),
    )


def station_metrics(cfg: Config, station_id: str) -> dict:
    """All methods' metrics on one station."""
    sdir, pdir = cfg.renders_dir / station_id, cfg.pairs_dir / station_id
    cams = read_cameras(sdir, truth=True)
    K = np.array(cams["left"]["K"])
    T_l, T_r = (np.array(cams[s]["T_world_cam"]) for s in ("left", "right"))
    T_gt = cv.relative_pose(T_l, T_r)
    prior = cv.relative_pose(
        np.array(cams["left"]["T_world_cam_prior"]), np.array(cams["right"]["T_world_cam_prior"])
    )
    depth_l = read_depth(gt_depth_path(sdir, "left"))
    calib = read_json(pdir / "calib.json")
    matches = read_matches(pdir / "matches.npz")
    secs = float(calib["seconds"].get("total", 0.0))
    ours = _estimate(calib, matches)
    methods = {OURS: method_metrics(ours, T_gt, depth_l, K, T_l, T_r, secs)}
    if ours.status == "ok" and calib.get("T_left_right_features") is not None:
        before = _estimate(calib, matches, T_key="T_left_right_features")
        secs_before = secs - calib["seconds"].get("dense_refinement", 0.0)
        methods[FEATURES_ONLY] = method_metrics(before, T_gt, depth_l, K, T_l, T_r, secs_before)
    compared = read_json(pdir / "compare.json")["methods"]
    arrays = read_arrays(pdir / "compare.npz", what="comparison matches")
    for name, record in compared.items():
        est = _estimate(record, arrays, prefix=f"{name}.")
        methods[name] = method_metrics(est, T_gt, depth_l, K, T_l, T_r, record["seconds"])
    return {
        "id": station_id,
        "baseline_gt_m": float(np.linalg.norm(T_gt[:3, 3])),
        "descriptor": calib.get("descriptor"),
        "fallback": bool(calib.get("fallback_from")) and calib["status"] == "ok",
        "floor": floor_metrics(calib, T_l, np.array(cams["left"]["T_world_cam_prior"])),
        "prior": pose_errors(prior, T_gt),
        "prior_bounds": cams["prior_bounds"],
        "figures": {
            "features": str(pdir / "features.png"),
            "gating": str(pdir / "gating.png"),
        },
        "methods": methods,
    }


def _angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    cos = float(a @ b / (np.linalg.norm(a) * np.linalg.norm(b)))
    return math.degrees(math.acos(min(1.0, max(-1.0, cos))))


def floor_metrics(calib: dict, T_left: np.ndarray, T_left_prior: np.ndarray) -> dict | None:
    """The calibration's floor plane against GT: its up's error and the nominal mount's."""
    plane = calib.get("floor_plane")
    if calib["status"] != "ok" or plane is None:
        return None
    up_gt, up_nominal = (T[:3, :3].T @ np.array([0.0, 0.0, 1.0]) for T in (T_left, T_left_prior))
    return {
        "source": plane["source"],
        "up_error_deg": _angle_deg(np.array(plane["up_left"], float), up_gt),
        "nominal_up_error_deg": _angle_deg(up_nominal, up_gt),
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


def calibrate_metrics(cfg: Config) -> dict:
    """Metrics of every station of the plan."""
    plan = read_stations(cfg.plan_dir)
    stations = [station_metrics(cfg, st["id"]) for st in plan["stations"]]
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
    floors = [st["floor"] for st in stations if st["floor"] is not None]

    def floor_median(key):
        return float(np.median([f[key] for f in floors])) if floors else None

    return {
        "num_stations": len(stations),
        "common_pairs": common_pairs(stations),
        "num_ok": ours.get("ok", 0),
        "num_failed": ours.get("failed", 0),
        "fallback_stations": [st["id"] for st in stations if st["fallback"]],
        "rotation_error_deg_median": ours.get("rotation_error_deg_median"),
        "direction_error_deg_median": ours.get("direction_error_deg_median"),
        "scale_error_pct_median": ours.get("scale_error_pct_median"),
        "match_precision_median": ours.get("match_precision_median"),
        "floor_up_error_deg_median": floor_median("up_error_deg"),
        "floor_nominal_up_error_deg_median": floor_median("nominal_up_error_deg"),
        "floor_fitted": sum(f["source"] != "mount" for f in floors),
        "methods": summary,
        "stations": stations,
    }
