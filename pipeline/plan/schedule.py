"""When each visit happens.

All tours run concurrently; a station is captured when both of its robots are
there (the first one waits).

The schedule is a longest-path problem on a precedence graph: one node per visit
(a station's two viewpoints share one node), edges along each robot's tour
weighted by travel and dwell time. A cycle means two robots would wait for each
other forever; `repair_deadlocks` breaks it by moving the blocking station
earlier in one tour.
"""

from __future__ import annotations

from collections import defaultdict

from pipeline.plan.market import Market


def _visit_key(market: Market, s: int) -> str:
    slot = market.slots[s]
    return slot.task  # a station's two slots share their task id


def earliest_times(
    market: Market, start_times: dict[str, float], speed: float, dwell: float
) -> tuple[dict[str, float] | None, list[str]]:
    """Capture time of every visit, or None and the visits stuck in a wait cycle.

    Returns:
        (capture time by task id, or None if deadlocked; task ids in the cycle).
    """
    preds: dict[str, list[tuple[str | None, float, str]]] = defaultdict(list)
    nodes: set[str] = set()
    for r, tour in market.tours.items():
        if r not in market.alive:
            continue
        prev_key, prev_node = None, market.robot_node[market.robots.index(r)]
        for s in tour:
            key = _visit_key(market, s)
            node = market.slots[s].node
            travel = float(market.D[prev_node, node]) / speed
            preds[key].append((prev_key, travel + (dwell if prev_key else 0.0), r))
            nodes.add(key)
            prev_key, prev_node = key, node
    indeg = {k: sum(1 for p, _, _ in preds[k] if p is not None) for k in nodes}
    succ: dict[str, list[str]] = defaultdict(list)
    for k in nodes:
        for p, _, _ in preds[k]:
            if p is not None:
                succ[p].append(k)
    ready = sorted(k for k in nodes if indeg[k] == 0)
    times: dict[str, float] = {}
    while ready:
        k = ready.pop()
        times[k] = max((times[p] if p is not None else start_times[r]) + w for p, w, r in preds[k])
        for n in succ[k]:
            indeg[n] -= 1
            if indeg[n] == 0:
                ready.append(n)
    stuck = sorted(nodes - set(times))
    return (times if not stuck else None), stuck


def repair_deadlocks(market: Market, start_times: dict[str, float], speed: float, dwell: float):
    """Reorder tours until every station can be captured; returns the capture times.

    Each repair takes a robot whose next pending visit is a station stuck in a
    cycle and moves that station to just before its partner's first stuck visit.
    """
    for _ in range(4 * len(market.slots) + 1):
        times, stuck = earliest_times(market, start_times, speed, dwell)
        if times is not None:
            return times
        stuck_set = set(stuck)
        for r in market.robots:
            tour = market.tours[r]
            pending = [s for s in tour if _visit_key(market, s) in stuck_set]
            if not pending:
                continue
            first = pending[0]
            task = market.slots[first].task
            partner = next(
                (
                    o
                    for o in market.robots
                    if o != r and any(market.slots[s].task == task for s in market.tours[o])
                ),
                None,
            )
            if partner is None:
                continue
            ptour = market.tours[partner]
            idx = next(i for i, s in enumerate(ptour) if market.slots[s].task == task)
            first_stuck = next(i for i, s in enumerate(ptour) if _visit_key(market, s) in stuck_set)
            if idx > first_stuck:
                ptour.insert(first_stuck, ptour.pop(idx))
                market.log.append(
                    {
                        "t": market.time,
                        "kind": "reorder",
                        "robot": partner,
                        "task": task,
                        "reason": f"deadlock: {r} waits for {partner} at {task}",
                    }
                )
                break
    raise RuntimeError("could not resolve a waiting cycle between robots")


def makespan(times: dict[str, float], dwell: float) -> float:
    """Time the last visit is done."""
    return max(times.values()) + dwell if times else 0.0
