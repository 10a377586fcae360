"""SIFT keypoints and Lowe's ratio-test matching: the one SIFT code path.

The calibration's SIFT descriptor option, the reference calibrations and the
render metrics' texture check (`sift_matches`), and the map-to-map factors of the
integration all detect and match here; what differs between them (how many
features, whether a match must be one to one) is an argument.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np


@dataclass
class ViewFeatures:
    """SIFT keypoints (N, 2) and descriptors (N, 128) of one image."""

    keypoints: np.ndarray
    descriptors: np.ndarray


def sift(grey: np.ndarray, num_features: int = 0) -> ViewFeatures:
    """OpenCV SIFT of a grey image.

    Args:
        grey: (H, W) uint8 image.
        num_features: the strongest this many keypoints are kept; 0 keeps all.

    Returns:
        keypoints (N, 2) float64 ``(x, y)`` pixels and descriptors (N, 128) float32.
    """
    kp, desc = cv2.SIFT_create(nfeatures=num_features).detectAndCompute(grey, None)
    pts = np.array([k.pt for k in kp], np.float64).reshape(-1, 2)
    return ViewFeatures(pts, desc if desc is not None else np.zeros((0, 128), np.float32))


def ratio_matches(
    d1: np.ndarray, d2: np.ndarray, ratio: float, one_to_one: bool = False
) -> np.ndarray:
    """(M, 2) index pairs passing Lowe's ratio test from ``d1`` to ``d2`` (brute force, L2).

    With ``one_to_one``, where several of ``d1`` pick the same ``d2`` (a bland
    descriptor), only the closest keeps it: the others are wrong, and repeated
    image points make a degenerate PnP sample; the pairs come sorted. Without it,
    every ``d1`` that passes keeps its match, in the order of ``d1``.
    """
    if len(d1) == 0 or len(d2) < 2:
        return np.zeros((0, 2), np.int64)
    knn = cv2.BFMatcher(cv2.NORM_L2).knnMatch(d1, d2, k=2)
    good = [
        (m.distance, m.queryIdx, m.trainIdx)
        for m, n in (p for p in knn if len(p) == 2)
        if m.distance < ratio * n.distance
    ]
    if not one_to_one:
        return np.array([(q, t) for _, q, t in good], np.int64).reshape(-1, 2)
    taken: set[int] = set()
    pairs = []
    for _, q, t in sorted(good):
        if t not in taken:
            taken.add(t)
            pairs.append((q, t))
    return np.array(sorted(pairs), np.int64).reshape(-1, 2)


def sift_matches(grey_l: np.ndarray, grey_r: np.ndarray, ratio: float = 0.8):
    """OpenCV SIFT keypoints of both images (all of them) and Lowe ratio-test matches.

    Returns:
        (kp_l (N, 2), kp_r (M, 2), matches (P, 2) int index pairs).
    """
    left, right = sift(grey_l), sift(grey_r)
    m = ratio_matches(left.descriptors, right.descriptors, ratio)
    return left.keypoints, right.keypoints, m
