"""The plan stage: manual stations and the auctioned mission on the tiny world."""

import dataclasses
import json
import math
import shutil

import numpy as np
import pytest

from pipeline import conventions as cv
from pipeline import plan
from pipeline.config import ConfigError, FailureConfig, MountErrorConfig, RobotConfig
from pipeline.io import read_json, read_occupancy, read_stations


def _auction_cfg(cfg, failures=(), **plan_changes):
    robots = (RobotConfig("r0", 0.5, 1.0), RobotConfig("r1", 3.0, 1.0), RobotConfig("r2", 2.0, 0.6))
    pcfg = dataclasses.replace(cfg.plan, mode="auction", robots=robots, **plan_changes)
    fails = dataclasses.replace(cfg.failures, robots=tuple(failures))
    return dataclasses.replace(cfg, plan=pcfg, failures=fails)


def test_auction_mode_generates_covering_stations_with_priors(tiny_world, tiny_cfg):
    cfg = _auction_cfg(tiny_cfg)
    plan.run(cfg)
    stations = read_stations(cfg.plan_dir, truth=True)["stations"]
    rec = read_json(cfg.plan_dir / "plan.json")
    assert rec["coverage"]["wall_share"] >= cfg.plan.coverage
    assert len(stations) == rec["coverage"]["captured"] == rec["coverage"]["stations"] >= 2
    for st in stations:
        assert st["left"]["robot"] != st["right"]["robot"]
        T_lr = cv.relative_pose(
            np.array(st["left"]["T_world_cam"]), np.array(st["right"]["T_world_cam"])
        )
        assert np.linalg.norm(T_lr[:3, 3]) == pytest.approx(cfg.plan.baseline)
        assert T_lr[0, 3] > 0  # right camera on the right
        assert st["prior_bounds"]["dT_max"] > 0 and st["prior_bounds"]["dtheta_max"] > 0
        assert st["prior_bounds"]["dT_max"] == pytest.approx(
            cfg.plan.bound_sigma * st["prior_error_std"]["dT"]
        )
    tasks = {t["id"]: t for t in rec["tasks"]}
    assert all(t["done"] for t in tasks.values())
    assert rec["team_cost"] > 0 and rec["makespan"] > 0
    assert rec["references"]["greedy"] >= rec["references"]["market_initial"] - 1e-9
    assert any(e["kind"] == "award" for e in rec["log"])


def test_a_failed_robots_stations_are_captured_by_the_others(tiny_world, tiny_cfg):
    cfg = _auction_cfg(tiny_cfg, failures=(FailureConfig("r1", 1.0),))
    plan.run(cfg)
    rec = read_json(cfg.plan_dir / "plan.json")
    assert [r["failed_at"] for r in rec["robots"] if r["id"] == "r1"] == [1.0]
    assert all(t["done"] for t in rec["tasks"])  # the survivors reach everything
    for st in read_json(cfg.plan_dir / "stations.json")["stations"]:
        if st["capture_time"] > 1.0:
            assert "r1" not in st["robots"]


def test_a_lone_survivor_gives_up_the_stations_it_cannot_pair(tiny_world, tiny_cfg):
    """Two of three robots lost early: a station needs two robots, so the survivor drops
    the viewpoints it held instead of capturing half a pair."""
    fails = (FailureConfig("r1", 1.0), FailureConfig("r2", 1.0))
    cfg = _auction_cfg(tiny_cfg, failures=fails)
    plan.run(cfg)
    rec = read_json(cfg.plan_dir / "plan.json")
    stations = read_json(cfg.plan_dir / "stations.json")["stations"]
    assert all(st["capture_time"] <= 1.0 for st in stations)  # only before the losses
    done = [t for t in rec["tasks"] if t["kind"] == "station" and t["done"]]
    assert len(done) == len(stations) and all(len(t["holders"]) == 2 for t in done)
    assert any(t["kind"] == "station" and not t["done"] for t in rec["tasks"])
    assert any(e["kind"] == "released" for e in rec["log"])


