"""The building's heights read from the map: the ceiling and the door tops.

The floor plan is cut from two height bands (``floorplan.band_m``, ``door_band_m``).
With ``auto`` (the default) they come from the map itself, not from the
generator's dimensions, so the floor plan follows buildings of any ceiling and
door height. Map normals point at the free space the cameras looked from, so in
the integrated cloud:

- the **ceiling** is the lowest cluster of at least ``MIN_CEILING_POINTS``
  downward-facing points (normal ``z < -HORIZONTAL``) above ``MIN_CEILING_M`` that
  at most ``WALLS_ABOVE_CEILING`` of the wall points rise above (not merely the
  largest: under a tall ceiling seen from far below, the lintels' cluster may be
  larger; nor the highest: depth noise piles a hump above a ceiling seen through a
  short baseline); when the map holds none, the tops of the walls
  (the ``WALL_TOP_QUANTILE`` of the wall points' heights, if above
  ``MIN_CEILING_M``) stand in for it: where the cameras' sight ended, a lower
  bound (1.08 m low in a 3.5 m building seen by the tiny mission's 160-px cameras);
- the **door tops** are the undersides of the lintels: the largest cluster of
  downward-facing points between ``MIN_CEILING_M`` and ``UNDER_CEILING_M`` under
  the ceiling, if it has at least ``MIN_LINTEL_POINTS``.

The wall band runs from ``ABOVE_M`` over the door tops to ``CEILING_CLEARANCE_M``
under the ceiling (where the ceiling's own points, spread by depth noise, do not
reach); with no door tops seen it is ``NO_LINTEL_DEPTH_M`` deep, and doors are
gaps in it. The door band runs from ``DOOR_BAND_FLOOR_M`` to just under the door
tops (with none seen, to ``DOOR_FOR_PEOPLE_M``). Furniture tops are not looked
for: a camera at a robot's height does not see them. On the default building
(ceiling 2.8 m, doors 2.1 m) the bands come out as the ones that were fixed
before, [2.15, 2.6] and [0.3, 2.0].
"""

from __future__ import annotations

import numpy as np

#: histogram bin of the heights, m
BIN_M = 0.02
#: a normal with |z| above this is a horizontal surface's
HORIZONTAL = 0.9
#: a normal with |z| below this is a wall's
VERTICAL = 0.3
#: ceilings and door tops are looked for above this height (the robots' cameras and
#: the tables' undersides are below it), m
MIN_CEILING_M = 1.5
#: downward-facing points the ceiling's cluster needs
MIN_CEILING_POINTS = 200
#: share of the wall points that may lie above the ceiling (depth noise)
WALLS_ABOVE_CEILING = 0.02
#: downward-facing points the lintels' cluster needs
MIN_LINTEL_POINTS = 40
#: without ceiling points, the ceiling is this quantile of the wall points' heights
WALL_TOP_QUANTILE = 0.995
#: points within this of a bin's centre make its cluster (their median is its height), m
CLUSTER_HALF_M = 0.05
#: door tops are looked for this far under the ceiling and lower: the ceiling's own
#: points spread below it with depth noise, and lintels nearer the ceiling leave no
#: wall band above the doors anyway, m
UNDER_CEILING_M = 0.3
#: the wall band stops this far under the ceiling, m
CEILING_CLEARANCE_M = 0.2
#: the wall band starts this far above the door tops, m
ABOVE_M = 0.05
#: the wall band's depth when no door tops are seen: as high as it can be, to stay clear
#: of door tops it cannot place (doors lower than it are gaps in it), m
NO_LINTEL_DEPTH_M = 0.3
#: the thinnest wall band, m
MIN_BAND_M = 0.1
#: the door band starts this far above the floor (the floor's points, skirting), m
DOOR_BAND_FLOOR_M = 0.3
#: ... and ends this far under the door tops, m
DOOR_BAND_GAP_M = 0.1
#: with no door tops seen, the door band ends here: a door for people is taller, m
DOOR_FOR_PEOPLE_M = 1.8


