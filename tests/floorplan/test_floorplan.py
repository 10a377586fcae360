"""Floor plan from a map: walls, doors and rooms of synthetic rooms, and the metrics."""

import dataclasses
import math

import numpy as np
import pytest

from pipeline import config as config_mod
from pipeline.evaluate.floorplan import door_metrics, height_metrics, room_metrics, wall_metrics
from pipeline.floorplan import extract, plan_svg
from pipeline.floorplan.heights import map_heights
from pipeline.world import groundtruth
from pipeline.world.geometry import build_parts
from pipeline.world.layout import generate

PARAMS = config_mod.from_dict({"run": "t"}).floorplan
CEILING = 2.8


def _wall(rng, a, b, normal, z=(0.0, CEILING), density=400, skip=None):
    """Points (and their normals) on the vertical rectangle over segment a-b, heights ``z``."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    length = np.linalg.norm(b - a)
    n = int(density * length * (z[1] - z[0]))
    t = rng.uniform(0, 1, n)
    h = rng.uniform(*z, n)
    xy = a + t[:, None] * (b - a)
    keep = np.ones(n, bool)
    if skip is not None:  # (t0, t1, z_top): a hole, e.g. a door
        s = t * length
        keep = ~((s > skip[0]) & (s < skip[1]) & (h < skip[2]))
    pts = np.c_[xy, h][keep]
    pts[:, :2] += rng.normal(0, 0.01, (len(pts), 2))  # stereo noise
    nrm = np.tile([*normal, 0.0], (len(pts), 1))
    return pts, nrm


def _room(rng, angle=0.0):
    """A 5 x 4 m room, a 1 m door (2.1 m high) in its south wall with a wall 3 m beyond it,
    and a 1.9 m shelf standing 0.35 m in front of its north wall. Returns map and GT."""
    parts = [
        _wall(rng, (0, 0), (5, 0), (0, 1), skip=(2.0, 3.0, 2.1)),  # south, with the door
        _wall(rng, (5, 0), (5, 4), (-1, 0)),
        _wall(rng, (5, 4), (0, 4), (0, -1)),
        _wall(rng, (0, 4), (0, 0), (1, 0)),
        _wall(rng, (1.8, -3.0), (3.2, -3.0), (0, 1), z=(0.0, 2.1)),  # seen through the door
        _wall(rng, (1.0, 3.65), (2.5, 3.65), (0, -1), z=(0.0, 1.9)),  # the shelf's front
    ]
    pts = np.concatenate([p for p, _ in parts])
    nrm = np.concatenate([n for _, n in parts])
    c, s = math.cos(angle), math.sin(angle)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    gt_walls = [[0, 0, 2, 0], [3, 0, 5, 0], [5, 0, 5, 4], [5, 4, 0, 4], [0, 4, 0, 0]]
    gt = {
        "walls": [_rot(w, R) for w in gt_walls],
        "doors": [_rot([2, 0, 3, 0], R)],
        "rooms": [
            {
                "id": "room0",
                "polygon": [
                    (R[:2, :2] @ p).tolist()
                    for p in np.array([[0, 0], [5, 0], [5, 4], [0, 4]], float)
                ],
            }
        ],
    }
    return pts @ R.T, nrm @ R.T, gt


def _rot(seg, R):
    a = R[:2, :2] @ np.array(seg[:2], float)
    b = R[:2, :2] @ np.array(seg[2:], float)
    return [*a.tolist(), *b.tolist()]


@pytest.mark.parametrize("angle_deg", [0.0, 20.0])
def test_a_room_with_a_door_and_a_shelf(angle_deg):
    pts, nrm, gt = _room(np.random.default_rng(0), math.radians(angle_deg))
    plan = extract(pts, nrm, PARAMS)
    assert plan["status"] == "ok"
    assert plan["dominant_angle_deg"] == pytest.approx(angle_deg, abs=0.3)
    walls = wall_metrics(plan["walls"], gt["walls"])
    f1 = {r["tolerance_m"]: r["f1"] for r in walls["tolerances"]}
    assert f1[0.05] > 0.95  # the shelf is not a wall, the doorway is not a wall
    doors = door_metrics(plan["doors"], gt["doors"])
    assert doors["correct"] == 1 and doors["precision"] == 1.0
    rooms = room_metrics(plan["rooms"], gt["rooms"])
    assert rooms["num_estimated"] == 1 and rooms["mean_iou"] > 0.95
    svg = plan_svg({**plan})
    assert svg.startswith("<svg") and svg.count("<line") == len(plan["walls"]) + len(plan["doors"])


def test_a_map_without_walls_in_the_band_fails_with_the_reason():
    rng = np.random.default_rng(1)
    pts, nrm = _wall(rng, (0, 0), (4, 0), (0, 1), z=(0.0, 1.0))  # nothing above 1 m
    plan = extract(pts, nrm, PARAMS)
    assert plan["status"] == "failed" and "shows no ceiling" in plan["reason"]
    given = dataclasses.replace(PARAMS, band_m=(2.15, 2.6), door_band_m=(0.3, 2.0))
    plan = extract(pts, nrm, given)
    assert plan["status"] == "failed" and "wall band [2.15, 2.6]" in plan["reason"]


def test_the_ceiling_is_the_cluster_the_walls_stop_under():
    """Lintels outnumbering a tall ceiling seen from far below, and depth noise piling a
    hump of points above a ceiling: neither is taken for it."""
    rng = np.random.default_rng(5)

    def horizontal(z):
        return np.c_[np.zeros((len(z), 2)), z], np.tile([0.0, 0.0, -1.0], (len(z), 1))

    def walls(top, n=5000):
        z = rng.uniform(0.0, top, n)
        return np.c_[np.zeros((n, 2)), z], np.tile([1.0, 0.0, 0.0], (n, 1))

    parts = [horizontal(rng.normal(2.1, 0.005, 300)), horizontal(rng.normal(4.0, 0.03, 250))]
    parts.append(walls(4.0))
    pts, nrm = (np.concatenate(x) for x in zip(*parts, strict=True))
    h = map_heights(pts, nrm)
    assert h["ceiling_m"] == pytest.approx(4.0, abs=0.02)
    assert h["door_top_m"] == pytest.approx(2.1, abs=0.01)
    parts = [horizontal(rng.normal(2.8, 0.01, 2000)), horizontal(rng.normal(2.9, 0.01, 700))]
    parts.append(walls(2.8))
    pts, nrm = (np.concatenate(x) for x in zip(*parts, strict=True))
    assert map_heights(pts, nrm)["ceiling_m"] == pytest.approx(2.8, abs=0.01)


def test_the_heights_are_scored_against_the_world():
    est = {"ceiling_m": 2.79, "door_top_m": None, "ceiling_source": "wall tops"}
    m = height_metrics(est, {"ceiling_height": 2.8, "door_height": 2.1})
    assert m["ceiling_error_m"] == pytest.approx(-0.01) and m["door_top_error_m"] is None
    assert m["door_top_gt_m"] == 2.1 and m["ceiling_source"] == "wall tops"
    assert height_metrics(None, {"ceiling_height": 2.8, "door_height": 2.1})["ceiling_m"] is None


def _mesh_map(layout, rng, density=300.0):
    """A building's surfaces sampled as a map: points and normals (at the free space)."""
    pts, nrm = [], []
    for name, (v, _, f) in build_parts(layout, 1.0, rng).arrays().items():
        if name == "light":
            continue
        tri = v[f]
        cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        area = 0.5 * np.linalg.norm(cross, axis=1)
        idx = np.repeat(np.arange(len(f)), rng.poisson(area * density))
        r1, r2 = np.sqrt(rng.random(len(idx))), rng.random(len(idx))
        t = tri[idx]
        pts.append((1 - r1)[:, None] * t[:, 0] + (r1 * (1 - r2))[:, None] * t[:, 1])
        pts[-1] += (r1 * r2)[:, None] * t[:, 2]
        nrm.append(cross[idx] / (2 * area[idx])[:, None])
    pts = np.concatenate(pts)
    pts += rng.normal(0, 0.01, pts.shape)  # stereo noise
    return pts, np.concatenate(nrm)


