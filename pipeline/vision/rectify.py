"""Rectification of a calibrated pair, and its refusal when it would be garbage.

``conventions.stereo_rectification`` defines the rectified frames (OpenCV's
``stereoRectify``, which also fixes the disparity convention the sparse stage
uses). This module picks OpenCV's free scaling ``alpha`` that keeps the most of
the left image at full resolution, builds the remap tables, and refuses pairs
whose epipole lies in or near the image (forward motion: rectification blows up)
or whose rectifying rotations are extreme.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from pipeline import conventions as cv
from pipeline.vision.stereo import MIN_PARALLAX_PX

ALPHAS = (0.0, 0.25, 0.5, 0.75, 1.0)


@dataclass
class Rectification:
    """The rectified pair's geometry and remap tables."""

    R1: np.ndarray
    R2: np.ndarray
    P1: np.ndarray
    P2: np.ndarray
    alpha: float
    coverage: float  #: share of left pixels inside the rectified left image
    maps: tuple  #: (left map x, left map y, right map x, right map y)

    @property
    def focal(self) -> float:
        """Rectified focal length, px."""
        return float(self.P1[0, 0])

    @property
    def baseline(self) -> float:
        """Baseline, m (``P2[0, 3] = -f B``)."""
        return float(-self.P2[0, 3] / self.P2[0, 0])

    @property
    def dcx(self) -> float:
        """``cx_left - cx_right``: disparity = f B / Z + dcx."""
        return float(self.P1[0, 2] - self.P2[0, 2])


def epipole_check(K, width, height, T_left_right, margin: float) -> str | None:
    """Why the pair cannot be rectified well (epipole in or near the image), or None."""
    c = T_left_right[:3, 3]
    if abs(c[2]) < 1e-9 * max(np.linalg.norm(c), 1e-12):
        return None  # epipole at infinity: the ideal side-by-side pair
    e = K @ c
    ex, ey = e[0] / e[2], e[1] / e[2]
    mx, my = margin * width, margin * height
    if -mx <= ex <= width - 1 + mx and -my <= ey <= height - 1 + my:
        return (
            f"epipole at ({ex:.0f}, {ey:.0f}) px lies within {margin:.0%} of the image: "
            "the robots stand one behind the other and rectification would blow up"
        )
    return None


def _coverage(K, R1, P1, width, height) -> float:
    """Share of left pixels that land inside the rectified left image."""
    v, u = np.mgrid[0:height:4, 0:width:4]
    out = cv.pixels_to_rectified(np.stack([u.ravel(), v.ravel()], 1), K, R1, P1)
    inside = (out[:, 0] >= 0) & (out[:, 0] < width) & (out[:, 1] >= 0) & (out[:, 1] < height)
    return float(inside.mean())


INTERPOLATION = {
    "nearest": cv2.INTER_NEAREST,
    "linear": cv2.INTER_LINEAR,
    "cubic": cv2.INTER_CUBIC,
    "lanczos4": cv2.INTER_LANCZOS4,
}


def rectify(K, width, height, T_left_right, max_epipole_margin, max_rotation_deg, alpha="auto"):
    """Rectification of the pair, or the reason it is refused.

    ``alpha``: OpenCV's free scaling; ``"auto"``: among ``ALPHAS`` the one with the
    largest share of the left image that stays in view, weighted by the rectified
    resolution (a zoomed-out rectification keeps more pixels at a coarser sampling).

    Returns:
        (Rectification, None) or (None, reason).
    """
    reason = epipole_check(K, width, height, T_left_right, max_epipole_margin)
    if reason:
        return None, reason
    best = None
    for a in ALPHAS if alpha == "auto" else (float(alpha),):
        R1, R2, P1, P2 = cv.stereo_rectification(K, width, height, T_left_right, a)
        cov = _coverage(K, R1, P1, width, height)
        score = cov * min(1.0, P1[0, 0] / K[0, 0]) ** 2
        if best is None or score > best[0] + 1e-9:
            best = (score, a, cov, R1, R2, P1, P2)
    _, alpha, cov, R1, R2, P1, P2 = best
    if -P2[0, 3] / P2[0, 0] <= 0:  # disparities would run below infinity's, not above
        return None, (
            "the right camera stands to the left of the left one: the pair's left and "
            "right are swapped"
        )
    for name, R in (("left", R1), ("right", R2)):
        angle = cv.rotation_angle_deg(R)
        if angle > max_rotation_deg:
            return None, (
                f"rectification turns the {name} camera by {angle:.0f} deg "
                f"(> {max_rotation_deg:.0f}): the views are too verged for rectified stereo"
            )
    size = (int(width), int(height))
    m1 = cv2.initUndistortRectifyMap(K, None, R1, P1, size, cv2.CV_32FC1)
    m2 = cv2.initUndistortRectifyMap(K, None, R2, P2, size, cv2.CV_32FC1)
    return Rectification(R1, R2, P1, P2, alpha, cov, (*m1, *m2)), None


