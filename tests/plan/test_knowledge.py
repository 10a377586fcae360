"""What the planner knows (plan.knowledge): the operator's outline, and the robots meeting
what it leaves out."""

import dataclasses
import itertools

import numpy as np
import pytest
from scipy import ndimage

from pipeline import config as config_mod
from pipeline import conventions as cv
from pipeline import plan
from pipeline.config import ConfigError
from pipeline.evaluate.plan import plan_metrics
from pipeline.io import read_json, read_stations
from pipeline.plan import outline
from pipeline.plan.mission import Mission, Oracle, TaskSpec
from pipeline.vision.routes import GridCosts, first_blocked, string_pull
from pipeline.world import groundtruth
from pipeline.world.layout import generate
from tests.plan.test_plan import _auction_cfg

LAYOUTS = [("corridor", 4, 6), ("branched", 5, 2), ("hall", 4, 5)]


def _world(name, n, seed):
    base = config_mod.load(config_mod.REPO_ROOT / "configs" / "default.yaml")
    wcfg = dataclasses.replace(base.world, layout=name, num_rooms=n, seed=seed)
    layout = generate(wcfg, np.random.default_rng(seed))
    record = groundtruth.world_record(layout, dataclasses.replace(base, world=wcfg), {}, 0)
    bare, origin = groundtruth.occupancy(
        dataclasses.replace(layout, furniture=[]), wcfg.occupancy_resolution, wcfg.robot_radius
    )
    like = {"grid": bare, "origin": origin, "resolution": wcfg.occupancy_resolution}
    return record, like, layout


@pytest.mark.parametrize("name, n, seed", LAYOUTS)
def test_an_exact_outline_is_the_building_without_its_furniture(name, n, seed):
    record, bare, layout = _world(name, n, seed)
    assert layout.furniture  # there is something for it to leave out
    exact = outline.outline(record, 0.0, seed=1)
    assert [w["p0"] for w in exact["walls"]] == [list(w["p0"]) for w in record["walls"]]
    grid = outline.occupancy(exact, bare, record["robot_radius"])
    assert np.array_equal(grid, bare["grid"])


@pytest.mark.parametrize("name, n, seed", LAYOUTS)
def test_outline_error_moves_each_wall_line_as_one_seeded_and_keeps_the_floor_connected(
    name, n, seed
):
    record, bare, _ = _world(name, n, seed)
    a = outline.outline(record, 0.1, seed=3)
    assert a == outline.outline(record, 0.1, seed=3)
    assert a["walls"] != outline.outline(record, 0.1, seed=4)["walls"]
    by_line = {}
    for gt, moved in zip(record["walls"], a["walls"], strict=True):
        d = np.subtract(moved["p0"], gt["p0"])
        assert np.allclose(d, np.subtract(moved["p1"], gt["p1"]))
        vertical = gt["p0"][0] == gt["p1"][0]
        assert d[1 if vertical else 0] == 0.0  # across the wall only
        by_line.setdefault((gt["room"], vertical, gt["p0"][0 if vertical else 1]), set()).add(
            round(float(d[0 if vertical else 1]), 12)
        )
    assert all(len(v) == 1 for v in by_line.values())  # a wall line moves as one
    shifts = np.array([s["shift_m"] for s in a["shifts"]])
    assert len(shifts) == len(by_line) and 0.05 < shifts.std() < 0.2
    # every space and door still joins one floor
    grid = outline.occupancy(a, bare, record["robot_radius"])
    labels, _ = ndimage.label(grid == cv.FREE)
    main = np.bincount(labels[labels > 0]).argmax()
    for space in a["rooms"]:
        x0, y0, x1, y1 = space["rect"]
        ix, iy = cv.world_to_grid(np.array([[(x0 + x1) / 2, (y0 + y1) / 2]]), bare["origin"], 0.05)[
            0
        ]
        if grid[iy, ix] == cv.FREE:
            assert labels[iy, ix] == main, space["id"]


def test_string_pulled_routes_never_touch_an_occupied_cell():
    grid = np.zeros((20, 20), dtype=np.uint8)
    grid[5:15, 8:12] = cv.OCCUPIED  # a block to drive round
    costs = GridCosts(grid, np.zeros(2), 0.1)
    a, b = np.array([0.25, 0.95]), np.array([1.85, 1.05])
    path = string_pull(np.vstack([a, costs.path(a, b), b]), costs)
    assert len(path) < 10
    assert first_blocked(path, grid, np.zeros(2), 0.1) is None
    for p, q in itertools.pairwise(path):
        cells, _ = cv.segment_cells(p, q, np.zeros(2), 0.1)
        assert (cv.cell_values(grid, cells, cv.OCCUPIED) == cv.FREE).all()
    # straight through the block: met where it enters the block's first column
    assert first_blocked(np.array([a, b]), grid, np.zeros(2), 0.1) == pytest.approx(
        np.linalg.norm(b - a) * (0.8 - 0.25) / 1.6
    )


