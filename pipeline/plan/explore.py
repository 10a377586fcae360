"""Exploration in rounds (``plan.explore``): the map's gaps as new stations.

Round 0 is the mission as planned on what the planner knows (`plan.knowledge`).
After each round's capture the workflow integrates every station so far into a
map and cuts its floor plan; the next round then reads that map:

- which of the walls the planner knows (the outline's, or the GT's under
  ``oracle``; under ``none`` the frontier of the team's map, `pipeline.plan.frontier`,
  which no map has seen) the map has seen: a wall sample is seen where at least
  `SEEN_MIN_POINTS` map points between `SEEN_BAND_M` up, facing the way the wall
  does (their normals within `SEEN_NORMAL_DEG`), stand within `seen_tolerance` of
  it across the wall and `SEEN_ALONG_M` along it;
- where a robot may drive: the team's map at the end of the last round (what the
  planner knew, and the obstacles the robots met), with the map's traversability
  grid over it (its free and occupied cells; the obstacles met stay; under ``none``
  its floor filled in on the frontier's cells, `frontier.fill_floor`);

and plans stations for the walls not seen (`auction_plan.StationPlanner`; none where
an earlier round's stood, whose images would be the same), which are auctioned to
the robots where they stand (the simulator routes each from where it truly is; its
dead reckoning, so its stations' priors, goes on from its believed pose of the last
round's end). The rounds stop at ``plan.explore.rounds``, once the team has driven
``budget_m``, once a round added less than ``min_gain`` of the walls' length to what
the map has seen (under ``none``: its map found less than that share of the free
floor the team knows after it), before a round whose stations would add less than
that (by what the planner expects them to see; not under ``none``), or when no
station sees a wall not seen.

Each round's plan folder holds every station so far (its ``stations.json`` is the
last round's with the new ones after them), the plan record of the whole mission
so far with an ``explore`` block (a line per round), and ``mission.npz``: where the
next round sets off (true and believed poses, the team's map).
"""

from __future__ import annotations

import copy
import logging
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from pipeline import conventions as cv
from pipeline.config import Config
from pipeline.io import InputError, read_json, read_occupancy, read_ply_vertices, read_stations
from pipeline.plan import frontier, outline
from pipeline.plan.auction_plan import ODOMETRY_DRAWS, RoundStart

log = logging.getLogger(__name__)

SEEN_BAND_M = (0.2, 2.0)  # heights of the map points that show a wall
SEEN_TOLERANCE_M = 0.15  # across the wall, plus twice the outline's error
SEEN_ALONG_M = 0.125  # along the wall: half the samples' spacing
SEEN_NORMAL_DEG = 45.0
SEEN_MIN_POINTS = 20
#: a wall sample is hidden when the map shows a surface facing the same way up to this
#: far in front of its seen band (a shelf or cabinet against the wall): no station in
#: the room sees the wall behind it, so it is not worth driving for
HIDDEN_DEPTH_M = 0.6
#: ... and that surface must stand this high: over a table or a cabinet the cameras see
#: the wall above it
HIDDEN_MIN_TOP_M = 1.5
ROBOT_CLEARANCE_CELLS = 1.5  # the cells a robot stands on are free, whatever the map says


def seen_tolerance(cfg: Config) -> float:
    """How near a wall sample map points must be to show it, metres."""
    pcfg = cfg.plan
    return SEEN_TOLERANCE_M + (2.0 * pcfg.outline_error_m if pcfg.knowledge == "outline" else 0.0)


def known_walls(
    cfg: Config, world: dict, known: np.ndarray, occupancy: dict, at: np.ndarray
) -> list[dict]:
    """The walls the stations are to see.

    The outline's, the building's under ``oracle``, or the frontier of the team's map
    ``known`` (of the free floor reached from ``at``, where the robots stand) under
    ``none``.
    """
    pcfg = cfg.plan
    if pcfg.knowledge == "outline":
        return outline.outline(world, pcfg.outline_error_m, pcfg.seed)["walls"]
    if pcfg.knowledge == "none":
        res = float(occupancy["resolution"])
        return frontier.faces(known, occupancy["origin"], res, at, world.get("robot_radius", 0.0))
    return world["walls"]


