"""Objects cut from a map, distances with their uncertainty, and their scoring."""

import numpy as np
import pytest

from pipeline import config as config_mod
from pipeline.evaluate.measure import object_metrics
from pipeline.measure import find_objects
from pipeline.vision.measuring import depth_sigma, distance_with_sigma, pixel_points

PARAMS = config_mod.from_dict({"run": "m"}).measure


def _box_faces(center, size, yaw, step=0.01, seen=("front", "left", "right", "top")):
    """Points on a box's faces (a piece of furniture), in the world."""
    w, d, h = size
    u = np.arange(-w / 2, w / 2 + 1e-9, step)
    v = np.arange(-d / 2, d / 2 + 1e-9, step)
    z = np.arange(0.0, h + 1e-9, step)
    faces = {
        "front": [(a, -d / 2, c) for a in u for c in z],
        "left": [(-w / 2, b, c) for b in v for c in z],
        "right": [(w / 2, b, c) for b in v for c in z],
        "top": [(a, b, h) for a in u for b in v],
    }
    local = np.array([p for f in seen for p in faces[f]])
    rot = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
    return np.column_stack([local[:, :2] @ rot.T + center, local[:, 2]])


def _wall(x0, x1, y, height=2.5, step=0.02):
    xs, zs = np.meshgrid(np.arange(x0, x1, step), np.arange(0, height, step))
    return np.column_stack([xs.ravel(), np.full(xs.size, y), zs.ravel()])


def test_a_box_against_a_wall_is_found_and_measured():
    # a 0.6 x 0.4 x 0.5 m box 10 cm off a wall at y = 0, its back unseen, and a floor (a
    # box nearer the wall than measure.object_wall_clearance_m loses that strip)
    rng = np.random.default_rng(0)
    box = _box_faces(np.array([2.0, 0.3]), (0.6, 0.4, 0.5), np.pi)
    floor = np.column_stack([rng.uniform(0, 4, 20000), rng.uniform(0, 3, 20000), np.zeros(20000)])
    cloud = np.vstack([box, _wall(0, 4, 0.0), floor]) + rng.normal(0, 0.003, (1, 3))
    walls = np.array([[0.0, 0.0, 4.0, 0.0]])
    (obj,) = find_objects(cloud, walls, 0.0, 2.2, PARAMS)
    assert obj["center"] == pytest.approx([2.0, 0.3], abs=0.02)
    assert obj["size"] == pytest.approx([0.6, 0.4, 0.5], abs=0.02)
    # without the wall in the floor plan, the wall reaches the top: structure, not an object
    assert [o["size"][0] for o in find_objects(cloud, np.zeros((0, 4)), 0.0, 2.2, PARAMS)] == []


def test_objects_are_boxed_along_the_building_axis():
    yaw = np.radians(30.0)
    box = _box_faces(np.array([1.0, 1.0]), (0.8, 0.3, 0.4), yaw)
    (obj,) = find_objects(box, np.zeros((0, 4)), 30.0, 2.2, PARAMS)
    assert obj["size"] == pytest.approx([0.8, 0.3, 0.4], abs=0.02)
    # boxed along another axis, the same box is wider than it is
    (skew,) = find_objects(box, np.zeros((0, 4)), 0.0, 2.2, PARAMS)
    assert skew["size"][0] > 0.8


def test_the_stated_std_of_a_distance_is_its_spread_under_depth_noise():
    rng = np.random.default_rng(1)
    K = np.array([[500.0, 0, 320], [0, 500.0, 240], [0, 0, 1]])
    depth = np.full((480, 640), 3.0, np.float32)
    depth[:, 400:] = 5.0
    uv = np.array([[100.0, 200.0], [500.0, 300.0]])
    p = pixel_points(depth, K, uv)
    assert p[0] == pytest.approx([-1.32, -0.24, 3.0], abs=1e-9)  # (u - cx) Z / f, ...
    s = depth_sigma(p, np.eye(3), 500.0, 1.0, 0.25)  # a parallel pair: Z^2 sigma_d / (B f)
    assert s == pytest.approx(p[:, 2] ** 2 * 0.25 / 500.0)
    turned = np.array([[1.0, 0, 0], [0, np.cos(0.2), -np.sin(0.2)], [0, np.sin(0.2), np.cos(0.2)]])
    assert depth_sigma(p, turned, 500.0, 1.0, 0.25) == pytest.approx(
        p[:, 2] * (p @ turned[2]) * 0.25 / 500.0
    )
    d, sigma = distance_with_sigma(p[:1], p[1:], s[:1], s[1:])
    # the spread of the distance when each depth is off by its std along its ray
    z = p[:, 2] + rng.normal(0, 1, (20000, 2)) * s
    samples = np.linalg.norm(p[0] / 3.0 * z[:, :1] - p[1] / 5.0 * z[:, 1:], axis=1)
    assert sigma[0] == pytest.approx(samples.std(), rel=0.03)
    assert d[0] == pytest.approx(samples.mean(), abs=3 * samples.std() / np.sqrt(20000) + 1e-4)
    # no depth, or outside the image: NaN
    assert np.isnan(pixel_points(np.zeros((4, 4)), K, [[1, 1]])).all()
    assert np.isnan(pixel_points(depth, K, [[700, 10]])).all()


def test_a_piece_is_found_only_by_an_object_that_covers_it():
    furniture = [
        {"id": "f0", "kind": "box", "center": [1.0, 1.0], "size": [0.6, 0.4, 0.5], "yaw": 0.0},
        {"id": "f1", "kind": "desk", "center": [3.0, 1.0], "size": [1.6, 0.7, 0.75], "yaw": 1.5708},
    ]

    def obj(i, center, w, d, h):
        cx, cy = center
        corners = [[cx - w / 2, cy - d / 2], [cx + w / 2, cy - d / 2]]
        corners += [[cx + w / 2, cy + d / 2], [cx - w / 2, cy + d / 2]]
        return {"id": i, "center": center, "size": [w, d, h], "yaw": 0.0, "footprint": corners}

    found = {
        "objects": [
            obj("o0", [1.01, 1.0], 0.58, 0.41, 0.48),  # the box
            obj("o1", [3.0, 1.6], 0.15, 0.15, 0.7),  # one leg of the desk: not the desk
            obj("o2", [3.0, 1.0], 0.7, 1.58, 0.74),  # the desk, turned to the axes
        ]
    }
    m = object_metrics(found, furniture)
    assert m["num_found"] == 2 and m["found_share"] == 1.0 and m["unmatched_objects"] == 1
    errors = {r["piece"]: r["size_error_m"] for r in m["matches"]}
    assert errors["f0"] == pytest.approx([-0.02, 0.01, -0.02])
    assert errors["f1"] == pytest.approx([0.0, -0.02, -0.01], abs=1e-3)
    m = object_metrics({"objects": found["objects"][1:2]}, furniture)
    assert m["found_share"] == 0.0 and m["missed"] == ["f0", "f1"]
