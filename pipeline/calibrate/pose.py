"""Relative pose of a robot pair from matches (paper §4.1).

1. Essential matrix with OpenCV's USAC MAGSAC++, cheirality by ``recoverPose``:
   rotation and translation direction, and the inliers.
2. Planar refinement: both cameras sit on robots on one floor with known mount
   height and pitch, so the pair has three degrees of freedom — the right
   robot's planar offset and heading in the left robot's frame. Least squares
   on the inliers' Sampson errors, with the prior as a weak factor.
3. Metric scale: from the prior baseline, or from the known camera height
   through triangulated floor points.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
from scipy.optimize import least_squares

from pipeline import conventions as cv


def essential(m_left: np.ndarray, m_right: np.ndarray, K: np.ndarray, threshold_px: float = 1.0):
    """Robust essential matrix and the pose it implies.

    Returns:
        (R (3, 3), t (3,) unit, inlier mask (N,) bool) for ``T_left_right`` —
        or None when there are too few matches or the estimate fails.
    """
    m_left = np.asarray(m_left, dtype=np.float64).reshape(-1, 2)
    m_right = np.asarray(m_right, dtype=np.float64).reshape(-1, 2)
    if len(m_left) < 8:
        return None
    E, mask = cv2.findEssentialMat(
        m_left,
        m_right,
        K,
        method=cv2.USAC_MAGSAC,
        prob=0.9999,
        threshold=threshold_px,
        maxIters=10000,
    )
    if E is None or E.shape != (3, 3):
        return None
    _, R_rl, t_rl, mask2 = cv2.recoverPose(E, m_left, m_right, K, mask=mask.copy())
    inliers = (mask2.ravel() > 0) & (mask.ravel() > 0)
    # recoverPose gives the left camera in the right frame (x_r = R x_l + t); invert
    T_rl = np.eye(4)
    T_rl[:3, :3], T_rl[:3, 3] = R_rl, t_rl.ravel()
    T_lr = cv.invert_pose(T_rl)
    t = T_lr[:3, 3] / max(np.linalg.norm(T_lr[:3, 3]), 1e-12)
    return T_lr[:3, :3], t, inliers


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
    """Inverse of `planar_relative_pose` (for poses that are planar)."""
    left = cv.robot_to_camera_pose(0.0, 0.0, 0.0, height, pitch)
    return cv.camera_to_robot_pose(left @ T_left_right)


def sampson(T_left_right: np.ndarray, xl: np.ndarray, xr: np.ndarray) -> np.ndarray:
    """Sampson distances (in normalised image units) of ray pairs for a pose."""
    T_rl = cv.invert_pose(T_left_right)
    R, t = T_rl[:3, :3], T_rl[:3, 3]
    E = cv.skew(t) @ R
    Ex = xl @ E.T
    Etx = xr @ E
    num = (xr * Ex).sum(1)
    den = Ex[:, 0] ** 2 + Ex[:, 1] ** 2 + Etx[:, 0] ** 2 + Etx[:, 1] ** 2
    return num / np.sqrt(np.maximum(den, 1e-18))


def refine_planar(
    m_left: np.ndarray,
    m_right: np.ndarray,
    K: np.ndarray,
    height: float,
    pitch: float,
    prior: tuple[float, float, float],
    prior_sigma: tuple[float, float],
    baseline: float,
) -> tuple[tuple[float, float, float], np.ndarray]:
    """Planar pose (dx, dy, dyaw) that best explains the matches, scale fixed to ``baseline``.

    The translation direction angle ``phi`` and the heading ``dyaw`` are free;
    the prior enters as weak residuals ``(value - prior) / sigma``.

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

    sol = least_squares(residuals, x0=[phi0, pyaw], loss="huber", f_scale=1.0, x_scale=[0.01, 0.01])
    phi, dyaw = sol.x
    return (baseline * math.cos(phi), baseline * math.sin(phi), float(dyaw)), sol.fun


def scale_from_floor(
    points_unit: np.ndarray,
    up_left: np.ndarray,
    height: float,
    band: float = 0.08,
    min_points: int = 8,
):
    """Metric scale of a unit-baseline reconstruction from its floor points.

    In the left camera frame the floor is the plane ``up · X = -height``. The
    floor is the lowest layer of points below the camera that holds at least
    ``min_points`` points within ``band`` (relative) of one depth below the
    camera; the scale makes that depth ``height``.

    Returns:
        (scale, number of floor points) or (None, 0) when no floor is seen.
    """
    h = -(np.asarray(points_unit, dtype=np.float64) @ np.asarray(up_left, dtype=np.float64))
    below = np.sort(h[h > 0])
    if len(below) < min_points:
        return None, 0
    support = (np.abs(below[None, :] / below[:, None] - 1.0) < band).sum(axis=1)
    layers = np.nonzero(support >= min_points)[0]
    if len(layers) == 0:
        return None, 0
    centre = below[layers[-1]]  # the lowest well-supported layer
    on_floor = np.abs(below / centre - 1.0) < band
    return float(height / np.median(below[on_floor])), int(on_floor.sum())