def _unseen(samples: np.ndarray, inward: np.ndarray) -> np.ndarray:
    """The frontier's samples: none is seen, or it would not be frontier."""
    return np.zeros(len(samples), dtype=bool)


def map_points(round_dir: Path) -> tuple[np.ndarray, np.ndarray]:
    """The integrated map's points in `SEEN_BAND_M` and their normals, (N, 3) each.

    None where its integration failed.
    """
    info = read_json(round_dir / "map" / "integrate.json")
    if info.get("status") == "failed":
        return np.empty((0, 3)), np.empty((0, 3))
    v = read_ply_vertices(round_dir / "map" / "global.ply")
    pts = np.stack([v["x"], v["y"], v["z"]], axis=1).astype(float)
    normals = np.stack([v["nx"], v["ny"], v["nz"]], axis=1).astype(float)
    lo, hi = SEEN_BAND_M
    keep = (pts[:, 2] >= lo) & (pts[:, 2] <= hi)
    return pts[keep], normals[keep]


def seen_by(points: np.ndarray, normals: np.ndarray, tolerance: float):
    """A callable: which wall samples the map's ``points`` (with their ``normals``) show.

    It takes the (S, 2) samples and their (S, 2) inward normals, returns (S,) bool. A
    sample counts as shown when the map has points on it, or when it is hidden behind a
    surface the map shows standing before it, as tall as a shelf (`HIDDEN_DEPTH_M`,
    `HIDDEN_MIN_TOP_M`).
    """
    tree = cKDTree(points[:, :2]) if len(points) else None
    cos = np.cos(np.radians(SEEN_NORMAL_DEG))
    reach = tolerance + HIDDEN_DEPTH_M

    def seen(samples: np.ndarray, inward: np.ndarray) -> np.ndarray:
        out = np.zeros(len(samples), dtype=bool)
        if tree is None:
            return out
        near = tree.query_ball_point(samples, np.hypot(reach, SEEN_ALONG_M))
        for i, (p, n, idx) in enumerate(zip(samples, inward, near, strict=True)):
            if len(idx) < SEEN_MIN_POINTS:
                continue
            d = points[idx, :2] - p
            along = np.array([-n[1], n[0]])
            facing = (np.abs(d @ along) <= SEEN_ALONG_M) & (normals[idx, :2] @ n >= cos)
            across = d @ n
            on = facing & (np.abs(across) <= tolerance)
            before = facing & (across > tolerance) & (across <= reach)
            hidden = int(before.sum()) >= SEEN_MIN_POINTS and (
                points[idx, 2][before].max() >= HIDDEN_MIN_TOP_M
            )
            out[i] = int(on.sum()) >= SEEN_MIN_POINTS or hidden
        return out

    return seen


def round_start(cfg: Config, world: dict, occupancy: dict, previous: Path, index: int):
    """Where round ``index`` sets off, from the last round's folder (plan/, map/, floorplan/)."""
    state = np.load(previous / "plan" / "mission.npz")
    rec = read_json(previous / "plan" / "plan.json")
    sensed = state["sensed"]
    integrated = read_json(previous / "map" / "integrate.json").get("status") != "failed"
    if cfg.plan.knowledge == "oracle":  # the planner knows the building; the map adds nothing
        known = occupancy["grid"].copy()
    else:
        known = state["known"].copy()
        if integrated:  # a failed map's floor plan is made of nothing
            trav = cv.resampled(
                read_occupancy(previous / "floorplan" / "traversable.npz"),
                occupancy,
                outside=cv.UNKNOWN,
            )
            known[trav == cv.FREE] = cv.FREE
            known[trav == cv.OCCUPIED] = cv.OCCUPIED
        res = float(occupancy["resolution"])
        centres = cv.cell_centres(known.shape, occupancy["origin"], res)
        for pose in state["poses"]:  # where a robot stands is free, whatever the map's points say
            known[np.linalg.norm(centres - pose[:2], axis=2) <= ROBOT_CLEARANCE_CELLS * res] = 0
        known[sensed] = cv.OCCUPIED  # what the robots met stays
        if integrated and cfg.plan.knowledge == "none":  # the far floor's sparse points
            known = frontier.fill_floor(known, trav == cv.FREE, res)
    robots = [str(r) for r in state["robots"]]
    return RoundStart(
        index=index,
        time=float(rec["makespan"]),
        poses={r: tuple(map(float, p)) for r, p in zip(robots, state["poses"], strict=True)},
        beliefs=dict(zip(robots, state["beliefs"], strict=True)),
        known=known,
        walls=known_walls(cfg, world, known, occupancy, state["poses"][:, :2]),
        seen=_unseen
        if cfg.plan.knowledge == "none"
        else seen_by(*map_points(previous), seen_tolerance(cfg)),
        sensed=sensed,
        tried=np.array(
            [t["points"] for t in rec["tasks"] if t["kind"] == "station" and t.get("done")],
            dtype=float,
        ).reshape(-1, 2, 2),
    )


