"""Relative pose of a robot pair from matches (paper §4.1).

1. Essential matrix with OpenCV's USAC MAGSAC++, cheirality by ``recoverPose``
   (`pipeline.vision.epipolar.essential`): rotation and translation direction,
   and the inliers.
2. Planar refinement: both cameras sit on robots on one floor with known mount
   height and pitch, so the pair has three degrees of freedom — the right
   robot's planar offset and heading in the left robot's frame. Least squares
   on the inliers' Sampson errors, with the prior as a weak factor.
3. Metric scale: from the known camera height, by sweeping the floor plane
   (`scale_from_floor_sweep`), or from the prior baseline.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
from scipy.optimize import least_squares

from pipeline import conventions as cv
from pipeline.vision.epipolar import sampson
from pipeline.vision.floor import floor_region, floor_zncc


def planar_relative_pose(
    dx: float, dy: float, dyaw: float, height: float, pitch: float
) -> np.ndarray:
    """``T_left_right`` of two robots' cameras, the right robot at ``(dx, dy, dyaw)``."""
    left = cv.robot_to_camera_pose(0.0, 0.0, 0.0, height, pitch)
    right = cv.robot_to_camera_pose(dx, dy, dyaw, height, pitch)
    return cv.relative_pose(left, right)


def robot_offset(
    T_left_right: np.ndarray, height: float, pitch: float
) -> tuple[float, float, float]:
    """Inverse of `planar_relative_pose`; a pose that is not planar is projected onto the plane.

    The heading is that of the right camera's optical axis seen from above, the
    offset is its centre's horizontal position, both in the left robot's frame.
    """
    left = cv.robot_to_camera_pose(0.0, 0.0, 0.0, height, pitch)
    T = left @ T_left_right
    axis = T[:3, 2]
    return float(T[0, 3]), float(T[1, 3]), float(math.atan2(axis[1], axis[0]))


def refine_planar(
    m_left: np.ndarray,
    m_right: np.ndarray,
    K: np.ndarray,
    height: float,
    pitch: float,
    prior: tuple[float, float, float],
    prior_sigma: tuple[float, float],
    baseline: float,
    start: tuple[float, float, float] | None = None,
) -> tuple[tuple[float, float, float], np.ndarray]:
    """Planar pose (dx, dy, dyaw) that best explains the matches, scale fixed to ``baseline``.

    The translation direction angle ``phi`` and the heading ``dyaw`` are free;
    the prior enters as weak residuals ``(value - prior) / sigma``. The search
    starts from the prior and, if given, from ``start`` (e.g. the essential
    matrix's pose); the lower robust cost wins, so neither a wrong prior nor a
    poor essential matrix can hold it in a local minimum.

    Returns:
        ((dx, dy, dyaw), final residuals).
    """
    Kinv = np.linalg.inv(K)
    xl = np.c_[m_left, np.ones(len(m_left))] @ Kinv.T
    xr = np.c_[m_right, np.ones(len(m_right))] @ Kinv.T
    pdx, pdy, pyaw = prior
    phi0 = math.atan2(pdy, pdx)
    yaw_sigma, t_sigma = prior_sigma
    phi_sigma = max(t_sigma / max(baseline, 1e-9), 1e-6)

    def residuals(p):
        phi, dyaw = p
        T = planar_relative_pose(
            baseline * math.cos(phi), baseline * math.sin(phi), dyaw, height, pitch
        )
        r = sampson(T, xl, xr) * K[0, 0]  # pixels
        weak = [
            (cv.wrap_angle(phi - phi0)) / phi_sigma,
            cv.wrap_angle(dyaw - pyaw) / max(yaw_sigma, 1e-6),
        ]
        return np.concatenate([r, weak])

    starts = [[phi0, pyaw]]
    if start is not None:
        starts.append([math.atan2(start[1], start[0]), start[2]])
    sol = min(
        (
            least_squares(residuals, x0=x0, loss="huber", f_scale=1.0, x_scale=[0.01, 0.01])
            for x0 in starts
        ),
        key=lambda r: r.cost,
    )
    phi, dyaw = sol.x
    return (baseline * math.cos(phi), baseline * math.sin(phi), float(dyaw)), sol.fun


