"""Exploration rounds (plan.explore): the walls a round's map has not seen become the next
round's stations, planned from where the robots stand."""

import dataclasses
import json

import numpy as np
import pytest

from pipeline import conventions as cv
from pipeline import plan
from pipeline.config import ConfigError, ExploreConfig
from pipeline.evaluate.explore import wall_completeness, wall_surface
from pipeline.io import (
    read_json,
    read_occupancy,
    read_stations,
    write_json,
    write_occupancy,
    write_ply,
)
from tests.plan.test_plan import _auction_cfg


def _cfg(tiny_cfg, **explore):
    cfg = _auction_cfg(tiny_cfg, knowledge="outline", coverage=0.5)
    e = dataclasses.replace(cfg.plan.explore, **{"rounds": 3, **explore})
    return dataclasses.replace(cfg, plan=dataclasses.replace(cfg.plan, explore=e))


def _round(cfg, work, k):
    """Plan round k into results/<run>/rounds/<k>/plan."""
    rounds = work / "results" / cfg.run / "rounds"
    plan.run(cfg.with_folders(plan=rounds / str(k) / "plan"), k, rounds / str(k - 1) if k else None)
    return rounds / str(k)


def _map(cfg, round_dir, keep):
    """A made-up map of a round: points on the GT walls that ``keep`` (x, y) -> bool passes,
    and a traversability grid knowing the GT floor there."""
    world = read_json(cfg.world_dir / "world.json")
    pts, normals = [], []
    for w in world["walls"]:  # each face's surface, its normal to the free side (its left)
        face = wall_surface({"walls": [w]})
        (x0, y0), (x1, y1) = w["p0"], w["p1"]
        n = np.array([y0 - y1, x1 - x0, 0.0]) / np.hypot(x1 - x0, y1 - y0)
        pts.append(face)
        normals.append(np.tile(n, (len(face), 1)))
    pts, normals = np.vstack(pts), np.vstack(normals)
    mine = keep(pts[:, :2])
    (round_dir / "map").mkdir(parents=True, exist_ok=True)
    write_ply(round_dir / "map" / "global.ply", pts[mine], normals=normals[mine])
    write_json(round_dir / "map" / "integrate.json", {"status": "ok", "reason": None})
    occ = read_occupancy(cfg.world_dir / "occupancy.npz")
    h, w = occ["grid"].shape
    iy, ix = np.mgrid[0:h, 0:w]
    xy = cv.grid_to_world(np.stack([ix.ravel(), iy.ravel()], 1), occ["origin"], occ["resolution"])
    grid = np.where(keep(xy).reshape(h, w), occ["grid"], cv.UNKNOWN).astype(np.uint8)
    (round_dir / "floorplan").mkdir(parents=True, exist_ok=True)
    write_occupancy(
        round_dir / "floorplan" / "traversable.npz", grid, occ["origin"], occ["resolution"]
    )
    return pts[mine]


def test_a_round_plans_stations_for_the_walls_its_map_has_not_seen(tiny_world, tiny_cfg):
    cfg = _cfg(tiny_cfg)
    r0 = _round(cfg, tiny_world, 0)
    rec0 = read_json(r0 / "plan" / "plan.json")
    assert rec0["explore"]["rounds"][0]["stations"] and not rec0["explore"]["done"]
    first = read_stations(r0 / "plan", truth=True)["stations"]
    _map(cfg, r0, lambda xy: xy[:, 1] < 0)  # the map holds the walls south of y = 0
    r1 = _round(cfg, tiny_world, 1)
    rec1 = read_json(r1 / "plan" / "plan.json")
    after = read_stations(r1 / "plan", truth=True)["stations"]
    assert after[: len(first)] == first  # round 0's stations as they were
    new = after[len(first) :]
    assert new and all(s["id"].startswith("e1s") for s in new)
    # they look north, at the walls the map has not seen
    assert np.mean([s["target"][1] > 0 for s in new]) >= 0.75
    entry = rec1["explore"]["rounds"][1]
    assert entry["stations"] == [s["id"] for s in new]
    assert 0.0 < entry["wall_seen_share_before"] < 0.8
    assert rec1["team_cost"] > rec0["team_cost"] and rec1["makespan"] > rec0["makespan"]
    # the robots set off where they stood, at the round's start
    for r in ("r0", "r1"):
        assert rec1["paths"][r][len(rec0["paths"][r])][0] == pytest.approx(rec0["paths"][r][-1][-1])
    assert min(s["capture_time"] for s in new) > rec0["makespan"]
    # every task of the mission so far is done or reported unreachable
    lost = {u["task"] for u in rec1["knowledge"]["unreachable"]}
    assert {t["id"] for t in rec1["tasks"] if not t["done"]} == lost
    # a map that shows every wall ends the exploration
    _map(cfg, r1, lambda xy: np.ones(len(xy), dtype=bool))
    r2 = _round(cfg, tiny_world, 2)
    rec2 = read_json(r2 / "plan" / "plan.json")
    assert rec2["explore"]["done"] and rec2["explore"]["rounds"][2]["stations"] == []
    assert rec2["explore"]["stop"] == "no station sees a wall the map has not seen"
    assert read_stations(r2 / "plan")["stations"] == read_stations(r1 / "plan")["stations"]
    with pytest.raises(Exception, match="the exploration ended there"):
        _round(cfg, tiny_world, 3)


