"""The dense stage's matcher on top of `pipeline.vision.stereo`: stretched passes and filling.

`pipeline.vision.stereo.disparity` matches a rectified pair with its checks; this
module adds what only the dense stage does: passes with the right image
stretched along the rows, for surfaces foreshortened differently in the two
views (`dense_disparity`), and the filling of what is still empty from the
background beside it (`fill_background`).
"""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np

from pipeline.config import DenseConfig
from pipeline.vision.stereo import (
    CONFIDENCE_WINDOW,
    disparity,
    hole_rims,
    near_jumps,
    num_disparities_for,
    to_grey,
)
from pipeline.vision.zncc import zncc_map


def fill_background(disp: np.ndarray) -> np.ndarray:
    """Invalid (NaN) pixels filled from the background beside them, along their row.

    An occluded pixel shows a surface behind the one that hides it from the other
    camera, so it takes the smaller of the nearest valid disparities to its left and
    right (Hirschmüller's occlusion filling); a 5x5 median then smooths the filled
    pixels alone. Rows with nothing valid stay NaN.

    Args:
        disp: (H, W) float32 disparity, NaN = invalid.
    """
    h, w = disp.shape
    valid = np.isfinite(disp)
    rows = np.arange(h)[:, None]
    cols = np.arange(w)[None, :]
    left = np.where(valid, cols, -1)
    np.maximum.accumulate(left, axis=1, out=left)
    right = np.where(valid, cols, w)
    right = np.minimum.accumulate(right[:, ::-1], axis=1)[:, ::-1]
    from_left = np.where(left >= 0, disp[rows, np.maximum(left, 0)], np.nan)
    from_right = np.where(right < w, disp[rows, np.minimum(right, w - 1)], np.nan)
    filled = np.where(valid, disp, np.fmin(from_left, from_right)).astype(np.float32)
    smooth = cv2.medianBlur(np.nan_to_num(filled, nan=0.0), 5)
    out = np.where(valid | ~np.isfinite(filled), filled, smooth)
    return out.astype(np.float32)


def stretch_range(k: float, lo: int, n: int, width: int, anchors=None) -> tuple[int, int]:
    """Search range of the pass with the right image stretched by ``k``.

    A left pixel ``x`` with disparity ``d`` matches ``x' = (x - d) / k`` in the stretched
    image, so its disparity there is ``d' = (d - (1 - k) x) / k``. ``anchors`` are
    (x (N,), d (N,)) of points of the pair (the sparse points); without them the whole
    range ``[lo, lo + n]`` at every ``x`` is covered.
    """
    if anchors is not None and len(anchors[0]):
        x, d = (np.asarray(a, float) for a in anchors)
        dk = (d - (1 - k) * x) / k
        lo_k, hi_k = np.percentile(dk, [1, 99])
        pad = max(16.0, 0.2 * (hi_k - lo_k))
        lo_k, hi_k = lo_k - pad, hi_k + pad
    else:
        corners = [(d - (1 - k) * x) / k for d in (lo, lo + n) for x in (0, width)]
        lo_k, hi_k = min(corners), max(corners)
    lo_k = int(np.floor(lo_k))
    return lo_k, num_disparities_for(np.ceil(hi_k) - lo_k)


def stretched_disparity(left, right, k: float, lo: int, n: int, params: DenseConfig):
    """Left disparity (px, NaN = invalid) matched against the right image stretched by ``k``.

    ``lo`` and ``n`` are the search range in the stretched pair (`stretch_range`).
    """
    h, w = left.shape[:2]
    wk = int(np.ceil(w / k))
    xmap = np.repeat((np.arange(wk, dtype=np.float32) * k)[None], h, axis=0)
    ymap = np.repeat(np.arange(h, dtype=np.float32)[:, None], wk, axis=1)
    rk = cv2.remap(right, xmap, ymap, cv2.INTER_LINEAR, borderValue=0)
    width = max(w, wk)
    pair = [
        cv2.copyMakeBorder(im, 0, 0, 0, width - im.shape[1], cv2.BORDER_CONSTANT, value=v)
        for im, v in ((left, 0), (rk, 255))
    ]
    dk = disparity(*pair, lo, n, params)[:, :w]
    return ((1 - k) * np.arange(w)[None, :] + k * dk).astype(np.float32)


