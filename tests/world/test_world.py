"""The world stage: determinism, mesh orientation, ground-truth records, occupancy."""

import dataclasses
import hashlib

import numpy as np
import pytest
import shapely
from scipy import ndimage
from shapely.geometry import Polygon

from pipeline import config as config_mod
from pipeline import world
from pipeline.io import read_json, read_ply_mesh
from pipeline.world import groundtruth
from pipeline.world.layout import (
    CLUTTER,
    FURNITURE,
    _door_zones,
    clutter_clearance,
    draw_dimensions,
    generate,
)
from tests.world.raycast import front_face_hits


def _digest(root):
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


def test_same_seed_gives_byte_identical_outputs(tmp_path, monkeypatch, tiny_cfg):
    digests = []
    for name in ("a", "b"):
        (tmp_path / name).mkdir()
        monkeypatch.chdir(tmp_path / name)
        world.run(tiny_cfg)
        digests.append(_digest(tmp_path / name / tiny_cfg.world_dir))
    assert digests[0] == digests[1]
    assert {"world.json", "mesh.ply", "floorplan_gt.json", "occupancy.npz", "preview.png"} <= set(
        digests[0]
    )


def test_another_seed_gives_another_building(tiny_cfg):
    a = generate(tiny_cfg.world, np.random.default_rng(1))
    b = generate(dataclasses.replace(tiny_cfg.world, seed=2), np.random.default_rng(2))
    assert [f.center for f in a.furniture] != [f.center for f in b.furniture]


@pytest.fixture(scope="module")
def default_layout():
    cfg = config_mod.load(config_mod.REPO_ROOT / "configs" / "default.yaml")
    return cfg, generate(cfg.world, np.random.default_rng(cfg.world.seed))


def test_layout_has_rooms_corridor_doors_and_walls_with_thickness(default_layout):
    cfg, layout = default_layout
    assert len(layout.rooms) == 4
    assert layout.free.geom_type == "Polygon"  # every room reachable through its door
    t = layout.wall_thickness
    assert t == cfg.world.wall_thickness[0]  # a range of one value
    for room in layout.rooms:
        gap = room.rect.polygon.distance(layout.corridor.rect.polygon)
        assert gap == pytest.approx(t)
        assert room.door.polygon.intersects(room.rect.polygon) and room.door.polygon.intersects(
            layout.corridor.rect.polygon
        )
    rooms = [r.rect.polygon for r in layout.rooms]
    for i in range(len(rooms)):
        for j in range(i + 1, len(rooms)):
            assert rooms[i].distance(rooms[j]) >= t - 1e-9


def test_dimensions_are_drawn_from_their_ranges_in_a_stream_of_their_own(tiny_cfg):
    ranges = dict(ceiling_height=(2.4, 4.0), door_height=(2.0, 2.3), wall_thickness=(0.1, 0.3))
    wide = dataclasses.replace(tiny_cfg.world, **ranges)
    drawn = {draw_dimensions(dataclasses.replace(wide, seed=s)) for s in range(6)}
    assert len(drawn) == 6  # another seed, other dimensions
    for d in drawn:
        for key, (lo, hi) in ranges.items():
            assert lo <= getattr(d, key) <= hi
    # the dimensions' draws leave the rest of the building alone: the same furniture
    # as with the default dimensions
    a = generate(tiny_cfg.world, np.random.default_rng(1))
    b = generate(dataclasses.replace(wide, wall_thickness=(0.15, 0.15)), np.random.default_rng(1))
    assert [f.center for f in a.furniture] == [f.center for f in b.furniture]
    assert b.ceiling_height != a.ceiling_height
    assert {w.height for w in b.walls} == {b.ceiling_height, b.door_height}
    assert all(li.center[2] == pytest.approx(b.ceiling_height - 0.005) for li in b.lights)