def rectify_images(
    rect: Rectification, left: np.ndarray, right: np.ndarray, interpolation: str = "linear"
):
    """The rectified left and right images (``interpolation``: a key of `INTERPOLATION`)."""
    lx, ly, rx, ry = rect.maps
    flag = INTERPOLATION[interpolation]
    return cv2.remap(left, lx, ly, flag), cv2.remap(right, rx, ry, flag)


def depth_in_left(rect: Rectification, disp: np.ndarray, K, width, height) -> np.ndarray:
    """Left (unrectified) z-depth (float32, 0 = invalid) from a rectified disparity map.

    Each left pixel's ray is carried into the rectified left camera and the
    disparity is read where the ray lands: bilinearly where the four rectified
    neighbours are valid and agree within a pixel (a slanted surface), else at
    the nearest rectified pixel (no blending across depth edges). The point it
    gives is expressed back in the left camera. A disparity within
    ``stereo.MIN_PARALLAX_PX`` of infinity gives none.
    """
    rays = cv.pixel_rays(K, width, height).reshape(-1, 3)
    rr = rays @ rect.R1.T  # rays in the rectified left frame
    uv = rr @ rect.P1[:, :3].T
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(rr[:, 2] > 0, uv[:, 0] / uv[:, 2], -1.0).astype(np.float32)
        v = np.where(rr[:, 2] > 0, uv[:, 1] / uv[:, 2], -1.0).astype(np.float32)
    u, v = u.reshape(height, width), v.reshape(height, width)
    src = disp.astype(np.float32)
    border = dict(borderMode=cv2.BORDER_CONSTANT, borderValue=np.nan)
    nearest = cv2.remap(src, u, v, cv2.INTER_NEAREST, **border)
    blended = cv2.remap(src, u, v, cv2.INTER_LINEAR, **border)  # NaN if a neighbour is
    # the footprint of (u, v) starts at (floor u, floor v): the spread stored there
    spread = cv2.remap(_neighbour_spread(src), u - 0.5, v - 0.5, cv2.INTER_NEAREST, **border)
    smooth = np.isfinite(blended) & (spread <= 1.0)
    d = np.where(smooth, blended, nearest).astype(np.float64)
    fb = rect.focal * rect.baseline
    parallax = d - rect.dcx
    with np.errstate(divide="ignore", invalid="ignore"):
        z_rect = np.where(parallax >= MIN_PARALLAX_PX, fb / parallax, np.nan)
        z = z_rect / rr[:, 2].reshape(height, width)  # left rays have z = 1: the left z-depth
    ok = np.isfinite(z) & (z > 0)
    return np.where(ok, z, 0.0).astype(np.float32)


def _neighbour_spread(disp: np.ndarray) -> np.ndarray:
    """Max minus min disparity over each pixel's 2x2 bilinear footprint (NaN where any is)."""
    right = np.pad(disp, ((0, 1), (0, 1)), mode="edge")
    quad = np.stack([right[:-1, :-1], right[:-1, 1:], right[1:, :-1], right[1:, 1:]])
    return quad.max(axis=0) - quad.min(axis=0)
