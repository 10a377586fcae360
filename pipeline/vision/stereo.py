"""Semi-global matching on a rectified pair, with the usual checks (paper §4.3).

OpenCV's StereoSGBM gives disparities at 1/16 px. A second matcher run right to
left (ximgproc's ``createRightMatcher``) gives the left-right consistency check, at
the cost of a second match (``dense.lr_max_diff: null`` leaves it out; SGBM's own
``disp12MaxDiff`` rejects nothing in OpenCV 5.1, so it stays off). Speckles are
removed by SGBM's own filter. A match must also look alike: the
right image warped onto the left by the disparity map must agree with it
(windowed ZNCC at least ``dense.min_zncc``), which drops what SGBM's smoothness
"matched" in render noise, dark corners and flat poster fields. Last, the rim
of every hole in what matched is dropped (`hole_rims`): there a block straddles
the matched surface and whatever made the hole, and most gross errors sit
there. WLS smoothing (ximgproc) is optional and runs after the checks, so it
never fills rejected pixels.

The dense stage builds its passes on `disparity`; the calibration's dense
refinement matches with it too, over the range `search_range` gives.
"""

from __future__ import annotations

import cv2
import numpy as np

from pipeline.config import MatcherConfig
from pipeline.vision.zncc import zncc_map

#: side of the window the match confidence (ZNCC) is measured over, px
CONFIDENCE_WINDOW = 9

#: a match nearer infinity than this (rectified disparity minus its value at infinity)
#: gives no depth: at 0.25 px of matching noise its depth is uncertain by over 12 %, and
#: at or past infinity it has none (a search padded past infinity returned points
#: kilometres away, GT 0.5 m)
MIN_PARALLAX_PX = 2.0

MODES = {
    "sgbm": cv2.STEREO_SGBM_MODE_SGBM,
    "hh": cv2.STEREO_SGBM_MODE_HH,
    "sgbm_3way": cv2.STEREO_SGBM_MODE_SGBM_3WAY,
    "hh4": cv2.STEREO_SGBM_MODE_HH4,
}


def num_disparities_for(width: float) -> int:
    """SGBM's search width: the next multiple of 16 at or above ``width``."""
    return int(16 * max(1, np.ceil(width / 16.0)))


def search_range(
    sparse: np.ndarray, floor: np.ndarray, params: MatcherConfig, infinity: float
) -> tuple[int, int]:
    """(min disparity, number of disparities) covering the scene with a margin.

    The scene is the sparse points (1st to 99th percentile: a stray wrong point does
    not stretch the range) and the floor both cameras see. The margin stops
    `MIN_PARALLAX_PX` short of ``infinity``, the rectified disparity of a point at
    infinity (`Rectification.dcx`): nothing lies beyond it. A scene all beyond that
    (a wrong pose) gives 0 disparities: there is nothing to search.
    """
    lo, hi = np.percentile(sparse, [1, 99]) if len(sparse) else (np.inf, -np.inf)
    if len(floor):
        lo, hi = min(lo, floor.min()), max(hi, floor.max())
    pad = max(16.0, params.disparity_margin * (hi - lo))
    lo = max(np.floor(lo - pad), np.ceil(infinity + MIN_PARALLAX_PX))
    hi = np.ceil(hi + pad)
    return int(lo), num_disparities_for(hi - lo) if hi > lo else 0


def matcher(min_disparity: int, num_disparities: int, params: MatcherConfig, channels: int = 1):
    """The configured ``cv2.StereoSGBM``."""
    bs = params.block_size
    return cv2.StereoSGBM_create(
        minDisparity=int(min_disparity),
        numDisparities=int(num_disparities),
        blockSize=bs,
        P1=params.p1 or 8 * channels * bs * bs,
        P2=params.p2 or 32 * channels * bs * bs,
        disp12MaxDiff=-1,  # the explicit left-right check below replaces it
        uniquenessRatio=params.uniqueness_ratio,
        speckleWindowSize=params.speckle_window,
        speckleRange=params.speckle_range,
        mode=MODES[params.mode],
    )