def _room_with_a_hidden_block():
    """A 6 x 3 m room (0.1 m cells) and, standing across its middle, a block the map lacks."""
    known = np.zeros((30, 60), dtype=np.uint8)
    known[[0, -1], :] = known[:, [0, -1]] = cv.OCCUPIED
    world = known.copy()
    world[5:30, 28:33] = cv.OCCUPIED
    return known, {"grid": world, "origin": np.zeros(2), "resolution": 0.1}


def test_a_robot_that_meets_an_obstacle_maps_it_and_drives_round_it():
    known, world = _room_with_a_hidden_block()
    tasks = [TaskSpec("c0", "city", ((5.0, 2.0),))]
    m = Mission(
        Oracle(GridCosts(known, np.zeros(2), 0.1)),
        ["r0"],
        np.array([[1.0, 2.0]]),
        tasks,
        {},
        {},
        world=world,
    )
    res = m.run()
    assert "c0" in res.done and not m.unreachable
    blocked = [e for e in res.events if e["kind"] == "blocked"]
    assert blocked and blocked[0]["cells_mapped"] > 0
    assert blocked[0]["at"][0] < 2.8  # stopped short of the block
    for path, _ in res.legs["r0"]:
        assert first_blocked(path, world["grid"], np.zeros(2), 0.1) is None
    # round the block's open end (y < 0.5): at least twice hypot(1.8, 1.5), not 4 m
    assert res.travelled["r0"] > 2 * np.hypot(1.8, 1.5)


def test_tasks_a_found_wall_cuts_off_together_are_all_reported_unreachable():
    known, world = _room_with_a_hidden_block()
    world["grid"][1:29, 28:33] = cv.OCCUPIED  # the block closes the room's east half off
    tasks = [TaskSpec("c0", "city", ((4.5, 1.0),)), TaskSpec("c1", "city", ((4.5, 2.0),))]
    costs = GridCosts(known, np.zeros(2), 0.1)
    m = Mission(Oracle(costs), ["r0"], np.array([[1.0, 2.0]]), tasks, {}, {}, world=world)
    res = m.run()  # a tour of the two, each a finite detour from the other: never awarded
    assert not res.done
    assert m.unreachable == dict.fromkeys(("c0", "c1"), "no route to it on the map the robots made")


def test_a_task_on_an_obstacle_is_reported_unreachable_and_a_stand_in_is_auctioned():
    known, world = _room_with_a_hidden_block()
    tasks = [TaskSpec("c0", "city", ((3.0, 2.0),))]  # inside the block
    costs = GridCosts(known, np.zeros(2), 0.1)
    m = Mission(Oracle(costs), ["r0"], np.array([[1.0, 2.0]]), tasks, {}, {}, world=world)
    res = m.run()
    assert "c0" not in res.done
    assert m.unreachable == {"c0": "a viewpoint stands on an obstacle the robots found"}
    asked = []

    def stand_in(lost, grid):
        asked.append((lost, grid.cell_of((3.0, 2.0))))
        return [TaskSpec("c1", "city", ((2.2, 2.0),))]

    m = Mission(
        Oracle(costs), ["r0"], np.array([[1.0, 2.0]]), tasks, {}, {}, world=world, replace=stand_in
    )
    res = m.run()
    assert asked == [(["c0"], None)]  # asked on the map with the block in it
    assert "c1" in res.done and m.appeared_at["c1"] > 0


def test_an_outline_mission_on_the_tiny_world_drives_clear_and_accounts_for_every_task(
    tiny_world,
    tiny_cfg,
):
    cfg = _auction_cfg(tiny_cfg, knowledge="outline", outline_error_m=0.1)
    plan.run(cfg)
    rec = read_json(cfg.plan_dir / "plan.json")
    k = rec["knowledge"]
    assert k["mode"] == "outline" and k["outline"]["error_m"] == 0.1
    done = {t["id"] for t in rec["tasks"] if t["done"]}
    lost = {u["task"] for u in k["unreachable"]}
    assert done | lost == {t["id"] for t in rec["tasks"]} and not done & lost
    stations = read_stations(cfg.plan_dir)["stations"]
    assert len(stations) >= 2 and {s["id"] for s in stations} <= done
    metrics = plan_metrics(cfg)
    assert metrics["routes"]["collision_free"] and metrics["routes"]["legs"] > 0
    # the outline is off the building: its walls are not the world's
    world = read_json(cfg.world_dir / "world.json")
    assert k["outline"]["walls"] != world["walls"]


def test_the_outline_needs_the_auction():
    with pytest.raises(ConfigError, match="plan.knowledge: outline .* needs plan.mode auction"):
        config_mod.from_dict({"run": "t", "plan": {"knowledge": "outline"}})