@pytest.mark.parametrize(
    "ceiling, door, wall", [(2.4, 2.0, 0.1), (2.8, 2.1, 0.15), (3.5, 2.35, 0.3), (4.0, 2.2, 0.2)]
)
def test_the_bands_follow_the_buildings_heights(ceiling, door, wall):
    """Buildings of other heights, their surfaces sampled as the map: the ceiling and
    door tops are read from it, and the plan's walls and rooms come out right."""
    base = config_mod.load(config_mod.REPO_ROOT / "configs" / "default.yaml").world
    wcfg = dataclasses.replace(
        base, ceiling_height=(ceiling,) * 2, door_height=(door,) * 2, wall_thickness=(wall,) * 2
    )
    layout = generate(wcfg, np.random.default_rng(3))
    pts, nrm = _mesh_map(layout, np.random.default_rng(4))
    plan = extract(pts, nrm, PARAMS)
    assert plan["status"] == "ok", plan["reason"]
    h = plan["heights"]
    assert h["ceiling_source"] == "ceiling points"
    assert h["ceiling_m"] == pytest.approx(ceiling, abs=0.02)
    assert h["door_top_m"] == pytest.approx(door, abs=0.02)
    assert door < plan["band_m"][0] < plan["band_m"][1] < ceiling
    assert plan["door_band_m"][1] < door
    gt = groundtruth.floorplan(layout)
    walls = wall_metrics(plan["walls"], gt["walls"])
    f1 = next(r["f1"] for r in walls["tolerances"] if r["tolerance_m"] == 0.10)
    assert f1 > 0.9
    rooms = room_metrics(plan["rooms"], gt["rooms"])
    assert rooms["num_estimated"] == rooms["num_gt"] and rooms["mean_iou"] > 0.85
    doors = door_metrics(plan["doors"], gt["doors"])
    assert doors["correct"] == doors["num_gt"] == len(layout.rooms)