def near_jumps(disp: np.ndarray, params: MatcherConfig) -> np.ndarray:
    """(H, W) bool: pixels within half a block of a disparity jump between valid neighbours.

    Block matching smears a foreground disparity over the background by about half
    a block at occlusion edges ("fattening"); these pixels are the ones to drop.
    """
    jump = np.zeros(disp.shape, bool)
    with np.errstate(invalid="ignore"):  # NaN neighbours compare False: no jump
        dx = np.abs(np.diff(disp, axis=1)) > params.edge_jump_px
        dy = np.abs(np.diff(disp, axis=0)) > params.edge_jump_px
    jump[:, 1:] |= dx
    jump[:, :-1] |= dx
    jump[1:] |= dy
    jump[:-1] |= dy
    r = params.block_size // 2
    if r == 0:
        return jump
    kernel = np.ones((2 * r + 1, 2 * r + 1), np.uint8)
    return cv2.dilate(jump.astype(np.uint8), kernel) > 0


def hole_rims(valid: np.ndarray, min_area: int, rim_px: tuple[int, int]) -> np.ndarray:
    """(H, W) bool: valid pixels within ``rim_px`` of a hole of at least ``min_area`` pixels.

    A hole is a 4-connected patch of invalid pixels (the image outside the
    rectified view counts too). Its rim straddles the matched surface and the
    cause of the hole: an occlusion, a depth edge whose far side lies outside the
    search range (a doorway), a dark or flat patch. Blocks there are partly the
    other surface, and the match takes the wrong one's disparity, tens of pixels
    off at a doorway's jamb. On the default mission the pixels more than 3 px off
    are 0.1-0.9 % of the matches yet 90-99 % of the squared depth error (four
    pairs checked), and most of them lie on these rims.

    Args:
        valid: (H, W) bool, the matched pixels.
        min_area: holes smaller than this (isolated rejections inside a surface) keep their rim.
        rim_px: (along, across) the epipolar lines, px: the rim is wider along the
            rows, the direction matching errors spread in.
    """
    along, across = (int(r) for r in rim_px)
    if along <= 0 and across <= 0:
        return np.zeros(valid.shape, bool)
    _, labels, stats, _ = cv2.connectedComponentsWithStats(
        (~valid).astype(np.uint8), connectivity=4
    )
    big = stats[:, cv2.CC_STAT_AREA] >= min_area
    big[0] = False  # label 0 is the valid pixels
    holes = big[labels].astype(np.uint8)
    kernel = np.ones((2 * across + 1, 2 * along + 1), np.uint8)
    return valid & (cv2.dilate(holes, kernel) > 0)


def match_zncc(left: np.ndarray, right: np.ndarray, disp: np.ndarray) -> np.ndarray:
    """(H, W) ZNCC of each left window with the right image warped by the disparity map.

    The warp uses the disparity averaged over the window, a plane through a
    smooth surface's disparities: warping by each pixel's own disparity would
    let a field of wild disparities in noise assemble a right image that looks
    like the left one pixel by pixel. Invalid (NaN) disparities are filled from
    the nearest valid pixel to their left first, so a window beside a hole is
    still scored. NaN where a window is flat.
    """
    h, w = disp.shape
    cols = np.where(np.isfinite(disp), np.arange(w)[None, :], 0)
    np.maximum.accumulate(cols, axis=1, out=cols)
    filled = np.nan_to_num(disp[np.arange(h)[:, None], cols], nan=0.0).astype(np.float32)
    k = (CONFIDENCE_WINDOW, CONFIDENCE_WINDOW)
    local = cv2.boxFilter(filled, cv2.CV_32F, k, borderType=cv2.BORDER_REPLICATE)
    map_x = (np.arange(w, dtype=np.float32)[None, :] - local).astype(np.float32)
    map_y = np.repeat(np.arange(h, dtype=np.float32)[:, None], w, axis=1)
    a, b = (
        cv2.GaussianBlur(im.astype(np.float64), (0, 0), 0.8)
        for im in (to_grey(left), to_grey(right))
    )
    warped = cv2.remap(b, map_x, map_y, cv2.INTER_LINEAR, borderValue=0)
    return zncc_map(a, warped, np.ones((h, w), bool), CONFIDENCE_WINDOW)


