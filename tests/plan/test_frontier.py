"""plan.knowledge: none: the stations look across the frontier of what the team has mapped,
first around the robots' starts, then past what each round's map shows."""

import dataclasses
import math

import numpy as np
import pytest

from pipeline import config as config_mod
from pipeline import conventions as cv
from pipeline.config import ConfigError
from pipeline.io import read_json, read_occupancy, read_stations
from pipeline.plan import frontier
from pipeline.plan.auction_plan import StationPlanner
from pipeline.plan.mission import SENSE_RANGE_M
from pipeline.plan.stations import wall_samples
from pipeline.vision.routes import GridCosts
from tests.plan.test_explore import _map, _round
from tests.plan.test_plan import _auction_cfg

F, OCC, U = cv.FREE, cv.OCCUPIED, cv.UNKNOWN


def _length(faces, kind):
    return sum(math.dist(f["p0"], f["p1"]) for f in faces if f["room"] == kind)


def test_the_frontier_is_where_known_free_floor_meets_unknown_space():
    # 0.05 m cells: a 2 x 1 m free floor, an obstacle along its west side, a 10 cm hole
    known = np.full((40, 80), U, np.uint8)
    known[10:30, 20:60] = F
    known[10:30, 16:20] = OCC
    known[15:25, 35:45] = U  # a hole in the map (0.25 m²), not the way on
    faces = frontier.faces(known, origin=(0.0, 0.0), resolution=0.05)
    # the floor's north, south and east sides are frontier, its west side an obstacle
    assert _length(faces, "frontier") == pytest.approx(2 + 2 + 1)
    assert _length(faces, "obstacle") == pytest.approx(1)
    assert [f["jamb"] for f in faces if f["room"] == "obstacle"] == [True]
    # every face's free side is its left: the samples' normals point into the floor
    pts, normals, _ = wall_samples(np.array([[*f["p0"], *f["p1"]] for f in faces]), 0.25)
    inside = pts + 0.1 * normals
    ix, iy = np.floor(inside / 0.05).astype(int).T
    assert (known[iy, ix] == F).all()
    # a floor walled all round: no frontier (beyond the grid is unknown)
    walled = np.full((40, 80), OCC, np.uint8)
    walled[4:-4, 4:-4] = F
    assert _length(frontier.faces(walled, (0, 0), 0.05), "frontier") == 0
    assert _length(frontier.faces(np.full((40, 80), F, np.uint8), (0, 0), 0.05), "frontier") == 12


def test_the_far_floors_sparse_points_fill_their_cells_but_not_an_obstacles():
    known = np.full((10, 20), U, np.uint8)  # 0.05 m cells: 2 x 4 coarse cells of 0.25 m
    floor = np.zeros_like(known, dtype=bool)
    floor[2, 2] = floor[7, 12] = floor[2, 17] = True  # one floor point in three coarse cells
    known[floor] = F
    known[3, 18] = OCC  # an obstacle in the third
    out = frontier.fill_floor(known, floor, 0.05)
    assert (out[0:5, 0:5] == F).all() and (out[5:10, 10:15] == F).all()
    assert out[2, 17] == F and out[3, 18] == OCC and out[2, 16] == U
    assert (out == F).sum() == 25 + 25 + 1
    assert (known == U).sum() > (out == U).sum()  # the input is left as it was


def test_a_wall_the_known_area_cuts_off_stays_an_obstacle_and_a_mapped_doorway_stays_open():
    known = np.full((40, 80), U, np.uint8)  # 0.05 m cells
    known[0:20, :] = F  # floor south of y = 1 m ...
    known[20:28, :] = OCC  # ... a wall grown by 0.2 m (its surface 1.2 to 1.2 m) ...
    known[28:40, 30:50] = F  # ... and past it, a room's floor the map saw through a door
    known[20:28, 34:46] = F  # the doorway's floor, 0.6 m between the jambs' grown cells
    grid, f = frontier.coarse(known, 0.05, grown_m=0.2)
    assert f == 5 and (grid[4:6, 0:6] != F).all()  # the wall, cut off by unknown at y = 1.4
    assert (grid[4:6, 7:9] == F).all()  # the doorway
    faces = frontier.faces(known, (0, 0), 0.05, at=[(0.5, 0.5)], grown_m=0.2)
    mids = [np.add(f["p0"], f["p1"]) / 2 for f in faces if f["room"] == "frontier"]
    in_wall = [m for m in mids if 1.0 + 1e-9 < m[1] < 1.4 - 1e-9]
    assert not in_wall  # no frontier inside the wall


