"""The comparison calibrations of one station, run beside the configured one.

``colony compare --config F --station ID`` runs the methods of
``evaluate.calibration_methods`` on the station's images (what the configured method
sees: images, intrinsics, priors; never the ground truth) and writes
``results/<run>/pairs/<ID>/compare.json`` (per method: status, reason,
``T_left_right``, counts, seconds) and ``compare.npz`` (per method ``<name>.keypoints_left``,
``.keypoints_right``, ``.matches``, ``.inliers``). The evaluation scores them.

- ``ungated``: ours without gating (and without the dense refinement, so that it
  compares with the configured method's features-only estimate), on the stage's own
  features;
- ``five_point``: the stage's gated matches through the five-point essential matrix
  alone, at the prior baseline (what the known camera height and planar motion buy);
- ``opencv_sift``, ``pycolmap_sift``: `pipeline.calibrate.references`, on one set of
  SIFT matches.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from pathlib import Path

import numpy as np

from pipeline.calibrate import calibrate_loaded, load_pair, prior_of, references
from pipeline.calibrate.core import CalibResult
from pipeline.config import CalibrateConfig, Config
from pipeline.io import (
    read_json,
    read_matches,
    staged_outputs,
    write_arrays,
    write_json,
)
from pipeline.vision.epipolar import essential
from pipeline.vision.features import sift_matches

log = logging.getLogger(__name__)

METHODS = ("ungated", "five_point", "opencv_sift", "pycolmap_sift")


def stored_result(pair_dir: Path) -> tuple[CalibResult, float]:
    """The calibrate stage's result of a station (``calib.json``, ``matches.npz``), seconds."""
    calib = read_json(pair_dir / "calib.json")
    data = read_matches(pair_dir / "matches.npz")
    T = np.array(calib["T_left_right"]) if calib["status"] == "ok" else None
    res = CalibResult(
        calib["status"],
        calib["reason"],
        T,
        (data["keypoints_left"], data["keypoints_right"]),
        data["matches"],
        data["inliers"].astype(bool),
        calib["num_candidates"],
        {"scale_source": calib.get("scale_source")},
    )
    return res, float(calib["seconds"].get("total", 0.0))


def stored_features(pair_dir: Path) -> tuple[tuple | None, float]:
    """The calibrate stage's (points, descriptors) of both images and their seconds, if stored."""
    z = read_matches(pair_dir / "matches.npz")
    calib = read_json(pair_dir / "calib.json")
    if "descriptors_left" not in z or calib.get("fallback_from"):
        return None, 0.0  # a fallback's are another descriptor's
    features = (
        (z["keypoints_left"], z["descriptors_left"]),
        (z["keypoints_right"], z["descriptors_right"]),
    )
    seconds = calib["seconds"].get("features", 0.0)
    return features, float(seconds)


def five_point(
    stage: CalibResult, K: np.ndarray, prior: np.ndarray, params: CalibrateConfig
) -> CalibResult:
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
    fn = {"opencv_sift": references.opencv_sift, "pycolmap_sift": references.pycolmap_sift}[name]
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


def compare_station(cfg: Config, station_id: str) -> dict[str, tuple[CalibResult, float]]:
    """Every configured comparison method on one station: (result, seconds) by name.

    Seconds include the features a method reuses (the stage's, or the shared SIFT).
    """
    pair = load_pair(cfg, station_id)
    pair_dir = cfg.pairs_dir / station_id
    stage, _ = stored_result(pair_dir)
    stage_features, features_seconds = stored_features(pair_dir)
    prior, _ = prior_of(pair["cameras"])
    sift, sift_seconds = None, 0.0
    out = {}
    for name in cfg.evaluate.calibration_methods:
        if name == "ungated" and not cfg.calibrate.gated:
            continue  # the configured method already is ungated
        t0 = time.perf_counter()
        if name == "five_point":  # the stage's matches: no features to compute again
            res = five_point(stage, pair["K"], prior, cfg.calibrate)
            out[name] = (res, time.perf_counter() - t0 + features_seconds)
            continue
        uses_sift = name in ("opencv_sift", "pycolmap_sift")
        if uses_sift and sift is None:  # both SIFT methods share one set of matches
            grey = pair["grey"]
            sift = sift_matches(grey["left"], grey["right"], cfg.calibrate.ratio)
            sift_seconds = time.perf_counter() - t0
            t0 = time.perf_counter()
        res = run_method(name, cfg, pair, sift if uses_sift else None, stage_features)
        out[name] = (
            res,
            time.perf_counter() - t0 + (sift_seconds if uses_sift else features_seconds),
        )
    return out


def run(cfg: Config, station_id: str) -> Path:
    """Run the comparison methods of one station; returns its pair directory."""
    results = compare_station(cfg, station_id)
    out_dir = cfg.pairs_dir / station_id
    records, arrays = {}, {}
    for name, (res, seconds) in results.items():
        records[name] = {
            "status": res.status,
            "reason": res.reason,
            "T_left_right": res.T_left_right,
            "num_candidates": int(res.num_candidates),
            "scale_source": res.extra.get("scale_source"),
            "seconds": seconds,
        }
        arrays |= {
            f"{name}.keypoints_left": res.keypoints[0],
            f"{name}.keypoints_right": res.keypoints[1],
            f"{name}.matches": res.matches,
            f"{name}.inliers": np.asarray(res.inliers, bool),
        }
        log.info(
            "compare %s: %s %s%s",
            station_id,
            name,
            res.status,
            f" ({res.reason})" * bool(res.reason),
        )
    with staged_outputs(out_dir) as tmp:
        write_json(tmp / "compare.json", {"station": station_id, "methods": records})
        write_arrays(tmp / "compare.npz", arrays)
    return out_dir