@pytest.mark.parametrize(
    "layout_name, rooms, ceiling, door, wall, seed",
    [
        ("branched", 4, 2.8, 2.1, 0.15, 3),
        ("branched", 6, 2.4, 2.0, 0.1, 5),
        ("hall", 5, 3.5, 2.35, 0.3, 7),
        ("hall", 4, 2.8, 2.1, 0.15, 3),
        ("corridor", 4, 2.8, 2.1, 0.45, 3),
        ("branched", 4, 2.8, 2.1, 0.45, 3),
    ],
)
def test_the_plan_of_branched_and_hall_buildings(layout_name, rooms, ceiling, door, wall, seed):
    """Side corridors joining the main one, rooms with two doors, free-standing walls
    between neighbours' doors, the hall's furniture, walls thicker than the plan's
    0.3 m gap rule: the plan still finds every wall, room and door."""
    base = config_mod.load(config_mod.REPO_ROOT / "configs" / "default.yaml").world
    wcfg = dataclasses.replace(
        base,
        layout=layout_name,
        num_rooms=rooms,
        seed=seed,
        ceiling_height=(ceiling,) * 2,
        door_height=(door,) * 2,
        wall_thickness=(wall,) * 2,
    )
    layout = generate(wcfg, np.random.default_rng(seed))
    pts, nrm = _mesh_map(layout, np.random.default_rng(4))
    plan = extract(pts, nrm, PARAMS)
    assert plan["status"] == "ok", plan["reason"]
    gt = groundtruth.floorplan(layout)
    walls = wall_metrics(plan["walls"], gt["walls"])
    assert next(r["f1"] for r in walls["tolerances"] if r["tolerance_m"] == 0.10) > 0.95
    found = room_metrics(plan["rooms"], gt["rooms"])
    assert found["num_estimated"] == found["num_gt"] == rooms + 1
    assert min(r["iou"] for r in found["rooms"]) > 0.85
    doors = door_metrics(plan["doors"], gt["doors"])
    assert doors["correct"] == doors["num_gt"] == len(layout.doors) > rooms - 1


