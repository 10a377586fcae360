"""Distances measured in a stereo depth map, with the uncertainty its matching leaves.

A pixel's point is its depth along its ray, ``P = Z K^-1 (u, v, 1)``; stereo gives ``Z``
to ``sigma_Z = Z^2 sigma_d / (B f)`` (``sigma_d``: the matching's disparity noise, px;
``B`` the baseline, ``f`` the focal length). The distance between two such points moves
with each depth along its own ray, ``d(|P1 - P2|)/dZ1 = (P1 - P2) . r1 / |P1 - P2|``, and
the two depths' errors are independent. The pair's calibration (its scale) is not in it.
"""

from __future__ import annotations

import numpy as np


def depth_sigma(z: np.ndarray, baseline: float, focal: float, sigma_d: float) -> np.ndarray:
    """Stereo depth std ``Z^2 sigma_d / (B f)``, m."""
    return np.asarray(z, float) ** 2 * sigma_d / (baseline * focal)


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