def to_grey(im: np.ndarray) -> np.ndarray:
    """The image itself if grey, else its RGB converted to grey."""
    return im if im.ndim == 2 else cv2.cvtColor(im, cv2.COLOR_RGB2GRAY)


def disparity(
    left: np.ndarray,
    right: np.ndarray,
    min_disparity: int,
    num_disparities: int,
    params: MatcherConfig,
) -> np.ndarray:
    """Left-image disparity (px, float32, NaN = invalid) of a rectified pair.

    Args:
        left: (H, W) uint8 grey or (H, W, 3) uint8 image, rectified.
        right: the other rectified image, same shape.
        min_disparity: smallest disparity searched, px (may be negative).
        num_disparities: search width, a positive multiple of 16.
        params: matcher and filter parameters.
    """
    if num_disparities <= 0 or num_disparities % 16:
        raise ValueError(
            f"num_disparities: expected a positive multiple of 16, got {num_disparities}"
        )
    if left.shape != right.shape:
        raise ValueError(f"left and right differ in shape: {left.shape} vs {right.shape}")
    channels = 1 if left.ndim == 2 else left.shape[2]
    # SGBM gives up on a border as wide as the search range; pad so that only pixels whose
    # match truly falls outside the other image are lost. The two paddings differ (black and
    # white), so a block that reaches into them matches nothing.
    pad = max(abs(min_disparity), abs(min_disparity + num_disparities))
    padded = [
        cv2.copyMakeBorder(im, 0, 0, pad, pad, cv2.BORDER_CONSTANT, value=(v, v, v))
        for im, v in ((left, 0), (right, 255))
    ]
    m_left = matcher(min_disparity, num_disparities, params, channels)
    crop = slice(pad, pad + left.shape[1])
    raw_l_padded = m_left.compute(*padded)  # int16, 16 x disparity
    raw_l = raw_l_padded[:, crop]
    invalid_code = (min_disparity - 1) * 16
    disp = raw_l.astype(np.float32) / 16.0
    h, w = disp.shape
    xs = np.arange(w, dtype=np.float32)[None, :] - disp
    # the match must lie in the other image
    consistent = (raw_l > invalid_code) & (xs >= 0) & (xs <= w - 1)
    # the right view's own match (negative disparities), for the check and for WLS
    raw_r_padded = (
        cv2.ximgproc.createRightMatcher(m_left).compute(padded[1], padded[0])
        if params.lr_max_diff is not None or params.wls
        else None
    )
    if params.lr_max_diff is not None:  # the right view's disparity at x - d must agree
        raw_r = raw_r_padded[:, crop]
        xr = np.round(np.where(consistent, xs, -1)).astype(np.int64)
        rows = np.broadcast_to(np.arange(h)[:, None], (h, w))
        back = np.full((h, w), np.nan, np.float32)
        r_raw = raw_r[rows[consistent], xr[consistent]]
        r_valid = r_raw > -(min_disparity + num_disparities) * 16  # the right matcher's invalid
        back[consistent] = np.where(r_valid, -r_raw.astype(np.float32) / 16.0, np.nan)
        consistent &= np.abs(back - disp) <= params.lr_max_diff
    if params.edge_jump_px > 0:
        consistent &= ~near_jumps(np.where(consistent, disp, np.nan), params)
    if params.min_zncc > -1:
        score = match_zncc(left, right, np.where(consistent, disp, np.nan))
        consistent &= np.nan_to_num(score, nan=-1.0) >= params.min_zncc
    consistent &= ~hole_rims(consistent, params.hole_min_area, params.hole_rim_px)
    if params.wls:
        wls = cv2.ximgproc.createDisparityWLSFilter(m_left)
        wls.setLambda(params.wls_lambda)
        wls.setSigmaColor(params.wls_sigma)
        # on the padded maps: the filter's valid area is as wide as the search range
        smooth = wls.filter(raw_l_padded, padded[0], disparity_map_right=raw_r_padded)
        smooth = smooth[:, crop].astype(np.float32) / 16.0
        smooth[~np.isfinite(smooth)] = np.nan
        disp = np.where(consistent, smooth, disp)
    return np.where(consistent, disp, np.nan).astype(np.float32)
