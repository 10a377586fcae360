"""A plane seen by a calibrated pair: the homography it induces and the agreement under it.

A plane ``n · X = c`` in the left camera's frame (``n`` a unit normal, ``c`` its
signed distance, never 0: the camera is not on it) maps left pixels to right
pixels by ``H = K (R + t n^T / c) K^-1``, with ``(R, t)`` the left-to-right
motion (``x_right = R x_left + t``). Warping the right image by ``H`` onto the
left and comparing windows (ZNCC) tests whether a pixel shows that plane: the
floor test does this for the one plane every robot knows, the dense stage's
plane sweep for the walls and ceilings it finds.
"""

from __future__ import annotations

import cv2
import numpy as np

from pipeline import conventions as cv
from pipeline.vision.zncc import zncc_map


def plane_homography(K: np.ndarray, T_left_right: np.ndarray, normal: np.ndarray, offset: float):
    """Homography taking left pixels of points on ``normal · X = offset`` to right pixels."""
    T_rl = cv.invert_pose(T_left_right)
    R, t = T_rl[:3, :3], T_rl[:3, 3]
    Hm = K @ (R + np.outer(t, normal) / offset) @ np.linalg.inv(K)
    return Hm / Hm[2, 2]


def warp_to_left(b: np.ndarray, Hm: np.ndarray, size=None) -> tuple[np.ndarray, np.ndarray]:
    """Right image ``b`` warped onto the left by ``Hm``, and the bool mask it covers.

    ``size`` (width, height) of the output: ``b``'s own by default; a crop of the left
    image takes ``Hm`` composed with the crop's shift.
    """
    size = size or b.shape[::-1]
    inverse = cv2.WARP_INVERSE_MAP
    warped = cv2.warpPerspective(b, Hm, size, flags=cv2.INTER_LINEAR | inverse, borderValue=0)
    ones = np.ones_like(b)
    inside = cv2.warpPerspective(ones, Hm, size, flags=cv2.INTER_NEAREST | inverse) > 0.5
    return warped, inside


def plane_zncc(a, b, Hm, region, win) -> np.ndarray:
    """ZNCC map of left image ``a`` and right image ``b`` warped onto it by the homography ``Hm``.

    NaN outside ``region``, where the warp leaves the right image, or on flat windows.
    """
    warped, inside = warp_to_left(b, Hm)
    return zncc_map(a, warped, region & inside, win)
