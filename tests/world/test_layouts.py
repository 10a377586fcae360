"""The building's layouts (world.layout): corridor, branched and hall."""

import dataclasses

import numpy as np
import pytest
from scipy import ndimage
from shapely.geometry import Point, Polygon

from pipeline import config as config_mod
from pipeline.io import space_doors, space_kind
from pipeline.plan.auction_plan import DOORWAY_OFFSET, doorway_point, room_openings
from pipeline.world import groundtruth
from pipeline.world.geometry import build_parts
from pipeline.world.layout import HALL_WIDTH_CORRIDORS, _door_zones, clutter_clearance, generate
from tests.world.raycast import front_face_hits


def _layout(name, n, seed, **changes):
    base = config_mod.load(config_mod.REPO_ROOT / "configs" / "default.yaml").world
    wcfg = dataclasses.replace(base, layout=name, num_rooms=n, seed=seed, **changes)
    return wcfg, generate(wcfg, np.random.default_rng(seed))


CASES = [
    ("branched", 3, 1, 0.1),
    ("branched", 5, 2, 0.3),
    ("branched", 9, 3, 0.15),
    ("hall", 3, 4, 0.1),
    ("hall", 6, 5, 0.3),
    ("corridor", 4, 6, 0.2),
]


@pytest.mark.parametrize("name, n, seed, wall", CASES)
def test_every_room_opens_onto_the_space_beyond_a_wall_thick_door(name, n, seed, wall):
    wcfg, layout = _layout(name, n, seed, wall_thickness=(wall, wall))
    t = layout.wall_thickness
    spaces = {s.id: s for s in layout.all_rooms}
    assert len(layout.rooms) == n and layout.corridor.kind == (
        "hall" if name == "hall" else "corridor"
    )
    assert layout.free.geom_type == "Polygon"  # all one building
    for room in layout.rooms:
        assert room.doors
        for d in room.doors:
            r = d.rect
            deep, wide = (r.y1 - r.y0, r.x1 - r.x0) if d.across_y else (r.x1 - r.x0, r.y1 - r.y0)
            assert deep == pytest.approx(t) and wide == pytest.approx(wcfg.door_width)
            # the opening joins its room and the space beyond, the way its normal points
            mid = np.array(r.polygon.centroid.coords[0])
            for space, sign in ((d.room, -1), (d.into, 1)):
                probe = mid + sign * np.array(d.normal) * (t / 2 + 0.05)
                assert spaces[space].rect.polygon.contains(Point(probe)), (d, space)
    # spaces stand a wall apart (only corridors meet corridors)
    everything = layout.all_rooms
    for i, a in enumerate(everything):
        for b in everything[i + 1 :]:
            if a.kind == b.kind == "corridor":
                continue
            assert a.rect.polygon.distance(b.rect.polygon) >= t - 1e-9, (a.id, b.id)
    # every wall face runs along the free space's boundary, its holes included
    boundary = layout.free.boundary
    assert sum(f.length for f in layout.walls) == pytest.approx(boundary.length)
    assert {f.height for f in layout.walls} == {layout.ceiling_height, layout.door_height}
    # the robots start free, and the free floor is one piece
    grid, origin = groundtruth.occupancy(layout, wcfg.occupancy_resolution, wcfg.robot_radius)
    for x, y in layout.entrance.starts:
        i, j = ((np.array([x, y]) - origin) / wcfg.occupancy_resolution).astype(int)
        assert grid[j, i] == 0


@pytest.mark.parametrize("name, n, seed, wall", [c for c in CASES if c[0] != "corridor"])
def test_the_mesh_is_closed_and_faces_the_free_space(name, n, seed, wall):
    """Rays from the free floor hit only front faces (Mitsuba's diffuse is one-sided)."""
    wcfg, layout = _layout(name, n, seed, wall_thickness=(wall, wall))
    vs, fs, base = [], [], 0
    for v, _, f in build_parts(layout, 1.0, np.random.default_rng(0)).arrays().values():
        vs.append(v)
        fs.append(f + base)
        base += len(v)
    grid, origin = groundtruth.occupancy(layout, wcfg.occupancy_resolution, wcfg.robot_radius)
    closed, front = front_face_hits(
        np.concatenate(vs), np.concatenate(fs), grid, origin, wcfg.occupancy_resolution, 60
    )
    assert closed and front > 0.999


def test_branched_side_corridors_run_off_the_main_one_and_some_rooms_have_two_doors():
    two_doors = 0
    for seed in range(5):
        _, layout = _layout("branched", 6, seed)
        main, *sides = layout.corridors
        assert sides
        for c in sides:  # north off the main corridor, at right angles to it
            assert c.rect.y0 == pytest.approx(main.rect.y1)
            assert main.rect.x0 < c.rect.x0 < c.rect.x1 < main.rect.x1
            assert c.rect.y1 - c.rect.y0 > c.rect.x1 - c.rect.x0
        onto = {d.into for d in layout.doors}
        assert main.id in onto and all(c.id in onto for c in sides)
        two_doors += sum(len(r.doors) == 2 for r in layout.rooms)
        # the floor plan's spaces: each room, and the corridors as one (no wall between)
        gt = groundtruth.floorplan(layout)
        assert [r["id"] for r in gt["rooms"]] == [*(r.id for r in layout.rooms), "corridor"]
        joined = Polygon(gt["rooms"][-1]["polygon"])
        assert joined.area == pytest.approx(sum(c.rect.polygon.area for c in layout.corridors))
    assert two_doors > 0