def test_wall_metrics_score_exact_shifted_and_missing_walls():
    gt = [[0, 0, 4, 0], [4, 0, 4, 3]]
    same = wall_metrics(gt, gt)
    assert all(r["f1"] == pytest.approx(1.0) for r in same["tolerances"])
    assert same["chamfer_m"] == pytest.approx(0.0, abs=1e-9)
    shifted = wall_metrics([[0, 0.15, 4, 0.15], [4.15, 0, 4.15, 3]], gt)
    f1 = {r["tolerance_m"]: r["f1"] for r in shifted["tolerances"]}
    assert f1[0.10] < 0.1 and f1[0.20] > 0.9
    half = wall_metrics([[0, 0, 4, 0]], gt)
    row = next(r for r in half["tolerances"] if r["tolerance_m"] == 0.10)
    assert row["precision"] == pytest.approx(1.0) and row["recall"] == pytest.approx(
        4 / 7, abs=0.02
    )


def test_room_and_door_metrics():
    square = [[0, 0], [4, 0], [4, 4], [0, 4]]
    half = [[0, 0], [2, 0], [2, 4], [0, 4]]
    r = room_metrics([{"id": "a", "polygon": half}], [{"id": "g", "polygon": square}])
    assert r["mean_iou"] == pytest.approx(0.5)
    r = room_metrics([], [{"id": "g", "polygon": square}])
    assert r["mean_iou"] == 0.0 and r["rooms"][0]["estimated_room"] is None
    d = door_metrics([[0, 0, 1, 0], [5, 5, 6, 5]], [[0.1, 0, 1.1, 0]])
    assert d["correct"] == 1 and d["precision"] == 0.5 and d["recall"] == 1.0


def test_the_stage_reports_a_failed_integration_and_writes_its_files(in_tmp):
    from pipeline import cli
    from pipeline.io import read_json, write_json, write_ply

    (in_tmp / "c.yaml").write_text("run: t\n")
    info = {"status": "failed", "reason": "no station"}
    write_json(in_tmp / "results/t/map/integrate.json", info)
    write_ply(in_tmp / "results/t/map/global.ply", np.zeros((0, 3)), normals=np.zeros((0, 3)))
    assert cli.main(["floorplan", "--config", str(in_tmp / "c.yaml")]) == 0
    plan = read_json(in_tmp / "results/t/floorplan/floorplan.json")
    assert plan["status"] == "failed" and "no station" in plan["reason"]
    assert plan["walls"] == [] and plan["rooms"] == []
    assert (in_tmp / "results/t/floorplan/floorplan.svg").is_file()


def test_a_corridor_between_rooms_whose_shared_wall_is_open_at_its_ends():
    """Two rooms side by side, 0.2 m of wall between their faces, a corridor along them.

    The faces of the shared wall stop where the map saw them, short of the
    corridor's face and of the outer wall: the inside of the wall then joins the
    corridor to the outside unless gaps that narrow count as wall.
    """
    from pipeline.floorplan.walls import rooms_from_walls

    t = 0.2
    segments = [
        [0.0, 0.0, 4.0, 0.0],  # room A: x 0..4, y -4..0
        [0.0, -4.0, 4.0, -4.0],
        [0.0, -4.0, 0.0, 0.0],
        [4.0, -3.85, 4.0, -0.15],  # its east face, short at both ends
        [4.0 + t, -3.85, 4.0 + t, -0.15],  # room B's west face
        [4.0 + t, 0.0, 8.0, 0.0],  # room B: x 4.2..8
        [4.0 + t, -4.0, 8.0, -4.0],
        [8.0, -4.0, 8.0, 0.0],
        [0.0, 0.0, 0.0, 2.0],  # the corridor: y 0..2, its north face
        [8.0, 0.0, 8.0, 2.0],
        [0.0, 2.0, 8.0, 2.0],
    ]
    polygons, _ = rooms_from_walls(segments, 0.05, 2.0)
    areas = sorted(round(abs(_shoelace(p)), 1) for p in polygons)
    assert len(polygons) == 3, areas
    assert areas[-1] == pytest.approx(16.0, rel=0.1)  # the corridor, 8 x 2 m


def _shoelace(p):
    x, y = np.asarray(p).T
    return 0.5 * (x @ np.roll(y, -1) - y @ np.roll(x, -1))


