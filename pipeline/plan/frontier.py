"""``plan.knowledge: none``: the edges of what the colony has mapped, as walls to see.

With no plan of the building, the stations look across the frontier: the
boundary between the floor the team knows is free and the space it has not
mapped (paper §4: coverage planning, the parts of the environment "which should
be explored"). The team's map is read on a coarse grid of `CELL_M` cells (`coarse`: occupied
where an obstacle stands, free where half the cells are free, unknown otherwise;
free floor no robot reaches counts as unknown); every side of a free
coarse cell that borders an unknown region of at least `MIN_UNKNOWN_M2` is
frontier (a smaller one is a hole in the map, not the way on). A straight run of
such sides is one face, laid out as world.json's walls (``p0``, ``p1``, its free
side on the left), that the stations are chosen to see; the sides of free cells
that border occupied ones are faces too, ``jamb`` ones, which block sight lines
and are not to be seen.

The robots know the building only around their starts at first: within the range
they sense (`pipeline.plan.mission.SENSE_RANGE_M`), as `start_grid` lays it out.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from pipeline import conventions as cv

CELL_M = 0.25  # the frontier's grid: a wall sample's spacing
MIN_UNKNOWN_M2 = 0.5  # an unknown region smaller than this is a hole in the map
MIN_SEEN_M = 0.2  # a frontier station sees this much of the frontier at least: a sample
LOOK_M = 1.0  # a frontier sample is seen where the point this far past it is
CLEAR_M = 0.35  # a frontier station's views are known free floor this far out
CLEAR_RAYS = 15  # across a field of view
SPACING_M = 0.25  # a frontier station's candidates stand this far apart


def start_grid(occupancy: dict, starts, radius: float, base=None) -> np.ndarray:
    """The team's map at the start: the building within ``radius`` of each start.

    Elsewhere ``base`` (what the planner knew beforehand, the outline's grid), or unknown.
    """
    shape = occupancy["grid"].shape
    grid = np.full(shape, cv.UNKNOWN, np.uint8) if base is None else base.copy()
    centres = cv.cell_centres(shape, occupancy["origin"], occupancy["resolution"])
    for x, y, *_ in starts:
        near = np.linalg.norm(centres - (x, y), axis=2) <= radius
        grid[near] = occupancy["grid"][near]
    return grid


def coarse(known: np.ndarray, resolution: float, grown_m: float = 0.0) -> tuple[np.ndarray, int]:
    """``known`` on `CELL_M` cells (the fine grid padded with unknown), and fine cells per side.

    ``known``'s obstacles are grown by ``grown_m`` (the robot's radius, for routes): a
    coarse cell is occupied where it holds an obstacle's core (the occupied cells
    eroded by that much again, which gives back the obstacle), free where at least half
    its fine cells are free or grown and some are free, unknown otherwise: a doorway
    stays open between its jambs (unknown where the map saw no floor in it: frontier),
    and a wall the known area cuts off, too thin there to erode, is not floor.
    """
    f = max(1, int(round(CELL_M / resolution)))
    occupied = known == cv.OCCUPIED
    core = occupied
    if grown_m > 0:
        r = int(np.ceil(grown_m / resolution))
        yy, xx = np.mgrid[-r : r + 1, -r : r + 1]
        disk = xx**2 + yy**2 <= (grown_m / resolution) ** 2
        core = ndimage.binary_erosion(occupied, disk, border_value=1)
    h, w = known.shape
    H, W = -(-h // f) * f, -(-w // f) * f

    def blocks(mask: np.ndarray) -> np.ndarray:
        out = np.zeros((H, W), bool)
        out[:h, :w] = mask
        return out.reshape(H // f, f, W // f, f)

    grid = np.full((H // f, W // f), cv.UNKNOWN, np.uint8)
    free = blocks(known == cv.FREE)
    roomy = blocks((known == cv.FREE) | (occupied & ~core)).mean(axis=(1, 3)) >= 0.5
    grid[roomy & free.any(axis=(1, 3))] = cv.FREE
    grid[blocks(core).any(axis=(1, 3))] = cv.OCCUPIED
    return grid, f


def fill_floor(known: np.ndarray, floor: np.ndarray, resolution: float) -> np.ndarray:
    """``known`` with the floor a map saw filled in on `CELL_M` cells.

    A map's floor points thin out with the distance from the cameras, fewer than one
    per fine cell far off: every unknown fine cell of a coarse cell where the map saw
    floor (``floor``, bool per fine cell) and ``known`` marks no obstacle becomes free.
    """
    f = max(1, int(round(CELL_M / resolution)))
    h, w = known.shape
    H, W = -(-h // f) * f, -(-w // f) * f
    seen = np.zeros((H, W), bool)
    seen[:h, :w] = floor
    blocked = np.zeros((H, W), bool)
    blocked[:h, :w] = known == cv.OCCUPIED
    coarse_ok = seen.reshape(H // f, f, W // f, f).any(axis=(1, 3)) & ~blocked.reshape(
        H // f, f, W // f, f
    ).any(axis=(1, 3))
    fill = np.repeat(np.repeat(coarse_ok, f, axis=0), f, axis=1)[:h, :w] & (known == cv.UNKNOWN)
    out = known.copy()
    out[fill] = cv.FREE
    return out


def _runs(mask: np.ndarray) -> list[tuple[int, int, int]]:
    """(row, first column, last column) of each run of True along the rows of ``mask``."""
    padded = np.pad(mask.astype(np.int8), ((0, 0), (1, 1)))
    d = np.diff(padded, axis=1)
    out = []
    for row in range(mask.shape[0]):
        starts = np.nonzero(d[row] == 1)[0]
        ends = np.nonzero(d[row] == -1)[0] - 1
        out += [(row, int(a), int(b)) for a, b in zip(starts, ends, strict=True)]
    return out


def faces(
    known: np.ndarray, origin, resolution: float, at=None, grown_m: float = 0.0
) -> list[dict]:
    """The frontier's faces and the known obstacles' (``jamb``) of the team's map ``known``.

    ``at``: (N, 2) where the robots stand: free floor no robot can reach (a stray map
    point's, outside the building) counts as unknown. None: all free floor counts.
    ``grown_m``: how much ``known``'s obstacles are grown by (`coarse`).
    """
    grid, f = coarse(known, resolution, grown_m)
    size = f * resolution
    x0, y0 = np.asarray(origin, dtype=float)
    if at is not None:
        grid = _reachable(grid, np.asarray(at, dtype=float).reshape(-1, 2), (x0, y0), size)
    unknown = np.pad(grid == cv.UNKNOWN, 1, constant_values=True)  # beyond the grid: unknown
    labels, _ = ndimage.label(unknown)
    area = np.bincount(labels.ravel()) * size * size
    open_unknown = (labels > 0) & (area[labels] >= MIN_UNKNOWN_M2)
    kinds = {"frontier": open_unknown, "obstacle": np.pad(grid == cv.OCCUPIED, 1)}
    free = grid == cv.FREE
    h, w = grid.shape
    out = []
    for kind, beyond in kinds.items():
        for dy, dx in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            # free cells whose neighbour (dy, dx) is of this kind
            edge = free & beyond[1 + dy : 1 + dy + h, 1 + dx : 1 + dx + w]
            if dx == 0:  # a side across y, runs along x; its free side at -dy
                for iy, a, b in _runs(edge):
                    y = y0 + (iy + (dy > 0)) * size
                    xa, xb = x0 + a * size, x0 + (b + 1) * size
                    p0, p1 = ((xb, y), (xa, y)) if dy > 0 else ((xa, y), (xb, y))
                    out.append(_face(p0, p1, kind))
            else:  # a side across x, runs along y; its free side at -dx
                for ix, a, b in _runs(edge.T):
                    x = x0 + (ix + (dx > 0)) * size
                    ya, yb = y0 + a * size, y0 + (b + 1) * size
                    p0, p1 = ((x, ya), (x, yb)) if dx > 0 else ((x, yb), (x, ya))
                    out.append(_face(p0, p1, kind))
    return out


def _reachable(grid: np.ndarray, at: np.ndarray, origin, size: float) -> np.ndarray:
    """``grid`` with its free cells but those connected to a point of ``at`` unknown."""
    labels, _ = ndimage.label(grid == cv.FREE)
    ij = cv.world_to_grid(at, origin, size)
    h, w = grid.shape
    keep = set()
    for ix, iy in ij:  # the robot's cell, or the cells about it where that is not free
        if 0 <= iy < h and 0 <= ix < w and labels[iy, ix] > 0:
            keep.add(int(labels[iy, ix]))
            continue
        near = labels[max(0, iy - 1) : max(0, iy + 2), max(0, ix - 1) : max(0, ix + 2)]
        keep |= set(np.unique(near[near > 0]).tolist())
    out = grid.copy()
    out[(labels > 0) & ~np.isin(labels, list(keep))] = cv.UNKNOWN
    return out


def _face(p0, p1, kind: str) -> dict:
    return {
        "p0": [float(p0[0]), float(p0[1])],
        "p1": [float(p1[0]), float(p1[1])],
        "room": kind,
        "jamb": kind != "frontier",
    }


def free_area(known: np.ndarray, resolution: float) -> float:
    """The free floor the team's map knows, m²."""
    return float((known == cv.FREE).sum()) * resolution * resolution


def clear_view(costs, hfov: float):
    """A callable ``(x, y, yaw)`` -> bool: whether the view's first `CLEAR_M` is known free.

    Free on ``costs``' grid (a `pipeline.vision.routes.GridCosts`), whose obstacles are
    grown by the robot's radius: the nearest surface in view is `CLEAR_M` and that far
    or more, not so near that its disparity outgrows the dense search, and no unknown
    space, which may hide one, is that near.
    """
    angles = np.linspace(-hfov / 2, hfov / 2, CLEAR_RAYS)
    steps = np.arange(0.5, CLEAR_M / costs.resolution * 2 + 1) * costs.resolution / 2
    h, w = costs.free.shape

    def check(view) -> bool:
        x, y, yaw = view
        a = yaw + angles[None, :]
        pts = np.stack([x + steps[:, None] * np.cos(a), y + steps[:, None] * np.sin(a)], -1)
        ix, iy = cv.world_to_grid(pts.reshape(-1, 2), costs.origin, costs.resolution).T
        inside = (ix >= 0) & (ix < w) & (iy >= 0) & (iy < h)
        return bool(inside.all() and costs.free[iy, ix].all())

    return check
