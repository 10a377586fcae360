"""What the stages' figures share: small images enlarged to draw on, and points scaled with them."""

from __future__ import annotations

import cv2
import numpy as np


def upscale(rgb: np.ndarray) -> tuple[np.ndarray, int]:
    """The image enlarged (nearest) by the largest whole factor that keeps it 640 px wide or less.

    Returns:
        (the enlarged image, the factor, at least 1).
    """
    s = max(1, 640 // rgb.shape[1])
    return cv2.resize(rgb, None, fx=s, fy=s, interpolation=cv2.INTER_NEAREST), s


def scaled_point(p, s: int) -> tuple[int, int]:
    """Pixel ``p`` ``(x, y)`` of the original image in the image enlarged by ``s`` (integers)."""
    return int(round(p[0] * s)), int(round(p[1] * s))
