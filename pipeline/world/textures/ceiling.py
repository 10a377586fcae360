"""The acoustic tile ceiling in its T-bar grid (tileable)."""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from pipeline.world.textures.noise import fine_grain, periodic_noise
from pipeline.world.textures.pixels import (
    REF_SIZE,
    coords,
    dist_to_lines,
    lerp,
    pick_colour,
    shade_relief,
    smoothstep,
)


def ceiling(size: int, rng: np.random.Generator) -> np.ndarray:
    """Acoustic ceiling: tegular tiles with fissures and pinholes in a T-bar grid (tileable).

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / REF_SIZE
    yy, xx = coords(size)
    nx = 4
    ny = int(rng.choice([2, 4]))
    px, py = size / nx, size / ny
    tid = np.minimum((yy / py).astype(np.int32), ny - 1) * nx + np.minimum(
        (xx / px).astype(np.int32), nx - 1
    )
    base = pick_colour(rng, ((0.86, 0.86, 0.84), (0.88, 0.87, 0.82), (0.83, 0.84, 0.85)), 0.02)
    tone = rng.normal(1.0, 0.025, nx * ny).astype(np.float32)
    yellow = np.clip(rng.normal(0, 0.02, nx * ny), 0, None).astype(np.float32)

    # fissures: worm-like grooves along the zero set of band-passed noise
    f1 = periodic_noise(size, rng, 26 * u, 3 * u, beta=0.5)
    f2 = periodic_noise(size, rng, 14 * u, 2 * u, beta=0.5)
    patch = periodic_noise(size, rng, 50 * u, 10 * u)
    fissure = np.maximum(
        np.exp(-((f1 / 0.12) ** 2)) * smoothstep(-0.3, 0.4, patch),
        np.exp(-((f2 / 0.09) ** 2)) * smoothstep(0.2, 0.9, -patch),
    )
    # perforation pinholes
    holes = rng.random((size, size), dtype=np.float32) < 0.012 / (u * u + 1e-6) * u * u
    holes_f = ndimage.gaussian_filter(holes.astype(np.float32), 0.7 * u + 0.3, mode="wrap")
    holes_f /= max(float(holes_f.max()), 1e-6)
    speck = fine_grain(size, rng)
    relief = shade_relief(periodic_noise(size, rng, 10 * u, 1.2, beta=0.6), 0.05)
    coarse = periodic_noise(size, rng, size / 2, size / 12, beta=1.3)
    lum = (1.0 + 0.03 * speck + relief + 0.02 * coarse) * tone[tid]
    lum *= 1.0 - 0.35 * fissure - 0.55 * holes_f
    img = base * lum[..., None]
    img[..., 2] -= yellow[tid] * 2.0

    # water stain on some tiles
    s = periodic_noise(size, rng, size / 3, size / 25, beta=1.4)
    thr = float(rng.uniform(1.6, 2.4))
    stain = smoothstep(thr, thr + 0.4, s) * 0.12 + np.exp(-(((s - thr) / 0.05) ** 2)) * 0.1
    img = lerp(img, img * np.array([0.85, 0.72, 0.5], np.float32), stain)

    # tegular edges and the T-bar grid
    dy = dist_to_lines(yy, py)
    dx = dist_to_lines(xx, px)
    d = np.minimum(np.abs(dy), np.abs(dx))
    bw = 5.0 * u + 0.5
    bevel = np.where(np.abs(dy) < np.abs(dx), np.sign(dy), np.sign(dx))
    edge = np.exp(-(((d - bw - 3 * u) / (3 * u + 0.5)) ** 2))
    img *= (1.0 + 0.08 * bevel * edge)[..., None]
    bar = 1.0 - smoothstep(bw - 0.5, bw + 0.5, d)
    bar_lum = 0.95 + 0.05 * np.cos(np.pi * d / bw) - 0.15 * np.exp(-(((d - bw + 1) / 1.0) ** 2))
    bar_lum = bar_lum + 0.02 * speck
    bar_img = np.array([0.93, 0.93, 0.92], np.float32) * bar_lum[..., None]
    return lerp(img, bar_img, bar)
