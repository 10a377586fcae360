"""Dense epipolar refinement of a pair's relative pose.

Side by side, two cameras' relative heading hardly shows in the epipolar
constraint. Turning the right camera by ``δ`` about the vertical moves its image
sideways by ``f δ``, along the epipolar lines, which looks like a change of depth.
Off the lines it moves points only by ``δ x y / f``: 0.07 px at the image corner
for 0.03°. A few hundred feature matches, located to about 0.3 px, pin the
heading to about 0.03°. That is 0.3 px of disparity at f = 550 px, more than
the dense matcher's noise. The floor sweep then takes the error into the
baseline as well (the floor lines up at a compensating scale).

The refinement measures that vertical offset at every matched pixel, not only
at the features:

1. Rectify with the current pose and run SGBM with its checks (the dense stage's
   matcher, with settings of its own: ``calibrate.refine_stereo``) over the range
   the inlier features span.
2. At each pixel whose window has valid, smooth disparities, one Lucas–Kanade
   step measures the vertical offset ``v`` between the left window and the right
   image warped by the disparity.
3. The rectified correspondences ``(x, y) ↔ (x - d, y + v)`` go back to the
   original pixels and refit the pose (heading and baseline direction, and the
   cameras' tilts where the mount is not exact; `pose.refine_pose`, Huber on the
   Sampson error).

Steps 1 to 3 are repeated until the pose stops moving. The scale is left to
the floor sweep that follows.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from pipeline import conventions as cv
from pipeline.calibrate import pose
from pipeline.vision.rectify import rectify, rectify_images
from pipeline.vision.stereo import disparity, search_range
from pipeline.vision.zncc import zncc_map

#: side of the window the vertical offset is measured over, px
WINDOW = 11
#: grid step of the pixels used for the fit, px (neighbouring windows overlap anyway)
STEP = 3
#: the least ZNCC of a window with its match for the window to count
MIN_ZNCC = 0.8
#: a window whose disparities depart from their best-fitting plane by more than this
#: (RMS) is across a depth edge, px. Not their spread: across a slanted wall seen by
#: a verged pair they change by 3-5 px over a window with no edge in it.
MAX_PLANE_RESIDUAL_PX = 0.5
#: fewer usable pixels leave the feature estimate as it is (a few hundred windows,
#: each locating its vertical offset to a few hundredths of a pixel, still outweigh
#: the features)
MIN_PIXELS = 300
#: the iterations stop once neither angle moves by more than this, deg
CONVERGED_DEG = 0.002


def vertical_offsets(rect_left: np.ndarray, rect_right: np.ndarray, disp: np.ndarray):
    """Vertical offset of each left window's match in the right image (rectified pair).

    For left pixel ``(x, y)`` with disparity ``d`` the match is at ``(x - d, y + v)``;
    ``v`` is one Gauss–Newton step on the window's mean-free intensities, from
    ``v = 0``.

    Returns:
        ``(v, usable)``: (H, W) float32 offsets (px) and the pixels whose window
        is fully matched, free of depth edges (its disparities within
        ``MAX_PLANE_RESIDUAL_PX`` of a plane), textured across rows and alike
        (ZNCC at least ``MIN_ZNCC``).
    """
    h, w = disp.shape
    a = cv2.GaussianBlur(rect_left.astype(np.float32), (0, 0), 1.0)
    b = cv2.GaussianBlur(rect_right.astype(np.float32), (0, 0), 1.0)
    ok = np.isfinite(disp)
    map_x = np.arange(w, dtype=np.float32)[None, :] - np.where(ok, disp, 0).astype(np.float32)
    map_y = np.repeat(np.arange(h, dtype=np.float32)[:, None], w, axis=1)
    grad_y = cv2.Sobel(b, cv2.CV_32F, 0, 1, ksize=3) / 8.0
    warped = cv2.remap(b, map_x, map_y, cv2.INTER_LINEAR)
    g = cv2.remap(grad_y, map_x, map_y, cv2.INTER_LINEAR)

    def mean(x):
        return cv2.boxFilter(x, cv2.CV_32F, (WINDOW, WINDOW))

    a0, b0, g0 = a - mean(a), warped - mean(warped), g - mean(g)
    gg, ge = mean(g0 * g0), mean(g0 * (a0 - b0))
    v = ge / np.maximum(gg, 1e-6)
    zncc = zncc_map(a.astype(np.float64), warped.astype(np.float64), ok, WINDOW)
    # zncc is NaN unless the window is fully matched
    alike = np.nan_to_num(zncc, nan=-1.0) >= MIN_ZNCC
    planar = _plane_residual(np.where(ok, disp, 0.0)) <= MAX_PLANE_RESIDUAL_PX
    usable = alike & planar & (gg > 4.0) & (np.abs(v) < 1.5)
    return v, usable


def _plane_residual(disp: np.ndarray) -> np.ndarray:
    """(H, W) RMS residual of each ``WINDOW``-square window's disparities about their plane.

    Least squares ``d = a + b u + c v`` in window-centred coordinates, from box
    filters of ``d``, ``x d``, ``y d`` and ``d²`` (meaningful where the window is fully valid).
    """
    h, w = disp.shape
    d = disp.astype(np.float64)
    x = np.arange(w, dtype=np.float64)[None, :]
    y = np.arange(h, dtype=np.float64)[:, None]

    def mean(im):
        return cv2.boxFilter(im, cv2.CV_64F, (WINDOW, WINDOW), borderType=cv2.BORDER_REPLICATE)

    md = mean(d)
    mu = mean(x * d) - x * md  # mean of (x - x0) d
    mv = mean(y * d) - y * md
    var_uv = (WINDOW**2 - 1) / 12.0  # mean of (x - x0)^2 over a window
    resid = mean(d * d) - md**2 - (mu**2 + mv**2) / var_uv
    return np.sqrt(np.maximum(resid, 0.0))


def _feature_range(K, rect, m_left, m_right, stereo):
    """(min disparity, number) the inlier features span in the rectified pair.

    Their 5th to 95th percentiles, widened as the dense stage widens its range: the
    refinement needs many good matches, not every surface, and a few wrong inliers
    would stretch the range (ambiguity) and cost time.
    """
    ul = cv.pixels_to_rectified(m_left, K, rect.R1, rect.P1)[:, 0]
    ur = cv.pixels_to_rectified(m_right, K, rect.R2, rect.P2)[:, 0]
    return search_range(np.percentile(ul - ur, [5, 95]), np.zeros(0), stereo, rect.dcx)


def refine_dense(
    grey_left: np.ndarray,
    grey_right: np.ndarray,
    K: np.ndarray,
    params: np.ndarray,
    baseline: float,
    m_left: np.ndarray,
    m_right: np.ndarray,
    mount: pose.Mount,
    prior: tuple[float, float, float],
    prior_sigma: tuple[float, float],
    stereo,
    iterations: int,
):
    """The pose refined by dense vertical offsets, and a record of what happened.

    Args:
        grey_left: (H, W) uint8 left image.
        grey_right: (H, W) uint8 right image.
        K: (3, 3) intrinsics.
        params: `pose.rig_pose` parameters of the pose to refine.
        baseline: its baseline, m (kept).
        m_left: (N, 2) inlier feature pixels, left (they give the disparity range).
        m_right: (N, 2) their matches, right.
        mount: what is known of the cameras' mounts.
        prior: the robots' planar prior ``(dx, dy, dyaw)``, a weak factor.
        prior_sigma: its ``(heading rad, position m)`` standard deviations.
        stereo: its matcher (`pipeline.config.MatcherConfig`: ``calibrate.refine_stereo``).
        iterations: most rounds of rectify, match and refit.

    Returns:
        ``(params, record)``: the refined parameters (``params`` itself when the
        refinement cannot run, with the reason in the record).
    """
    h, w = grey_left.shape
    record: dict = {"applied": False, "reason": None, "iterations": 0, "pixels": 0}
    start = current = np.asarray(params, float)
    for it in range(iterations):
        T = pose.rig_pose(current, baseline, mount)
        rect, why = rectify(
            K,
            w,
            h,
            T,
            stereo.max_epipole_margin,
            stereo.max_rectify_rotation_deg,
            stereo.rectify_alpha,
        )
        if rect is None:
            record["reason"] = f"not rectifiable: {why}"
            break
        lo, num = _feature_range(K, rect, m_left, m_right, stereo)
        if num == 0:
            record["reason"] = "the inliers lie at or beyond infinity for this pose"
            break
        if num > stereo.max_num_disparities:
            record["reason"] = (
                f"disparity range {num} px exceeds calibrate.refine_stereo.max_num_disparities"
            )
            break
        rl, rr = rectify_images(rect, grey_left, grey_right, stereo.interpolation)
        disp = disparity(rl, rr, lo, num, stereo)
        v, usable = vertical_offsets(rl, rr, disp)
        ys, xs = np.nonzero(usable[::STEP, ::STEP])
        ys, xs = ys * STEP, xs * STEP
        if len(xs) < MIN_PIXELS:
            record["reason"] = f"too few matched, textured pixels ({len(xs)} < {MIN_PIXELS})"
            break
        left = cv.rectified_to_pixels(np.c_[xs, ys], K, rect.R1, rect.P1)
        right = cv.rectified_to_pixels(
            np.c_[xs - disp[ys, xs], ys + v[ys, xs]], K, rect.R2, rect.P2
        )
        new, _ = pose.refine_pose(left, right, K, mount, prior, prior_sigma, baseline, current)
        moved = math.degrees(np.abs(cv.wrap_angle(new - current)[:6]).max())
        current = new
        record.update(
            applied=True,
            iterations=it + 1,
            pixels=int(len(xs)),
            median_abs_vertical_offset_px=float(np.median(np.abs(v[ys, xs]))),
        )
        if moved < CONVERGED_DEG:
            break
    if record["applied"]:
        record["heading_change_deg"] = math.degrees(cv.wrap_angle(current[1] - start[1]))
        record["direction_change_deg"] = math.degrees(cv.wrap_angle(current[0] - start[0]))
    return current, record
