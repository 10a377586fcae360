"""Figures of the sparse stage, drawn from its own results (no ground truth).

- `depth_points_figure`: the paper's Figure 6, sparse points coloured by depth over the left image.
"""

from __future__ import annotations

import cv2
import numpy as np

from pipeline.vision.colour import depth_colours
from pipeline.vision.figures import scaled_point, upscale


def depth_points_figure(rgb_left: np.ndarray, uv: np.ndarray, z: np.ndarray, z_range) -> np.ndarray:
    """Sparse points coloured by depth (turbo, near = blue) over the dimmed left image."""
    img, s = upscale(rgb_left)
    img = (0.45 * img).astype(np.uint8)
    for p, c in zip(uv, depth_colours(z, *z_range), strict=True):
        cv2.circle(img, scaled_point(p, s), 3, tuple(int(v) for v in c), -1, cv2.LINE_AA)
    return img
