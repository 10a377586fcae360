"""Deterministic procedural textures for the synthetic building interior.

Every texture is an ``(size, size, 3)`` uint8 RGB image built from numpy, OpenCV and
scipy only, with no file I/O. All randomness comes from the ``numpy.random.Generator``
passed in, so the same seed always gives byte-identical images.

The textures exist to give stereo matching and feature detection something to lock
onto: one tile covers roughly 2.5 m x 2.5 m of surface at ``size = 1024`` (about
2.4 mm per texel), seen from 1-8 m away by a 640 px camera whose pixel covers 5-11 mm
of a wall 3-6 m off. What a detector such as SIFT finds there is contrast at the
1-10 cm scale (5-40 texels), so the wall finishes (see ``WALL_KINDS``: painted and
repaired plaster, printed wallpaper, brick, formwork concrete) and floors put their
strongest marks at that scale: paint mottling, filler patches, holes, motifs,
per-brick and per-tile tone, blowholes, stains. Detail finer than about 5 mm is
removed from the walls again (:func:`.pixels.soften`): it cannot be resolved and only turns
into sampling noise that differs between two views. Nothing repeats with a period
shorter than the tile except the brick, plank and tile layouts themselves, and every
brick, plank and tile gets its own tone and marks, because repeated patterns make
false matches. Each kind also carries coarse variation of tens of centimetres.

The kinds used on big surfaces (see ``TILEABLE_KINDS``) wrap around seamlessly: their
noise is FFT-filtered white noise, which is periodic by construction, their layouts
(planks, tiles, bricks, panels) repeat an integer number of times per tile, and shapes
are drawn onto a 3 x 3 canvas that is folded back onto the torus.
"""

from pipeline.world.textures.kinds import (
    FLOOR_KINDS,
    KINDS,
    TILEABLE_KINDS,
    WALL_KINDS,
    make_texture,
)

__all__ = ["FLOOR_KINDS", "KINDS", "TILEABLE_KINDS", "WALL_KINDS", "make_texture"]