def _clusters(z: np.ndarray, lo: float, hi: float, min_points: int) -> list[tuple[float, int]]:
    """The clusters of ``z`` in ``[lo, hi)``, lowest first: ``(height, points)`` each.

    A cluster is a local peak of the count of points within ``CLUSTER_HALF_M`` of a
    bin's centre, with at least ``min_points`` of them; its height is their median.
    """
    z = np.sort(z[(z >= lo) & (z < hi)])
    centres = np.arange(lo + BIN_M / 2, hi, BIN_M)
    near = np.searchsorted(z, centres + CLUSTER_HALF_M, "right") - np.searchsorted(
        z, centres - CLUSTER_HALF_M, "left"
    )
    padded = np.r_[-1, near, -1]
    peaks = (near >= min_points) & (near >= padded[:-2]) & (near > padded[2:])
    out = []
    for c in centres[peaks]:
        members = z[np.abs(z - c) <= CLUSTER_HALF_M]
        out.append((float(np.median(members)), int(len(members))))
    return out


def map_heights(points: np.ndarray, normals: np.ndarray) -> dict:
    """Ceiling and door-top heights of a world-frame map (m above the floor).

    Returns:
        ``{"ceiling_m", "ceiling_source" ("ceiling points" | "wall tops" | None),
        "ceiling_points", "door_top_m", "lintel_points"}``; a height the map does not
        show is None.
    """
    z, nz = points[:, 2], normals[:, 2]
    down, wall = z[nz < -HORIZONTAL], z[np.abs(nz) < VERTICAL]
    top = float(z.max()) + BIN_M if len(z) else MIN_CEILING_M
    # the lowest cluster the walls do not rise above (under a tall ceiling seen from far
    # below, the lintels' cluster may be the larger)
    ceiling, n_ceiling = None, 0
    wall_sorted = np.sort(wall)
    for height, count in _clusters(down, MIN_CEILING_M, top, MIN_CEILING_POINTS):
        above = len(wall) - np.searchsorted(wall_sorted, height + CLUSTER_HALF_M, "right")
        ceiling, n_ceiling = height, count
        if above <= WALLS_ABOVE_CEILING * max(len(wall), 1):
            break
    source = "ceiling points" if ceiling is not None else None
    if ceiling is None and len(wall) >= MIN_CEILING_POINTS:
        wall_top = float(np.quantile(wall, WALL_TOP_QUANTILE))
        if wall_top >= MIN_CEILING_M:
            ceiling, source = wall_top, "wall tops"
    out = {
        "ceiling_m": ceiling,
        "ceiling_source": source,
        "ceiling_points": n_ceiling,
        "door_top_m": None,
        "lintel_points": 0,
    }
    if ceiling is not None:
        below = ceiling - UNDER_CEILING_M
        lintels = _clusters(down, MIN_CEILING_M, below, MIN_LINTEL_POINTS)
        if lintels:
            out["door_top_m"], out["lintel_points"] = max(lintels, key=lambda c: c[1])
    return out


def bands(heights: dict) -> tuple[tuple[float, float], tuple[float, float]] | None:
    """The wall band and the door band (m) for a map's heights; None without a ceiling."""
    ceiling = heights["ceiling_m"]
    if ceiling is None:
        return None
    hi = ceiling - CEILING_CLEARANCE_M
    door_top = heights["door_top_m"]
    lo = door_top + ABOVE_M if door_top is not None else hi - NO_LINTEL_DEPTH_M
    lo = min(lo, hi - MIN_BAND_M)
    door_hi = door_top - DOOR_BAND_GAP_M if door_top is not None else DOOR_FOR_PEOPLE_M
    door_hi = min(door_hi, lo - DOOR_BAND_GAP_M)
    return (round(lo, 3), round(hi, 3)), (DOOR_BAND_FLOOR_M, round(door_hi, 3))
