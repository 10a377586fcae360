"""Windowed zero-mean normalised cross-correlation (ZNCC) of two images.

The agreement measure of the floor test, the dense matcher's checks and the
calibration's dense refinement: invariant to a gain and an offset between the
two views, so exposure differences between the robots' cameras do not count.
"""

from __future__ import annotations

import cv2
import numpy as np


def zncc_map(a: np.ndarray, b: np.ndarray, valid: np.ndarray, win: int) -> np.ndarray:
    """Windowed zero-mean normalised cross-correlation of two float images."""
    k = (win, win)
    mean = lambda x: cv2.boxFilter(x, cv2.CV_64F, k, normalize=True)  # noqa: E731
    ma, mb = mean(a), mean(b)
    cov = mean(a * b) - ma * mb
    va = mean(a * a) - ma**2
    vb = mean(b * b) - mb**2
    ok = valid & (mean(valid.astype(np.float64)) > 0.999) & (va > 1e-6) & (vb > 1e-6)
    return np.where(ok, cov / np.sqrt(np.maximum(va * vb, 1e-18)), np.nan)
