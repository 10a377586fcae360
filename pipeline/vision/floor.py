"""The floor plane seen from a robot's camera.

Every camera sits at a known height above one floor, so in a camera's frame the
floor is the plane ``up · X = -height``, with ``up`` the world's up direction in
that frame. That fixes which pixels see the floor and at what depth, and, with a
pair's relative pose, the homography that maps one view's floor onto the other's:
the calibration sweeps it for the metric scale, the dense stage tests it for the
floor's depth.
"""

from __future__ import annotations

import numpy as np

from pipeline import conventions as cv
from pipeline.vision.planes import plane_homography, plane_zncc


def up_in_camera(T_world_cam: np.ndarray) -> np.ndarray:
    """World up (+z) expressed in a camera's frame."""
    return np.asarray(T_world_cam, dtype=np.float64)[:3, :3].T @ np.array([0.0, 0.0, 1.0])


def floor_homography(K: np.ndarray, T_left_right: np.ndarray, up_left: np.ndarray, height: float):
    """Homography taking left pixels of floor points to right pixels.

    The floor is ``up · X = -height`` in the left camera frame (`plane_homography`).
    """
    return plane_homography(K, T_left_right, up_left, -height)


def floor_z(K: np.ndarray, shape, up_left: np.ndarray, height: float) -> np.ndarray:
    """(H, W) z-depth at which each left pixel's ray meets the floor (inf: it never does)."""
    h, w = shape
    rays = cv.pixel_rays(K, w, h)
    down = -(rays @ up_left)  # height drop per unit z
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(down > 1e-6, height / down, np.inf)


def floor_region(K: np.ndarray, shape, up_left: np.ndarray, height: float, max_range: float = 6.0):
    """(H, W) bool: left pixels whose ray meets the floor within ``max_range`` metres."""
    h, w = shape
    dist = floor_z(K, shape, up_left, height) * np.linalg.norm(cv.pixel_rays(K, w, h), axis=2)
    return np.isfinite(dist) & (dist < max_range)


def floor_zncc(a, b, K, T_left_right, up_left, height, region, win) -> np.ndarray:
    """ZNCC map of left image ``a`` and right image ``b`` warped onto it by the floor homography.

    NaN outside ``region``, where the warp leaves the right image, or on flat windows.
    """
    return plane_zncc(a, b, floor_homography(K, T_left_right, up_left, height), region, win)
