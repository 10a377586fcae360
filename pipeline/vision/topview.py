"""A building seen from above: furniture footprints and floor-plan records on a plot.

The world stage draws its preview with these, and the report draws the ground
truth under its station, tour and floor-plan figures from ``world.json`` with them.
"""

from __future__ import annotations

import math

import numpy as np


def footprint_corners(center, size, yaw: float) -> np.ndarray:
    """(4, 2) floor corners of a piece of ``size`` (width, depth[, height]) turned by ``yaw``."""
    w, d = size[0], size[1]
    u = np.array([math.cos(yaw), math.sin(yaw)])
    n = np.array([-math.sin(yaw), math.cos(yaw)])
    signs = ((-1, -1), (1, -1), (1, 1), (-1, 1))
    return np.array([np.asarray(center) + a * u * w / 2 + b * n * d / 2 for a, b in signs])


def draw_floorplan(ax, plan: dict, color="k", lw=1.5, label=None) -> None:
    """Draw a floor-plan record (walls, doors) onto a matplotlib axis."""
    for i, (x1, y1, x2, y2) in enumerate(plan["walls"]):
        ax.plot([x1, x2], [y1, y2], color=color, lw=lw, label=label if i == 0 else None, zorder=2)
    for x1, y1, x2, y2 in plan.get("doors", []):
        ax.plot([x1, x2], [y1, y2], color="tab:orange", lw=lw, ls=":", zorder=2)
