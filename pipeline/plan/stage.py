"""The plan stage's driver (what it does: `pipeline.plan`)."""

from __future__ import annotations

import logging
import math
from pathlib import Path

import numpy as np

from pipeline import conventions as cv
from pipeline.config import Config, ConfigError, StationConfig
from pipeline.io import (
    read_json,
    read_occupancy,
    staged_outputs,
    write_json,
    write_stations,
)
from pipeline.plan.mounts import error_bounds, viewpoint_record

log = logging.getLogger(__name__)


def prior_bounds(
    xy_std: float, yaw_std: float, baseline: float, bound_sigma: float
) -> dict[str, float]:
    """Bounds on the error of a pair's prior relative pose.

    Two independent pose beliefs with per-axis position noise ``xy_std`` and
    heading noise ``yaw_std`` give a relative heading error of std
    ``sqrt(2) * yaw_std`` and a relative planar translation error whose larger
    per-axis std is ``sqrt(2 xy_std^2 + (baseline * yaw_std)^2)`` (the left
    robot's heading error swings the baseline). The bounds are ``bound_sigma``
    times these.
    """
    return {
        "dtheta_max": bound_sigma * math.sqrt(2.0) * yaw_std,
        "dT_max": bound_sigma * math.sqrt(2.0 * xy_std**2 + (baseline * yaw_std) ** 2),
    }


def _free_at(grid: np.ndarray, origin: np.ndarray, resolution: float, x: float, y: float) -> bool:
    ix, iy = cv.world_to_grid(np.array([[x, y]]), origin, resolution)[0]
    inside = 0 <= iy < grid.shape[0] and 0 <= ix < grid.shape[1]
    return bool(inside and grid[iy, ix] == 0)


def manual_stations(cfg: Config, world: dict, occupancy: dict) -> list[dict]:
    """Station records for the stations listed in ``cfg.plan.stations`` (``world``: world.json).

    Raises:
        ConfigError: a viewpoint stands outside the free space of the occupancy grid.
    """
    pcfg = cfg.plan
    rng = np.random.default_rng(pcfg.seed)
    yaw_std = math.radians(pcfg.prior_yaw_std_deg)
    grid, origin, res = occupancy["grid"], occupancy["origin"], float(occupancy["resolution"])
    mount_bounds = error_bounds(cfg, world)[0]
    records = []
    for i, st in enumerate(pcfg.stations):
        st: StationConfig
        views = {}
        for side in ("left", "right"):
            vp = getattr(st, side)
            if not _free_at(grid, origin, res, vp.x, vp.y):
                raise ConfigError(
                    f"{cfg.path}: plan.stations[{i}].{side}: ({vp.x}, {vp.y}) is not free floor "
                    f"for a robot (wall, furniture or outside the building)"
                )
            pose = np.array([vp.x, vp.y, vp.yaw])
            noise = np.array([*rng.normal(0.0, pcfg.prior_xy_std, 2), rng.normal(0.0, yaw_std)])
            prior = pose + noise
            prior[2] = float(cv.wrap_angle(prior[2]))
            views[side] = viewpoint_record(cfg, world, vp.robot, pose, prior)
        T_lr = cv.relative_pose(
            np.array(views["left"]["T_world_cam"]), np.array(views["right"]["T_world_cam"])
        )
        if T_lr[0, 3] <= 0:
            raise ConfigError(
                f"{cfg.path}: plan.stations[{i}]: the right viewpoint is not to the right of the "
                f"left camera (x = {T_lr[0, 3]:.2f} m in the left camera frame); swap them"
            )
        baseline = math.hypot(st.right.x - st.left.x, st.right.y - st.left.y)
        records.append(
            {
                "id": st.id,
                "robots": [st.left.robot, st.right.robot],
                "left": views["left"],
                "right": views["right"],
                "baseline": baseline,
                "prior_bounds": {
                    **prior_bounds(pcfg.prior_xy_std, yaw_std, baseline, pcfg.bound_sigma),
                    **mount_bounds,
                },
            }
        )
    return records


