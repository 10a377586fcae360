"""The map's traversability grid, and routes planned on it scored against the GT."""

import numpy as np
import pytest

from pipeline import conventions as cv
from pipeline.evaluate.floorplan import traversable_metrics
from pipeline.floorplan.traversable import FREE, OCCUPIED, UNKNOWN, traversable

RES, RADIUS = 0.05, 0.2


def _state(grid, origin, xy):
    ix, iy = cv.world_to_grid(np.atleast_2d(xy), origin, RES)[0]
    return grid[iy, ix]


def _pose(x, y):
    T = np.eye(4)
    T[:2, 3] = x, y
    return T.tolist()


def _floor(x0, x1, y0, y1, z=0.0):
    g = np.mgrid[x0:x1:0.02, y0:y1:0.02].reshape(2, -1).T
    return np.column_stack([g, np.full(len(g), z)])


def test_floor_is_free_an_obstacle_grows_by_the_radius_and_the_rest_is_unknown():
    b = np.mgrid[0.96:1.04:0.02, 0.96:1.04:0.02].reshape(2, -1).T
    box = np.column_stack([b, np.full(len(b), 0.3)])
    high = np.array([[0.5, 1.5, 1.5]] * 10)  # above the band: a lamp, not an obstacle
    pair = np.array([[1.71, 0.31, 0.3], [1.72, 0.32, 0.4]])  # 2 points: an obstacle
    lone = np.array([[0.31, 1.71, 0.3]])  # 1 point: noise
    points = np.vstack(
        [
            _floor(0.0, 2.0, 0.0, 2.0),
            _floor(2.4, 2.8, 0.2, 0.6, z=-0.02),  # floor a little low: still floor
            _floor(2.4, 2.8, 1.2, 1.6, z=-0.06),  # too far below: not floor
            box,
            high,
            pair,
            lone,
        ]
    )
    grid, origin = traversable(points, [[3.5, 3.5]], RES, RADIUS, (0.05, 1.0), 0.03, 2)
    assert _state(grid, origin, (1.0, 1.0)) == OCCUPIED
    assert _state(grid, origin, (1.04 + RADIUS - RES, 1.0)) == OCCUPIED  # grown by the radius
    assert _state(grid, origin, (1.04 + RADIUS + 2 * RES, 1.0)) == FREE
    assert _state(grid, origin, (0.5, 1.5)) == FREE
    assert _state(grid, origin, (1.71, 0.31)) == OCCUPIED
    assert _state(grid, origin, (0.31, 1.71)) == FREE
    assert _state(grid, origin, (2.6, 0.4)) == FREE
    assert _state(grid, origin, (2.6, 1.4)) == UNKNOWN
    assert _state(grid, origin, (3.3, 3.3)) == UNKNOWN  # no floor seen
    # a robot stood at (3.5, 3.5): half its radius around it is free
    assert _state(grid, origin, (3.5 + 0.5 * RADIUS - RES / 2, 3.5)) == FREE
    assert _state(grid, origin, (3.5 + 0.5 * RADIUS + RES, 3.5)) == UNKNOWN
    # points matched at nearly zero disparity, kilometres off, mark nothing: the grid
    # does not span them (a 15 km one once asked for a 252 GiB grid)
    strays = np.array([[540.9, 774.3, 141.9], [10721.9, 15737.4, 251.5], [5000.0, 5000.0, 0.3]])
    again = traversable(
        np.vstack([points, strays]), [[3.5, 3.5]], RES, RADIUS, (0.05, 1.0), 0.03, 2
    )
    assert np.array_equal(again[0], grid) and np.allclose(again[1], origin)


def test_traversability_and_routes_are_scored_against_the_gt():
    # GT: a 3 x 1 m strip with a wall across it at x = 1.5 m that leaves a gap at the top
    gt = np.zeros((20, 60), np.uint8)
    gt[:14, 30] = 1
    gt_occ = {"grid": gt, "origin": np.zeros(2), "resolution": RES}
    # the map knows the left half and the gap's rows, and misses the wall's top 4 cells
    est = np.full_like(gt, UNKNOWN)
    est[:, :31] = FREE
    est[14:, :] = FREE
    est[:10, 30] = OCCUPIED
    drive = {"grid": est, "origin": np.zeros(2), "resolution": RES}
    views = {"s0/left": _pose(0.3, 0.2), "s1/left": _pose(2.0, 0.9), "s2/left": _pose(2.5, 0.2)}
    plan = {"tours": {"r0": ["s0/left", "s1/left", "s2/left", "s9/left"]}}
    m = traversable_metrics(drive, gt_occ, plan, views)
    gt_free = gt == 0
    assert m["known_free_share"] == pytest.approx(((est == FREE) & gt_free).sum() / gt_free.sum())
    assert m["unknown_share_of_gt_free"] == pytest.approx(
        ((est == UNKNOWN) & gt_free).sum() / gt_free.sum()
    )
    assert m["false_free_m2"] == pytest.approx(4 * RES**2)  # the wall's cells the map missed
    assert m["false_free_share"] == pytest.approx(4 / int((est == FREE).sum()))
    r = m["routes"]
    assert r["legs"] == 2  # s9 is not in the map
    # s0 -> s1 goes through the gap; s1 -> s2 ends on a cell the map does not know
    assert r["planned"] == 1 and r["compared"] == 1
    assert r["length_over_gt_median"] == pytest.approx(1.0, abs=0.05)
    # and it cuts the corner through a cell the map missed: a collision the GT shows
    assert r["collision_free"] == 0 and r["collision_free_whole"] == 0
    assert r["collisions"][0]["xy"][0] == pytest.approx(1.525)


def test_a_detour_the_map_forces_is_longer_than_the_gt_route():
    gt = np.zeros((40, 60), np.uint8)
    gt_occ = {"grid": gt, "origin": np.zeros(2), "resolution": RES}
    est = np.zeros_like(gt)
    est[5:40, 28:32] = OCCUPIED  # an obstacle only the map sees, between the two captures
    drive = {"grid": est, "origin": np.zeros(2), "resolution": RES}
    views = {"a/left": _pose(0.5, 1.5), "b/left": _pose(2.5, 1.5)}
    r = traversable_metrics(drive, gt_occ, {"tours": {"r0": ["a/left", "b/left"]}}, views)["routes"]
    assert r["planned"] == 1 and r["collision_free"] == 1
    assert r["length_over_gt_median"] > 1.2  # round the obstacle's end: 2.8 m or more for 2 m
