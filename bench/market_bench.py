"""The market against reference solvers on random euclidean instances.

`run`: plan time and team cost (distance objective) against OR-Tools.
`objectives`: each `plan.objective` against the exact optimum on small
instances, and against OR-Tools on larger ones.
"""

import time

import numpy as np

from pipeline.plan import market as mk
from pipeline.plan import references
from pipeline.vision.routes import euclidean_matrix

SIZES = ((20, 4), (20, 8), (50, 4), (50, 8), (100, 4), (100, 8))
SEEDS = range(5)
EXACT_SIZES = ((8, 3), (10, 4))  # (tasks, robots): references.optimal's reach
EXACT_SEEDS = range(10)
NEAR_SIZES = ((20, 4), (50, 8))
NEAR_SECONDS = 2.0  # OR-Tools' limit per start (two starts with a makespan part)
VISIT_COST = 5.0 * 0.5  # the default plan.dwell (s) at the default plan.speed (m/s)
WEIGHT = 0.5


def _instance(seed: int, n_tasks: int, n_robots: int):
    rng = np.random.default_rng(seed)
    D = euclidean_matrix(rng.uniform(0.0, 30.0, (n_robots + n_tasks, 2)))
    market = mk.city_market(
        D, [f"r{i}" for i in range(n_robots)], [f"t{i}" for i in range(n_tasks)]
    )
    return D, market


def run() -> list[dict]:
    rows = []
    for n_tasks, n_robots in SIZES:
        ratios, greedy, seconds = [], [], []
        for seed in SEEDS:
            D, m = _instance(seed, n_tasks, n_robots)
            t0 = time.perf_counter()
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


def objectives() -> list[dict]:
    """Market over reference per objective: exact on small instances, OR-Tools on larger."""
    rows = []
    cases = [(size, "exact", EXACT_SEEDS) for size in EXACT_SIZES]
    cases += [(size, "OR-Tools", SEEDS) for size in NEAR_SIZES]
    for (n_tasks, n_robots), reference, seeds in cases:
        # distance against OR-Tools is `run`'s table, at 5 s
        for name in mk.OBJECTIVES if reference == "exact" else mk.OBJECTIVES[1:]:
            objective = mk.Objective(name, WEIGHT, visit_cost=VISIT_COST)
            ratios, greedy, seconds, makespans = [], [], [], []
            for seed in seeds:
                D, m = _instance(seed, n_tasks, n_robots)
                m.objective = objective
                t0 = time.perf_counter()
                res = mk.solve(m)
                seconds.append(time.perf_counter() - t0)
                ref = (
                    references.optimal(D, n_robots, objective)
                    if reference == "exact"
                    else references.near_optimal(D, n_robots, NEAR_SECONDS, objective)
                )
                ratios.append(res["market"] / ref)
                greedy.append(res["greedy"] / ref)
                makespans.append(max(m.work(r) for r in m.robots))
            rows.append(
                {
                    "objective": name,
                    "reference": reference,
                    "tasks": n_tasks,
                    "robots": n_robots,
                    "seeds": len(seeds),
                    "market_over_reference_median": float(np.median(ratios)),
                    "market_over_reference_max": float(np.max(ratios)),
                    "at_reference": int(sum(r <= 1.0 + 1e-6 for r in ratios)),
                    "greedy_over_reference_median": float(np.median(greedy)),
                    "longest_work_m_median": float(np.median(makespans)),
                    "plan_seconds_max": float(np.max(seconds)),
                }
            )
    return rows


def objectives_table(rows: list[dict]) -> str:
    lines = [
        f"Objectives (`plan.objective`; weighted: makespan weight {WEIGHT}; a visit costs "
        f"{VISIT_COST} m of work, the default dwell at the default speed)",
        "",
        "| objective | tasks | robots | reference | market / reference (median / worst) "
        "| at the reference | greedy / reference (median) | longest work m (median) "
        "| plan s (max) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['objective']} | {r['tasks']} | {r['robots']} | {r['reference']} "
            f"| {r['market_over_reference_median']:.3f} / {r['market_over_reference_max']:.3f} "
            f"| {r['at_reference']}/{r['seeds']} | {r['greedy_over_reference_median']:.3f} "
            f"| {r['longest_work_m_median']:.1f} | {r['plan_seconds_max']:.2f} |"
        )
    return "\n".join(lines) + "\n"
