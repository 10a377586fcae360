"""The mission as it unfolds: the market plans, robots move, events change the plan.

1. The executive awards the known tasks greedily and the robots trade.
2. All tours run concurrently (`schedule`). The next event is the earliest of a
   robot failure from the config, a robot passing the doorway of a room whose
   observation points are still hidden (paper §5), or, when the robots plan on
   a map that is not the building's (``plan.knowledge: outline``), a robot's
   route meeting an obstacle the map did not show.
3. At an event every robot stops where it is: finished visits are booked, a
   failed robot's unfinished tasks go back to the executive and are
   re-auctioned among the survivors, newly seen tasks are auctioned, and the
   robots renegotiate from their current positions. A robot that meets an
   obstacle stops short of it and adds the occupied cells within
   `SENSE_RANGE_M` of where it stands to the team's map; every route is then
   planned again on that map, and a task it leaves no route to is dropped from
   the tours and reported unreachable.
4. Repeat until no event is left; the final schedule gives the makespan.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from pipeline import conventions as cv
from pipeline.plan import schedule as sch
from pipeline.plan.market import Market, Objective, Slot
from pipeline.vision.routes import GridCosts, first_blocked

log = logging.getLogger(__name__)

SENSE_RANGE_M = 1.0  # a robot stopped by an obstacle maps the occupied cells this close
MAX_EVENTS = 10_000


@dataclass(frozen=True)
class TaskSpec:
    """A task of the mission: a city (one point) or a station (left and right viewpoints)."""

    id: str
    kind: str  # "city" | "station"
    points: tuple[tuple[float, float], ...]
    hidden_in: str | None = None  # room whose doorway reveals the task


class Oracle:
    """Travel costs and paths between floor points (grid shortest paths or straight lines)."""

    def __init__(self, grid_costs=None):
        self.grid = grid_costs
        self._paths: dict[tuple, np.ndarray] = {}

    def matrix(self, points: np.ndarray) -> np.ndarray:
        """(N, N) costs between points."""
        from pipeline.vision.routes import euclidean_matrix

        return self.grid.matrix(points) if self.grid is not None else euclidean_matrix(points)

    def path(self, a, b) -> np.ndarray:
        """Waypoints from a to b, both ends included."""
        if self.grid is None or np.allclose(a, b):
            return np.array([a, b], dtype=np.float64)
        from pipeline.vision.routes import string_pull

        key = (*map(float, a), *map(float, b))
        if key not in self._paths:
            mid = self.grid.path(a, b)
            full = np.vstack(
                [np.asarray(a, dtype=np.float64)[None], mid, np.asarray(b, dtype=np.float64)[None]]
            )
            self._paths[key] = string_pull(full, self.grid)
        return self._paths[key].copy()


def point_along(path: np.ndarray, fraction: float) -> np.ndarray:
    """The point a ``fraction`` of the way along a polyline."""
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    total = seg.sum()
    if total <= 0 or fraction <= 0:
        return path[0].copy()
    if fraction >= 1:
        return path[-1].copy()
    target = fraction * total
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    i = int(np.searchsorted(cum, target, side="right") - 1)
    i = min(i, len(seg) - 1)
    f = (target - cum[i]) / seg[i] if seg[i] > 0 else 0.0
    return path[i] + f * (path[i + 1] - path[i])


@dataclass
class MissionResult:
    """What happened: final market, visits done, events, snapshots of the tours."""

    market: Market
    points: np.ndarray
    done: dict[str, dict] = field(default_factory=dict)  # task -> {"time", "robots"}
    events: list[dict] = field(default_factory=list)
    snapshots: list[dict] = field(default_factory=list)
    # per robot, the polylines driven in order, each with the slot it reached (None: cut short)
    legs: dict[str, list[tuple[np.ndarray, int | None]]] = field(default_factory=dict)
    greedy_cost: float = 0.0
    initial_market_cost: float = 0.0
    greedy_value: float = 0.0  # the market's objective; the costs are distances
    initial_market_value: float = 0.0
    makespan: float = 0.0
    travelled: dict[str, float] = field(default_factory=dict)


class Mission:
    """Event-driven simulation of the market and the robots' motion."""

    def __init__(
        self,
        oracle: Oracle,
        robots: list[str],
        starts: np.ndarray,
        tasks: list[TaskSpec],
        doors: dict[str, list[np.ndarray]],
        failures: dict[str, float],
        speed: float = 0.5,
        dwell: float = 5.0,
        kinds: set[str] | None = None,
        objective: str = "distance",
        makespan_weight: float = 0.5,
        world: dict | None = None,
        replace=None,
        start_time: float = 0.0,
        sensed: np.ndarray | None = None,
    ):
        """An event-driven mission.

        ``world``: the building's occupancy grid (as `pipeline.io.read_occupancy` gives
        it) when the robots plan on another (``oracle``'s grid): routes are driven in it.
        ``replace``: ``(lost task ids, the map's GridCosts) -> [TaskSpec]``, new tasks
        standing in for those that became unreachable, auctioned at once.
        ``start_time``: the mission clock when the robots set off (a later round's).
        ``sensed``: the building's occupied cells the robots found before (earlier rounds).
        """
        self.t0 = start_time
        self.oracle = oracle
        self.world = world
        self.replace = replace
        self.speed, self.dwell = speed, dwell
        self.doors = doors  # room -> its door openings, each [x0, y0, x1, y1]
        self.failures = dict(failures)
        self.tasks = {t.id: t for t in tasks}
        points = [np.asarray(s, dtype=np.float64)[:2] for s in starts]
        slots = []
        for t in tasks:
            sides = (None,) if t.kind == "city" else ("left", "right")
            for side, p in zip(sides, t.points, strict=True):
                slots.append(Slot(t.id, side, len(points)))
                points.append(np.asarray(p, dtype=np.float64))
        self.points = np.array(points)
        D = oracle.matrix(self.points)
        self.market = Market(
            D=D,
            robots=list(robots),
            robot_node=list(range(len(robots))),
            slots=slots,
            objective=Objective(objective, makespan_weight, visit_cost=dwell * speed),
        )
        if kinds is not None:
            self.market.kinds = set(kinds)
        self.revealed = {t.id for t in tasks if t.hidden_in is None}
        self.hidden_rooms = {t.hidden_in for t in tasks if t.hidden_in is not None}
        self.start_times = {r: start_time for r in robots}
        self.market.time = start_time
        self.result = MissionResult(self.market, self.points, travelled={r: 0.0 for r in robots})
        self.result.legs = {r: [] for r in robots}
        self.unreachable: dict[str, str] = {}  # task -> why no robot can reach it
        # the building's occupied cells the robots found (met on a route, sensed there)
        if world is None:
            self.sensed = None
        else:
            shape = world["grid"].shape
            self.sensed = np.zeros(shape, dtype=bool) if sensed is None else sensed.copy()
        self.appeared_at = {t.id: start_time for t in tasks if t.hidden_in is None}

    # ------------------------------------------------------------ helpers

    def _slots_of(self, task: str) -> list[int]:
        return [i for i, s in enumerate(self.market.slots) if s.task == task]

    def _award(self, task: str) -> None:
        """Award the task's slots that no robot holds.

        A station that no second robot can take gives up its other, held viewpoint: one
        robot cannot capture a stereo pair.
        """
        m = self.market
        slots = self._slots_of(task)
        pending = [s for s in slots if not any(s in t for t in m.tours.values())]
        if not pending or m.award(pending):
            return
        held = [s for s in slots if s not in pending]
        if held:
            for r, tour in m.tours.items():
                m.tours[r] = [s for s in tour if s not in held]
            m.log.append(
                {
                    "t": m.time,
                    "kind": "released",
                    "task": task,
                    "reason": "no second robot can take its other viewpoint",
                }
            )

    def _snapshot(self, label: str) -> None:
        self.result.snapshots.append(
            {
                "label": label,
                "t": self.market.time,
                "positions": {
                    r: self.points[self.market.robot_node[i]].tolist()
                    for i, r in enumerate(self.market.robots)
                },
                "tours": self.market.tour_labels(),
                "alive": sorted(self.market.alive),
            }
        )

    def _legs(self, r: str, times: dict[str, float]):
        """(depart, arrive, from_node, to_node, slot) for each pending visit of robot r."""
        m = self.market
        node, t = m.robot_node[m.robots.index(r)], self.start_times[r]
        out = []
        for s in m.tours[r]:
            slot = m.slots[s]
            arrive = t + float(m.D[node, slot.node]) / self.speed
            out.append((t, arrive, node, slot.node, s))
            node, t = slot.node, times[slot.task] + self.dwell
        return out

    def _next_discovery(self, times) -> tuple[float, str, str] | None:
        best = None
        rooms = {room for room in self.hidden_rooms if not self._room_revealed(room)}
        if not rooms:
            return None
        for r in sorted(self.market.alive):
            for depart, arrive, a, b, _ in self._legs(r, times):
                path = self.oracle.path(self.points[a], self.points[b])
                for room in rooms:
                    entered = [_first_inside(path, rect) for rect in self.doors[room]]
                    f = min((e for e in entered if e is not None), default=None)
                    if f is not None:
                        t = depart + f * (arrive - depart)
                        if best is None or t < best[0]:
                            best = (t, r, room)
        return best

    def _next_block(self, times) -> tuple[float, str] | None:
        """The first time a robot's route meets an obstacle of the building, and the robot."""
        if self.world is None:
            return None
        best = None
        w = self.world
        for r in sorted(self.market.alive):
            for depart, arrive, a, b, _ in self._legs(r, times):
                if a == b:
                    continue
                path = self.oracle.path(self.points[a], self.points[b])
                hit = first_blocked(path, w["grid"], w["origin"], w["resolution"])
                if hit is None:
                    continue
                length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
                if length <= 0.0:
                    continue
                stop = max(0.0, hit - 0.25 * w["resolution"])  # short of it, on a free cell
                t = depart + stop / length * (arrive - depart)
                if best is None or t < best[0]:
                    best = (t, r)
                break  # its later legs are planned again once it is stopped
        return best

    def _sense(self, xy: np.ndarray) -> int:
        """Add the building's occupied cells within `SENSE_RANGE_M` of ``xy`` to the map."""
        w, grid = self.world, self.oracle.grid.grid
        centres = cv.cell_centres(grid.shape, w["origin"], w["resolution"])
        near = np.linalg.norm(centres - xy, axis=2) <= SENSE_RANGE_M
        new = near & (w["grid"] != cv.FREE) & (grid == cv.FREE)
        self.sensed |= new
        if new.any():
            known = grid.copy()
            known[new] = cv.OCCUPIED
            self.oracle = Oracle(GridCosts(known, self.oracle.grid.origin, w["resolution"]))
            self.market.D = self.oracle.matrix(self.points)
        return int(new.sum())

    def _add_tasks(self, specs: list[TaskSpec]) -> None:
        """New tasks, known from now on, and their slots; then auctioned."""
        m, pts = self.market, []
        for t in specs:
            self.tasks[t.id] = t
            self.revealed.add(t.id)
            self.appeared_at[t.id] = m.time
            sides = (None,) if t.kind == "city" else ("left", "right")
            for side, p in zip(sides, t.points, strict=True):
                m.slots.append(Slot(t.id, side, len(self.points) + len(pts)))
                pts.append(np.asarray(p, dtype=np.float64))
        if pts:
            self._add_points(np.array(pts))
        for t in specs:
            self._award(t.id)

    def _drop_unreachable(self) -> list[str]:
        """Take the tasks no route reaches any more out of the tours, and offer them again.

        Returns the tasks taken out; those no robot took again are `unreachable`, and
        ``replace``'s stand-ins for them are auctioned.
        """
        m = self.market
        cut = []
        for i, r in enumerate(m.robots):
            if r in m.alive:
                node = m.robot_node[i]
                cut += [
                    m.slots[s].task
                    for s in m.tours[r]
                    if not np.isfinite(m.D[node, m.slots[s].node])
                ]
        cut = sorted(set(cut))
        # out of every tour first: a slot inserted beside another unreachable one costs a
        # finite detour on a route that is not there
        gone = {s for task in cut for s in self._slots_of(task)}
        for r in m.tours:
            m.tours[r] = [s for s in m.tours[r] if s not in gone]
        for task in cut:
            mine = set(self._slots_of(task))
            self._award(task)
            if not any(s in tour for s in mine for tour in m.tours.values()):
                on_obstacle = any(
                    self.oracle.grid.cell_of(self.points[m.slots[s].node]) is None for s in mine
                )
                self.unreachable[task] = (
                    "a viewpoint stands on an obstacle the robots found"
                    if on_obstacle
                    else "no route to it on the map the robots made"
                )
                m.log.append(
                    {
                        "t": m.time,
                        "kind": "unreachable",
                        "task": task,
                        "reason": self.unreachable[task],
                    }
                )
        lost = [t for t in cut if t in self.unreachable]
        if lost and self.replace is not None:
            specs = self.replace(lost, self.oracle.grid)
            if specs:
                m.log.append(
                    {"t": m.time, "kind": "new tasks", "tasks": [t.id for t in specs], "for": lost}
                )
                self._add_tasks(specs)
        return cut

    def _room_revealed(self, room: str) -> bool:
        return all(t.id in self.revealed for t in self.tasks.values() if t.hidden_in == room)

    # ------------------------------------------------------------ events

    def _stop_all(self, t: float, times: dict[str, float]) -> None:
        """Book the visits done by time t and move every robot to where it is at t."""
        m = self.market
        new_points, new_nodes = [], {}
        for r in m.robots:
            if r not in m.alive:
                continue
            legs = self._legs(r, times)
            pos_node, pos, located = None, None, False
            kept = []
            for depart, arrive, a, b, s in legs:
                task = m.slots[s].task
                if times[task] <= t:  # captured: done
                    rec = self.result.done.setdefault(task, {"time": times[task], "robots": {}})
                    rec["robots"][m.slots[s].side or "city"] = r
                    self.result.travelled[r] += float(m.D[a, b])
                    self.result.legs[r].append(
                        (self.oracle.path(self.points[a], self.points[b]), s)
                    )
                    pos_node = b
                    continue
                if not located:
                    located = True
                    if t <= depart:
                        pos_node = a
                    elif t >= arrive:
                        pos_node = b  # waiting at the viewpoint for the partner
                        self.result.travelled[r] += float(m.D[a, b])
                        self.result.legs[r].append(
                            (self.oracle.path(self.points[a], self.points[b]), None)
                        )
                    else:
                        frac = (t - depart) / (arrive - depart)
                        path = self.oracle.path(self.points[a], self.points[b])
                        pos = point_along(path, frac)
                        self.result.travelled[r] += frac * float(m.D[a, b])
                        self.result.legs[r].append((_polyline_until(path, frac), None))
                kept.append(s)
            if pos is None:
                pos = self.points[
                    pos_node if pos_node is not None else m.robot_node[m.robots.index(r)]
                ]
            new_nodes[r] = len(self.points) + len(new_points)
            new_points.append(pos)
            m.tours[r] = kept
        if new_points:
            self._add_points(np.array(new_points))
        for r, node in new_nodes.items():
            m.robot_node[m.robots.index(r)] = node
            self.start_times[r] = t
        m.time = t

    def _add_points(self, pts: np.ndarray) -> None:
        all_pts = np.vstack([self.points, pts])
        D = self.oracle.matrix(all_pts)  # recomputed whole: simple, and cheap at this size
        self.points = all_pts
        self.result.points = all_pts
        self.market.D = D

    # ------------------------------------------------------------ run

    def run(self) -> MissionResult:
        """Simulate the mission to the end."""
        m = self.market
        for task in self.tasks:
            if task in self.revealed:
                self._award(task)
        held = {m.slots[s].task for tour in m.tours.values() for s in tour}
        for task in sorted(self.revealed - held):  # no robot can reach it from the start
            self.unreachable[task] = "no route to it on the map the robots made"
        self.result.greedy_cost, self.result.greedy_value = m.team_cost(), m.team_value()
        self._snapshot("greedy")
        m.trade()
        self.result.initial_market_cost = m.team_cost()
        self.result.initial_market_value = m.team_value()
        self._snapshot("initial")
        for _ in range(MAX_EVENTS):
            times = sch.repair_deadlocks(m, self.start_times, self.speed, self.dwell)
            fail = min(((t, r) for r, t in self.failures.items() if r in m.alive), default=None)
            disc = self._next_discovery(times)
            block = self._next_block(times)
            kinds = [
                (e[0], k, e)
                for k, e in (("discovery", disc), ("failure", fail), ("block", block))
                if e
            ]
            if not kinds:
                break
            _, kind, event = min(kinds, key=lambda k: k[0])
            if kind == "discovery":
                t, robot, room = event
                self._stop_all(t, times)
                new = [tid for tid, spec in self.tasks.items() if spec.hidden_in == room]
                self.revealed.update(new)
                self.appeared_at.update(dict.fromkeys(new, t))
                self.result.events.append(
                    {"t": t, "kind": "discovery", "robot": robot, "room": room, "tasks": new}
                )
                m.log.append(
                    {"t": t, "kind": "discovery", "robot": robot, "room": room, "tasks": new}
                )
                self._snapshot(f"before renegotiation at t={t:.1f} s")
                for tid in new:
                    self._award(tid)
            elif kind == "block":
                t, robot = event
                self._stop_all(t, times)
                at = self.points[m.robot_node[m.robots.index(robot)]]
                learned = self._sense(at)
                dropped = self._drop_unreachable()
                record = {
                    "t": t,
                    "kind": "blocked",
                    "robot": robot,
                    "at": at.tolist(),
                    "cells_mapped": learned,
                    "tasks": dropped,
                }
                self.result.events.append(record)
                m.log.append(record)
            else:
                t, robot = event
                if t > max(times.values(), default=0.0):
                    del self.failures[robot]  # fails after the mission is over
                    continue
                self._stop_all(t, times)
                orphaned = [m.slots[s].task for s in m.tours[robot]]
                m.tours[robot] = []
                m.alive.discard(robot)
                del self.failures[robot]
                self.result.events.append(
                    {"t": t, "kind": "failure", "robot": robot, "tasks": orphaned}
                )
                m.log.append({"t": t, "kind": "failure", "robot": robot, "tasks": orphaned})
                for tid in orphaned:
                    self._award(tid)
            m.trade()
            if kind != "block":
                self._snapshot(f"after renegotiation at t={t:.1f} s")
        else:
            raise RuntimeError(f"the mission did not end within {MAX_EVENTS} events")
        times = sch.repair_deadlocks(m, self.start_times, self.speed, self.dwell)
        self._stop_all(max(times.values(), default=m.time) + self.dwell, times)
        self.result.makespan = (
            max((d["time"] for d in self.result.done.values()), default=self.t0 - self.dwell)
            + self.dwell
        )
        return self.result


def _first_inside(path: np.ndarray, rect) -> float | None:
    """Fraction along a polyline where it first enters a rectangle, or None."""
    x0, y0, x1, y1 = rect
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    total = seg.sum()
    if total <= 0:
        return None
    inside = (path[:, 0] >= x0) & (path[:, 0] <= x1) & (path[:, 1] >= y0) & (path[:, 1] <= y1)
    if not inside.any():
        return None
    i = int(np.argmax(inside))
    return float(np.concatenate([[0.0], np.cumsum(seg)])[i] / total)


def _polyline_until(path: np.ndarray, fraction: float) -> np.ndarray:
    """The first ``fraction`` of a polyline."""
    end = point_along(path, fraction)
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    keep = path[cum < fraction * cum[-1]]
    return np.vstack([keep, end[None]])
