"""Reference solutions of the single-robot-task problem the market solves.

Min-sum of open paths, one from each robot's start, that together visit every
task once. `optimal` is exact (Held-Karp over subsets, small instances only);
`near_optimal` is OR-Tools' routing solver with guided local search.
Robots are nodes ``0..R-1`` of the cost matrix, tasks ``R..R+T-1``.
"""

from __future__ import annotations

import itertools

import numpy as np

MAX_EXACT_TASKS = 10


def _open_path_costs(D: np.ndarray, start: int, tasks: list[int]) -> np.ndarray:
    """Cheapest open path from ``start`` through every subset of ``tasks`` (Held-Karp)."""
    n = len(tasks)
    full = 1 << n
    dp = np.full((full, n), np.inf)
    for j, t in enumerate(tasks):
        dp[1 << j, j] = D[start, t]
    for mask in range(1, full):
        for j in range(n):
            if not (mask >> j) & 1 or not np.isfinite(dp[mask, j]):
                continue
            for k in range(n):
                if (mask >> k) & 1:
                    continue
                nxt = mask | (1 << k)
                c = dp[mask, j] + D[tasks[j], tasks[k]]
                if c < dp[nxt, k]:
                    dp[nxt, k] = c
    best = dp.min(axis=1)
    best[0] = 0.0
    return best


def optimal(D: np.ndarray, n_robots: int) -> float:
    """Exact minimum team cost (small instances).

    Raises:
        ValueError: more than `MAX_EXACT_TASKS` tasks.
    """
    n_tasks = D.shape[0] - n_robots
    if n_tasks > MAX_EXACT_TASKS:
        raise ValueError(f"exact solution limited to {MAX_EXACT_TASKS} tasks, got {n_tasks}")
    tasks = list(range(n_robots, n_robots + n_tasks))
    paths = [_open_path_costs(D, r, tasks) for r in range(n_robots)]
    full = (1 << n_tasks) - 1
    best = paths[0].copy()  # best[mask]: robots so far cover exactly mask
    for r in range(1, n_robots):
        nxt = np.full_like(best, np.inf)
        for mask in range(full + 1):
            sub = mask
            while True:
                c = best[mask ^ sub] + paths[r][sub]
                if c < nxt[mask]:
                    nxt[mask] = c
                if sub == 0:
                    break
                sub = (sub - 1) & mask
        best = nxt
    return float(best[full])


def near_optimal(D: np.ndarray, n_robots: int, time_limit_s: float = 1.0) -> float | None:
    """OR-Tools routing: open paths from each start, min-sum; None if no solution.

    Costs are rounded to millimetres for the solver; the returned team cost is
    recomputed from ``D`` on the solver's tours.
    """
    from ortools.constraint_solver import pywrapcp, routing_enums_pb2

    n = D.shape[0]
    end = n  # a dummy node every path ends at for free: open paths
    big = 10**9
    scaled = np.full((n + 1, n + 1), big, dtype=np.int64)
    finite = np.isfinite(D)
    scaled[:n, :n][finite] = np.round(D[finite] * 1000.0).astype(np.int64)
    scaled[:n, end] = 0
    scaled[end, end] = 0
    manager = pywrapcp.RoutingIndexManager(n + 1, n_robots, list(range(n_robots)), [end] * n_robots)
    routing = pywrapcp.RoutingModel(manager)

    def cost(i, j):
        return int(scaled[manager.IndexToNode(i), manager.IndexToNode(j)])

    routing.SetArcCostEvaluatorOfAllVehicles(routing.RegisterTransitCallback(cost))
    for r in range(n_robots):  # other robots' starts are not tasks
        for other in range(n_robots):
            if other != r:
                routing.VehicleVar(manager.NodeToIndex(other)).RemoveValue(r)
    params = pywrapcp.DefaultRoutingSearchParameters()
    params.first_solution_strategy = routing_enums_pb2.FirstSolutionStrategy.PATH_CHEAPEST_ARC
    params.local_search_metaheuristic = (
        routing_enums_pb2.LocalSearchMetaheuristic.GUIDED_LOCAL_SEARCH
    )
    params.time_limit.FromMilliseconds(int(time_limit_s * 1000))
    solution = routing.SolveWithParameters(params)
    if solution is None:
        return None
    total = 0.0
    for r in range(n_robots):
        idx = routing.Start(r)
        prev = manager.IndexToNode(idx)
        idx = solution.Value(routing.NextVar(idx))
        while not routing.IsEnd(idx):
            node = manager.IndexToNode(idx)
            total += float(D[prev, node])
            prev = node
            idx = solution.Value(routing.NextVar(idx))
    return total


def brute_force_tours(D: np.ndarray, n_robots: int) -> float:
    """Exact minimum by enumerating assignments and orders (tests cross-check `optimal`)."""
    n_tasks = D.shape[0] - n_robots
    best = np.inf
    for assign in itertools.product(range(n_robots), repeat=n_tasks):
        total = 0.0
        for r in range(n_robots):
            mine = [n_robots + i for i, a in enumerate(assign) if a == r]
            if mine:
                total += min(
                    D[r, p[0]] + sum(D[a, b] for a, b in itertools.pairwise(p))
                    for p in itertools.permutations(mine)
                )
            if total >= best:
                break
        best = min(best, total)
    return float(best)
