"""Where a robot may drive, from the map's own points (paper §4: route planning).

A top-view grid of three states:

- occupied (`OCCUPIED`): map points stand in the obstacle band (above the floor, up to
  the band's top) in the cell, grown by the robot's radius as a planner needs;
- free (`FREE`): the map saw floor there and nothing stands in reach, or a robot stood
  there (its cameras' positions in the map);
- unknown (`UNKNOWN`): neither.

A planner on it (`pipeline.vision.routes.GridCosts`) drives on free cells only.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from pipeline import conventions as cv

FREE, OCCUPIED, UNKNOWN = cv.FREE, cv.OCCUPIED, cv.UNKNOWN


def traversable(
    points: np.ndarray,
    stood: np.ndarray,
    resolution: float,
    robot_radius: float,
    band: tuple[float, float],
    floor_tolerance: float,
    min_points: int,
) -> tuple[np.ndarray, np.ndarray]:
    """The grid of a map's points (world metres, floor at z = 0).

    Args:
        points: (N, 3) map points.
        stood: (M, 2) x-y where robots stood; the cells within half the robot's
            radius of one are free, whatever the points say.
        resolution: cell side, m.
        robot_radius: obstacles grow by this, m.
        band: [low, high] heights of the points that are obstacles, m.
        floor_tolerance: points at most this high are floor, m.
        min_points: band points a cell needs to be an obstacle.

    Returns:
        (grid (H, W) uint8 of FREE / OCCUPIED / UNKNOWN, indexed ``grid[iy, ix]``,
        origin: world x-y of cell (0, 0)'s corner).
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    stood = np.asarray(stood, dtype=np.float64).reshape(-1, 2)
    z = points[:, 2]
    # the cells that mark something: an obstacle's (min_points band points) or floor;
    # the grid spans them and where the robots stood, not every stray point (a pixel
    # matched at nearly zero disparity lands kilometres off)
    cells, counts_in = np.unique(
        np.floor(points[(z >= band[0]) & (z <= band[1]), :2] / resolution),
        axis=0,
        return_counts=True,
    )
    ob_xy = (cells[counts_in >= min_points] + 0.5) * resolution
    fl_xy = points[np.abs(z) <= floor_tolerance, :2]
    xy = np.vstack([ob_xy, fl_xy, stood])
    margin = robot_radius + 2 * resolution
    if not len(xy):
        return np.full((1, 1), UNKNOWN, np.uint8), np.zeros(2)
    origin = np.floor((xy.min(axis=0) - margin) / resolution) * resolution  # on `cells`' lattice
    shape = tuple(np.ceil((xy.max(axis=0) + margin - origin) / resolution).astype(int)[::-1])

    def mask(pts):
        out = np.zeros(shape, bool)
        ij = cv.world_to_grid(pts, origin, resolution)
        out[ij[:, 1], ij[:, 0]] = True
        return out

    obstacles = mask(ob_xy)
    floor = mask(fl_xy)
    grid = np.full(shape, UNKNOWN, np.uint8)
    grid[floor] = FREE
    grid[ndimage.binary_dilation(obstacles, _disk(robot_radius / resolution))] = OCCUPIED
    if len(stood):  # a robot stood there, so its centre could
        here = np.zeros(shape, bool)
        ij = cv.world_to_grid(stood, origin, resolution)
        here[ij[:, 1], ij[:, 0]] = True
        grid[ndimage.binary_dilation(here, _disk(0.5 * robot_radius / resolution))] = FREE
    return grid, origin


def _disk(radius_cells: float) -> np.ndarray:
    r = int(np.ceil(radius_cells))
    yy, xx = np.mgrid[-r : r + 1, -r : r + 1]
    return xx**2 + yy**2 <= radius_cells**2


def image(grid: np.ndarray) -> np.ndarray:
    """An RGB picture, y up: free light, occupied dark, unknown mid grey."""
    colours = np.array([[235, 235, 225], [40, 40, 40], [150, 150, 150]], np.uint8)
    return colours[np.clip(grid, 0, 2)][::-1]