def test_a_corridor_whose_end_wall_no_camera_saw_is_still_a_room():
    """The corridor's end wall and the corner beside it unseen (the robots start there facing
    away): the gap in its wall line shows nothing behind it, so it is wall, not an opening,
    and the corridor is a room; a gap the cameras saw through stays open."""
    rng = np.random.default_rng(5)
    parts = [
        _wall(rng, (0, 0), (5, 0), (0, 1)),  # a room's wall, the corridor's south face
        _wall(rng, (0, 0), (0, -4), (1, 0)),  # the room: x 0..5, y -4..0
        _wall(rng, (0, -4), (5, -4), (0, 1)),
        _wall(rng, (5, -4), (5, 0), (-1, 0)),
        _wall(rng, (0, -0.2), (5, -0.2), (0, -1)),  # the room's inner face of that wall
        _wall(rng, (8, 0), (8, 2), (-1, 0)),  # the corridor's far end
        _wall(rng, (0, 2), (8, 2), (0, -1)),  # its north face
        _wall(rng, (5, 0), (8, 0), (0, 1)),
        _wall(rng, (0, 1.7), (0, 4), (1, 0)),  # the building's west wall, seen from y = 1.7
    ]
    pts = np.concatenate([p for p, _ in parts])
    nrm = np.concatenate([n for _, n in parts])
    corridor = {"id": "corridor", "polygon": [[0, 0], [8, 0], [8, 2], [0, 2]]}
    plan = extract(pts, nrm, PARAMS)
    found = room_metrics(plan["rooms"], [corridor])
    assert found["rooms"][0]["iou"] > 0.9
    without = extract(pts, nrm, dataclasses.replace(PARAMS, close_unseen_gaps=False))
    assert room_metrics(without["rooms"], [corridor])["rooms"][0]["iou"] == 0.0
    # the same gap (wider than a door) looked through, a wall beyond it, is an opening
    beyond = _wall(rng, (-3, 0), (-3, 2), (1, 0), z=(0.0, 2.0))
    pts2, nrm2 = np.r_[pts, beyond[0]], np.r_[nrm, beyond[1]]
    opened = extract(pts2, nrm2, PARAMS)
    assert room_metrics(opened["rooms"], [corridor])["rooms"][0]["iou"] == 0.0


def _parts(parts):
    return np.concatenate([p for p, _ in parts]), np.concatenate([n for _, n in parts])


def test_a_corridor_whose_end_no_camera_saw_is_closed_where_its_cameras_stood():
    """Neither the corridor's east end wall nor the last metres of its sides were seen:
    the sides' open ends are capped at the farther one, but only with a camera between
    them, and not where the map shows the space going on beyond."""
    rng = np.random.default_rng(8)
    corridor = {"id": "corridor", "polygon": [[0, 0], [8, 0], [8, 2], [0, 2]]}
    parts = [
        _wall(rng, (0, 0), (0, 2), (1, 0)),  # the west end
        _wall(rng, (0, 2), (8, 2), (0, -1)),  # the north side, seen to its end
        _wall(rng, (0, 0), (7.4, 0), (0, 1)),  # the south side, its last 0.6 m unseen
    ]
    pts, nrm = _parts(parts)
    cameras = np.array([[1.0, 1.0], [3.0, 0.8]])
    iou = room_metrics(extract(pts, nrm, PARAMS, cameras)["rooms"], [corridor])["rooms"][0]["iou"]
    assert iou > 0.9
    # without cameras between them (a sampled surface, the outside of two buildings): open
    assert room_metrics(extract(pts, nrm, PARAMS)["rooms"], [corridor])["rooms"][0]["iou"] == 0
    # a hall beyond, seen across the corridor's width: open
    hall = _wall(rng, (11, -2), (11, 4), (-1, 0), z=(0.0, 2.0))
    p2, n2 = np.r_[pts, hall[0]], np.r_[nrm, hall[1]]
    opened = extract(p2, n2, PARAMS, cameras)
    assert room_metrics(opened["rooms"], [corridor])["rooms"][0]["iou"] == 0
    # a stray cluster of stereo points beyond it does not open it
    blob = _wall(rng, (9.0, 1.0), (9.0, 1.2), (-1, 0), z=(0.0, 2.0))
    p3, n3 = np.r_[pts, blob[0]], np.r_[nrm, blob[1]]
    capped = extract(p3, n3, PARAMS, cameras)
    assert room_metrics(capped["rooms"], [corridor])["rooms"][0]["iou"] > 0.9