def seen_share(cfg: Config, world: dict, start: RoundStart) -> float | None:
    """Share of the known walls' length the map shows; None for the frontier's."""
    from pipeline.plan.stations import wall_samples

    if cfg.plan.knowledge == "none":
        return None
    faces = np.array([[*w["p0"], *w["p1"]] for w in start.walls if not w["jamb"]])
    points, normals, lengths = wall_samples(faces, 0.25)
    return float(lengths[start.seen(points, normals)].sum() / lengths.sum())


def stop_reason(
    cfg: Config, rec: dict, share: float | None, free_m2: float, found_m2: float
) -> str | None:
    """Why the exploration ends before round ``len(rounds)``, or None.

    ``share``: of the known walls the map shows now (`seen_share`); ``free_m2``: the
    free floor the team knows now; ``found_m2``: of it, the floor the team did not
    know free at the last round's end (the last round's map found it). The floor the
    map shows blocked that was known free does not count against a round: it is
    mostly the first maps' floor along the walls that a later map corrects.
    """
    e = cfg.plan.explore
    last = rec["explore"]["rounds"][-1]
    if e.budget_m is not None and rec["team_cost"] >= e.budget_m:
        return f"plan.explore.budget_m: {rec['team_cost']:.1f} m driven of {e.budget_m:g}"
    if cfg.plan.knowledge == "none":  # the share of the free floor known now it found
        what = "of the free floor known"
        gain = found_m2 / free_m2 if free_m2 else None
    else:
        before, what = last["wall_seen_share_before"], "of the walls seen"
        gain = None if before is None else share - before
    if gain is not None and gain < e.min_gain:
        return (
            f"plan.explore.min_gain: the last round added {gain:.3f} {what}, "
            f"less than {e.min_gain:g}"
        )
    return None


def state_arrays(end: dict) -> dict[str, np.ndarray]:
    """``mission.npz``'s arrays from an auction plan's end state."""
    robots = sorted(end["poses"])
    draws = [end["beliefs"][r] for r in robots]
    poses = [end["poses"][r] for r in robots]
    return {
        "robots": np.array(robots, dtype=str),
        "poses": np.array(poses, dtype=float).reshape(-1, 3),
        "beliefs": np.array(
            [
                d if d is not None else np.tile(p, (ODOMETRY_DRAWS, 1))
                for d, p in zip(draws, poses, strict=True)
            ]
        ).reshape(len(robots), ODOMETRY_DRAWS, 3),
        "known": end["known"],
        "sensed": end["sensed"]
        if end["sensed"] is not None
        else np.zeros(end["known"].shape, dtype=bool),
    }


def first_round(rec: dict, stations: list[dict], cfg: Config) -> dict:
    """Round 0's ``explore`` block."""
    return {
        "rounds": [
            {
                "round": 0,
                "stations": [s["id"] for s in stations],
                "wall_seen_share_before": None,
                "free_m2_before": rec["knowledge"]["free_m2_at_start"],
                "driven_m": rec["team_cost"],
                "time_s": rec["makespan"],
            }
        ],
        "done": cfg.plan.explore.rounds == 1,
        "stop": "plan.explore.rounds: 1" if cfg.plan.explore.rounds == 1 else None,
    }


