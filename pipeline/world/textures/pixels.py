"""The pixel grid and the per-pixel steps every texture kind uses.

Scale (``REF_SIZE``), pixel-centre coordinates, distances to line lattices, smooth
steps, relief shading, palette picks, blending and the final wall softening.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy import ndimage

REF_SIZE = 1024.0  # the size at which the kinds' pixel scales are tuned (2.5 m / 1024 px)


def smoothstep(e0: float, e1: float, x: np.ndarray) -> np.ndarray:
    """Hermite step from 0 at ``e0`` to 1 at ``e1``, elementwise."""
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def coords(size: int) -> tuple[np.ndarray, np.ndarray]:
    """Pixel-centre coordinates: ``yy`` is (size, 1), ``xx`` is (1, size), float32."""
    c = np.arange(size, dtype=np.float32) + 0.5
    return c[:, None], c[None, :]


def dist_to_lines(coord: np.ndarray, period: float, offset: float = 0.0) -> np.ndarray:
    """Signed distance from ``coord`` to the nearest of lines ``offset + k * period``."""
    return (coord - offset + period / 2) % period - period / 2


def shade_relief(height: np.ndarray, strength: float, angle: float = -2.3) -> np.ndarray:
    """Lambert-like relief shading of a periodic height field (central differences).

    Args:
        height: (H, W) height field, wraps around.
        strength: gain from slope to brightness.
        angle: direction the light comes from, radians (default: upper left).

    Returns:
        (H, W) float32 brightness offset, zero where the field is flat.
    """
    gx = np.roll(height, -1, axis=1) - np.roll(height, 1, axis=1)
    gy = np.roll(height, -1, axis=0) - np.roll(height, 1, axis=0)
    lx, ly = math.cos(angle), math.sin(angle)
    return (-(gx * lx + gy * ly) * (0.5 * strength)).astype(np.float32)


def pick_colour(
    rng: np.random.Generator, palette: Sequence[Sequence[float]], jitter: float
) -> np.ndarray:
    """One palette colour, jittered per channel, as a float32 RGB triple in [0, 1]."""
    c = np.asarray(palette[int(rng.integers(len(palette)))], np.float32)
    c = c * np.float32(1.0 + rng.normal(0.0, jitter)) + rng.normal(0.0, jitter / 4, 3)
    return np.clip(c, 0.02, 0.98).astype(np.float32)


def lerp(a: np.ndarray, b: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Blend images/colours ``a`` and ``b`` by the (H, W) weight ``t``."""
    out = np.multiply(np.subtract(b, a, dtype=np.float32), t[..., None], dtype=np.float32)
    out += a
    return out


def soften(img: np.ndarray, u: float, grain: np.ndarray | None = None) -> np.ndarray:
    """Periodic low-pass of a finished wall image, with optional fine grain added back.

    Detail finer than about 5 mm is far below a camera pixel at the distances the
    walls are seen from (5-11 mm per pixel at 3-6 m); rendered with a few samples per
    pixel it only turns into sampling noise that differs between two views. The blur
    removes it; a faint grain keeps close-ups from looking airbrushed.

    Args:
        img: (size, size, 3) float32 image.
        u: pixel scale factor (``size / 1024``).
        grain: optional (size, size) field added with a small weight after the blur.

    Returns:
        (size, size, 3) float32 image.
    """
    out = ndimage.gaussian_filter(img, (2.5 * u, 2.5 * u, 0), mode="wrap")
    if grain is not None:
        out += (0.01 * grain)[..., None]
    return out