def test_clutter_stands_anywhere_on_the_floor_clear_of_doors_and_furniture(default_layout):
    cfg, plain = default_layout
    wcfg = dataclasses.replace(cfg.world, clutter_per_room=(3, 5))
    layout = generate(wcfg, np.random.default_rng(cfg.world.seed))
    furniture = [f for f in layout.furniture if f.kind in FURNITURE]
    clutter = [f for f in layout.furniture if f.kind in CLUTTER]
    assert [f.center for f in furniture] == [f.center for f in plain.furniture]
    assert len({f.id for f in layout.furniture}) == len(layout.furniture)
    rooms = {r.id: r for r in layout.rooms}
    per_room = {r: sum(f.room == r for f in clutter) for r in rooms}
    assert all(3 <= n <= 5 for n in per_room.values()), per_room
    assert len({round(f.yaw, 2) for f in clutter}) > 4  # any way round, not squared to walls
    gap = clutter_clearance(wcfg)
    assert gap >= 2 * wcfg.robot_radius + wcfg.occupancy_resolution
    for f in clutter:
        fp, room = f.footprint(), rooms[f.room]
        assert room.rect.polygon.buffer(-gap + 1e-6).contains(fp)
        assert not any(fp.intersects(z) for z in _door_zones(layout, room.id))
        others = [o.footprint() for o in layout.furniture if o is not f and o.room == f.room]
        assert min(fp.distance(o) for o in others) >= gap - 1e-9
    res, radius = wcfg.occupancy_resolution, wcfg.robot_radius
    grid, origin = groundtruth.occupancy(layout, res, radius)
    for f in clutter:  # an obstacle to the robots
        i, j = ((np.array(f.center) - origin) / res).astype(int)
        assert grid[j, i] == 1
    # and no part of the floor the robots could reach before is cut off by it
    before, _ = groundtruth.occupancy(plain, res, radius)
    parts = [ndimage.label(g == 0, structure=np.ones((3, 3)))[1] for g in (before, grid)]
    assert parts[1] == parts[0]


def test_furniture_stays_in_its_room_and_off_the_doors(default_layout):
    _, layout = default_layout
    assert len(layout.furniture) >= 4
    rooms = {r.id: r for r in layout.rooms}
    for f in layout.furniture:
        room = rooms[f.room]
        fp = f.footprint()
        assert room.rect.polygon.buffer(1e-6).contains(fp)
        for door in room.doors:
            door_mid = door.rect.polygon.centroid
            assert fp.distance(door_mid) > 1.0
    for i, a in enumerate(layout.furniture):
        for b in layout.furniture[i + 1 :]:
            assert not a.footprint().intersects(b.footprint())


def test_mesh_faces_point_at_the_free_space(tiny_run, tiny_cfg):
    """Rays cast from inside the building hit only front faces (Mitsuba's diffuse is one-sided)."""
    v, f = read_ply_mesh(tiny_run / tiny_cfg.world_dir / "mesh.ply")
    with np.load(tiny_run / tiny_cfg.world_dir / "occupancy.npz") as occ:
        grid, origin, res = occ["grid"], occ["origin"], float(occ["resolution"])
    closed, front = front_face_hits(v, f, grid, origin, res)
    assert closed  # every ray hits a surface
    assert front > 0.999


def test_floorplan_gt_walls_are_the_faces_bounding_the_rooms(tiny_run, tiny_cfg):
    plan = read_json(tiny_run / tiny_cfg.world_dir / "floorplan_gt.json")
    assert set(plan) >= {"schema", "walls", "doors", "rooms"}
    walls = shapely.MultiLineString([[(x1, y1), (x2, y2)] for x1, y1, x2, y2 in plan["walls"]])
    free = shapely.union_all([Polygon(r["polygon"]) for r in plan["rooms"]])
    # every room edge is covered by wall faces, except where doors open
    doors = shapely.MultiLineString([[(x1, y1), (x2, y2)] for x1, y1, x2, y2 in plan["doors"]])
    uncovered = free.boundary.difference(walls.buffer(1e-6))
    assert uncovered.length <= doors.length * 2 + 1e-6
    assert {r["id"] for r in plan["rooms"]} == {"room0", "room1", "corridor"}


def test_occupancy_is_inflated_by_the_robot_radius(tiny_run, tiny_cfg):
    with np.load(tiny_run / tiny_cfg.world_dir / "occupancy.npz") as occ:
        grid, origin, res = occ["grid"], occ["origin"], float(occ["resolution"])
    plan = read_json(tiny_run / tiny_cfg.world_dir / "floorplan_gt.json")
    walls = shapely.MultiLineString([[(x1, y1), (x2, y2)] for x1, y1, x2, y2 in plan["walls"]])
    iy, ix = np.nonzero(grid == 0)
    centres = np.stack([origin[0] + (ix + 0.5) * res, origin[1] + (iy + 0.5) * res], 1)
    d = shapely.distance(walls, shapely.points(centres))
    assert d.min() >= tiny_cfg.world.robot_radius - 1e-6
    assert grid.dtype == np.uint8 and set(np.unique(grid)) == {0, 1}
    assert (grid == 0).sum() * res * res > 10.0  # room to move
