"""Depth of the floor by testing the known floor plane (the one surface SGBM misses).

Seen from 0.4 m with a metre of baseline, the floor in front of the robots is so
slanted between the two views that block matching finds almost none of it (3 %
of its visible pixels on the default mission). Its plane, though, is known: the
camera height and the calibrated pose give the homography that maps the left
image's floor onto the right image's. Where the right image, warped by it,
agrees with the left one (windowed ZNCC above a threshold), the pixel shows the
floor and takes the plane's depth; where it does not (furniture, walls,
occlusions), nothing is claimed.
"""

from __future__ import annotations

import cv2
import numpy as np

from pipeline import conventions as cv
from pipeline.calibrate.pose import floor_homography, floor_region, zncc_map


def floor_depth(
    grey_left: np.ndarray,
    grey_right: np.ndarray,
    K: np.ndarray,
    T_left_right: np.ndarray,
    up_left: np.ndarray,
    height: float,
    min_zncc: float,
    window: int = 11,
    max_range: float = 15.0,
) -> np.ndarray:
    """(H, W) float32 z-depth of the pixels that pass the floor test, 0 elsewhere."""
    h, w = grey_left.shape
    region = floor_region(K, (h, w), up_left, height, max_range)
    Hm = floor_homography(K, T_left_right, up_left, height)
    flags = cv2.WARP_INVERSE_MAP
    a = cv2.GaussianBlur(grey_left.astype(np.float64), (0, 0), 0.8)
    b = cv2.GaussianBlur(grey_right.astype(np.float64), (0, 0), 0.8)
    warped = cv2.warpPerspective(b, Hm, (w, h), flags=cv2.INTER_LINEAR | flags)
    inside = cv2.warpPerspective(np.ones_like(b), Hm, (w, h), flags=cv2.INTER_NEAREST | flags) > 0.5
    ncc = zncc_map(a, warped, region & inside, window)
    floor = np.nan_to_num(ncc, nan=-1.0) >= min_zncc
    rays = cv.pixel_rays(K, w, h)
    down = -(rays @ up_left)
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(floor & (down > 0), height / down, 0.0)
    return z.astype(np.float32)