def test_a_hall_is_wide_with_furniture_standing_free_and_doors_between_areas():
    between = 0
    for seed in range(4):
        wcfg, layout = _layout("hall", 5, seed)
        hall = layout.corridor
        assert hall.rect.y1 - hall.rect.y0 >= HALL_WIDTH_CORRIDORS * wcfg.corridor_width
        free_standing = [f for f in layout.furniture if f.room == hall.id]
        assert free_standing
        assert any(abs(np.sin(2 * f.yaw)) > 0.1 for f in free_standing)  # any way round
        gap = clutter_clearance(wcfg)
        zones = _door_zones(layout, hall.id)
        for f in free_standing:
            fp = f.footprint()
            assert hall.rect.polygon.buffer(-gap + 1e-6).contains(fp)
            assert not any(fp.intersects(z) for z in zones)
            assert not fp.intersects(layout.entrance.rect.polygon)
            others = [o.footprint() for o in free_standing if o is not f]
            assert all(fp.distance(o) >= gap - 1e-9 for o in others)
        between += sum(d.into != hall.id for d in layout.doors)
        # the free-standing pieces cut no floor off: as many free parts as without them
        res, radius = wcfg.occupancy_resolution, wcfg.robot_radius
        bare = dataclasses.replace(
            layout, furniture=[f for f in layout.furniture if f.room != hall.id]
        )
        parts = [
            ndimage.label(g == 0, structure=np.ones((3, 3)))[1]
            for g in (groundtruth.occupancy(x, res, radius)[0] for x in (bare, layout))
        ]
        assert parts[1] == parts[0]
    assert between > 0


def test_world_json_records_the_layout_kinds_and_every_door():
    cfg = config_mod.from_dict({"run": "t", "world": {"layout": "branched", "num_rooms": 5}})
    layout = generate(cfg.world, np.random.default_rng(cfg.world.seed))
    record = groundtruth.world_record(layout, cfg, {}, 0)
    assert record["layout"] == "branched"
    spaces = {s["id"]: s for s in record["rooms"]}
    assert {space_kind(s) for s in spaces.values()} == {"room", "corridor"}
    for room in layout.rooms:
        doors = space_doors(spaces[room.id])
        assert [d["rect"] for d in doors] == [d.rect.as_list() for d in room.doors]
        assert spaces[room.id]["door"] == room.doors[0].rect.as_list()
        # a robot looks into a room from the space its first door opens onto
        x, y = doorway_point(spaces[room.id])
        beyond = next(s for s in layout.all_rooms if s.id == room.doors[0].into)
        assert beyond.rect.polygon.contains(Point(x, y))
        assert room.doors[0].rect.polygon.distance(Point(x, y)) == pytest.approx(DOORWAY_OFFSET)
    # a record from before rooms had several doors: its one door, onto the corridor
    old = {k: v for k, v in spaces["room0"].items() if k not in ("doors", "kind")}
    corridor_room = {"id": "r", "rect": [0, 2.15, 4, 6], "door": [1, 2.0, 2, 2.15]}
    assert space_doors(corridor_room) == [
        {"rect": [1, 2.0, 2, 2.15], "into": "corridor", "normal": [0, -1]}
    ]
    assert space_kind(old) == "room" and space_kind({"id": "corridor"}) == "corridor"


def test_an_unknown_layout_is_a_config_error():
    with pytest.raises(config_mod.ConfigError, match="world.layout"):
        config_mod.from_dict({"run": "t", "world": {"layout": "maze"}})


def test_the_corridor_layout_is_the_building_from_before_layouts():
    """The default mission's building, as the generator drew it before layouts existed
    (world.json of commit af3824b): no layout key means corridor."""
    cfg = config_mod.load(config_mod.REPO_ROOT / "configs" / "default.yaml")
    assert cfg.world.layout == "corridor"
    stream = np.random.SeedSequence(cfg.world.seed).spawn(3)[0]  # the world stage's
    layout = generate(cfg.world, np.random.default_rng(stream))
    room0 = layout.rooms[0]
    assert room0.rect.as_list() == [0.0, 2.15, 5.074, 6.681]
    assert room0.door.as_list() == pytest.approx([3.624, 2.0, 4.624, 2.15])
    assert layout.corridor.rect.as_list() == [0.0, 0.0, 10.673, 2.0]
    assert (len(layout.furniture), len(layout.posters), len(layout.lights)) == (17, 23, 11)
    assert [len(r.doors) for r in layout.rooms] == [1, 1, 1, 1]


def test_a_hidden_area_is_entered_through_its_own_doors_and_its_neighbours():
    cfg = config_mod.from_dict({"run": "t", "world": {"layout": "hall", "num_rooms": 6}})
    between = []
    for seed in range(6):
        wcfg = dataclasses.replace(cfg.world, seed=seed)
        layout = generate(wcfg, np.random.default_rng(seed))
        record = groundtruth.world_record(layout, dataclasses.replace(cfg, world=wcfg), {}, 0)
        openings = room_openings(record, 0.0)
        for d in layout.doors:
            for space in (d.room, d.into):
                assert any(np.allclose(o, d.rect.as_list()) for o in openings[space])
            between += [d] if d.into != layout.corridor.id else []
    assert between  # some area was entered through its neighbour


@pytest.mark.parametrize("rooms, width", [(11, (1.4, 1.45)), (6, (1.4, 1.4))])
def test_rooms_just_wide_enough_for_a_door_generate(rooms, width):
    """A room exactly a door and 0.2 m either side wide: the door's range may round empty."""
    for name in ("corridor", "branched", "hall"):
        for seed in range(4):
            _, layout = _layout(name, rooms, seed, room_width=width, room_depth=(1.4, 1.6))
            assert len(layout.rooms) == rooms


def test_a_branched_room_must_fit_a_door_along_its_depth():
    with pytest.raises(config_mod.ConfigError, match="world.room_depth"):
        config_mod.from_dict(
            {"run": "t", "world": {"layout": "branched", "room_depth": [1.0, 1.2]}}
        )
