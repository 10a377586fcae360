"""Figures of the calibration, drawn from the stage's own results (no ground truth).

- `features_figure`: the paper's Figure 4, interest points and matches.
- `gating_figure`: Figure 5, the gating region of a few left features in the right image.

(Figure 6, the sparse points coloured by depth, is the sparse stage's: `pipeline.sparse.figures`.)
"""

from __future__ import annotations

import cv2
import numpy as np

from pipeline.calibrate import gating
from pipeline.vision.figures import scaled_point, upscale

#: distinct colours (RGB) for the features of the gating figure
PALETTE = ((255, 80, 40), (40, 200, 255), (255, 220, 0), (220, 60, 255))


def features_figure(rgb: dict, res, max_lines: int = 150) -> np.ndarray:
    """Left and right images side by side: keypoints, inlier (green) and outlier (red) matches."""
    left, s = upscale(rgb["left"])
    right, _ = upscale(rgb["right"])
    canvas = np.concatenate([left, right], axis=1).copy()
    w = left.shape[1]
    pl, pr = res.keypoints
    for pts, dx in ((pl, 0), (pr, w)):
        for p in pts:
            x, y = scaled_point(p, s)
            cv2.circle(canvas, (x + dx, y), 2, (0, 255, 255), -1, cv2.LINE_AA)
    rng = np.random.default_rng(0)
    for flag, colour in ((False, (255, 40, 40)), (True, (40, 255, 40))):
        idx = np.nonzero(res.inliers == flag)[0] if len(res.inliers) else np.zeros(0, int)
        if len(idx) > max_lines:
            idx = rng.choice(idx, max_lines, replace=False)
        for i, j in res.matches[idx]:
            a, b = scaled_point(pl[i], s), scaled_point(pr[j], s)
            cv2.line(canvas, a, (b[0] + w, b[1]), colour, 1, cv2.LINE_AA)
    return canvas


def _spread_features(points: np.ndarray, n: int, shape) -> np.ndarray:
    """Indices of ``n`` points spread over the image (nearest to fixed anchors)."""
    if len(points) == 0:
        return np.zeros(0, int)
    h, w = shape
    anchors = np.array(
        [[0.25 * w, 0.35 * h], [0.75 * w, 0.35 * h], [0.3 * w, 0.7 * h], [0.7 * w, 0.7 * h]]
    )[:n]
    d = ((points[None] - anchors[:, None]) ** 2).sum(-1)
    return np.unique(d.argmin(axis=1))


def gating_figure(rgb: dict, res, K, prior, up, bounds, num: int = 4) -> np.ndarray:
    """Left image with a few features; right image with their gating regions and epipolar lines."""
    h, w = rgb["left"].shape[:2]
    pl, pr = res.keypoints
    matched = dict(zip(res.matches[:, 0].tolist(), res.matches[:, 1].tolist(), strict=True))
    pool = np.array(sorted(matched)) if len(matched) >= num else np.arange(len(pl))
    chosen = pool[_spread_features(pl[pool], num, (h, w))] if len(pool) else pool
    left, s = upscale(rgb["left"])
    right, _ = upscale(rgb["right"])
    right = (0.6 * right).astype(np.uint8)
    stride = max(1, w // 160)
    colours = [PALETTE[k % len(PALETTE)] for k in range(len(chosen))]
    for i, col in zip(chosen, colours, strict=True):  # regions first, so marks stay on top
        mask = gating.region_mask(
            pl[i],
            K,
            (h, w),
            prior,
            up,
            bounds["dtheta_max"],
            bounds["dT_max"],
            stride=stride,
            tilt_max=bounds.get("tilt_max", 0.0),
            dz_max=bounds.get("dz_max", 0.0),
        )
        mask = cv2.resize(
            mask.astype(np.uint8), (right.shape[1], right.shape[0]), interpolation=cv2.INTER_NEAREST
        ).astype(bool)
        right[mask] = (0.55 * right[mask] + 0.45 * np.array(col, dtype=np.float64)).astype(np.uint8)
    for i, col in zip(chosen, colours, strict=True):
        a, b, c = gating.epipolar_line(pl[i], K, prior)
        if abs(b) > 1e-9:
            p0 = (-1.0, -(a * -1.0 + c) / b)
            p1 = (float(w), -(a * w + c) / b)
            cv2.line(right, scaled_point(p0, s), scaled_point(p1, s), col, 1, cv2.LINE_AA)
        cv2.circle(left, scaled_point(pl[i], s), 7, col, 2, cv2.LINE_AA)
        if int(i) in matched:
            cv2.circle(right, scaled_point(pr[matched[int(i)]], s), 7, col, 2, cv2.LINE_AA)
    return np.concatenate([left, right], axis=1)