def merged(
    cfg: Config,
    prev: dict,
    rec: dict | None,
    stations: list[dict],
    known: tuple[float | None, float],
    stop: str | None,
) -> dict:
    """The plan record of the mission so far: the last round's, this round's after it.

    ``known``: at this round's start, the share of the known walls the map shows (None
    for the frontier's) and the free floor the team knows, m².

    The last round ``plan.explore.rounds`` allows ends the exploration (``done``).
    """
    out = copy.deepcopy(prev)
    entry = {
        "round": len(prev["explore"]["rounds"]),
        "stations": [s["id"] for s in stations],
        "wall_seen_share_before": known[0],
        "free_m2_before": known[1],
    }
    if rec is not None:
        alive = {r["id"]: r for r in rec["robots"]}
        for r in out["robots"]:
            if r["id"] in alive and alive[r["id"]]["failed_at"] is not None:
                r["failed_at"] = alive[r["id"]]["failed_at"]
        out["tasks"] += rec["tasks"]
        for key in ("tours", "paths", "odometry"):
            for r, items in rec[key].items():
                out[key].setdefault(r, []).extend(items)
        for r, d in rec["travelled"].items():
            out["travelled"][r] = out["travelled"].get(r, 0.0) + d
        out["team_cost"] = float(sum(out["travelled"].values()))
        out["makespan"] = max(prev["makespan"], rec["makespan"])
        for key in ("events", "snapshots", "log"):
            out[key] += rec[key]
        out["plan_seconds"] += rec["plan_seconds"]
        k, new = out["knowledge"], rec["knowledge"]
        k["blocked"] += new["blocked"]
        k["cells_mapped"] += new["cells_mapped"]
        k["unreachable"] += new["unreachable"]
        for key in ("stations", "stand_ins", "captured"):
            out["coverage"][key] += rec["coverage"][key]
        for r, books in rec["accounts"].items():
            mine = out["accounts"].setdefault(r, dict.fromkeys(books, 0.0))
            for key, value in books.items():
                mine[key] += value
    entry |= {"driven_m": out["team_cost"], "time_s": out["makespan"]}
    out["explore"]["rounds"].append(entry)
    if stop is None and len(out["explore"]["rounds"]) >= cfg.plan.explore.rounds:
        stop = f"plan.explore.rounds: {cfg.plan.explore.rounds} rounds done"
    out["explore"]["done"] = stop is not None
    out["explore"]["stop"] = stop
    return out


def plan_round(cfg: Config, world: dict, occupancy: dict, previous: Path, index: int):
    """Round ``index``: (every station so far, the mission's plan record, its end state)."""
    from pipeline.plan import auction_plan

    prev = read_json(previous / "plan" / "plan.json")
    if prev.get("explore", {}).get("done"):
        raise InputError(
            f"{previous / 'plan' / 'plan.json'}: the exploration ended there "
            f"({prev['explore']['stop']}): no round follows it"
        )
    stations = read_stations(previous / "plan", truth=True)["stations"]
    state = dict(np.load(previous / "plan" / "mission.npz"))
    start = round_start(cfg, world, occupancy, previous, index)
    share = seen_share(cfg, world, start)
    free_m2 = frontier.free_area(start.known, float(occupancy["resolution"]))
    found = np.where(state["known"] == cv.FREE, cv.UNKNOWN, start.known)
    found_m2 = frontier.free_area(found, float(occupancy["resolution"]))
    stop = stop_reason(cfg, prev, share, free_m2, found_m2) or (
        None if start.poses else "no robot is left"
    )
    planned = None if stop else auction_plan.plan(cfg, world, occupancy, start)
    if planned is not None and share is not None:  # not worth driving for
        gain = planned[1]["coverage"]["wall_share"] - share
        if gain < cfg.plan.explore.min_gain:
            stop = (
                f"plan.explore.min_gain: the round's stations would add {gain:.3f} of the "
                f"walls seen, less than {cfg.plan.explore.min_gain:g}"
            )
            planned = None
    if stop is None and planned is None:
        stop = (
            "no station sees the frontier"
            if cfg.plan.knowledge == "none"
            else "no station sees a wall the map has not seen"
        )
    known = (share, free_m2)
    shown = f"{free_m2:.1f} m² of free floor known" + (
        "" if share is None else f", the map sees {100 * share:.1f}% of the walls"
    )
    if planned is None:
        log.info("round %d: none (%s); %s", index, stop, shown)
        return stations, merged(cfg, prev, None, [], known, stop), state
    records, rec, end = planned
    log.info("round %d: %d stations for what the map has not seen (%s)", index, len(records), shown)
    return stations + records, merged(cfg, prev, rec, records, known, None), state_arrays(end)