def scale_from_floor_sweep(
    grey_left: np.ndarray,
    grey_right: np.ndarray,
    K: np.ndarray,
    T_unit: np.ndarray,
    up_left: np.ndarray,
    height: float,
    scale_range: tuple[float, float],
    steps: int = 81,
    fine_steps: int = 21,
    win: int = 15,
    min_fraction: float = 0.02,
) -> dict:
    """Metric scale of a unit-baseline pose by sweeping the known floor plane.

    The camera height fixes the floor plane in metres; for a trial baseline
    ``s`` the floor homography maps the left image's floor onto the right one.
    The right image is warped by it and compared with the left in windows
    (ZNCC) over the left pixels that look at the floor. The floor is the one
    surface that lines up at the true ``s``; furniture and walls line up at no
    common ``s``, so the score over the region peaks at the metric baseline.
    The coarse peak is swept again finely between its neighbours (``fine_steps``),
    and that peak refined by a parabola through its neighbours.

    Returns:
        ``{"scale": float | None, "score": peak mean ZNCC, "pixels": floor pixels scored,
        "reason": str | None}``; no scale when the floor is seen by both cameras in
        fewer than ``min_fraction`` of the pixels, or the peak is at the range's edge.
    """
    h, w = grey_left.shape
    min_pixels = int(min_fraction * h * w)
    region = floor_region(K, (h, w), up_left, height)
    a = cv2.GaussianBlur(grey_left.astype(np.float64), (0, 0), 1.0)
    b = cv2.GaussianBlur(grey_right.astype(np.float64), (0, 0), 1.0)

    def sweep(scales):
        scores, counts = np.full(len(scales), np.nan), np.zeros(len(scales), int)
        for i, sc in enumerate(scales):
            T = T_unit.copy()
            T[:3, 3] = T_unit[:3, 3] * sc
            ncc = floor_zncc(a, b, K, T, up_left, height, region, win)
            good = np.isfinite(ncc)
            counts[i] = int(good.sum())
            if counts[i] >= min_pixels:
                scores[i] = float(np.mean(ncc[good]))
        return scores, counts

    scales = np.linspace(*scale_range, steps)
    scores, counts = sweep(scales)
    if not np.isfinite(scores).any():
        return {
            "scale": None,
            "score": None,
            "pixels": int(counts.max()),
            "reason": f"the floor is seen by both cameras in fewer than {min_pixels} pixels",
        }
    k = int(np.nanargmax(scores))
    if k in (0, steps - 1):
        return {
            "scale": None,
            "score": float(scores[k]),
            "pixels": int(counts[k]),
            "reason": "floor alignment peaks at the edge of the scale range",
        }
    # a fine sweep over the coarse peak's neighbours (a coarse step is about 1 % of the
    # baseline; the parabola through coarse samples is biased by the peak's asymmetry)
    step = scales[1] - scales[0]
    fine = np.linspace(scales[k] - step, scales[k] + step, fine_steps)
    f_scores, f_counts = sweep(fine)
    if np.isfinite(f_scores).any():
        scales, scores, counts, step = fine, f_scores, f_counts, fine[1] - fine[0]
        k = int(np.nanargmax(scores))
    best = float(scales[k])
    if 0 < k < len(scales) - 1 and np.isfinite(scores[k - 1 : k + 2]).all():
        y0, y1, y2 = scores[k - 1 : k + 2]
        denom = y0 - 2 * y1 + y2
        if denom < 0:
            best += 0.5 * (y0 - y2) / denom * step
    return {"scale": best, "score": float(scores[k]), "pixels": int(counts[k]), "reason": None}
