"""Reference solutions of the single-robot-task problem the market solves.

Open paths, one from each robot's start, that together visit every task once,
at the least `Objective` (total distance, makespan or a weighted sum).
`optimal` is exact (Held-Karp over subsets, small instances only);
`near_optimal` is OR-Tools' routing solver with guided local search.
Robots are nodes ``0..R-1`` of the cost matrix, tasks ``R..R+T-1``.
"""

from __future__ import annotations

import itertools

import numpy as np

from pipeline.plan.market import EPS, Objective

MAX_EXACT_TASKS = 10
WEIGHT_SCALE = 10_000  # OR-Tools' integer weights of the arcs and of the span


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


def _pareto(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The (sum, longest) pairs no other pair beats in both."""
    out: list[tuple[float, float]] = []
    for total, longest in sorted(points):
        if not out or longest < out[-1][1] - EPS:
            out.append((total, longest))
    return out


def optimal(D: np.ndarray, n_robots: int, objective: Objective | None = None) -> float:
    """Exact least objective (small instances).

    Per robot, Held-Karp gives the shortest open path through every subset of
    tasks; a dynamic programme over subsets then splits the tasks between the
    robots, keeping for each subset the pairs (summed length, longest work) that
    no other split beats in both. Every objective is monotone in both, so its
    optimum is among them.

    Raises:
        ValueError: more than `MAX_EXACT_TASKS` tasks.
    """
    objective = objective or Objective()
    n_tasks = D.shape[0] - n_robots
    if n_tasks > MAX_EXACT_TASKS:
        raise ValueError(f"exact solution limited to {MAX_EXACT_TASKS} tasks, got {n_tasks}")
    tasks = list(range(n_robots, n_robots + n_tasks))
    visits = np.array([bin(m).count("1") for m in range(1 << n_tasks)], dtype=np.float64)
    paths = [_open_path_costs(D, r, tasks) for r in range(n_robots)]
    full = (1 << n_tasks) - 1
    w = objective.weight

    def work(r, sub):
        return float(paths[r][sub] + objective.visit_cost * visits[sub])

    # fronts[mask]: (sum, longest) pairs of the robots so far covering exactly mask
    fronts = [
        [(float(paths[0][m]), work(0, m))] if np.isfinite(paths[0][m]) else []
        for m in range(full + 1)
    ]
    for r in range(1, n_robots):
        nxt = []
        for mask in range(full + 1):
            points = []
            sub = mask
            while True:
                if np.isfinite(paths[r][sub]):
                    length, longest = float(paths[r][sub]), work(r, sub)
                    points += [(t + length, max(m, longest)) for t, m in fronts[mask ^ sub]]
                if sub == 0:
                    break
                sub = (sub - 1) & mask
            front = _pareto(points)
            if w == 0.0:
                front = front[:1]
            nxt.append(front)
        fronts = nxt
    if not fronts[full]:
        return float("inf")
    return min((1.0 - w) * t + w * m for t, m in fronts[full])


def near_optimal(
    D: np.ndarray, n_robots: int, time_limit_s: float = 1.0, objective: Objective | None = None
) -> float | None:
    """OR-Tools routing: open paths from each start at the least objective; None if none found.

    Path lengths are rounded to millimetres for the solver, and a robot's work is
    a routing dimension whose global span the solver weighs against the arc
    lengths. The returned objective is recomputed from ``D`` on the solver's tours.
    The objective's weights are quantised to 1e-4 for the solver (under the makespan
    it minimises the longest work plus 1e-4 of the total length).
    Guided local search starts from the cheapest-arc paths; an objective with a
    makespan part is solved again from parallel cheapest insertion (it balances
    the robots from the start), each run with the whole time limit, and the
    better result is kept.
    """
    from ortools.constraint_solver import routing_enums_pb2

    objective = objective or Objective()
    strategy = routing_enums_pb2.FirstSolutionStrategy
    starts = [strategy.PATH_CHEAPEST_ARC]
    if objective.weight > 0.0:
        starts.append(strategy.PARALLEL_CHEAPEST_INSERTION)
    values = [_route(D, n_robots, time_limit_s, objective, first) for first in starts]
    return min((v for v in values if v is not None), default=None)


def _route(
    D: np.ndarray, n_robots: int, time_limit_s: float, objective: Objective, first: int
) -> float | None:
    from ortools.constraint_solver import pywrapcp, routing_enums_pb2

    n = D.shape[0]
    end = n  # a dummy node every path ends at for free: open paths
    big = 10**9
    scaled = np.full((n + 1, n + 1), big, dtype=np.int64)
    finite = np.isfinite(D)
    scaled[:n, :n][finite] = np.round(D[finite] * 1000.0).astype(np.int64)
    scaled[:n, end] = 0
    scaled[end, end] = 0
    visit = np.zeros(n + 1, dtype=np.int64)
    visit[n_robots:n] = round(objective.visit_cost * 1000.0)
    manager = pywrapcp.RoutingIndexManager(n + 1, n_robots, list(range(n_robots)), [end] * n_robots)
    routing = pywrapcp.RoutingModel(manager)
    # the longest work enters as a span cost, the weights quantised to 1e-4; under the
    # makespan an arc cost of 1e-4 keeps spare tours short
    w = objective.weight
    if w == 0.0:
        arc_weight, span_weight = 1, 0
    else:
        arc_weight, span_weight = max(1, round(WEIGHT_SCALE * (1.0 - w))), round(WEIGHT_SCALE * w)

    def cost(i, j):
        return arc_weight * int(scaled[manager.IndexToNode(i), manager.IndexToNode(j)])

    def work(i, j):
        a, b = manager.IndexToNode(i), manager.IndexToNode(j)
        return int(scaled[a, b] + visit[a])

    routing.SetArcCostEvaluatorOfAllVehicles(routing.RegisterTransitCallback(cost))
    if span_weight:
        routing.AddDimension(routing.RegisterTransitCallback(work), 0, 10**15, True, "work")
        routing.GetDimensionOrDie("work").SetGlobalSpanCostCoefficient(span_weight)
    for r in range(n_robots):  # other robots' starts are not tasks
        for other in range(n_robots):
            if other != r:
                routing.VehicleVar(manager.NodeToIndex(other)).RemoveValue(r)
    params = pywrapcp.DefaultRoutingSearchParameters()
    params.first_solution_strategy = first
    params.local_search_metaheuristic = (
        routing_enums_pb2.LocalSearchMetaheuristic.GUIDED_LOCAL_SEARCH
    )
    params.time_limit.FromMilliseconds(int(time_limit_s * 1000))
    solution = routing.SolveWithParameters(params)
    if solution is None:
        return None
    lengths, visits, total = [], [], 0.0
    for r in range(n_robots):
        idx = routing.Start(r)
        prev = manager.IndexToNode(idx)
        idx = solution.Value(routing.NextVar(idx))
        length, count = 0.0, 0
        while not routing.IsEnd(idx):
            node = manager.IndexToNode(idx)
            length += float(D[prev, node])
            total += float(D[prev, node])
            count += 1
            prev = node
            idx = solution.Value(routing.NextVar(idx))
        lengths.append(length)
        visits.append(count)
    return total if w == 0.0 else objective.value(lengths, visits)


def brute_force_tours(D: np.ndarray, n_robots: int, objective: Objective | None = None) -> float:
    """Exact minimum by enumerating assignments and orders (tests cross-check `optimal`)."""
    objective = objective or Objective()
    n_tasks = D.shape[0] - n_robots
    best = np.inf
    for assign in itertools.product(range(n_robots), repeat=n_tasks):
        lengths, visits = [], []
        for r in range(n_robots):
            mine = [n_robots + i for i, a in enumerate(assign) if a == r]
            lengths.append(
                min(
                    D[r, p[0]] + sum(D[a, b] for a, b in itertools.pairwise(p))
                    for p in itertools.permutations(mine)
                )
                if mine
                else 0.0
            )
            visits.append(len(mine))
        best = min(best, objective.value(lengths, visits))
    return float(best)
