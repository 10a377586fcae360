"""Shapes and lettering rasterised onto the torus, so that drawn marks tile too.

Shapes are drawn onto a 3 x 3 canvas that :func:`wrap_mask` folds back onto one
tile: blobs, polygons, hairline cracks; plus the fonts and pseudo-words that labels,
book spines and posters print.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import cv2
import numpy as np

FONTS = (
    cv2.FONT_HERSHEY_SIMPLEX,
    cv2.FONT_HERSHEY_DUPLEX,
    cv2.FONT_HERSHEY_COMPLEX,
    cv2.FONT_HERSHEY_TRIPLEX,
    cv2.FONT_HERSHEY_PLAIN,
)
_LETTERS = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"


def wrap_mask(size: int, draw: Callable[[np.ndarray, int], None]) -> np.ndarray:
    """Rasterise shapes periodically.

    ``draw(canvas, offset)`` paints 0-255 values on a (3 size, 3 size) uint8 canvas,
    adding ``offset`` to its own coordinates (which lie in ``[0, size)``); shapes may
    spill up to ``size`` pixels past the tile. The canvas is folded onto the torus
    with a maximum, so the result tiles seamlessly.

    Args:
        size: tile side, px.
        draw: callback that paints the shapes.

    Returns:
        (size, size) float32 mask in [0, 1].
    """
    canvas = np.zeros((3 * size, 3 * size), np.uint8)
    draw(canvas, size)
    folded = canvas.reshape(3, size, 3, size).max(axis=(0, 2))
    return folded.astype(np.float32) * np.float32(1.0 / 255.0)


def blob_polygons(
    rng: np.random.Generator,
    centres: np.ndarray,
    radii: np.ndarray,
    *,
    aspect: np.ndarray | float = 1.0,
    rough: float = 0.25,
    k: int = 10,
    shift: int = 2,
) -> np.ndarray:
    """Irregular star-shaped polygons (one per centre), in fixed point for ``cv2.fillPoly``.

    Args:
        rng: random generator.
        centres: (n, 2) blob centres (x, y), px.
        radii: (n,) mean radii, px.
        aspect: minor / major axis ratio, scalar or (n,).
        rough: relative jitter of the vertex radii.
        k: vertices per polygon.
        shift: fixed-point fractional bits of the returned coordinates.

    Returns:
        (n, k, 2) int32 vertex coordinates scaled by ``2**shift``.
    """
    n = len(radii)
    a = np.linspace(0, 2 * np.pi, k, endpoint=False)[None, :] + rng.uniform(-0.25, 0.25, (n, k))
    r = radii[:, None] * np.clip(1.0 + rough * rng.standard_normal((n, k)), 0.35, 2.0)
    x = r * np.cos(a)
    y = r * np.sin(a) * np.broadcast_to(np.asarray(aspect, np.float64), (n,))[:, None]
    rot = rng.uniform(0, np.pi, n)[:, None]
    c, s = np.cos(rot), np.sin(rot)
    px = centres[:, :1] + x * c - y * s
    py = centres[:, 1:] + x * s + y * c
    return np.round(np.stack([px, py], -1) * (1 << shift)).astype(np.int32)


def draw_polygons(
    size: int, polys: np.ndarray, values: np.ndarray | None = None, shift: int = 2
) -> np.ndarray:
    """Rasterise polygons periodically (see :func:`wrap_mask`), later ones on top.

    Args:
        size: tile side, px.
        polys: (n, k, 2) fixed-point vertices from :func:`blob_polygons`.
        values: optional (n,) fill values in 1..255 (default 255).
        shift: fixed-point fractional bits of ``polys``.

    Returns:
        (size, size) float32 mask in [0, 1].
    """
    vals = np.full(len(polys), 255) if values is None else np.asarray(values)

    def draw(canvas: np.ndarray, off: int) -> None:
        o = off << shift
        for poly, v in zip(polys, vals, strict=True):
            cv2.fillPoly(canvas, [poly + o], int(v), cv2.LINE_AA, shift)

    return wrap_mask(size, draw)


def scatter(
    size: int,
    rng: np.random.Generator,
    n: int,
    r_lo: float,
    r_hi: float,
    *,
    aspect: tuple[float, float] = (0.5, 1.0),
    rough: float = 0.25,
    k: int = 10,
    values: tuple[int, int] = (255, 256),
) -> np.ndarray:
    """Irregular blobs at uniform random places with log-uniform radii (periodic mask).

    Args:
        size: tile side, px.
        rng: random generator.
        n: number of blobs.
        r_lo: smallest mean radius, px.
        r_hi: largest mean radius, px.
        aspect: range of the minor / major axis ratio.
        rough: relative jitter of the outline.
        k: polygon vertices.
        values: range of fill values (opacity * 255), upper bound exclusive.

    Returns:
        (size, size) float32 mask in [0, 1].
    """
    if n <= 0:
        return np.zeros((size, size), np.float32)
    centres = rng.uniform(0, size, (n, 2))
    radii = np.exp(rng.uniform(math.log(max(r_lo, 0.5)), math.log(max(r_hi, 0.6)), n))
    asp = rng.uniform(aspect[0], aspect[1], n)
    polys = blob_polygons(rng, centres, radii, aspect=asp, rough=rough, k=k)
    return draw_polygons(size, polys, rng.integers(values[0], values[1], n))


def hairline_cracks(
    size: int, rng: np.random.Generator, n: int, length: float, width: float
) -> np.ndarray:
    """Branching hairline cracks as jittered random walks (periodic mask).

    Args:
        size: tile side, px.
        rng: random generator.
        n: number of cracks.
        length: typical crack length, px.
        width: line width, px (at least 1).

    Returns:
        (size, size) float32 mask in [0, 1].
    """
    paths = []
    for _ in range(n):
        p = rng.uniform(0, size, 2)
        heading = rng.uniform(0, 2 * np.pi)
        seg = max(2.0, length / 25)
        for _branch in range(int(rng.integers(1, 4))):
            pts = [p.copy()]
            q, h = p.copy(), heading
            for _step in range(int(rng.uniform(0.4, 1.0) * length / seg)):
                h += rng.normal(0, 0.18)
                q = q + seg * np.array([math.cos(h), math.sin(h)])
                pts.append(q.copy())
            paths.append(np.round(np.array(pts) * 4).astype(np.int32))
            p = pts[int(rng.integers(len(pts)))]
            heading = h + rng.choice([-1.0, 1.0]) * rng.uniform(0.5, 1.2)
    th = max(1, int(round(width)))

    def draw(canvas: np.ndarray, off: int) -> None:
        for pts in paths:
            cv2.polylines(canvas, [pts + (off << 2)], False, 255, th, cv2.LINE_AA, 2)

    return wrap_mask(size, draw)


def random_text(rng: np.random.Generator, n_words: int, upper: bool = False) -> str:
    """Random pseudo-words joined by spaces."""
    words = []
    for _ in range(n_words):
        n = int(rng.integers(2, 9))
        w = "".join(_LETTERS[int(i)] for i in rng.integers(0, 52, n))
        words.append(w.upper() if upper else w.capitalize())
    return " ".join(words)
