"""The comparison matcher of one station: OpenCV's StereoSGBM with its default parameters.

``colony compare --stage dense --station ID`` matches the pair the dense stage rectified
(its estimated pose, its disparity range) with ``cv2.StereoSGBM_create(minDisparity,
numDisparities)`` and nothing else: no floor help, no filtering. It writes
``results/<run>/pairs/<ID>/compare_dense.json`` (status, reason, seconds) and
``compare_dense.npz`` (``depth``: left z-depth, metres, 0 = invalid; absent when the dense
stage refused the pair). The evaluation scores it on the same pixels as ours.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path

import cv2
import numpy as np

from pipeline.config import Config
from pipeline.io import (
    read_json,
    read_station,
    staged_outputs,
    write_arrays,
    write_json,
)
from pipeline.vision.rectify import depth_in_left, rectify, rectify_images

log = logging.getLogger(__name__)


class Refused(Exception):
    """OpenCV's matcher would not match the pair (its reason in the message)."""


def opencv_default(cfg: Config, station_id: str, info: dict) -> tuple[np.ndarray, float]:
    """OpenCV StereoSGBM with its default parameters on the dense stage's rectified pair and range.

    Returns:
        (left z-depth (H, W), seconds of matching).

    Raises:
        Refused: OpenCV's SGBM refuses the pair.
    """
    pair = read_station(cfg.renders_dir / station_id)
    cams, K = pair["cameras"], pair["K"]
    w, h = cams["left"]["width"], cams["left"]["height"]
    calib = read_json(cfg.pairs_dir / station_id / "calib.json")
    rect, _ = rectify(
        K,
        w,
        h,
        np.array(calib["T_left_right"]),
        cfg.dense.max_epipole_margin,
        cfg.dense.max_rectify_rotation_deg,
        cfg.dense.rectify_alpha,
    )
    grey = pair["grey"]
    rl, rr = rectify_images(rect, grey["left"], grey["right"], cfg.dense.interpolation)
    lo, num = info["disparity_range_px"]["min"], info["disparity_range_px"]["num"]
    t0 = time.perf_counter()
    try:
        raw = cv2.StereoSGBM_create(minDisparity=lo, numDisparities=num).compute(rl, rr)
    except cv2.error as exc:  # e.g. a search range wider than the image allows
        why = next((ln.lstrip("> ") for ln in str(exc).splitlines() if ln.startswith(">")), "")
        raise Refused(f"OpenCV's SGBM refused the pair: {why or str(exc).strip()}") from None
    seconds = time.perf_counter() - t0
    disp = np.where(raw > (lo - 1) * 16, raw.astype(np.float32) / 16.0, np.nan)
    return depth_in_left(rect, disp, K, w, h), seconds


def run(cfg: Config, station_id: str) -> Path:
    """Match one station with OpenCV's defaults; returns its pair directory."""
    out_dir = cfg.pairs_dir / station_id
    info = read_json(out_dir / "dense.json")
    arrays = {}
    if info["status"] == "ok":
        try:
            depth, seconds = opencv_default(cfg, station_id, info)
            rec = {"status": "ok", "reason": None, "seconds": seconds}
        except Refused as exc:
            rec = {"status": "failed", "reason": str(exc), "seconds": None}
            cams = read_station(cfg.renders_dir / station_id)["cameras"]["left"]
            depth = np.zeros((cams["height"], cams["width"]))  # no depth: counted as missing
        arrays["depth"] = depth.astype(np.float32)
    else:
        rec = {"status": "skipped", "reason": f"the dense stage refused the pair: {info['reason']}"}
    with staged_outputs(out_dir) as tmp:
        write_json(
            tmp / "compare_dense.json", {"station": station_id, "method": "opencv_default", **rec}
        )
        write_arrays(tmp / "compare_dense.npz", arrays)
    log.info("compare dense %s: %s", station_id, rec["status"])
    return out_dir
