"""Travel costs: shortest 8-connected paths on the occupancy grid, or straight lines.

Cost is money in the market, and it is metres of travel: an orthogonal step
costs one cell, a diagonal step sqrt(2) cells (paper §3). Diagonal steps may not
cut the corner of an occupied cell.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from pipeline import conventions as cv

_STEPS = ((0, 1, 1.0), (1, 0, 1.0), (1, 1, np.sqrt(2.0)), (1, -1, np.sqrt(2.0)))


class GridCosts:
    """Shortest-path travel costs between floor points on an occupancy grid.

    Args:
        grid: (H, W) uint8, 0 = free and any other value blocked (occupied, or a map's
            unknown), indexed ``grid[iy, ix]``.
        origin: (2,) world x-y of the grid's lower-left corner.
        resolution: cell size, metres.
    """

    def __init__(self, grid: np.ndarray, origin: np.ndarray, resolution: float):
        grid = np.asarray(grid)
        if grid.ndim != 2:
            raise ValueError(f"grid: expected a 2-D array, got shape {grid.shape}")
        self.grid = grid
        self.origin = np.asarray(origin, dtype=np.float64)
        self.resolution = float(resolution)
        self.free = grid == 0
        h, w = grid.shape
        self._index = np.full(grid.shape, -1, dtype=np.int64)
        self._index[self.free] = np.arange(int(self.free.sum()))
        rows, cols, weights = [], [], []
        for dy, dx, length in _STEPS:
            a = self.free[max(0, -dy) : h - max(0, dy), max(0, -dx) : w - max(0, dx)]
            b = self.free[max(0, dy) : h + min(0, dy), max(0, dx) : w + min(0, dx)]
            ok = a & b
            if dx and dy:  # no corner cutting: both orthogonal neighbours free too
                ok &= self.free[max(0, -dy) : h - max(0, dy), max(0, dx) : w + min(0, dx)]
                ok &= self.free[max(0, dy) : h + min(0, dy), max(0, -dx) : w - max(0, dx)]
            iy, ix = np.nonzero(ok)
            iy_a, ix_a = iy + max(0, -dy), ix + max(0, -dx)
            rows.append(self._index[iy_a, ix_a])
            cols.append(self._index[iy_a + dy, ix_a + dx])
            weights.append(np.full(len(iy), length * self.resolution))
        n = int(self.free.sum())
        r, c, wts = np.concatenate(rows), np.concatenate(cols), np.concatenate(weights)
        self.graph = coo_matrix((wts, (r, c)), shape=(n, n)).tocsr()

    def cell_of(self, xy) -> int | None:
        """Graph node of the free cell holding a world point, or None if it is occupied."""
        ix, iy = cv.world_to_grid(
            np.asarray(xy, dtype=np.float64)[None], self.origin, self.resolution
        )[0]
        if not (0 <= iy < self.grid.shape[0] and 0 <= ix < self.grid.shape[1]):
            return None
        node = int(self._index[iy, ix])
        return node if node >= 0 else None

    def matrix(self, points: np.ndarray) -> np.ndarray:
        """(N, N) shortest-path lengths between points, metres; inf where unreachable.

        A point on an occupied cell is unreachable from everywhere (inf row and column).
        """
        points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        nodes = [self.cell_of(p) for p in points]
        out = np.full((len(points), len(points)), np.inf)
        valid = [i for i, n in enumerate(nodes) if n is not None]
        if not valid:
            return out
        sources = np.array([nodes[i] for i in valid])
        unique, inverse = np.unique(sources, return_inverse=True)
        dist = dijkstra(self.graph, directed=False, indices=unique)
        for row, i in zip(inverse, valid, strict=True):
            out[i, valid] = dist[row, sources]
        np.fill_diagonal(out, np.where(np.isfinite(np.diag(out)), 0.0, np.inf))
        return out

    def path(self, a, b) -> np.ndarray:
        """World x-y waypoints (cell centres) of a shortest path from ``a`` to ``b``.

        Raises:
            ValueError: an end point is occupied or ``b`` cannot be reached from ``a``.
        """
        na, nb = self.cell_of(a), self.cell_of(b)
        if na is None or nb is None:
            raise ValueError(f"path end point on an occupied cell: {a} -> {b}")
        dist, pred = dijkstra(self.graph, directed=False, indices=na, return_predecessors=True)
        if not np.isfinite(dist[nb]):
            raise ValueError(f"no path from {a} to {b}")
        cells = [nb]
        while cells[-1] != na:
            cells.append(int(pred[cells[-1]]))
        iy, ix = np.nonzero(self.free)
        ij = np.stack([ix[cells[::-1]], iy[cells[::-1]]], axis=1)
        return cv.grid_to_world(ij, self.origin, self.resolution)


def string_pull(path: np.ndarray, costs: GridCosts) -> np.ndarray:
    """Shorten a grid path to the few waypoints a robot would drive between in straight lines.

    From each kept waypoint, jump to the farthest later one whose straight segment
    crosses or touches only free cells (`cv.segment_cells`, exact), so the robot's
    body, grown into the obstacles, never reaches one.
    """
    path = np.asarray(path, dtype=np.float64)
    if len(path) <= 2:
        return path

    def clear(a, b):
        cells, _ = cv.segment_cells(a, b, costs.origin, costs.resolution)
        return bool((cv.cell_values(costs.grid, cells, outside=cv.OCCUPIED) == cv.FREE).all())

    out, i = [path[0]], 0
    while i < len(path) - 1:
        j = len(path) - 1
        while j > i + 1 and not clear(path[i], path[j]):
            j -= 1
        out.append(path[j])
        i = j
    return np.array(out)


def first_blocked(path: np.ndarray, grid: np.ndarray, origin, resolution: float) -> float | None:
    """How far along a polyline it first meets a cell of ``grid`` that is not free, or None.

    Metres from the polyline's start to where it enters (or touches the corner of) the
    first such cell, off the grid counting as occupied.
    """
    path = np.asarray(path, dtype=np.float64).reshape(-1, 2)
    done = 0.0
    for a, b in zip(path[:-1], path[1:], strict=True):
        cells, lengths = cv.segment_cells(a, b, np.asarray(origin), resolution)
        hit = cv.cell_values(grid, cells, outside=cv.OCCUPIED) != cv.FREE
        if hit.any():
            k = int(np.argmax(hit))
            return done + float(lengths[:k].sum())
        done += float(np.linalg.norm(b - a))
    return None


def euclidean_matrix(points: np.ndarray) -> np.ndarray:
    """(N, N) straight-line distances between (N, 2) points."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    return np.linalg.norm(p[:, None] - p[None], axis=2)
