"""Floorplan stage (paper §7): a vector floor plan cut from the integrated map.

``colony floorplan --config F`` reads ``results/<run>/map/global.ply`` (with each
point's ``station``, for the sight lines through gaps in the walls), the cameras of
``poses.json`` (the spaces they stood in) and ``integrate.json``, and writes
``results/<run>/floorplan/``:

- ``floorplan.json``: docs/DESIGN.md's form, the same as the world's GT floor plan
  (``walls`` and ``doors`` as ``[x1, y1, x2, y2]`` wall faces and openings, metres,
  world x-y; ``rooms`` with polygons), plus ``status``, ``reason`` and what the
  extraction found (dominant orientation, bands, the map's heights, counts);
- ``floorplan.svg``: the plan as vector graphics;
- ``occupancy.npz`` and ``occupancy.png``: the band's points per raster cell, over the
  cells that hold two or more and a cell round them (a lone point far off is left out);
- ``traversable.npz`` and ``traversable.png``: where a robot may drive, from the
  map's points (`pipeline.floorplan.traversable`: 0 free, 1 occupied, 2 unknown; an
  occupancy grid as `pipeline.io.write_occupancy` writes, for `GridCosts`).

How walls, doors and rooms are found: ``pipeline.floorplan.walls``; the height bands
they are cut from: ``pipeline.floorplan.heights``.
"""

from pipeline.floorplan.stage import (
    MIN_LOW_BAND_WALL,
    extract,
    occupancy,
    plan_svg,
    run,
)

__all__ = [
    "MIN_LOW_BAND_WALL",
    "extract",
    "occupancy",
    "plan_svg",
    "run",
]