def _plan_record(stations: list[dict]) -> dict:
    """``plan.json`` for manual mode: tours in listed order, travel as straight lines."""
    tours: dict[str, list[str]] = {}
    starts: dict[str, list[float]] = {}
    length: dict[str, float] = {}
    last: dict[str, np.ndarray] = {}
    paths: dict[str, list] = {}
    for st in stations:
        for side in ("left", "right"):
            vp = st[side]
            r = vp["robot"]
            pose = np.array(vp["pose"])
            starts.setdefault(r, vp["pose"])
            tours.setdefault(r, []).append(st["id"])
            length[r] = length.get(r, 0.0) + (
                float(np.hypot(*(pose[:2] - last[r][:2]))) if r in last else 0.0
            )
            if r in last:
                paths.setdefault(r, []).append([last[r][:2].tolist(), pose[:2].tolist()])
            last[r] = pose
    return {
        "mode": "manual",
        "metric": "euclidean",
        "robots": [{"id": r, "start": starts[r], "failed_at": None} for r in sorted(tours)],
        "tasks": [
            {
                "id": st["id"],
                "kind": "station",
                "points": [st["left"]["pose"][:2], st["right"]["pose"][:2]],
                "appeared_at": 0.0,
                "holders": st["robots"],
                "done": True,
            }
            for st in stations
        ],
        "tours": {r: tours[r] for r in sorted(tours)},
        "team_cost": sum(length.values()),
        "makespan": max(length.values(), default=0.0),
        "references": {"greedy": None, "near_optimal": None},
        "paths": paths,
        "log": [],
    }


def run(
    cfg: Config, round_index: int | None = None, previous: Path | None = None
) -> dict[str, Path]:
    """Plan the mission and write ``stations.json`` and ``plan.json``.

    ``round_index``: an exploration round's plan (`pipeline.plan.explore`), every station
    so far and ``mission.npz``; ``previous``: the last round's folder (plan/, map/,
    floorplan/), for rounds after the first.

    Raises:
        ConfigError: rounds without ``plan.explore.rounds`` > 1, or a round after the first
            without ``previous``.
    """
    world_dir = cfg.world_dir
    world = read_json(world_dir / "world.json")  # the world stage must have run
    occupancy = read_occupancy(world_dir / "occupancy.npz")  # the world stage's
    state = None
    if round_index is not None:
        from pipeline.plan import auction_plan, explore

        if cfg.plan.explore.rounds < 2:
            raise ConfigError(
                f"{cfg.path}: plan.explore.rounds: {cfg.plan.explore.rounds}; --round plans an "
                f"exploration round, which needs 2 or more"
            )
        if round_index == 0:
            stations, plan_rec, end = auction_plan.plan(cfg, world, occupancy)
            plan_rec["explore"] = explore.first_round(plan_rec, stations, cfg)
            state = explore.state_arrays(end)
        elif previous is None:
            raise ConfigError(f"--round {round_index}: needs --previous, the last round's folder")
        else:
            stations, plan_rec, state = explore.plan_round(
                cfg, world, occupancy, Path(previous), round_index
            )
    elif cfg.plan.mode == "auction":
        from pipeline.plan import auction_plan

        stations, plan_rec, _ = auction_plan.plan(cfg, world, occupancy)
    else:
        stations = manual_stations(cfg, world, occupancy)
        if not stations:
            raise ConfigError(f"{cfg.path}: plan.stations: no stations listed for manual mode")
        plan_rec = _plan_record(stations)
    K = cv.intrinsics_from_fov(cfg.camera.width, cfg.camera.height, cfg.camera.hfov)
    camera = {
        "K": K,
        "width": cfg.camera.width,
        "height": cfg.camera.height,
        "mount_height": cfg.camera.mount_height,
        "mount_pitch": cfg.camera.pitch,
    }
    with staged_outputs(cfg.plan_dir) as tmp:
        write_stations(tmp, camera, stations)
        write_json(tmp / "plan.json", plan_rec)
        if state is not None:
            np.savez_compressed(tmp / "mission.npz", **state)
    log.info("plan: %d stations (%s mode)", len(stations), cfg.plan.mode)
    return {"stations": cfg.plan_dir / "stations.json", "plan": cfg.plan_dir / "plan.json"}