def test_hidden_room_points_appear_when_its_door_is_reached(tiny_world, tiny_cfg):
    cfg = _auction_cfg(
        tiny_cfg, generate_stations=False, cities=4, hidden_rooms=("room1",), hidden_cities=3
    )
    plan.run(cfg)
    rec = read_json(cfg.plan_dir / "plan.json")
    hidden = [t for t in rec["tasks"] if t["appeared_at"] > 0]
    assert len(hidden) == 3 and all(t["done"] for t in hidden)
    assert [e["kind"] for e in rec["events"]] == ["discovery"]
    assert read_json(cfg.plan_dir / "stations.json")["stations"] == []
    # after the mission the books hold what each robot drove, not its empty remaining tour
    for r, books in rec["accounts"].items():
        assert books["cost"] == pytest.approx(rec["travelled"][r])
        assert books["profit"] == pytest.approx(books["revenue"] - books["cost"])
    assert sum(b["cost"] for b in rec["accounts"].values()) == pytest.approx(rec["team_cost"])
    assert max(b["cost"] for b in rec["accounts"].values()) > 0


def test_same_config_same_plan(tiny_world, tiny_cfg):
    cfg = _auction_cfg(tiny_cfg)
    plan.run(cfg)
    first = (cfg.plan_dir / "plan.json").read_text()
    plan.run(cfg)
    assert (cfg.plan_dir / "plan.json").read_text().split('"plan_seconds"')[0] == first.split(
        '"plan_seconds"'
    )[0]


def test_each_robots_camera_is_mounted_off_the_nominal_by_its_own_draw(tiny_world, tiny_cfg):
    error = MountErrorConfig(height_std_m=0.02, pitch_std_deg=1.0, roll_std_deg=1.0)
    cfg = dataclasses.replace(
        tiny_cfg, camera=dataclasses.replace(tiny_cfg.camera, mount_error=error)
    )
    plan.run(cfg)
    gt = read_stations(cfg.plan_dir, truth=True)["stations"]
    known = read_json(cfg.plan_dir / "stations.json")
    # the estimators know only the nominal mount
    assert all("mount" not in st[side] for st in known["stations"] for side in ("left", "right"))
    mounts = {}
    for st in gt:
        for side in ("left", "right"):
            view = st[side]
            T, T_prior = np.array(view["T_world_cam"]), np.array(view["T_world_cam_prior"])
            m = view["mount"]
            assert T[2, 3] == pytest.approx(m["height_m"])
            assert T_prior[2, 3] == pytest.approx(tiny_cfg.camera.mount_height)
            pitch = math.degrees(math.asin(T[2, 2]))  # optical axis above the horizontal
            assert pitch == pytest.approx(m["pitch_deg"], abs=1e-9)
            # rolled about the optical axis, the camera's x axis leaves the horizontal
            roll, p = math.radians(m["roll_deg"]), math.radians(pitch)
            assert T[2, 0] == pytest.approx(-math.sin(roll) * math.cos(p), abs=1e-12)
            assert mounts.setdefault(view["robot"], m) == m  # fixed for the mission
    assert len({json.dumps(m, sort_keys=True) for m in mounts.values()}) == len(mounts) > 1
    off = [abs(m["height_m"] - tiny_cfg.camera.mount_height) for m in mounts.values()]
    assert 0 < max(off) < 0.1
    plan.run(tiny_cfg)  # absent: the mounts as nominal
    for st in read_stations(tiny_cfg.plan_dir, truth=True)["stations"]:
        assert st["left"]["mount"] == {
            "height_m": tiny_cfg.camera.mount_height,
            "pitch_deg": pytest.approx(tiny_cfg.camera.mount_pitch_deg),
            "roll_deg": 0.0,
        }