def test_a_round_repeats_no_station_an_earlier_round_captured(tiny_world, tiny_cfg):
    # a map that shows nothing: round 0's stations still see the walls best, but their
    # images would be the ones the map was made of
    cfg = _cfg(tiny_cfg)
    r0 = _round(cfg, tiny_world, 0)
    _map(cfg, r0, lambda xy: np.zeros(len(xy), dtype=bool))
    rec1 = read_json(_round(cfg, tiny_world, 1) / "plan" / "plan.json")
    done = [t for t in rec1["tasks"] if t["kind"] == "station" and t["done"]]
    first = np.array([t["points"] for t in done if not t["id"].startswith("e")])
    later = np.array([t["points"] for t in done if t["id"].startswith("e1")])
    assert len(first) and len(later)
    apart = np.linalg.norm(later[:, None] - first[None], axis=3).max(axis=2)  # (later, first)
    assert apart.min() > plan.auction_plan.REPEAT_M


def test_the_rounds_stop_at_their_budget_their_count_and_their_gain(tiny_world, tiny_cfg):
    cfg = _cfg(tiny_cfg, budget_m=1.0)
    r0 = _round(cfg, tiny_world, 0)
    _map(cfg, r0, lambda xy: xy[:, 1] < 0)
    rec = read_json(_round(cfg, tiny_world, 1) / "plan" / "plan.json")
    assert rec["explore"]["done"] and rec["explore"]["stop"].startswith("plan.explore.budget_m")
    cfg = _cfg(tiny_cfg, rounds=2)
    r0 = _round(cfg, tiny_world, 0)
    _map(cfg, r0, lambda xy: xy[:, 1] < 0)
    rec = read_json(_round(cfg, tiny_world, 1) / "plan" / "plan.json")
    assert rec["explore"]["done"] and rec["explore"]["stop"] == "plan.explore.rounds: 2 rounds done"
    assert rec["explore"]["rounds"][1]["stations"]  # the last round still captures
    # a round whose stations would add less than min_gain is not driven
    cfg = _cfg(tiny_cfg, min_gain=0.99)
    r0 = _round(cfg, tiny_world, 0)
    rec0 = read_json(r0 / "plan" / "plan.json")
    _map(cfg, r0, lambda xy: xy[:, 1] < 0)
    rec = read_json(_round(cfg, tiny_world, 1) / "plan" / "plan.json")
    entry = rec["explore"]["rounds"][1]
    assert rec["explore"]["done"] and entry["stations"] == []
    would = float(rec["explore"]["stop"].split("would add ")[1].split(" ")[0])
    assert 0.0 < would <= 1.0 - entry["wall_seen_share_before"] + 1e-3
    assert rec["team_cost"] == rec0["team_cost"] and rec["tasks"] == rec0["tasks"]


def test_rounds_need_the_exploration_and_the_last_rounds_folder(tiny_world, tiny_cfg):
    with pytest.raises(ConfigError, match="plan.explore.rounds: 1; --round"):
        plan.run(_auction_cfg(tiny_cfg), 0)
    with pytest.raises(ConfigError, match="--round 1: needs --previous"):
        plan.run(_cfg(tiny_cfg), 1)
    assert ExploreConfig(1, 0.02, None) == _auction_cfg(tiny_cfg).plan.explore


def test_wall_completeness_counts_the_building_walls_the_map_holds():
    world = {"walls": [{"p0": [0, 0], "p1": [2, 0], "height": 2.8}]}
    surface = wall_surface(world)
    assert len(surface) == 20 * 18 and surface[:, 2].min() > 0.2 and surface[:, 2].max() < 2.0
    half = surface[surface[:, 0] < 1.0] + [0, 0.05, 0]  # 5 cm off the wall
    assert wall_completeness(half, surface) == pytest.approx(0.5)
    assert wall_completeness(half + [0, 0.1, 0], surface) == 0.0
    assert json.dumps(wall_completeness(np.empty((0, 3)), surface)) == "0.0"


def test_a_wall_behind_a_surface_standing_before_it_counts_as_seen():
    """A shelf against a wall hides it from every station in the room: the default
    building's round 1 drove 27.7 m to look behind two shelves and added 0.2 % of the walls.
    The map's points on a wall show it; so do points of a surface facing the same way up
    to HIDDEN_DEPTH_M before its seen band, as tall as a shelf; a lower surface, one
    farther off, or one facing the other way (the back of a partition), does not."""
    from pipeline.plan.explore import HIDDEN_DEPTH_M, seen_by

    tolerance = 0.35
    samples, inward = (
        np.array([[0.0, 0.0]]),
        np.array([[0.0, 1.0]]),
    )  # a wall along x, room at y > 0
    rng = np.random.default_rng(0)

    def surface(y, facing, top, n=50):  # points of a face parallel to the wall, at y
        pts = np.stack([rng.uniform(-0.1, 0.1, n), np.full(n, y), rng.uniform(0.2, top, n)], 1)
        return pts, np.tile([0.0, facing, 0.0], (n, 1))

    def shown(y, facing=1.0, top=1.9):
        return bool(seen_by(*surface(y, facing, top), tolerance)(samples, inward)[0])

    assert shown(0.05)  # on the wall, within the outline's tolerance
    assert shown(tolerance + 0.3)  # a shelf's front, 0.65 m before the outline's line
    assert not shown(tolerance + 0.3, top=0.75)  # a desk: the wall above it is in sight
    assert not shown(tolerance + HIDDEN_DEPTH_M + 0.005)  # a shelf in the room: look past it
    assert not shown(0.5, facing=-1.0)  # facing the wall, not the room
    assert not shown(-0.5)  # behind the wall: another room's
    assert not seen_by(np.empty((0, 3)), np.empty((0, 3)), tolerance)(samples, inward).any()
