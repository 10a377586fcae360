"""World stage: a seeded procedural building with its ground truth.

Writes, under ``results/<run>/world/``: ``world.json`` (rooms, walls, doors,
furniture, posters, lights, materials), ``mesh.ply`` (the whole GT surface),
``parts/<material>.ply`` (the same triangles split by material, with texture
coordinates, for the renderer), ``textures/<material>.png``,
``floorplan_gt.json``, ``occupancy.npz`` and ``preview.png``.
"""

from pipeline.world.stage import (
    FURNITURE_MATERIALS,
    TEXTURE_THREADS,
    run,
)

__all__ = [
    "FURNITURE_MATERIALS",
    "TEXTURE_THREADS",
    "run",
]