def test_no_frontier_left_plans_no_station(tiny_cfg):
    cfg = _auction_cfg(tiny_cfg, knowledge="none")
    walled = np.full((40, 80), OCC, np.uint8)
    walled[4:-4, 4:-4] = F
    walls = frontier.faces(walled, (0, 0), 0.05, at=[(2.0, 1.0)])
    assert walls and all(w["jamb"] for w in walls)
    stations, share = StationPlanner(cfg, walls).plan(GridCosts(walled, np.zeros(2), 0.05))
    assert stations == [] and share == 0.0


def test_a_frontier_view_needs_known_free_floor_before_it():
    grid = np.full((40, 40), F, np.uint8)  # 0.05 m cells, 2 x 2 m
    grid[:, 30:] = OCC  # a wall from x = 1.5 m
    grid[35:, :] = U  # unknown north of y = 1.75 m
    clear = frontier.clear_view(GridCosts(grid, np.zeros(2), 0.05), math.radians(60))
    assert clear((1.0, 1.0, math.pi))  # facing west, 1 m of free floor ahead
    assert clear((1.1, 0.6, 0.0))  # the wall 0.4 m ahead
    assert not clear((1.2, 0.6, 0.0))  # 0.3 m ahead
    assert not clear((1.0, 1.5, math.pi / 2))  # the unknown 0.25 m ahead
    assert not clear((1.2, 1.0, math.pi / 4))  # its 15 deg edge meets the wall 0.31 m out
    assert not clear((0.2, 1.0, math.pi))  # off the grid


def test_frontier_stations_stand_where_the_robots_can_drive(tiny_cfg):
    cfg = _auction_cfg(tiny_cfg, knowledge="none")
    known = np.full((60, 140), U, np.uint8)  # 0.05 m cells, 3 x 7 m
    known[10:50, 10:60] = F  # the robots' floor, x 0.5 to 3 m
    known[10:50, 80:130] = F  # floor seen past a wall, x 4 to 6.5 m
    known[10:50, 60:80] = OCC
    costs = GridCosts(known, np.zeros(2), 0.05)
    walls = frontier.faces(known, (0, 0), 0.05)

    def xs(at):
        stations, _ = StationPlanner(cfg, walls).plan(costs, None, at)
        return [s[side][0] for s in stations for side in ("left", "right")]

    assert max(xs(None)) > 4.0  # on any free floor
    assert xs([(1.5, 1.5)]) and max(xs([(1.5, 1.5)])) < 3.0


def test_the_team_knows_the_building_only_around_its_starts(tiny_world, tiny_cfg):
    occ = read_occupancy(tiny_cfg.world_dir / "occupancy.npz")
    grid = frontier.start_grid(occ, [(0.5, 1.0, 0.0)], SENSE_RANGE_M)
    known = grid != U
    assert (grid[known] == occ["grid"][known]).all()
    area = known.sum() * occ["resolution"] ** 2
    assert area == pytest.approx(math.pi * SENSE_RANGE_M**2, rel=0.1)


def _blind(tiny_cfg, **explore):
    cfg = _auction_cfg(tiny_cfg, knowledge="none", coverage=0.5)
    e = dataclasses.replace(cfg.plan.explore, **{"rounds": 3, **explore})
    return dataclasses.replace(cfg, plan=dataclasses.replace(cfg.plan, explore=e))


