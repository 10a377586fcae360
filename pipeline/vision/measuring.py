"""Distances measured in a stereo depth map, with the uncertainty its matching leaves.

A pixel's point is its depth along its ray, ``P = Z K^-1 (u, v, 1)``; stereo gives ``Z``
to ``sigma_Z = Z Z_rect sigma_d / (B f)`` (``sigma_d``: the matching's disparity noise,
px; ``B``, ``f``: the rectified pair's baseline and focal length; ``Z_rect`` the point's
depth in the rectified left camera). The distance between two such points moves
with each depth along its own ray, ``d(|P1 - P2|)/dZ1 = (P1 - P2) . r1 / |P1 - P2|``, and
the two depths' errors are independent. The pair's calibration (its scale) is not in it.
"""

from __future__ import annotations

import numpy as np

from pipeline import conventions as cv


def depth_sigma(
    points: np.ndarray, R1: np.ndarray, focal: float, baseline: float, sigma_d: float
) -> np.ndarray:
    """Each left-camera point's depth std (N,), m, from the matching's disparity noise.

    The disparity is matched in the rectified pair (rotation ``R1`` from the left camera,
    focal ``focal``, baseline ``baseline``), so its noise moves the rectified depth by
    ``Z_rect^2 sigma_d / (B f)``; along the pixel's ray that is ``Z Z_rect sigma_d / (B f)``
    of the left camera's depth ``Z``.
    """
    points = np.atleast_2d(points)
    z_rect = points @ np.asarray(R1, float)[2]
    return points[:, 2] * z_rect * sigma_d / (baseline * focal)


def pair_distances(
    depth: np.ndarray,
    K: np.ndarray,
    rectification: dict,
    sigma_d: float,
    uv1: np.ndarray,
    uv2: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Distances between pixel pairs of a left depth map, with their std.

    ``rectification``: ``R1``, ``focal_px``, ``baseline_m`` of the pair's rectified
    geometry. Returns (distance (N,), sigma (N,), points of ``uv1``, of ``uv2`` (N, 3)),
    NaN where a pixel has no depth.
    """
    p1, p2 = pixel_points(depth, K, uv1), pixel_points(depth, K, uv2)
    R1, f, B = rectification["R1"], rectification["focal_px"], rectification["baseline_m"]
    s1, s2 = (depth_sigma(p, R1, f, B, sigma_d) for p in (p1, p2))
    d, sigma = distance_with_sigma(p1, p2, s1, s2)
    return d, sigma, p1, p2


def pixel_points(depth: np.ndarray, K: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """(N, 3) camera-frame points of the pixels ``uv`` (N, 2), nearest pixel.

    NaN where the map has no depth or the pixel is outside the image.
    """
    uv = np.atleast_2d(np.asarray(uv, float))
    h, w = depth.shape
    iu, iv = np.rint(uv[:, 0]).astype(int), np.rint(uv[:, 1]).astype(int)
    inside = (iu >= 0) & (iu < w) & (iv >= 0) & (iv < h)
    z = np.zeros(len(uv))
    z[inside] = depth[iv[inside], iu[inside]]
    rays = np.linalg.solve(K, np.stack([iu, iv, np.ones(len(uv))]).astype(float)).T
    points = rays * z[:, None]
    points[z <= 0] = np.nan
    return points


def distance_with_sigma(
    p1: np.ndarray, p2: np.ndarray, sigma_z1: np.ndarray, sigma_z2: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Distances between camera-frame points (N, 3) and their std from depth errors.

    Returns:
        (distance, sigma), each (N,), metres.
    """
    p1, p2 = np.atleast_2d(p1), np.atleast_2d(p2)
    diff = p1 - p2
    d = np.linalg.norm(diff, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        g1 = np.einsum("ij,ij->i", diff, p1 / p1[:, 2:3]) / d
        g2 = -np.einsum("ij,ij->i", diff, p2 / p2[:, 2:3]) / d
    sigma = np.sqrt((g1 * sigma_z1) ** 2 + (g2 * sigma_z2) ** 2)
    return d, np.where(d > 0, sigma, np.hypot(sigma_z1, sigma_z2))


def rectification_of(dense: dict, T_left_right: np.ndarray, K: np.ndarray, width: int, height: int):
    """A station's rectified geometry from its ``dense.json`` and calibration.

    ``R1`` from the calibrated pose (OpenCV's rectifying rotation does not depend on the
    free scaling), the focal length and baseline the dense stage matched at.
    """
    R1, *_ = cv.stereo_rectification(K, width, height, np.asarray(T_left_right, float))
    rect = dense["rectification"]
    return {"R1": R1, "focal_px": float(rect["focal_px"]), "baseline_m": float(rect["baseline_m"])}
