"""The one colouring of depth: turbo (near = blue, far = red), OpenCV's table.

The dense and sparse stages' previews and the report's depth images all colour
through `depth_colours`; they differ only in the range they span.
"""

from __future__ import annotations

import cv2
import numpy as np


def colour_range(z: np.ndarray) -> tuple[float, float]:
    """Depth range a colour map spans: the 2nd to 98th percentile (0-1 m when empty)."""
    z = np.asarray(z)
    return (float(np.percentile(z, 2)), float(np.percentile(z, 98))) if len(z) else (0.0, 1.0)


def depth_colours(z: np.ndarray, z_min: float, z_max: float) -> np.ndarray:
    """(..., 3) uint8 RGB turbo colours of depths (...) over ``[z_min, z_max]``."""
    t = np.clip((np.asarray(z) - z_min) / max(z_max - z_min, 1e-9), 0, 1)
    lut = cv2.applyColorMap(np.arange(256, dtype=np.uint8)[:, None], cv2.COLORMAP_TURBO)
    return lut[(t * 255).astype(int), 0, ::-1]
