"""Pose-prior gating of matches (paper §4.1.2, Figure 5).

The robots' beliefs give a prior relative pose ``T_left_right'`` and bounds: the
true right camera is turned by at most ``dtheta_max`` about the vertical (the
plane of travel) and displaced by at most ``dT_max`` within the horizontal
plane. For a left feature, the epipolar lines of all poses within the bounds
sweep a region of the right image; only candidates inside it may match.

A right pixel with ray ``x_r`` is consistent with a pose when the two rays and
the baseline are coplanar: ``c · (x_l × R x_r) = 0`` in the left camera frame
(``R``, ``c``: rotation and centre of the right camera). Over the disk of
centres ``c' + dT`` the left side ranges over ``n·c' ± dT_max |n_h|`` (``n_h``:
the horizontal part of ``n = x_l × R x_r``), so the test is exact in ``dT``.
The rotation is sampled; a slack of the Lipschitz bound times half the step
keeps the test conservative, so a true correspondence is never gated out, and
it vanishes with the bounds, leaving a band around the prior's epipolar line.

Cameras mounted off their nominal mount, or robots on a tilted floor, turn the
true rotation off the vertical by up to the cameras' tilts and lift the baseline
out of the plane: a rotation ``ε`` moves ``n`` by at most ``|ε|`` (unit rays), so
``n·c`` by ``|ε| (|c| + dT_max)``, and a height difference ``δz`` moves it by
``δz``. The left camera's own tilt tips the plane of the disk and the axis of the
sampled rotations, by the same bound. Those terms widen the band (`inside_region`'s
``tilt_max``, ``dz_max``: each camera's bounds), keeping it conservative.
"""

from __future__ import annotations

import math

import numpy as np

from pipeline import conventions as cv


def _rotate_about(axis: np.ndarray, theta: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rodrigues: rotate vectors (..., 3) about a unit axis by angles (T,) -> (T, ..., 3)."""
    c = np.cos(theta)[:, None, None]
    s = np.sin(theta)[:, None, None]
    par = (v @ axis)[None, :, None] * axis
    return par + c * (v[None] - par) + s * np.cross(axis, v)[None]


def inside_region(
    m_left: np.ndarray,
    m_right: np.ndarray,
    K: np.ndarray,
    T_left_right_prior: np.ndarray,
    up_left: np.ndarray,
    dtheta_max: float,
    dT_max: float,
    samples: int = 17,
    tilt_max: float = 0.0,
    dz_max: float = 0.0,
) -> np.ndarray:
    """Which candidate right pixels lie in the gating region of each left pixel.

    Args:
        m_left: (N, 2) left pixels.
        m_right: (M, 2) candidate right pixels.
        K: (3, 3) intrinsics (both cameras).
        T_left_right_prior: (4, 4) prior pose of the right camera in the left frame.
        up_left: (3,) world up in the left camera frame.
        dtheta_max: yaw bound, rad.
        dT_max: planar translation bound, m.
        samples: rotation samples over [-dtheta_max, dtheta_max].
        tilt_max: bound on each camera's tilt off its nominal mount, rad.
        dz_max: bound on each camera's height off its nominal mount, m.

    Returns:
        (N, M) bool.
    """
    m_left = np.asarray(m_left, dtype=np.float64).reshape(-1, 2)
    m_right = np.asarray(m_right, dtype=np.float64).reshape(-1, 2)
    Kinv = np.linalg.inv(np.asarray(K, dtype=np.float64))
    xl = np.c_[m_left, np.ones(len(m_left))] @ Kinv.T
    xr = np.c_[m_right, np.ones(len(m_right))] @ Kinv.T
    xl /= np.linalg.norm(xl, axis=1, keepdims=True)
    xr /= np.linalg.norm(xr, axis=1, keepdims=True)
    u = np.asarray(up_left, dtype=np.float64)
    u = u / np.linalg.norm(u)
    R, c = T_left_right_prior[:3, :3], T_left_right_prior[:3, 3]
    y = xr @ R.T  # right rays in the left frame at the prior rotation
    n_theta = max(1, samples) if dtheta_max > 0 else 1
    thetas = np.linspace(-dtheta_max, dtheta_max, n_theta) if n_theta > 1 else np.zeros(1)
    step = (thetas[1] - thetas[0]) if n_theta > 1 else 0.0
    # |d/dtheta (n . c) - dT |n_h|| <= |x_l| |y| (|c| + dT) with unit rays
    reach = np.linalg.norm(c) + dT_max
    slack = 0.5 * step * reach
    # the relative tilt of the two cameras (sqrt(2) one's bound), the left one's tilt
    # tipping the disk and the rotation axis, and the cameras' height difference
    slack += (math.sqrt(2.0) + 1.0) * tilt_max * reach + dtheta_max * tilt_max * reach
    slack += math.sqrt(2.0) * dz_max
    # With unit rays, n = x_l x y: n . c = y . (c x x_l), n . u = y . (u x x_l) and
    # |n|^2 = 1 - (x_l . y)^2, so each rotation sample costs three (N, 3) @ (3, M) products.
    cxl = np.cross(c, xl)
    uxl = np.cross(u, xl)
    out = np.zeros((len(xl), len(xr)), dtype=bool)
    for yt in _rotate_about(u, thetas, y):  # (M, 3) per rotation sample
        nc = np.abs(cxl @ yt.T)
        nu = uxl @ yt.T
        dot = xl @ yt.T
        nh = np.sqrt(np.maximum(1.0 - dot**2 - nu**2, 0.0))
        out |= nc <= dT_max * nh + slack
    return out


def region_mask(
    m_left, K, shape, T_left_right_prior, up_left, dtheta_max, dT_max, stride=1, **tilt
) -> np.ndarray:
    """(H, W) bool: the gating region in the right image of one left pixel (for figures)."""
    h, w = shape
    v, u = np.mgrid[0:h:stride, 0:w:stride]
    pix = np.stack([u.ravel(), v.ravel()], axis=1).astype(np.float64)
    inside = inside_region(
        np.atleast_2d(m_left), pix, K, T_left_right_prior, up_left, dtheta_max, dT_max, **tilt
    )
    return inside[0].reshape(v.shape)


def epipolar_line(m_left: np.ndarray, K: np.ndarray, T_left_right: np.ndarray) -> np.ndarray:
    """Line ``(a, b, c)`` (normalised, a^2 + b^2 = 1) in the right image of a left pixel."""
    T_rl = cv.invert_pose(T_left_right)
    R, t = T_rl[:3, :3], T_rl[:3, 3]
    Kinv = np.linalg.inv(K)
    F = Kinv.T @ cv.skew(t) @ R @ Kinv
    line = F @ np.array([m_left[0], m_left[1], 1.0])
    return line / np.hypot(line[0], line[1])
