"""Station generation: visibility, convergent viewpoints, greedy wall coverage."""

import math

import numpy as np
import pytest

from pipeline.plan import stations as st

# A 6 m x 4 m room, free side on the left of each face (counter-clockwise).
ROOM = np.array([[0, 0, 6, 0], [6, 0, 6, 4], [6, 4, 0, 4], [0, 4, 0, 0]], dtype=float)


def _free(xy):
    xy = np.atleast_2d(xy)
    return (xy[:, 0] > 0.3) & (xy[:, 0] < 5.7) & (xy[:, 1] > 0.3) & (xy[:, 1] < 3.7)


def test_wall_samples_cover_the_wall_length_with_inward_normals():
    pts, nrm, lens = st.wall_samples(ROOM, 0.25)
    assert lens.sum() == pytest.approx(20.0)
    inside = pts + 0.1 * nrm
    assert ((inside > 0) & (inside < [6, 4])).all()


def test_visibility_respects_field_of_view_range_and_occlusion():
    pts = np.array([[3.0, 4.0], [0.0, 2.0], [3.0, 0.0]])
    nrm = np.array([[0, -1.0], [1.0, 0], [0, 1.0]])
    cam = np.array([[3.0, 2.0, math.pi / 2]])  # looking +y at the north wall
    vis = st.visible(cam, pts, nrm, ROOM, math.radians(60), 0.5, 8.0)
    assert vis.tolist() == [[True, False, False]]  # the others are behind or beside it
    blocker = np.vstack([ROOM, [[2.0, 3.0, 4.0, 3.0]]])  # a wall between camera and target
    assert not st.visible(cam, pts, nrm, blocker, math.radians(60), 0.5, 8.0)[0, 0]
    far = st.visible(cam, pts, nrm, ROOM, math.radians(60), 0.5, 1.5)
    assert not far[0, 0]  # 2 m away, beyond the range band


def test_candidates_are_side_by_side_and_converge_on_the_target():
    pts, nrm, _ = st.wall_samples(ROOM, 0.25)
    cands = st.candidates(
        np.array([[3.0, 1.5]]), _free, ROOM, pts, nrm, 1.0, 4, math.radians(60), 1.0, 8.0
    )
    assert cands
    for c in cands:
        (xl, yl, al), (xr, yr, _) = c.left, c.right
        assert math.hypot(xr - xl, yr - yl) == pytest.approx(1.0)
        for x, y, a in (c.left, c.right):  # each camera points at the target
            bearing = math.atan2(c.target[1] - y, c.target[0] - x)
            assert abs((bearing - a + math.pi) % (2 * math.pi) - math.pi) < 1e-9
        # the right viewpoint is on the right of the left camera
        heading = np.array([math.cos(al), math.sin(al)])
        rel = np.array([xr - xl, yr - yl])
        assert heading[0] * rel[1] - heading[1] * rel[0] < 0
        assert len(c.seen) > 0


def test_greedy_cover_reaches_the_target_fraction_with_few_stations():
    pts, nrm, lens = st.wall_samples(ROOM, 0.25)
    grid = np.stack(np.meshgrid(np.arange(0.5, 6, 0.5), np.arange(0.5, 4, 0.5)), -1).reshape(-1, 2)
    cands = st.candidates(grid, _free, ROOM, pts, nrm, 1.0, 8, math.radians(60), 1.0, 8.0)
    chosen, frac = st.greedy_cover(cands, lens, 0.9, 20)
    assert frac >= 0.9
    assert 2 <= len(chosen) <= 8
    seen = np.zeros(len(lens), bool)
    for c in chosen:
        seen[c.seen] = True
    assert seen @ lens / lens.sum() == pytest.approx(frac)
