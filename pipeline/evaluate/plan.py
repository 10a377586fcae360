"""Plan metrics: the market against its references, tasks done, deals, events, routes.

The driven routes are checked against the GT occupancy.
"""

from __future__ import annotations

import itertools
from collections import Counter

import numpy as np

from pipeline import conventions as cv
from pipeline.config import Config
from pipeline.io import read_json, read_occupancy, read_stations

MAX_LISTED = 10


def route_collisions(paths: dict[str, list], occupancy: dict) -> dict:
    """The driven routes against an occupancy grid (obstacles grown by the robot radius).

    A leg that passes through an occupied cell, or off the grid, collides: the
    robot's body would touch a wall or furniture there (`cv.segment_cells`:
    every cell a straight piece crosses, and the corners it touches).

    Returns:
        ``legs``, ``legs_colliding``, ``colliding_m`` (length of route on occupied
        cells), ``collision_free``, and up to `MAX_LISTED` ``collisions``
        (robot, leg index, an occupied cell's centre on it).
    """
    grid, origin, res = occupancy["grid"], occupancy["origin"], occupancy["resolution"]
    legs = colliding = 0
    colliding_m = 0.0
    listed = []
    for robot in sorted(paths):
        for k, leg in enumerate(paths[robot]):
            pts = np.asarray(leg, dtype=np.float64).reshape(-1, 2)
            legs += 1
            pieces = [cv.segment_cells(a, b, origin, res) for a, b in itertools.pairwise(pts)]
            if not pieces:
                continue
            cells = np.vstack([c for c, _ in pieces])
            lengths = np.concatenate([m for _, m in pieces])
            hit = cv.cell_values(grid, cells, outside=cv.OCCUPIED) != cv.FREE
            if hit.any():
                colliding += 1
                colliding_m += float(lengths[hit].sum())
                if len(listed) < MAX_LISTED:
                    centre = cv.grid_to_world(cells[hit][:1], origin, res)[0]
                    listed.append({"robot": robot, "leg": k, "xy": centre.tolist()})
    return {
        "legs": legs,
        "legs_colliding": colliding,
        "colliding_m": colliding_m,
        "collision_free": colliding == 0,
        "collisions": listed,
    }


def _knowledge(rec: dict) -> dict:
    """The planner's knowledge: mode, obstacles met, tasks that became unreachable."""
    k = rec.get("knowledge") or {"mode": "oracle", "blocked": 0, "unreachable": []}
    out = {
        "mode": k["mode"],
        "num_blocked": k.get("blocked", 0),
        "cells_mapped": k.get("cells_mapped", 0),
        "num_unreachable": len(k.get("unreachable", [])),
        "unreachable": k.get("unreachable", []),
        "num_stand_ins": rec.get("coverage", {}).get("stand_ins", 0),
    }
    if k.get("outline"):
        out["outline_error_m"] = k["outline"]["error_m"]
        shifts = [abs(s["shift_m"]) for s in k["outline"]["shifts"]]
        out["outline_wall_error_median_m"] = float(np.median(shifts)) if shifts else None
        out["outline_walls"] = [[*w["p0"], *w["p1"]] for w in k["outline"]["walls"]]
    return out


def plan_metrics(cfg: Config) -> dict:
    """Metrics of ``results/<run>/plan``."""
    rec = read_json(cfg.plan_dir / "plan.json")
    stations = read_stations(cfg.plan_dir, truth=True)["stations"]
    tasks = rec["tasks"]
    deals = [e for e in rec["log"] if e["kind"] == "deal"]
    base = rec["references"]
    events = rec.get("events", [])
    return {
        "mode": rec["mode"],
        "num_robots": len(rec["robots"]),
        "num_tasks": len(tasks),
        "num_tasks_appeared": sum(1 for t in tasks if t.get("appeared", True)),
        "num_tasks_done": sum(1 for t in tasks if t["done"]),
        "num_stations_captured": len(stations),
        "team_cost_m": rec["team_cost"],
        "makespan_s": rec["makespan"],
        "greedy_cost_m": base.get("greedy"),
        "market_cost_initial_m": base.get("market_initial"),
        "near_optimal_cost_m": base.get("near_optimal"),
        "market_over_near_optimal": base.get("market_over_near_optimal"),
        "market_gain_over_greedy": (
            1.0 - base["market_initial"] / base["greedy"]
            if base.get("greedy") and base.get("market_initial") is not None
            else None
        ),
        # what the market minimised, in metres (time as metres at the robots' speed)
        "objective": rec.get("objective", {"name": "distance"}),
        "deals": dict(Counter(e["deal"] for e in deals)),
        "num_deals": len(deals),
        "num_failures": sum(1 for e in events if e["kind"] == "failure"),
        "num_discoveries": sum(1 for e in events if e["kind"] == "discovery"),
        "wall_coverage": rec.get("coverage", {}).get("wall_share"),
        # what the planner knew (plan.knowledge), and what the robots found it lacked
        "knowledge": _knowledge(rec),
        "routes": (
            route_collisions(rec.get("paths", {}), read_occupancy(cfg.world_dir / "occupancy.npz"))
            if rec["mode"] == "auction"
            else {
                "collision_free": None,
                "reason": "manual mode: travel is drawn as straight lines between the "
                "listed stations, not planned on the occupancy grid",
            }
        ),
        "plan_seconds": rec.get("plan_seconds"),
        "prior_bounds": [{"id": s["id"], **s["prior_bounds"]} for s in stations],
        # For the report's drawings.
        "robots": [
            {
                **r,
                "travelled": rec.get("travelled", {}).get(r["id"]),
                "tour": rec["tours"].get(r["id"], []),
            }
            for r in rec["robots"]
        ],
        "tasks": tasks,
        "paths": rec.get("paths", {}),
        "events": events,
        "snapshots": rec.get("snapshots", []),
        "deal_timeline": [
            {k: e.get(k) for k in ("t", "deal", "seller", "buyer", "tasks", "price")} for e in deals
        ],
        "accounts": rec.get("accounts", {}),
        "stations": [
            {
                "id": s["id"],
                "robots": s["robots"],
                "left": s["left"]["pose"],
                "right": s["right"]["pose"],
            }
            for s in stations
        ],
    }
