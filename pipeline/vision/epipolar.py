"""Two-view geometry of matched pixels: the essential matrix, Sampson distances, triangulation.

Poses are ``T_left_right`` (the right camera in the left camera's frame,
`pipeline.conventions`); OpenCV's ``x_right = R x_left + t`` is its inverse.
"""

from __future__ import annotations

import cv2
import numpy as np

from pipeline import conventions as cv


def essential(m_left: np.ndarray, m_right: np.ndarray, K: np.ndarray, threshold_px: float = 1.0):
    """Robust essential matrix and the pose it implies.

    OpenCV's USAC MAGSAC++ for the matrix, cheirality by ``recoverPose``.

    Returns:
        (R (3, 3), t (3,) unit, inlier mask (N,) bool) for ``T_left_right`` —
        or None when there are too few matches or the estimate fails.
    """
    m_left = np.asarray(m_left, dtype=np.float64).reshape(-1, 2)
    m_right = np.asarray(m_right, dtype=np.float64).reshape(-1, 2)
    if len(m_left) < 8:
        return None
    cv2.setRNGSeed(0)  # RANSAC draws from OpenCV's global generator: same input, same answer
    try:
        E, mask = cv2.findEssentialMat(
            m_left,
            m_right,
            K,
            method=cv2.USAC_MAGSAC,
            prob=0.9999,
            threshold=threshold_px,
            maxIters=10000,
        )
    except cv2.error:  # the five-point solver meets a degenerate sample
        return None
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


def triangulate(
    m_left: np.ndarray, m_right: np.ndarray, K: np.ndarray, T_left_right: np.ndarray
) -> np.ndarray:
    """(N, 3) points in the left camera frame from matched pixels (linear DLT, OpenCV)."""
    T_rl = cv.invert_pose(T_left_right)
    P_l = K @ np.eye(4)[:3]
    P_r = K @ T_rl[:3]
    X = cv2.triangulatePoints(P_l, P_r, m_left.T.astype(np.float64), m_right.T.astype(np.float64))
    return (X[:3] / X[3]).T