def test_a_gap_in_a_wall_mapped_from_its_other_side_is_wall():
    """The corridor never saw 4.5 m of its south side. The room behind 3 m of it, mapped
    from its own stations, shows points behind that gap, but the wall's other face stands
    there: that stretch is wall, and the rest, with nothing behind, is unseen wall; the
    corridor and the room are two rooms. Taken whole, the gap was seen through."""
    rng = np.random.default_rng(9)
    corridor = {"id": "corridor", "polygon": [[0, 0], [8, 0], [8, 2], [0, 2]]}
    room = {"id": "room", "polygon": [[0, -0.2], [5, -0.2], [5, -4], [0, -4]]}
    parts = [
        _wall(rng, (0, 0), (0, 2), (1, 0)),
        _wall(rng, (8, 0), (8, 2), (-1, 0)),
        _wall(rng, (0, 2), (8, 2), (0, -1)),
        _wall(rng, (0, 0), (2, 0), (0, 1)),  # the corridor's south side, 2..6.5 unseen
        _wall(rng, (6.5, 0), (8, 0), (0, 1)),
        _wall(rng, (0, -0.2), (5, -0.2), (0, -1)),  # the room's face of that wall
        _wall(rng, (0, -0.2), (0, -4), (1, 0)),
        _wall(rng, (5, -0.2), (5, -4), (-1, 0)),
        _wall(rng, (0, -4), (5, -4), (0, 1)),
    ]
    pts, nrm = _parts(parts)
    plan = extract(pts, nrm, PARAMS)
    scores = room_metrics(plan["rooms"], [corridor, room])
    assert len(plan["rooms"]) == 2
    assert min(r["iou"] for r in scores["rooms"]) > 0.9


def test_a_room_corner_no_camera_saw_is_closed_but_furniture_is_not_carried_to_the_walls():
    """The room's north-west corner unseen: 1.5 m of its north wall and 1.5 m of its west
    one. Each is carried on to the other (a camera in the room); a desk's 1.5 m face
    standing free beside the corner, below the door tops, is not."""
    rng = np.random.default_rng(10)
    room = {"id": "room", "polygon": [[0, 0], [5, 0], [5, 4], [0, 4]]}
    parts = [
        _wall(rng, (0, 0), (5, 0), (0, 1)),
        _wall(rng, (5, 0), (5, 4), (-1, 0)),
        _wall(rng, (5, 4), (1.5, 4), (0, -1)),
        _wall(rng, (0, 2.5), (0, 0), (1, 0)),
        _wall(rng, (0.8, 2.0), (0.8, 3.5), (-1, 0), z=(0.0, 0.8)),  # the desk's east face
    ]
    pts, nrm = _parts(parts)
    cameras = np.array([[2.5, 1.5]])
    plan = extract(pts, nrm, PARAMS, cameras)
    assert len(plan["rooms"]) == 1
    assert room_metrics(plan["rooms"], [room])["rooms"][0]["iou"] > 0.9
    assert room_metrics(extract(pts, nrm, PARAMS)["rooms"], [room])["rooms"][0]["iou"] == 0


def test_scalar_properties_of_a_point_cloud_round_trip_and_other_viewers_skip_them(tmp_path):
    import open3d as o3d

    from pipeline.io import read_ply_scalar, write_ply

    rng = np.random.default_rng(3)
    pts = rng.uniform(0, 1, (50, 3))
    station = rng.integers(0, 7, 50).astype(np.uint16)
    path = tmp_path / "c.ply"
    write_ply(
        path, pts, normals=pts, colors=np.zeros((50, 3), np.uint8), scalars={"station": station}
    )
    assert np.array_equal(read_ply_scalar(path, "station"), station)
    assert read_ply_scalar(path, "weight") is None
    cloud = o3d.io.read_point_cloud(str(path))
    assert np.allclose(np.asarray(cloud.points), pts, atol=1e-6) and cloud.has_normals()
    with pytest.raises(ValueError, match="station"):
        write_ply(path, pts, scalars={"station": station.astype(np.int64)})


