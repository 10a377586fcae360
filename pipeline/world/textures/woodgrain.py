"""Wood grain shared by floors, furniture veneer, shelves and picture frames."""

from __future__ import annotations

import numpy as np

from pipeline.world.textures.noise import periodic_noise
from pipeline.world.textures.pixels import coords, smoothstep


def ring_field(size: int, rng: np.random.Generator, ring_px: float, warp: float) -> np.ndarray:
    """Periodic growth-ring coordinate for grain running along x.

    ``frac`` of the result gives position inside a ring; it grows by an integer
    number of rings down the tile, plus a low-frequency warp that bends rings into
    cathedral arches.

    Args:
        size: side, px.
        rng: random generator.
        ring_px: mean ring spacing across the grain, px.
        warp: warp amplitude, in rings.

    Returns:
        (size, size) float32 ring coordinate.
    """
    yy, _ = coords(size)
    n_rings = max(1, round(size / ring_px))
    big = periodic_noise(size, rng, size / 2, size / 10, beta=1.5, aniso=6.0)
    small = periodic_noise(size, rng, size / 16, size / 160, beta=1.0, aniso=10.0)
    return yy * np.float32(n_rings / size) + warp * big + 0.15 * small


def ring_profile(t: np.ndarray) -> np.ndarray:
    """Latewood darkness in [0, 1] from a ring coordinate (sharp edge each ring)."""
    p = t - np.floor(t)
    return smoothstep(0.45, 1.0, p) ** 2


def wood_pores(size: int, rng: np.random.Generator, u: float) -> np.ndarray:
    """Fine streaky pores along x, zero mean, roughly unit std."""
    a = periodic_noise(size, rng, 16 * u, 1.0, beta=0.6, aniso=10.0)
    b = periodic_noise(size, rng, 60 * u, 4 * u, beta=1.0, aniso=14.0)
    return 0.8 * a + 0.6 * b


WOOD_COLOURS = (
    (0.66, 0.47, 0.29),  # oak
    (0.55, 0.34, 0.19),  # cherry
    (0.38, 0.25, 0.15),  # walnut
    (0.76, 0.62, 0.45),  # maple / birch
    (0.60, 0.40, 0.24),  # teak
    (0.62, 0.55, 0.47),  # grey-washed oak
    (0.47, 0.30, 0.18),  # mahogany
)
