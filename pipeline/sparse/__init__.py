"""Sparse stage (paper §4.2): triangulate one calibrated pair's inliers.

``colony sparse --config F --station ID`` reads ``calib.json`` and
``matches.npz`` and writes beside them:

- ``sparse.ply``: the kept points in the left camera frame (OpenCV axes,
  metres), coloured from the left image;
- ``sparse.npz``: per point ``points``, ``uv_left``, ``uv_right``,
  ``sigma_z`` (m), ``angle_deg``, ``reprojection_px``;
- ``sparse.json``: status, counts (triangulated, rejected and why), depth
  range, the disparity range in the rectified pair (for the dense stage),
  medians of error, angle and uncertainty;
- ``sparse_depth.png``: the points coloured by depth over the left image
  (the paper's Figure 6).

A station whose calibration failed gets ``status: failed`` and no points.
"""

from pipeline.sparse.stage import (
    run,
    sparse_points,
)

__all__ = [
    "run",
    "sparse_points",
]