def test_robots_without_a_start_line_up_at_the_entrance(tiny_world, tiny_cfg):
    cfg = _auction_cfg(tiny_cfg)
    robots = tuple(RobotConfig(f"r{i}") for i in range(4))
    cfg = dataclasses.replace(cfg, plan=dataclasses.replace(cfg.plan, robots=robots))
    plan.run(cfg)
    entrance = read_json(cfg.world_dir / "world.json")["entrance"]
    starts = [r["start"] for r in read_json(cfg.plan_dir / "plan.json")["robots"]]
    assert [s[:2] for s in starts] == entrance["starts"][:4]
    assert all(s[2] == 0.0 for s in starts)  # yaw_deg's default: along +x, into the corridor
    x0, y0, x1, y1 = entrance["rect"]
    first_row = [s for s in starts if s[0] == starts[0][0]]
    assert len(first_row) == 3  # side by side across the 2 m corridor
    radius = tiny_cfg.world.robot_radius
    for a, b in zip(starts, starts[1:], strict=False):
        assert math.dist(a[:2], b[:2]) >= 2 * radius
    assert all(
        x0 + radius <= s[0] <= x1 - radius and y0 + radius <= s[1] <= y1 - radius for s in starts
    )
    occ = read_occupancy(cfg.world_dir / "occupancy.npz")  # every place is free floor
    cells = cv.world_to_grid(np.array(entrance["starts"]), occ["origin"], occ["resolution"])
    assert all(occ["grid"][iy, ix] == 0 for ix, iy in cells)
    assert read_json(cfg.plan_dir / "plan.json")["team_cost"] > 0  # and the mission ran
    # a robot given its start on one place and one between two: the others go round them
    first, second, third = entrance["starts"][:3]
    between = ((second[0] + third[0]) / 2, (second[1] + third[1]) / 2)
    given = (RobotConfig("g0", *first), RobotConfig("g1", *between), *robots[:2])
    cfg = dataclasses.replace(cfg, plan=dataclasses.replace(cfg.plan, robots=given))
    shutil.rmtree(cfg.plan_dir)
    plan.run(cfg)
    starts = [r["start"][:2] for r in read_json(cfg.plan_dir / "plan.json")["robots"]]
    assert starts == [first, list(between), *entrance["starts"][3:5]]
    assert entrance["spacing"] == pytest.approx(math.dist(first, second))
    many = tuple(RobotConfig(f"r{i}") for i in range(len(entrance["starts"]) + 1))
    cfg = dataclasses.replace(cfg, plan=dataclasses.replace(cfg.plan, robots=many))
    shutil.rmtree(cfg.plan_dir)
    with pytest.raises(ConfigError, match=r"plan.robots\[\d+\]: no start given.*places are taken"):
        plan.run(cfg)
    assert not cfg.plan_dir.exists()
    # a world.json written before entrances: given starts still plan, the others are named
    world_json = cfg.world_dir / "world.json"
    old = {k: v for k, v in read_json(world_json).items() if k != "entrance"}
    world_json.write_text(json.dumps(old))
    with pytest.raises(ConfigError, match=r"plan.robots\[0\]: no start given, and the world marks"):
        plan.run(cfg)
    plan.run(_auction_cfg(tiny_cfg))


@pytest.mark.parametrize(
    "changes, message",
    [
        (dict(robots=(RobotConfig("r0", -5.0, -5.0),)), "plan.robots[0]"),
        (dict(robots=()), "plan.robots"),
        (dict(failures=(FailureConfig("r9", 3.0),)), "failures.robots[0].robot"),
        (dict(hidden_rooms=("attic",), cities=2), "plan.hidden_rooms"),
    ],
)
def test_bad_auction_configs_are_named(tiny_world, tiny_cfg, changes, message):
    changes = dict(changes)
    cfg = _auction_cfg(tiny_cfg, failures=changes.pop("failures", ()))
    cfg = dataclasses.replace(cfg, plan=dataclasses.replace(cfg.plan, **changes))
    with pytest.raises(ConfigError, match=message.replace("[", r"\[").replace("]", r"\]")):
        plan.run(cfg)
    assert not (cfg.plan_dir / "plan.json").exists()


def test_manual_viewpoint_off_the_floor_is_named(tiny_world, tiny_cfg):
    st = tiny_cfg.plan.stations[0]
    bad = dataclasses.replace(st, left=dataclasses.replace(st.left, x=-3.0))
    cfg = dataclasses.replace(tiny_cfg, plan=dataclasses.replace(tiny_cfg.plan, stations=(bad,)))
    with pytest.raises(ConfigError, match=r"plan.stations\[0\].left"):
        plan.run(cfg)


def test_manual_prior_bounds_follow_the_noise_model():
    b = plan.prior_bounds(0.05, math.radians(1.0), 1.0, 3.0)
    assert b["dtheta_max"] == pytest.approx(3 * math.sqrt(2) * math.radians(1.0))
    assert b["dT_max"] == pytest.approx(3 * math.sqrt(2 * 0.05**2 + math.radians(1.0) ** 2))