def test_a_gap_is_seen_through_only_where_a_sight_line_crosses_it():
    """Two rooms side by side, their shared wall's faces seen only at its ends, each room
    mapped by its own camera. Points lie behind the wall's middle from either room, but
    no sight line crosses it: with each point's camera it is wall, and the rooms are two;
    by points behind alone, it is an opening that joins them."""
    rng = np.random.default_rng(11)
    rooms = [
        {"id": "a", "polygon": [[0, 0], [4, 0], [4, 4], [0, 4]]},
        {"id": "b", "polygon": [[0, 4], [4, 4], [4, 8], [0, 8]]},
    ]
    parts = [  # room a (camera at 2, 1) and room b (camera at 2, 7)
        (_wall(rng, (0, 0), (4, 0), (0, 1)), (2, 1)),
        (_wall(rng, (0, 0), (0, 4), (1, 0)), (2, 1)),
        (_wall(rng, (4, 0), (4, 4), (-1, 0)), (2, 1)),
        (_wall(rng, (0, 4), (0.8, 4), (0, -1)), (2, 1)),  # the shared wall from a's side
        (_wall(rng, (3.2, 4), (4, 4), (0, -1)), (2, 1)),
        (_wall(rng, (0, 8), (4, 8), (0, -1)), (2, 7)),
        (_wall(rng, (0, 4), (0, 8), (1, 0)), (2, 7)),
        (_wall(rng, (4, 4), (4, 8), (-1, 0)), (2, 7)),
    ]
    pts = np.concatenate([p for (p, _), _ in parts])
    nrm = np.concatenate([n for (_, n), _ in parts])
    origins = np.concatenate([np.tile(c, (len(p), 1)) for (p, _), c in parts]).astype(float)
    cameras = np.array([[2.0, 1.0], [2.0, 7.0]])
    seen = extract(pts, nrm, PARAMS, cameras, origins)
    assert len(seen["rooms"]) == 2
    assert min(r["iou"] for r in room_metrics(seen["rooms"], rooms)["rooms"]) > 0.85
    behind = extract(pts, nrm, PARAMS, cameras)
    assert len(behind["rooms"]) < 2


def test_a_corridor_crossing_the_line_of_two_rooms_walls_stays_open():
    """A side corridor (x 4..6) runs north across the line y = 4 of two rooms' collinear
    walls; the cameras saw along it, so few sight lines cross that line: the walls
    running across it keep the gap between them open, one corridor."""
    from pipeline.floorplan.walls import Face, _passages

    wall = Face(np.array([0.0, -1.0]), -4.0, 0.0, 10.0, 0)  # y = 4, facing south
    span = Face(wall.normal, wall.offset, 4.0, 6.0, 0)  # its gap over x 4..6
    west = Face(np.array([1.0, 0.0]), 4.0, 1.0, 8.0, 0)  # x = 4 facing east, y 1..8
    east = Face(np.array([-1.0, 0.0]), -6.0, -8.0, -1.0, 0)  # x = 6 facing west
    assert [tuple(np.round(p, 6)) for p in _passages(span, [west, east])] == [(4.0, 6.0)]
    # a partition meeting the line from one side only (a T) is no passage
    stub = Face(np.array([1.0, 0.0]), 4.0, 4.1, 8.0, 0)
    assert _passages(span, [stub, east]) == []


def test_the_band_raster_counts_the_points_and_a_lone_far_one_does_not_stretch_it():
    from pipeline.floorplan.stage import occupancy

    near = np.array([[0.01, 0.01], [0.02, 0.02], [0.31, 0.12], [0.32, 0.13], [0.33, 0.14]])
    grid, origin = occupancy(near, 0.05)
    assert grid.sum() == 5 and grid.max() == 3
    ix, iy = np.floor((near[-1] - origin) / 0.05).astype(int)
    assert grid[iy, ix] == 3  # the cell of (0.31 .. 0.33, 0.12 .. 0.14)
    # a point 7 km off (nearly zero disparity): the same raster, the stray left out
    again, origin2 = occupancy(np.vstack([near, [[5000.0, 5000.0]]]), 0.05)
    assert np.array_equal(again, grid) and np.allclose(origin2, origin)
