"""A finished run's mission planned again under each market objective (plan stage only).

Run as ``python -m bench.plan_objectives RUN [--weight W ...]`` in the folder that holds
``results/RUN``; prints one JSON object. The plan stage's mission (stations, market,
schedule, failures and discoveries) is replanned on the run's world with
``plan.objective`` distance, makespan, and weighted at each ``--weight`` (default 0.5),
the rest of the run's plan config as it was: per objective the distance driven, the
mission's makespan, the tasks per robot and the stations captured. Only the plan is
replanned: what it would do to the maps needs the whole mission run with the setting.
The run itself is not touched.
"""

import argparse
import dataclasses
import json

from pipeline import config as config_mod
from pipeline.io import read_json_plain, read_occupancy
from pipeline.plan import auction_plan


def replan(cfg: config_mod.Config, world: dict, occupancy: dict, weights=(0.5,)) -> list[dict]:
    """The mission's plan under each objective, summed up."""
    settings = [("distance", 0.5), ("makespan", 0.5)] + [("weighted", w) for w in weights]
    rows = []
    for name, w in settings:
        pcfg = dataclasses.replace(cfg.plan, objective=name, makespan_weight=w)
        records, plan, _ = auction_plan.plan(dataclasses.replace(cfg, plan=pcfg), world, occupancy)
        rows.append(
            {
                "objective": name,
                "makespan_weight": w if name == "weighted" else None,
                "driven_m": plan["team_cost"],
                "makespan_s": plan["makespan"],
                "tasks_per_robot": {r: len(t) for r, t in plan["tours"].items()},
                "stations_captured": len(records),
                "tasks_done": sum(1 for t in plan["tasks"] if t["done"]),
                "plan_seconds": plan["plan_seconds"],
            }
        )
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--weight", type=float, action="append", default=None)
    args = ap.parse_args(argv)
    cfg = config_mod.load(f"results/{args.run}/config/plan.yaml")
    if cfg.plan.mode != "auction":
        raise SystemExit(f"results/{args.run}: plan.mode is {cfg.plan.mode!r}; nothing to replan")
    world = read_json_plain(cfg.world_dir / "world.json")
    occupancy = read_occupancy(cfg.world_dir / "occupancy.npz")
    rows = replan(cfg, world, occupancy, tuple(args.weight or (0.5,)))
    print(json.dumps({"run": args.run, "objectives": rows}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
