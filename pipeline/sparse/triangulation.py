"""Two-view triangulation refined per point, with uncertainty.

The linear start is `pipeline.vision.epipolar.triangulate`. Points live in the left
camera frame; ``T_left_right`` places the right camera.
The refinement minimises the reprojection error in both views (Gauss-Newton,
all points at once); its normal matrix gives each point's covariance for a
given pixel noise, whose z entry is the depth uncertainty. For a rectified pair
that is the textbook ``sigma_Z = Z^2 sigma_d / (B f)`` with
``sigma_d = sqrt(2) sigma_px``.
"""

from __future__ import annotations

import numpy as np

from pipeline import conventions as cv


def _project_jac(X: np.ndarray, K: np.ndarray):
    """Pixels (N, 2) of camera-frame points and d(pixel)/dX (N, 2, 3)."""
    x, y, z = X.T
    u = K[0, 0] * x / z + K[0, 1] * y / z + K[0, 2]
    v = K[1, 1] * y / z + K[1, 2]
    J = np.zeros((len(X), 2, 3))
    J[:, 0, 0] = K[0, 0] / z
    J[:, 0, 1] = K[0, 1] / z
    J[:, 0, 2] = -(K[0, 0] * x + K[0, 1] * y) / z**2
    J[:, 1, 1] = K[1, 1] / z
    J[:, 1, 2] = -K[1, 1] * y / z**2
    return np.stack([u, v], axis=1), J


def refine(
    X: np.ndarray,
    m_left: np.ndarray,
    m_right: np.ndarray,
    K: np.ndarray,
    T_left_right: np.ndarray,
    iterations: int = 8,
):
    """Refine points by Gauss-Newton on their two-view reprojection error.

    Returns:
        (points (N, 3), reprojection errors (N, 2) px as (left, right), normal matrices (N, 3, 3)).
    """
    T_rl = cv.invert_pose(T_left_right)
    R, t = T_rl[:3, :3], T_rl[:3, 3]
    X = np.array(X, dtype=np.float64)
    for it in range(iterations + 1):
        ul, Jl = _project_jac(X, K)
        ur, Jr = _project_jac(X @ R.T + t, K)
        Jr = Jr @ R
        r = np.concatenate([ul - m_left, ur - m_right], axis=1)  # (N, 4)
        J = np.concatenate([Jl, Jr], axis=1)  # (N, 4, 3)
        H = np.einsum("nki,nkj->nij", J, J)
        if it == iterations:
            break
        g = np.einsum("nki,nk->ni", J, r)
        step = np.linalg.solve(H + 1e-9 * np.eye(3), -g[..., None])[..., 0]
        X = X + step
    err = np.stack([np.linalg.norm(r[:, :2], axis=1), np.linalg.norm(r[:, 2:], axis=1)], axis=1)
    return X, err, H


def depth_sigma(H: np.ndarray, sigma_px: float) -> np.ndarray:
    """(N,) standard deviation of z of points with normal matrices H, for pixel noise sigma_px."""
    cov = np.linalg.inv(H) * sigma_px**2
    return np.sqrt(np.maximum(cov[:, 2, 2], 0.0))


def triangulation_angle(X: np.ndarray, T_left_right: np.ndarray) -> np.ndarray:
    """(N,) angle (rad) between the two viewing rays of each point."""
    a = X
    b = X - T_left_right[:3, 3]
    cosang = (a * b).sum(1) / np.maximum(
        np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1), 1e-12
    )
    return np.arccos(np.clip(cosang, -1.0, 1.0))