def window_agreement(a, b, disp) -> np.ndarray:
    """(H, W) 9x9 ZNCC of the left image with the right warped by a disparity map.

    ``a`` and ``b`` are the left and right images, float64 and blurred (sigma 0.8 px).
    Each pixel is carried by its own (3x3 median) disparity, so a slanted surface's
    foreshortening is undone: this compares candidates of the same pixel, not matches
    against noise (`match_zncc`). -2 where the map has nothing.
    """
    h, w = disp.shape
    smooth = cv2.medianBlur(np.nan_to_num(disp, nan=0.0).astype(np.float32), 3)
    map_x = (np.arange(w, dtype=np.float32)[None, :] - smooth).astype(np.float32)
    map_y = np.repeat(np.arange(h, dtype=np.float32)[:, None], w, axis=1)
    warped = cv2.remap(b, map_x, map_y, cv2.INTER_LINEAR, borderValue=0)
    score = zncc_map(a, warped, np.ones((h, w), bool), CONFIDENCE_WINDOW)
    return np.where(np.isfinite(disp), np.nan_to_num(score, nan=-2.0), -2.0)


def dense_disparity(left, right, min_disparity, num_disparities, params, anchors=None):
    """The dense stage's matcher: SGBM with its checks, stretched passes, then filling.

    1. `disparity` on the rectified pair.
    2. For each factor ``k`` of ``dense.stretch``, the same with the right image
       stretched by ``k`` along the rows. A surface whose disparity falls by ``1 - k``
       px per px across the image (foreshortened differently in the two views, as the
       walls of a verged pair are) looks fronto-parallel there, and block matching,
       which assumes a constant disparity over its window, finds it.
    3. Each pixel the first pass left empty takes the stretched candidate whose
       right image, warped by it, agrees best with the left (`window_agreement`).
    4. The depth-edge check runs again on the fused map, and the hole rims again on
       the pixels the stretched passes added (their own rims lay in stretched
       coordinates).
    5. ``dense.fill``: what is still empty is filled from the background, or not.

    Args:
        left: (H, W) uint8 rectified left image.
        right: the rectified right image, same shape.
        min_disparity: smallest disparity of the first pass, px.
        num_disparities: its search width, a positive multiple of 16.
        params: matcher and filter parameters.
        anchors: (x (N,), d (N,)) rectified left x and disparity of known points of the
            pair (the sparse points), which set each stretched pass's range; None: the
            first pass's range.
    """
    disp = disparity(left, right, min_disparity, num_disparities, params)

    def candidates():
        for k in params.stretch:
            lo_k, n_k = stretch_range(k, min_disparity, num_disparities, left.shape[1], anchors)
            if n_k <= params.max_num_disparities:  # wider is too wide to search
                yield stretched_disparity(left, right, k, lo_k, n_k, params)
        if params.wide_block_size:
            wide = dataclasses.replace(params, block_size=params.wide_block_size)
            yield disparity(left, right, min_disparity, num_disparities, wide)

    if params.stretch or params.wide_block_size:
        first = np.isfinite(disp)
        best = np.where(first, np.inf, -2.0)
        a, b = (
            cv2.GaussianBlur(im.astype(np.float64), (0, 0), 0.8)
            for im in (to_grey(left), to_grey(right))
        )
        for cand in candidates():
            score = window_agreement(a, b, cand)
            take = ~first & np.isfinite(cand) & (score > best)
            disp[take], best[take] = cand[take], score[take]
        added = np.isfinite(disp) & ~first
        valid = np.isfinite(disp)
        if params.edge_jump_px > 0:
            valid &= ~near_jumps(np.where(valid, disp, np.nan), params)
        valid &= ~(added & hole_rims(valid, params.hole_min_area, params.hole_rim_px))
        disp = np.where(valid, disp, np.nan).astype(np.float32)
    return fill_background(disp) if params.fill == "background" else disp
