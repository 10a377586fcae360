"""Plan metrics: team cost against the reference solvers, makespan, tasks done, deals, events."""

from __future__ import annotations

from collections import Counter

from pipeline.config import Config
from pipeline.io import read_json, read_stations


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
        "deals": dict(Counter(e["deal"] for e in deals)),
        "num_deals": len(deals),
        "num_failures": sum(1 for e in events if e["kind"] == "failure"),
        "num_discoveries": sum(1 for e in events if e["kind"] == "discovery"),
        "wall_coverage": rec.get("coverage", {}).get("wall_share"),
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
