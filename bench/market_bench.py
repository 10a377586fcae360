"""Plan time and the market's team cost against OR-Tools on random euclidean instances."""

import time

import numpy as np

from pipeline.plan import market as mk
from pipeline.plan import references
from pipeline.plan.costs import euclidean_matrix

SIZES = ((20, 4), (20, 8), (50, 4), (50, 8), (100, 4), (100, 8))
SEEDS = range(5)


def run() -> list[dict]:
    rows = []
    for n_tasks, n_robots in SIZES:
        ratios, greedy, seconds = [], [], []
        for seed in SEEDS:
            rng = np.random.default_rng(seed)
            D = euclidean_matrix(rng.uniform(0.0, 30.0, (n_robots + n_tasks, 2)))
            t0 = time.perf_counter()
            m = mk.city_market(
                D, [f"r{i}" for i in range(n_robots)], [f"t{i}" for i in range(n_tasks)]
            )
            res = mk.solve(m)
            seconds.append(time.perf_counter() - t0)
            near = references.near_optimal(D, n_robots, time_limit_s=5.0)
            ratios.append(res["market"] / near)
            greedy.append(res["greedy"] / near)
        rows.append(
            {
                "tasks": n_tasks,
                "robots": n_robots,
                "seeds": len(SEEDS),
                "plan_seconds_mean": float(np.mean(seconds)),
                "plan_seconds_max": float(np.max(seconds)),
                "market_over_ortools_mean": float(np.mean(ratios)),
                "market_over_ortools_max": float(np.max(ratios)),
                "greedy_over_ortools_mean": float(np.mean(greedy)),
            }
        )
    return rows


def table(rows: list[dict]) -> str:
    lines = [
        "| tasks | robots | plan s (mean/max) | market / OR-Tools (mean/max) | greedy / OR-Tools |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['tasks']} | {r['robots']} "
            f"| {r['plan_seconds_mean']:.2f} / {r['plan_seconds_max']:.2f} "
            f"| {r['market_over_ortools_mean']:.3f} / {r['market_over_ortools_max']:.3f} "
            f"| {r['greedy_over_ortools_mean']:.3f} |"
        )
    return "\n".join(lines) + "\n"
