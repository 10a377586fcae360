"""Stand-alone market: ``colony auction --instance IN.json --out OUT.json``.

IN: ``{"robots": [{"id": "r0", "start": [x, y]}], "tasks": [{"id": "t0",
"position": [x, y]}], "metric": "euclidean"}``, or ``"metric": "grid"`` with
``"grid": "path/to/occupancy.npz"`` (8-connected shortest paths). Optional
``"speed"`` (m/s, default 1) and ``"dwell"`` (s at each task, default 0) for the
makespan, ``"objective"`` (``"distance"``, the default, ``"makespan"`` or
``"weighted"``) with ``"makespan_weight"`` (weighted only, default 0.5), and
``"near_optimal_seconds"`` (OR-Tools' time limit, default 1). Tours are open paths
from each start.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from pipeline.io import InputError, read_json_plain, read_occupancy, write_json
from pipeline.plan import market as mk
from pipeline.plan import references
from pipeline.vision.routes import GridCosts, euclidean_matrix


def _points(items: list, key: str, what: str, path: str) -> np.ndarray:
    pts = []
    for i, item in enumerate(items):
        if not isinstance(item, dict) or "id" not in item or key not in item:
            raise InputError(f'{path}: {what}[{i}]: expected an object with "id" and "{key}"')
        p = item[key]
        if not (
            isinstance(p, list) and len(p) >= 2 and all(isinstance(v, int | float) for v in p[:2])
        ):
            raise InputError(f"{path}: {what}[{i}].{key}: expected [x, y], got {p!r}")
        pts.append(p[:2])
    return np.array(pts, dtype=np.float64).reshape(-1, 2)


def cost_matrix(instance: dict, points: np.ndarray, path: str) -> np.ndarray:
    """Travel costs between all points by the instance's metric."""
    metric = instance.get("metric", "euclidean")
    if metric == "euclidean":
        return euclidean_matrix(points)
    if metric == "grid":
        grid_path = instance.get("grid")
        if not isinstance(grid_path, str):
            raise InputError(f'{path}: metric "grid" needs "grid": path of an occupancy .npz')
        grid_file = (
            (Path(path).parent / grid_path)
            if not Path(grid_path).is_absolute()
            else Path(grid_path)
        )
        if not grid_file.is_file():
            raise InputError(f"{path}: grid: {grid_file} not found")
        occ = read_occupancy(grid_file)
        costs = GridCosts(occ["grid"], occ["origin"], occ["resolution"])
        return costs.matrix(points)
    raise InputError(f'{path}: metric: expected "euclidean" or "grid", got {metric!r}')


def _number(instance: dict, key: str, default: float, path: str, above_zero: bool) -> float:
    value = instance.get(key, default)
    if (
        not isinstance(value, int | float)
        or isinstance(value, bool)
        or value < 0
        or (above_zero and value == 0)
    ):
        bound = "> 0" if above_zero else ">= 0"
        raise InputError(f"{path}: {key}: expected a number {bound}, got {value!r}")
    return float(value)


def solve_instance(instance: dict, path: str = "instance") -> dict:
    """Run the market on an instance; the result has the form docs/DESIGN.md gives.

    Raises:
        InputError: the instance is malformed, or a task no robot can reach.
    """
    for key in ("robots", "tasks"):
        if not isinstance(instance.get(key), list) or not instance[key]:
            raise InputError(f"{path}: {key}: expected a non-empty list")
    starts = _points(instance["robots"], "start", "robots", path)
    positions = _points(instance["tasks"], "position", "tasks", path)
    robots = [str(r["id"]) for r in instance["robots"]]
    tasks = [str(t["id"]) for t in instance["tasks"]]
    for what, ids in (("robots", robots), ("tasks", tasks)):
        if len(set(ids)) != len(ids):
            raise InputError(f"{path}: {what}: ids are not unique")
    D = cost_matrix(instance, np.vstack([starts, positions]), path)
    n = len(robots)
    for i, t in enumerate(tasks):
        if not np.isfinite(D[:n, n + i]).any():
            raise InputError(
                f"{path}: task {t!r} at {positions[i].tolist()} cannot be reached by any robot"
            )
    speed = _number(instance, "speed", 1.0, path, above_zero=True)
    dwell = _number(instance, "dwell", 0.0, path, above_zero=False)
    try:
        objective = mk.Objective(
            instance.get("objective", "distance"),
            _number(instance, "makespan_weight", 0.5, path, above_zero=False),
            visit_cost=dwell * speed,
        )
    except (TypeError, ValueError) as e:
        raise InputError(f"{path}: {e}") from None
    t0 = time.perf_counter()
    market = mk.city_market(D, robots, tasks)
    market.objective = objective
    result = mk.solve(market)
    plan_seconds = time.perf_counter() - t0
    near = references.near_optimal(
        D, n, float(instance.get("near_optimal_seconds", 1.0)), objective
    )
    costs = {r: market.cost(r) for r in robots}
    value = result["market"]
    return {
        "tours": market.tour_labels(),
        "objective": objective.name,
        "objective_value": value,
        "team_cost": market.team_cost(),
        "makespan": max(market.work(r) for r in robots) / speed,
        "tour_costs": costs,
        "accounts": market.accounts_dict(),
        "references": {
            "greedy": result["greedy"],
            "near_optimal": near,
            "market_over_near_optimal": value / near if near else None,
        },
        "deals": result["deals"],
        "plan_seconds": plan_seconds,
        "log": market.log,
    }


def run(instance_path: str | Path, out_path: str | Path) -> Path:
    """Solve the instance file and write the result file."""
    instance = read_json_plain(instance_path)
    write_json(out_path, solve_instance(instance, str(instance_path)))
    return Path(out_path)