def test_the_floor_tilt_field_is_smooth_seeded_and_of_its_std():
    from pipeline.plan.mounts import floor_tilt

    world = {"seed": 5, "floor_tilt_std_deg": 1.0}
    rng = np.random.default_rng(0)
    xy = rng.uniform(0, 40, (4000, 2))
    tilts = np.degrees([floor_tilt(world, x, y) for x, y in xy])
    assert tilts.std(0) == pytest.approx([1.0, 1.0], rel=0.15)
    assert abs(np.corrcoef(tilts.T)[0, 1]) < 0.1  # two independent components
    near = np.degrees([floor_tilt(world, x + 0.05, y) for x, y in xy[:200]])
    assert np.abs(near - tilts[:200]).max() < 0.5  # 5 cm apart: nearly the same ground
    assert floor_tilt(world, 3.0, 4.0) == floor_tilt(dict(world), 3.0, 4.0)
    assert floor_tilt({**world, "seed": 6}, 3.0, 4.0) != floor_tilt(world, 3.0, 4.0)
    assert floor_tilt({"seed": 5}, 3.0, 4.0) == (0.0, 0.0)


def test_an_uneven_floor_tilts_the_gt_poses_and_the_priors_know_its_std(tiny_world, tiny_cfg):
    path = tiny_cfg.world_dir / "world.json"
    original = path.read_text()
    try:
        path.write_text(json.dumps({**json.loads(original), "floor_tilt_std_deg": 1.0}))
        plan.run(tiny_cfg)
        gt = read_stations(tiny_cfg.plan_dir, truth=True)["stations"]
        known = read_json(tiny_cfg.plan_dir / "stations.json")["stations"]
    finally:
        path.write_text(original)
    tilted = 0
    for st, st_known in zip(gt, known, strict=True):
        bounds = st_known["prior_bounds"]
        assert bounds["tilt_max"] == pytest.approx(tiny_cfg.plan.bound_sigma * math.radians(1.0))
        assert bounds["dz_max"] == 0.0
        for side in ("left", "right"):
            view = st[side]
            assert "floor_tilt_deg" not in st_known[side]  # ground truth only
            T, T_flat = (
                np.array(view["T_world_cam"]),
                cv.robot_to_camera_pose(
                    *view["pose"], tiny_cfg.camera.mount_height, tiny_cfg.camera.pitch
                ),
            )
            a, b = np.radians(view["floor_tilt_deg"])
            np.testing.assert_allclose(
                T,
                cv.robot_to_camera_pose(
                    *view["pose"], tiny_cfg.camera.mount_height, tiny_cfg.camera.pitch, tilt=(a, b)
                ),
                atol=1e-12,
            )
            up = T[:3, :3].T @ [0, 0, 1.0]
            up_flat = T_flat[:3, :3].T @ [0, 0, 1.0]
            tilted += math.degrees(math.acos(min(1.0, up @ up_flat))) > 0.05
    assert tilted > 0
    plan.run(tiny_cfg)  # a flat floor: the records as before
    assert (
        "tilt_max"
        not in read_json(tiny_cfg.plan_dir / "stations.json")["stations"][0]["prior_bounds"]
    )


def test_a_finished_missions_plan_is_replanned_under_each_objective(tiny_world, tiny_cfg):
    from bench.plan_objectives import replan

    cfg = _auction_cfg(tiny_cfg)
    plan.run(cfg)
    rec = read_json(cfg.plan_dir / "plan.json")
    world = read_json(cfg.world_dir / "world.json")
    occupancy = read_occupancy(cfg.world_dir / "occupancy.npz")
    rows = replan(cfg, world, occupancy, weights=(0.5, 0.9))
    assert [(r["objective"], r["makespan_weight"]) for r in rows] == [
        ("distance", None),
        ("makespan", None),
        ("weighted", 0.5),
        ("weighted", 0.9),
    ]
    assert rows[0]["driven_m"] == rec["team_cost"] and rows[0]["makespan_s"] == rec["makespan"]
    assert {r["stations_captured"] for r in rows} == {rec["coverage"]["captured"]}
