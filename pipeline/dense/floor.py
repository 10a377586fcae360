"""Depth of the floor by testing the known floor plane (the one surface SGBM misses).

Seen from 0.4 m with a metre of baseline, the floor in front of the robots is so
slanted between the two views that block matching finds almost none of it (3 %
of its visible pixels on the default mission). Its plane, though, is known: the
camera height and the calibrated pose give the homography that maps the left
image's floor onto the right image's. Where the right image, warped by it,
agrees with the left one (windowed ZNCC above a threshold), the pixel shows the
floor and takes the plane's depth; where it does not (furniture, walls,
occlusions), nothing is claimed.

Agreement alone is not enough where the texture runs along the baseline (brick
courses, mortar lines): a wall standing just above the floor's junction, whose
true disparity is a few pixels off the floor's, still correlates under the floor's
warp. So the floor's warp must also score about best among its neighbours:
shifted `PEAK_SHIFT_PX` either way along the baseline, the score must not rise by
more than `PEAK_MARGIN`. Where it does, the window matches better at another depth,
and it counts as a failure of the floor test.
"""

from __future__ import annotations

import cv2
import numpy as np

from pipeline.vision.floor import floor_homography, floor_region, floor_z
from pipeline.vision.planes import plane_zncc

#: the floor's warp must score about best against itself shifted this far either way along
#: the baseline (right-image pixels; the robots' baselines are level, so horizontally)
PEAK_SHIFT_PX = 2.0
#: ... by more than this ZNCC (render noise moves a flat peak: at 0, 3.3 points of the
#: default mission's floor went, at 0.05 0.6 points; docs/config.md, dense.floor_plane)
PEAK_MARGIN = 0.05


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
    a = cv2.GaussianBlur(grey_left.astype(np.float64), (0, 0), 0.8)
    b = cv2.GaussianBlur(grey_right.astype(np.float64), (0, 0), 0.8)
    Hm = floor_homography(K, T_left_right, up_left, height)
    ncc = plane_zncc(a, b, Hm, region, window)
    for shift in (-PEAK_SHIFT_PX, PEAK_SHIFT_PX):
        moved = np.array([[1.0, 0.0, shift], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]) @ Hm
        off_peak = plane_zncc(a, b, moved, region, window) > ncc + PEAK_MARGIN
        ncc[off_peak] = -1.0  # a failure: the window matches better at another depth
    floor = np.nan_to_num(ncc, nan=-1.0) >= min_zncc
    # A window that straddles the floor and a wall or a cabinet's foot can pass the test
    # while its centre pixel is on the other surface: the claim stops half a window short
    # of what is not floor, the pixels that failed the test and the rays that miss the
    # floor. (A window left unscored, flat or warped out of the right image, says nothing.)
    r = window // 2
    failed = (np.isfinite(ncc) & ~floor).astype(np.uint8)
    # a surface, not the scattered failures of a noisy floor: what a window's worth survives
    failed = cv2.morphologyEx(failed, cv2.MORPH_OPEN, np.ones((r + 1, r + 1), np.uint8)) > 0
    not_floor = failed | ~region
    near = cv2.dilate(not_floor.astype(np.uint8), np.ones((2 * r + 1, 2 * r + 1), np.uint8)) > 0
    floor &= ~near
    return np.where(floor, floor_z(K, (h, w), up_left, height), 0.0).astype(np.float32)
