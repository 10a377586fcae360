"""Multi-scale Harris interest points, spread over the image (paper §4.1, Figure 4).

Harris responses of the image smoothed at several scales, each
scale-normalised; local maxima in 3x3 neighbourhoods; then adaptive non-maximal
suppression (Brown, Szeliski & Winder 2005) keeps the points that are strongest
within the largest radius, which spreads them over the image instead of
clustering them on the most textured patch.
"""

from __future__ import annotations

import cv2
import numpy as np

ANMS_ROBUST = 0.9  # a neighbour suppresses a point only if clearly stronger
NEAREST = 16  # neighbours searched for a stronger one before the exhaustive pass


def harris_points(
    grey: np.ndarray,
    num: int = 2000,
    scales: tuple[float, ...] = (1.0, 1.5, 2.25, 3.4),
    k: float = 0.04,
    rel_threshold: float = 1e-3,
    border: int = 12,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Interest points of a grey image.

    Args:
        grey: (H, W) image, uint8 or float in [0, 1].
        num: points to keep after non-maximal suppression.
        scales: Gaussian smoothing scales, pixels.
        k: Harris constant.
        rel_threshold: minimum response as a share of the strongest, per scale.
        border: margin (px) without points, where descriptors would see padding.

    Returns:
        (points (N, 2) float64 ``(x, y)``, scale (N,), response (N,)), strongest first.
    """
    img = np.asarray(grey)
    if img.ndim != 2:
        raise ValueError(f"grey: expected an (H, W) image, got shape {img.shape}")
    img = img.astype(np.float32) / (255.0 if img.dtype == np.uint8 else 1.0)
    pts, scl, resp = [], [], []
    for s in scales:
        ksize = 2 * int(np.ceil(3 * s)) + 1
        blurred = _blur(img, ksize, s) if s > 0 else img
        r = harris_response(blurred, k) * s**4
        peak = cv2.dilate(r, np.ones((3, 3), np.uint8), borderType=cv2.BORDER_REPLICATE)
        is_max = (r == peak) & (r > rel_threshold * max(r.max(), 1e-12))
        is_max[:border] = is_max[-border:] = False
        is_max[:, :border] = is_max[:, -border:] = False
        v, u = np.nonzero(is_max)
        pts.append(np.stack([u, v], axis=1) + _subpixel(r, v, u))
        scl.append(np.full(len(u), s))
        resp.append(r[v, u])
    points = np.concatenate(pts).astype(np.float64)
    scale = np.concatenate(scl)
    response = np.concatenate(resp)
    keep = anms(points, response, num)
    return points[keep], scale[keep], response[keep]


def harris_response(img: np.ndarray, k: float = 0.04) -> np.ndarray:
    """Harris response det(M) - k trace(M)^2 of a float32 image.

    M: the products of Sobel gradients (divided by 8, so a unit ramp gives 1; border
    replicated) under a 7x7 Gaussian of σ = 1.
    """
    dx = cv2.Sobel(img, cv2.CV_32F, 1, 0, ksize=3, scale=0.125, borderType=cv2.BORDER_REPLICATE)
    dy = cv2.Sobel(img, cv2.CV_32F, 0, 1, ksize=3, scale=0.125, borderType=cv2.BORDER_REPLICATE)
    dx2, dy2, dxy = (_blur(p, 7, 1.0) for p in (dx * dx, dy * dy, dx * dy))
    return dx2 * dy2 - dxy * dxy - k * (dx2 + dy2) ** 2


def _blur(img: np.ndarray, ksize: int, sigma: float) -> np.ndarray:
    """Gaussian smoothing, the border mirrored about its edge pixel."""
    return cv2.GaussianBlur(
        img, (ksize, ksize), sigma, sigmaY=sigma, borderType=cv2.BORDER_REFLECT_101
    )


def _subpixel(r: np.ndarray, v: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Offsets (N, 2) of the response peak from a parabola through each 3-pixel row and column."""

    def offset(minus, centre, plus):
        denom = minus - 2 * centre + plus
        with np.errstate(divide="ignore", invalid="ignore"):
            off = np.where(denom < 0, 0.5 * (minus - plus) / denom, 0.0)
        return np.clip(off, -0.5, 0.5)

    dx = offset(r[v, u - 1], r[v, u], r[v, u + 1])
    dy = offset(r[v - 1, u], r[v, u], r[v + 1, u])
    return np.stack([dx, dy], axis=1)


def anms(points: np.ndarray, response: np.ndarray, num: int, chunk: int = 1024) -> np.ndarray:
    """Indices of the ``num`` points with the largest suppression radius, strongest first.

    A point's radius is its distance to the nearest clearly stronger point
    (``ANMS_ROBUST``). Most points have one among their few nearest neighbours (a
    k-d tree query); only the rest, the locally strongest, are compared with every
    stronger point.

    Args:
        points: (N, 2) positions.
        response: (N,) strengths.
        num: how many to keep.
        chunk: rows processed at once in the exhaustive pass (memory bound).
    """
    from scipy.spatial import cKDTree

    order = np.argsort(-response, kind="stable")
    p, r = points[order], response[order]
    # Sorted by strength, the points that suppress point i form a prefix: all j with
    # ANMS_ROBUST * r_j > r_i.
    n_stronger = np.searchsorted(-ANMS_ROBUST * r, -r, side="left")
    radius = np.full(len(p), np.inf)
    if len(p) > 1:
        k = min(NEAREST, len(p))
        dist, idx = cKDTree(p).query(p, k=k)
        stronger = idx < n_stronger[:, None]  # neighbours come nearest first
        found = stronger.any(axis=1)
        radius[found] = dist[found, stronger[found].argmax(axis=1)] ** 2
        rest = np.nonzero(~found & (n_stronger > 0))[0]
        sq = (p**2).sum(1)
        for start in range(0, len(rest), chunk):
            rows = rest[start : start + chunk]
            width = int(n_stronger[rows].max())
            d2 = sq[rows, None] + sq[None, :width] - 2.0 * p[rows] @ p[:width].T
            d2[np.arange(width)[None, :] >= n_stronger[rows][:, None]] = np.inf
            radius[rows] = d2.min(axis=1)
    best = np.argsort(-radius, kind="stable")[:num]
    return order[np.sort(best)]  # keep strongest-first order among the survivors
