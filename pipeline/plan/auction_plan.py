"""``plan.mode: auction``: the whole planned mission.

Generated stations and observation points, the market, the mission with its
failures and discoveries, and the robots' odometry priors.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from pipeline import conventions as cv
from pipeline.config import Config, ConfigError
from pipeline.io import space_doors, space_kind
from pipeline.plan import frontier, outline, references
from pipeline.plan import stations as st
from pipeline.plan.mission import SENSE_RANGE_M, Mission, MissionResult, Oracle, TaskSpec
from pipeline.plan.mounts import error_bounds, viewpoint_record
from pipeline.plan.odometry import OdometryNoise, dead_reckon, relative_error_std
from pipeline.vision.routes import GridCosts

log = logging.getLogger(__name__)

ODOMETRY_DRAWS = 256
DOORWAY_OFFSET = 0.6  # a hidden room's known observation point stands this far out of its door
ROUND_MIN_WALL_M = 0.5  # an exploration round's station must see this much wall not seen
REPEAT_M = 0.1  # a station whose two viewpoints are this near an earlier one's repeats it


def _free_cells(costs: GridCosts) -> np.ndarray:
    iy, ix = np.nonzero(costs.free)
    return cv.grid_to_world(np.stack([ix, iy], axis=1), costs.origin, costs.resolution)


def _is_free(costs: GridCosts):
    def check(xy):
        return np.array([costs.cell_of(p) is not None for p in np.atleast_2d(xy)])

    return check


def _reached(costs: GridCosts, at) -> GridCosts:
    """``costs`` on the free cells a robot at one of ``at`` (N, 2) can drive to, alone."""
    labels, _ = ndimage.label(costs.free)  # 4-connected: a diagonal step cuts no corner
    at = np.asarray(at, dtype=float).reshape(-1, 2)
    ij = cv.world_to_grid(at, costs.origin, costs.resolution)
    h, w = costs.free.shape
    ours = {int(labels[iy, ix]) for ix, iy in ij if 0 <= iy < h and 0 <= ix < w} - {0}
    grid = np.where(np.isin(labels, list(ours)), cv.FREE, cv.OCCUPIED).astype(np.uint8)
    return GridCosts(grid, costs.origin, costs.resolution)


def _lattice(points: np.ndarray, spacing: float) -> np.ndarray:
    """One point per ``spacing``-sized square, the one nearest its centre."""
    keys = np.floor(points / spacing).astype(np.int64)
    centre = (keys + 0.5) * spacing
    order = np.lexsort((np.linalg.norm(points - centre, axis=1), keys[:, 1], keys[:, 0]))
    _, first = np.unique(keys[order], axis=0, return_index=True)
    return points[order[first]]


class StationPlanner:
    """Stations chosen to see ``plan.coverage`` of the walls' length, and their stand-ins.

    ``walls``: wall faces laid out as world.json's (the building's, or the outline's).
    `plan` picks the mission's stations; `replace` picks, on the map the robots have
    made since, new ones to see what stations that became unreachable were to see.
    Under ``plan.knowledge: none`` the walls are the team's map's frontier
    (`pipeline.plan.frontier`): a station sees a frontier sample where both views see
    the point `frontier.LOOK_M` past it, across the unknown, with only the known
    obstacles in the way; their views meet at the range band's far end (``plan.range``),
    each view's first `frontier.CLEAR_M` is known free floor (`frontier.clear_view`),
    and each sees `frontier.MIN_SEEN_M` of the frontier at least.
    """

    def __init__(self, cfg: Config, walls: list[dict], prefix: str = ""):
        self.cfg = cfg
        self.prefix = prefix  # of the station ids: a later round's ("e1": e1s00, ...)
        self.frontier = cfg.plan.knowledge == "none"
        self.faces = np.array([[*w["p0"], *w["p1"]] for w in walls if not w["jamb"]])
        self.all_faces = np.array([[*w["p0"], *w["p1"]] for w in walls])
        self.points, self.normals, self.lengths = st.wall_samples(self.faces, 0.25)
        # what a station is to see of each sample, and the faces in its way
        self.looks, self.occluders = self.points, self.all_faces
        if self.frontier:
            self.looks = self.points - frontier.LOOK_M * self.normals
            self.occluders = np.array(
                [[*w["p0"], *w["p1"]] for w in walls if w["jamb"]], dtype=float
            ).reshape(-1, 4)
        self.stations: dict[str, dict] = {}  # id -> record, with the samples it sees
        self.lost: set[str] = set()
        self.at = None  # where the robots stand as the mission starts (frontier stations)
        self.tried = np.empty((0, 2, 2))  # earlier rounds' stations: (left, right) x-y

    def _choose(self, costs: GridCosts, covered: np.ndarray, cap: int) -> tuple[list[dict], float]:
        pcfg = self.cfg.plan
        # a later round (and the frontier) looks for every wall not seen, a station for at
        # least ROUND_MIN_WALL_M
        later = bool(self.prefix) or self.frontier
        fraction, least = (1.0, ROUND_MIN_WALL_M) if later else (pcfg.coverage, 0.0)
        aim = 0.0
        if self.frontier:  # nearly parallel views, across open space
            least, aim = frontier.MIN_SEEN_M, pcfg.range[1]
        spacing = frontier.SPACING_M if self.frontier else pcfg.candidate_spacing
        if self.frontier and self.at is not None:
            costs = _reached(costs, self.at)
        centres = _lattice(_free_cells(costs), spacing)
        cands = st.candidates(
            centres,
            _is_free(costs),
            self.all_faces,
            self.looks,
            self.normals,
            pcfg.baseline,
            pcfg.headings,
            self.cfg.camera.hfov,
            *pcfg.range,
            aim,
            self.occluders,
            frontier.clear_view(costs, self.cfg.camera.hfov) if self.frontier else None,
        )
        cands = [c for c in cands if not self._repeats(c)]
        chosen, share = st.greedy_cover(cands, self.lengths, fraction, cap, covered, least)
        new = []
        for c in chosen:
            sid = f"{self.prefix}s{len(self.stations):02d}"
            self.stations[sid] = {
                "id": sid,
                "left": c.left,
                "right": c.right,
                "target": c.target,
                "wall_seen_m": float(self.lengths[c.seen].sum()),
                "seen": c.seen,
            }
            new.append(self.stations[sid])
        log.info(
            "stations: %d of %d candidates, the walls %.1f%% covered",
            len(chosen),
            len(cands),
            100 * share,
        )
        return new, share

    def _repeats(self, c: st.StationCandidate) -> bool:
        """Whether ``c`` stands where an earlier round's station stood, left and right.

        It would capture the same two images again: what they did not show, they will
        not show now.
        """
        if not len(self.tried):
            return False
        here = np.array([c.left[:2], c.right[:2]])
        return bool((np.linalg.norm(self.tried - here, axis=2).max(axis=1) <= REPEAT_M).any())

    def plan(
        self, costs: GridCosts, seen: np.ndarray | None = None, at=None, tried=None
    ) -> tuple[list[dict], float]:
        """The mission's stations, and the share of the walls' length seen with them.

        ``seen``: the wall samples already seen (a later round's: by the map). ``at``:
        where the robots stand, (N, 2); a frontier station stands where they can drive
        to from there (the map's floor seen through a doorway it shows shut is not).
        ``tried``: (K, 2, 2) the left and right x-y of earlier rounds' stations, which no
        station repeats (`REPEAT_M`).
        """
        self.at = at
        if tried is not None:
            self.tried = np.asarray(tried, dtype=float).reshape(-1, 2, 2)
        self.seen = np.zeros(len(self.lengths), dtype=bool) if seen is None else seen
        return self._choose(costs, self.seen, self.cfg.plan.max_stations)

    def replace(self, lost: list[str], costs: GridCosts) -> list[TaskSpec]:
        """Stations standing in for ``lost`` ones, chosen on ``costs``' map."""
        self.lost |= set(lost)
        kept = [s for sid, s in self.stations.items() if sid not in self.lost]
        covered = self.seen.copy()
        for s in kept:
            covered[s["seen"]] = True
        new, _ = self._choose(costs, covered, self.cfg.plan.max_stations - len(kept))
        return [TaskSpec(s["id"], "station", (s["left"][:2], s["right"][:2])) for s in new]


def doorway_point(room: dict) -> tuple[float, float]:
    """Where a robot looks into a room from: `DOORWAY_OFFSET` out of its first door."""
    door = space_doors(room)[0]
    x0, y0, x1, y1 = door["rect"]
    nx, ny = door["normal"]
    if nx == 0:  # out of the wall's far face, before the opening's middle
        return ((x0 + x1) / 2, (y1 if ny > 0 else y0) + ny * DOORWAY_OFFSET)
    return ((x1 if nx > 0 else x0) + nx * DOORWAY_OFFSET, (y0 + y1) / 2)


def observation_points(
    cfg: Config, world: dict, costs: GridCosts, rng: np.random.Generator
) -> list[TaskSpec]:
    """Single-robot observation points: known ones (one at each hidden room's door), hidden ones."""
    pcfg = cfg.plan
    rooms = {r["id"]: r for r in world["rooms"]}
    for name in pcfg.hidden_rooms:
        if name not in rooms or not space_kind(rooms[name]) == "room":
            raise ConfigError(f"{cfg.path}: plan.hidden_rooms: {name!r} is not a room of the world")
    free = _free_cells(costs)

    def inside(rect):
        x0, y0, x1, y1 = rect
        return (free[:, 0] > x0) & (free[:, 0] < x1) & (free[:, 1] > y0) & (free[:, 1] < y1)

    known_area = np.zeros(len(free), dtype=bool)
    for r in world["rooms"]:
        if r["id"] not in pcfg.hidden_rooms:
            known_area |= inside(r["rect"])
    tasks: list[TaskSpec] = []
    for name in pcfg.hidden_rooms:  # look into each unknown room from its (first) doorway
        tasks.append(TaskSpec(f"c{len(tasks):02d}", "city", (doorway_point(rooms[name]),)))
    if len(tasks) > pcfg.cities:
        raise ConfigError(
            f"{cfg.path}: plan.cities: {pcfg.cities} is fewer than the hidden rooms' doorways"
        )
    pool = free[known_area]
    for p in pool[rng.choice(len(pool), pcfg.cities - len(tasks), replace=False)]:
        tasks.append(TaskSpec(f"c{len(tasks):02d}", "city", (tuple(map(float, p)),)))
    for k in range(pcfg.hidden_cities):
        room = pcfg.hidden_rooms[k % len(pcfg.hidden_rooms)]
        cell = free[inside(rooms[room]["rect"])]
        p = cell[rng.integers(len(cell))]
        tasks.append(
            TaskSpec(f"c{len(tasks):02d}", "city", (tuple(map(float, p)),), hidden_in=room)
        )
    return tasks


def priors(
    cfg: Config, result: MissionResult, starts: dict, yaws: dict, rng, start_beliefs=None
) -> tuple[dict, dict, dict]:
    """Dead reckoning along the legs driven: believed poses and each robot's odometer log.

    ``start_beliefs``: per robot, its (draws, 3) believed start poses (a later round's);
    None: every robot knows its start.

    Returns:
        ``{(robot, slot): (draws, 3)}`` believed poses at every reached slot, and per
        robot, per leg driven in order, the visit it reached (``task`` and ``side``:
        ``"s03"`` and ``"left"``, ``"c01"`` and None; both None for a leg cut short by
        a stop or spent waiting for a partner) with the distance and the turn
        the robot's own odometer counted: what the integrate stage may know of the
        motion between two viewpoints; and per robot where it ended, its true pose
        and its (draws, 3) believed ones.
    """
    o = cfg.plan.odometry
    noise = OdometryNoise(
        o.trans_std, math.radians(o.yaw_std_per_m_deg), math.radians(o.yaw_std_per_rad_deg)
    )
    out, log_, ends = {}, {}, {}
    slots = result.market.slots
    for r in result.market.robots:
        legs = result.legs[r]
        start = (start_beliefs or {}).get(r)
        beliefs = dead_reckon(
            starts[r],
            [(path, yaws.get(slot)) for path, slot in legs],
            noise,
            rng,
            ODOMETRY_DRAWS,
            start,
        )
        ends[r] = (
            (beliefs[-1].pose, beliefs[-1].ends)
            if beliefs
            else (np.array(starts[r], dtype=float), start if start is not None else None)
        )
        log_[r] = []
        for (_, slot), b in zip(legs, beliefs, strict=True):
            if slot is not None:
                out[r, slot] = b.ends
            log_[r].append(
                {
                    "task": slots[slot].task if slot is not None else None,
                    "side": slots[slot].side if slot is not None else None,
                    "distance_m": b.distance,
                    "turned_rad": b.turned,
                }
            )
    return out, log_, ends


def room_openings(world: dict, reach: float) -> dict[str, list[np.ndarray]]:
    """Per space, its doorways grown by ``reach``: its own doors and those into it.

    In a hall an area is also entered through its neighbour's partition door.
    """
    doors: dict[str, list[np.ndarray]] = {}
    for r in world["rooms"]:
        for d in space_doors(r):
            opening = np.add(d["rect"], [-reach, -reach, reach, reach])
            doors.setdefault(r["id"], []).append(opening)
            doors.setdefault(d["into"], []).append(opening)
    return doors


def free_places(places: list, spacing: float | None, robots) -> list:
    """The entrance's places no robot given its start stands on or beside.

    Places are ``spacing`` apart (a robot's width and a margin; a world.json from
    before it was recorded: the places' least distance); one nearer than that to a
    given start is taken.
    """
    given = [(r.x, r.y) for r in robots if r.x is not None]
    if spacing is None:
        pairs = (math.dist(a, b) for i, a in enumerate(places) for b in places[i + 1 :])
        spacing = min(pairs, default=0.0)
    return [p for p in places if all(math.dist(p, g) >= spacing - 1e-9 for g in given)]


def known_map(cfg: Config, world: dict, occupancy: dict, starts: dict) -> tuple[dict, dict | None]:
    """What the planner knows at the start: its walls and occupancy grid, and the outline.

    ``oracle``: the building's own. ``outline``: the operator's outline
    (`pipeline.plan.outline`), and around each robot's start, within the range it
    senses (`SENSE_RANGE_M`), the building as the robot sees it there. ``none``: that
    alone, the rest unknown; the walls are its frontier's (`pipeline.plan.frontier`).

    Returns:
        (``{"walls", "grid"}``, the outline record or None).
    """
    pcfg = cfg.plan
    if pcfg.knowledge == "oracle":
        return {"walls": world["walls"], "grid": occupancy["grid"]}, None
    if "robot_radius" not in world:
        raise ConfigError(
            f"{cfg.path}: plan.knowledge: {pcfg.knowledge} needs the robot radius in "
            f"world.json, which predates it: rerun the world stage"
        )
    if pcfg.knowledge == "none":
        grid = frontier.start_grid(occupancy, starts.values(), SENSE_RANGE_M)
        at = [s[:2] for s in starts.values()]
        res, grown = float(occupancy["resolution"]), world["robot_radius"]
        walls = frontier.faces(grid, occupancy["origin"], res, at, grown)
        return {"walls": walls, "grid": grid}, None
    plan_outline = outline.outline(world, pcfg.outline_error_m, pcfg.seed)
    base = outline.occupancy(plan_outline, occupancy, world["robot_radius"])
    grid = frontier.start_grid(occupancy, starts.values(), SENSE_RANGE_M, base)
    return {"walls": plan_outline["walls"], "grid": grid}, plan_outline


@dataclass
class RoundStart:
    """Where an exploration round sets off: the last round's end (`pipeline.plan.explore`)."""

    index: int  #: the round, 1 for the first after the mission's own
    time: float  #: the mission clock, s
    poses: dict[str, tuple[float, float, float]]  #: the robots still alive: true poses
    beliefs: dict[str, np.ndarray | None]  #: their (draws, 3) believed poses
    known: np.ndarray  #: the team's map on the occupancy grid's cells
    walls: list[dict]  #: the walls the stations are to see
    seen: object  #: callable (wall samples (S, 2), their normals (S, 2)) -> (S,) bool
    sensed: np.ndarray  #: the building's occupied cells the robots met in earlier rounds
    tried: np.ndarray  #: (K, 2, 2) where earlier rounds' stations stood, left and right x-y


def _starts(cfg: Config, world: dict, costs: GridCosts) -> dict:
    """Each robot's start pose ``(x, y, yaw)``, given or at the entrance."""
    pcfg = cfg.plan
    if not pcfg.robots:
        raise ConfigError(f"{cfg.path}: plan.robots: auction mode needs at least one robot")
    starts = {}
    entrance = world.get("entrance")  # absent from a world.json written before entrances
    spots = entrance["starts"] if entrance else []
    places = iter(free_places(spots, entrance.get("spacing") if entrance else None, pcfg.robots))
    for i, r in enumerate(pcfg.robots):
        x, y = r.x, r.y
        if x is None:  # side by side at the entrance, in the robots' order
            x, y = next(places, (None, None))
            if x is None:
                why = (
                    "the world marks no entrance (its world.json predates entrances: "
                    "rerun the world stage)"
                    if entrance is None
                    else "the entrance has no places (its corridor is too narrow for "
                    "world.robot_radius)"
                    if not entrance["starts"]
                    else f"the entrance's {len(entrance['starts'])} places are taken"
                )
                raise ConfigError(
                    f"{cfg.path}: plan.robots[{i}]: no start given, and {why}; give x and y"
                )
        if costs.cell_of((x, y)) is None:
            raise ConfigError(f"{cfg.path}: plan.robots[{i}]: start ({x}, {y}) is not free floor")
        starts[r.id] = (x, y, math.radians(r.yaw_deg))
    ids = [r.id for r in pcfg.robots]
    for i, f in enumerate(cfg.failures.robots):
        if f.robot not in ids:
            raise ConfigError(
                f"{cfg.path}: failures.robots[{i}].robot: {f.robot!r} is not in plan.robots"
            )
    return starts


def plan(
    cfg: Config, world: dict, occupancy: dict, start: RoundStart | None = None
) -> tuple[list[dict], dict, dict] | None:
    """Stations, plan record and end state of an auctioned mission, or of a later round.

    A round (``start``) plans stations on its map for the walls the map has not seen,
    from where the robots stand; None when it finds none to add. The end state: the
    robots' true and believed poses, the team's map, the clock (`RoundStart`'s).
    """
    pcfg = cfg.plan
    t0 = time.perf_counter()
    if start is None:
        costs = GridCosts(occupancy["grid"], occupancy["origin"], float(occupancy["resolution"]))
        starts = _starts(cfg, world, costs)
        known, plan_outline = known_map(cfg, world, occupancy, starts)
        rng = np.random.default_rng(pcfg.seed)
        failures = {f.robot: f.time for f in cfg.failures.robots}
    else:
        starts = start.poses
        known, plan_outline = {"walls": start.walls, "grid": start.known}, None
        rng = np.random.default_rng([pcfg.seed, start.index])
        # a robot due to fail while the last round's map was made fails as this one starts
        failures = {
            f.robot: max(f.time, start.time) for f in cfg.failures.robots if f.robot in starts
        }
    ids = list(starts)
    # 1. Tasks, on what the planner knows: stereo stations and observation points.
    costs = GridCosts(known["grid"], occupancy["origin"], float(occupancy["resolution"]))
    planner = StationPlanner(cfg, known["walls"], "" if start is None else f"e{start.index}")
    seen = None if start is None else start.seen(planner.points, planner.normals)
    at = [starts[r][:2] for r in ids]
    tried = None if start is None else start.tried
    stations, share = planner.plan(costs, seen, at, tried) if pcfg.generate_stations else ([], 0.0)
    tasks = [TaskSpec(s["id"], "station", (s["left"][:2], s["right"][:2])) for s in stations]
    if start is None:
        if pcfg.knowledge != "none":  # observation points stand in rooms the planner knows
            tasks += observation_points(cfg, world, costs, rng)
        if not tasks:
            raise ConfigError(
                f"{cfg.path}: plan: auction mode produced no tasks (no stations, no cities)"
            )
    elif not tasks:
        return None
    # 2. The mission: market, schedule, failures, discoveries.
    # a robot "reaches a doorway" when it comes this close to the opening
    reach = DOORWAY_OFFSET + 0.1
    doors = room_openings(world, reach) if start is None and pcfg.knowledge != "none" else {}
    mission = Mission(
        Oracle(costs),
        ids,
        np.array([starts[r][:2] for r in ids]),
        tasks,
        doors,
        failures,
        pcfg.speed,
        pcfg.dwell,
        set(pcfg.deals),
        pcfg.objective,
        pcfg.makespan_weight,
        # the robots drive in the building wherever the planner's map is not the GT's
        world=None if pcfg.knowledge == "oracle" and start is None else occupancy,
        replace=planner.replace if pcfg.generate_stations else None,
        start_time=0.0 if start is None else start.time,
        sensed=None if start is None else start.sensed,
    )
    result = mission.run()
    m = result.market
    plan_seconds = time.perf_counter() - t0
    # 3. Odometry priors along the paths actually driven.
    by_id = planner.stations  # the mission's and their stand-ins
    yaws = {}
    for i, slot in enumerate(m.slots):
        if slot.side is not None:
            yaws[i] = by_id[slot.task][slot.side][2]
    beliefs, odometer, ends = priors(
        cfg, result, starts, yaws, rng, None if start is None else start.beliefs
    )
    slot_index = {(s.task, s.side): i for i, s in enumerate(m.slots)}
    mount_bounds, mount_std = error_bounds(cfg, world)
    records = []
    for s in planner.stations.values():
        done = result.done.get(s["id"])
        if done is None:
            continue
        views, draws = {}, {}
        for side in ("left", "right"):
            robot = done["robots"][side]
            draws[side] = beliefs[robot, slot_index[s["id"], side]]
            views[side] = viewpoint_record(cfg, world, robot, s[side], draws[side][0].tolist())
        yaw_std, t_std = relative_error_std(
            np.array(s["left"]), np.array(s["right"]), draws["left"], draws["right"]
        )
        records.append(
            {
                "id": s["id"],
                "robots": [views["left"]["robot"], views["right"]["robot"]],
                "left": views["left"],
                "right": views["right"],
                "baseline": pcfg.baseline,
                "target": s["target"],
                "wall_seen_m": s["wall_seen_m"],
                "capture_time": done["time"],
                "prior_bounds": {
                    "dtheta_max": pcfg.bound_sigma * yaw_std,
                    "dT_max": pcfg.bound_sigma * t_std,
                    **mount_bounds,
                },
                "prior_error_std": {"dtheta": yaw_std, "dT": t_std, **mount_std},
            }
        )
    # 4. Baselines on the single-robot-task problem known at the start.
    known_cities = [t for t in tasks if t.kind == "city" and t.hidden_in is None]
    near = near_value = None
    if known_cities and not stations:
        pts = np.array([starts[r][:2] for r in ids] + [t.points[0] for t in known_cities])
        D = costs.matrix(pts)
        near = references.near_optimal(D, len(ids), time_limit_s=2.0)
        near_value = (
            near
            if m.objective.weight == 0.0
            else references.near_optimal(D, len(ids), time_limit_s=2.0, objective=m.objective)
        )
    failed_at = {r: t for r, t in failures.items() if r not in m.alive}
    plan_rec = {
        "mode": "auction",
        "metric": "grid",
        "robots": [{"id": r, "start": list(starts[r]), "failed_at": failed_at.get(r)} for r in ids],
        "tasks": [
            {
                "id": t.id,
                "kind": t.kind,
                "points": [list(p) for p in t.points],
                "appeared_at": mission.appeared_at.get(t.id, 0.0),
                "appeared": t.hidden_in is None or t.id in mission.revealed,
                "holders": list(result.done[t.id]["robots"].values())
                if t.id in result.done
                else [],
                "done": t.id in result.done,
                "done_at": result.done[t.id]["time"] if t.id in result.done else None,
            }
            for t in mission.tasks.values()
        ],
        "tours": {r: [e for e in _visit_order(result, r)] for r in ids},
        "team_cost": float(sum(result.travelled.values())),
        "travelled": result.travelled,
        "makespan": result.makespan,
        "references": {
            "greedy": result.greedy_cost,
            "market_initial": result.initial_market_cost,
            "near_optimal": near,
            "market_over_near_optimal": result.initial_market_cost / near if near else None,
        },
        "objective": {
            "name": m.objective.name,
            "makespan_weight": m.objective.weight,
            "visit_cost_m": m.objective.visit_cost,
            "greedy": result.greedy_value,
            "market_initial": result.initial_market_value,
            "near_optimal": near_value,
            "market_over_near_optimal": (
                result.initial_market_value / near_value if near_value else None
            ),
        },
        "coverage": {
            "wall_share": share,  # of the walls the stations were chosen on
            "stations": len(stations),
            "stand_ins": len(planner.stations) - len(stations),
            "captured": len(records),
        },
        "knowledge": {
            "mode": pcfg.knowledge,
            "free_m2_at_start": frontier.free_area(known["grid"], float(occupancy["resolution"])),
            # the walls the stations were chosen on: the outline's, or None (the building's)
            "outline": plan_outline,
            "blocked": sum(1 for e in result.events if e["kind"] == "blocked"),
            "cells_mapped": sum(e["cells_mapped"] for e in result.events if e["kind"] == "blocked"),
            "unreachable": [
                {"task": t, "reason": why} for t, why in sorted(mission.unreachable.items())
            ],
        },
        "accounts": m.accounts_dict(result.travelled),
        "events": result.events,
        "snapshots": result.snapshots,
        "paths": {r: [p.tolist() for p, _ in result.legs[r]] for r in ids},  # GT, as driven
        "odometry": odometer,  # what each robot's odometer counted, leg by leg
        "plan_seconds": plan_seconds,
        "log": m.log,
    }
    end = {
        "time": result.makespan,
        "poses": {r: ends[r][0] for r in ids if r in m.alive},
        "beliefs": {r: ends[r][1] for r in ids if r in m.alive},
        "known": mission.oracle.grid.grid,
        "sensed": mission.sensed,
    }
    return records, plan_rec, end


def _visit_order(result: MissionResult, robot: str) -> list[str]:
    m = result.market
    return [m.slots[slot].label for _, slot in result.legs[robot] if slot is not None]