def test_blind_rounds_look_past_the_frontier_from_the_starts_then_from_the_map(
    tiny_world, tiny_cfg
):
    cfg = _blind(tiny_cfg)
    r0 = _round(cfg, tiny_world, 0)
    rec0 = read_json(r0 / "plan" / "plan.json")
    assert rec0["knowledge"]["mode"] == "none" and rec0["knowledge"]["outline"] is None
    assert all(t["kind"] == "station" for t in rec0["tasks"])  # no rooms known: no cities
    first = read_stations(r0 / "plan", truth=True)["stations"]
    starts = np.array([r["start"][:2] for r in rec0["robots"]])
    assert first
    for s in first:  # the stations stand on the floor known at the start, looking out of it
        for side in ("left", "right"):
            xy = np.array(s[side]["T_world_cam"])[:2, 3]
            assert np.linalg.norm(starts - xy, axis=1).min() <= SENSE_RANGE_M + 0.05
        mid = (np.array(s["left"]["T_world_cam"]) + np.array(s["right"]["T_world_cam"]))[:2, 3] / 2
        # their views meet across the frontier, 8 m out, or on an obstacle in range
        assert np.linalg.norm(np.array(s["target"]) - mid) >= cfg.plan.range[0] - 1e-6
    free0 = rec0["explore"]["rounds"][0]["free_m2_before"]
    assert 0 < free0 <= len(starts) * math.pi * SENSE_RANGE_M**2 * 1.1
    # round 0's map shows the floor south of y = 4, into the north room: round 1's
    # stations stand further out, looking across the frontier there
    _map(cfg, r0, lambda xy: xy[:, 1] < 4.0)
    r1 = _round(cfg, tiny_world, 1)
    rec1 = read_json(r1 / "plan" / "plan.json")
    entry = rec1["explore"]["rounds"][1]
    assert entry["free_m2_before"] > 2 * free0 and entry["wall_seen_share_before"] is None
    new = read_stations(r1 / "plan", truth=True)["stations"][len(first) :]
    assert new and entry["stations"] == [s["id"] for s in new]
    far = [
        np.linalg.norm(starts - np.array(s[side]["T_world_cam"])[:2, 3], axis=1).min()
        for s in new
        for side in ("left", "right")
    ]
    assert max(far) > SENSE_RANGE_M + 0.5
    # a round whose map adds no free floor ends the exploration
    _map(cfg, r1, lambda xy: xy[:, 1] < 4.0)
    rec2 = read_json(_round(cfg, tiny_world, 2) / "plan" / "plan.json")
    assert rec2["explore"]["done"]
    assert rec2["explore"]["stop"].startswith("plan.explore.min_gain: the last round added")
    before = [r["free_m2_before"] for r in rec2["explore"]["rounds"]]
    assert before[2] == pytest.approx(before[1], rel=0.02)
    assert rec2["explore"]["stop"].endswith("of the free floor known, less than 0.02")


def test_a_blind_rounds_gain_is_the_floor_its_map_found(tiny_cfg):
    # the default building's blind run: round 1's map found 2.3 m² of new floor, and
    # showed 3.5 m² known free blocked (mostly the first map's floor along the walls)
    from pipeline.plan.explore import stop_reason

    cfg = _blind(tiny_cfg)
    rec = {
        "team_cost": 30.0,
        "explore": {"rounds": [{"free_m2_before": 4.4}, {"free_m2_before": 19.7}]},
    }
    assert stop_reason(cfg, rec, None, 18.5, 2.3) is None
    why = stop_reason(cfg, rec, None, 18.5, 0.3)
    assert why == (
        "plan.explore.min_gain: the last round added 0.016 of the free floor known, less than 0.02"
    )


def test_blind_knowledge_knows_no_rooms_to_stand_observation_points_in():
    with pytest.raises(ConfigError, match="plan.knowledge: none knows no rooms"):
        config_mod.from_dict(
            {"run": "t", "plan": {"mode": "auction", "knowledge": "none", "cities": 2}}
        )
