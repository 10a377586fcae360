"""The texture kinds and :func:`make_texture`, which picks and runs a kind's generator."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from pipeline.world.textures.ceiling import ceiling
from pipeline.world.textures.floors import carpet, tiles, wood_floor
from pipeline.world.textures.furniture import bookshelf, cardboard, painted_metal, wood
from pipeline.world.textures.posters import picture, poster
from pipeline.world.textures.wallpaper import wallpaper
from pipeline.world.textures.walls import brick, concrete, plaster

KINDS: tuple[str, ...] = (
    "plaster",
    "wallpaper",
    "brick",
    "concrete",
    "wood_floor",
    "tiles",
    "carpet",
    "ceiling",
    "wood",
    "painted_metal",
    "bookshelf",
    "cardboard",
    "poster",
    "picture",
)

#: Kinds whose textures wrap around seamlessly (used on large surfaces).
TILEABLE_KINDS: tuple[str, ...] = (
    "plaster",
    "wallpaper",
    "brick",
    "concrete",
    "wood_floor",
    "tiles",
    "carpet",
    "ceiling",
    "wood",
    "painted_metal",
    "cardboard",
)

#: Wall finishes a room may get (one per room, seeded).
WALL_KINDS: tuple[str, ...] = ("plaster", "wallpaper", "brick", "concrete")

#: Floor finishes a room may get.
FLOOR_KINDS: tuple[str, ...] = ("wood_floor", "tiles", "carpet")

_MIN_SIZE = 16


def _to_uint8(img: np.ndarray) -> np.ndarray:
    """Convert a float RGB image in [0, 1] to contiguous uint8."""
    return np.ascontiguousarray(np.clip(img * 255.0 + 0.5, 0, 255).astype(np.uint8))


_GENERATORS: dict[str, Callable[[int, np.random.Generator], np.ndarray]] = {
    "plaster": plaster,
    "wallpaper": wallpaper,
    "brick": brick,
    "concrete": concrete,
    "wood_floor": wood_floor,
    "tiles": tiles,
    "carpet": carpet,
    "ceiling": ceiling,
    "wood": wood,
    "painted_metal": painted_metal,
    "bookshelf": bookshelf,
    "cardboard": cardboard,
    "poster": poster,
    "picture": picture,
}


def make_texture(kind: str, size: int, rng: np.random.Generator) -> np.ndarray:
    """Generate one procedural texture.

    Args:
        kind: one of :data:`KINDS`.
        size: side of the square texture, px (at least 16). Pixel scales are tuned
            for 1024 px covering about 2.5 m.
        rng: the only source of randomness; the same generator state gives
            byte-identical output.

    Returns:
        (size, size, 3) uint8 RGB image (RGB order, not BGR). Kinds in
        :data:`TILEABLE_KINDS` wrap around seamlessly.

    Raises:
        ValueError: if ``kind`` is unknown or ``size`` is below 16.
    """
    gen = _GENERATORS.get(kind)
    if gen is None:
        raise ValueError(f"unknown texture kind {kind!r}; valid kinds: {', '.join(KINDS)}")
    if int(size) != size or size < _MIN_SIZE:
        raise ValueError(f"texture size must be an integer >= {_MIN_SIZE}, got {size!r}")
    return _to_uint8(gen(int(size), rng))
