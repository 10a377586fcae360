"""The calibrate stage's driver (what it does: `pipeline.calibrate`)."""

from __future__ import annotations

import logging
import time
from pathlib import Path

import numpy as np

from pipeline import conventions as cv
from pipeline.calibrate import figures
from pipeline.calibrate.core import CalibResult, calibrate_pair
from pipeline.calibrate.pose import Mount
from pipeline.config import CalibrateConfig, Config
from pipeline.io import read_station, staged_outputs, write_arrays, write_image, write_json
from pipeline.vision.floor import up_in_camera

log = logging.getLogger(__name__)


def load_pair(cfg: Config, station_id: str) -> dict:
    """A station's grey images, RGB images and camera record (`pipeline.io.read_station`)."""
    return read_station(cfg.renders_dir / station_id)


def prior_of(cams: dict) -> tuple[np.ndarray, np.ndarray]:
    """The prior ``T_left_right`` and world up in the left camera, from the robots' beliefs."""
    Tl = np.array(cams["left"]["T_world_cam_prior"])
    Tr = np.array(cams["right"]["T_world_cam_prior"])
    return cv.relative_pose(Tl, Tr), up_in_camera(Tl)


def calibrate_loaded(
    cfg: Config, pair: dict, params: CalibrateConfig, features=None
) -> CalibResult:
    """Run `calibrate_pair` on a loaded pair with the robots' priors (``features``: reused)."""
    cams = pair["cameras"]
    prior, up = prior_of(cams)
    bounds = cams["prior_bounds"]
    mount = Mount(
        cfg.camera.mount_height,
        cfg.camera.pitch,
        bounds.get("tilt_max", 0.0),
        bounds.get("dz_max", 0.0),
    )
    return calibrate_pair(
        pair["grey"]["left"],
        pair["grey"]["right"],
        pair["K"],
        prior,
        up,
        bounds,
        mount,
        params,
        features,
    )


def calib_record(station_id: str, res: CalibResult, params: CalibrateConfig, prior) -> dict:
    """``calib.json`` of a result (docs/DESIGN.md, "Interfaces")."""
    T = res.T_left_right
    return {
        "station": station_id,
        "status": res.status,
        "reason": res.reason,
        "T_left_right": T,
        "baseline_m": float(np.linalg.norm(T[:3, 3])) if T is not None else None,
        "scale_source": res.extra.get("scale_source") if T is not None else None,
        "num_features": [int(len(k)) for k in res.keypoints],
        "num_candidates": res.num_candidates,
        "num_matches": int(len(res.matches)),
        "num_inliers": int(res.inliers.sum()),
        "gated": params.gated,
        "descriptor": res.extra.get("descriptor", params.descriptor),
        "fallback_from": res.extra.get("fallback_from"),
        "T_left_right_prior": prior,
        "floor": res.extra.get("floor"),
        "floor_plane": res.extra.get("floor_plane") if T is not None else None,
        "dtheta_from_prior": res.extra.get("dtheta_from_prior"),
        "dT_from_prior": res.extra.get("dT_from_prior"),
        "dz_from_left_m": res.extra.get("dz_from_left"),
        "tilt_from_left": res.extra.get("tilt_from_left"),
        "T_left_right_features": res.extra.get("T_features") if T is not None else None,
        "dense_refinement": res.extra.get("dense_refinement"),
        "seconds": {k[8:]: v for k, v in res.extra.items() if k.startswith("seconds_")},
    }


def run(cfg: Config, station_id: str) -> Path:
    """Calibrate one station; returns its pair directory."""
    t0 = time.perf_counter()
    pair = load_pair(cfg, station_id)
    params = cfg.calibrate
    res = calibrate_loaded(cfg, pair, params)
    cams = pair["cameras"]
    prior, up = prior_of(cams)
    out_dir = cfg.pairs_dir / station_id
    with staged_outputs(out_dir) as tmp:
        rec = calib_record(station_id, res, params, prior)
        rec["seconds"]["total"] = time.perf_counter() - t0
        write_json(tmp / "calib.json", rec)
        write_arrays(
            tmp / "matches.npz",
            {
                "keypoints_left": res.keypoints[0],
                "keypoints_right": res.keypoints[1],
                "matches": res.matches,
                "inliers": res.inliers,
                "descriptors_left": res.descriptors[0],
                "descriptors_right": res.descriptors[1],
            },
        )
        write_image(tmp / "features.png", figures.features_figure(pair["rgb"], res))
        write_image(
            tmp / "gating.png",
            figures.gating_figure(pair["rgb"], res, pair["K"], prior, up, cams["prior_bounds"]),
        )
    if res.status == "ok":
        log.info(
            "calibrate %s: ok, %d candidates, %d matches, %d inliers, scale from %s",
            station_id,
            res.num_candidates,
            len(res.matches),
            int(res.inliers.sum()),
            rec["scale_source"],
        )
    else:
        log.warning("calibrate %s: failed: %s", station_id, res.reason)
    return out_dir
