"""Calibrate stage (paper §4.1): one station's relative pose from image features.

``colony calibrate --config F --station ID`` reads the station's renders and
``cameras.json`` (the images, the intrinsics and the robots' *prior* poses and
bounds; never the ground truth) and writes ``results/<run>/pairs/<ID>/``:

- ``calib.json`` (docs/DESIGN.md): status, reason, ``T_left_right``, scale source,
  counts, timings;
- ``matches.npz``: ``keypoints_left`` (N, 2), ``keypoints_right`` (M, 2), their
  ``descriptors_left`` / ``descriptors_right``,
  ``matches`` (K, 2) index pairs, ``inliers`` (K,) bool;
- ``features.png`` (the paper's Figure 4) and ``gating.png`` (Figure 5).

A pair that cannot be calibrated gets ``status: failed`` with the reason, and
no pose.
"""

from pipeline.calibrate.stage import (
    calib_record,
    calibrate_loaded,
    load_pair,
    prior_of,
    run,
)

__all__ = [
    "calib_record",
    "calibrate_loaded",
    "load_pair",
    "prior_of",
    "run",
]
