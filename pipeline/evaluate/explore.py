"""Exploration metrics: how much of the building the map holds, round by round.

Every mission has them, a mission that does not explore in one round, so an
exploring mission compares with the oracle planner's on the same building.

- ``wall_completeness_10cm``: the share of the building's wall surface (the GT wall
  faces of world.json, between `BAND_M` above the floor, sampled every `STEP_M`)
  within 10 cm of a map point. Unlike the integrate stage's completeness, which is
  over the surface the mission's own views saw, this one is over the whole building,
  so two missions with different views compare on it.
- ``wall_f1_10cm``: the floor plan's walls against the GT floor plan
  (`pipeline.evaluate.floorplan.wall_metrics`).
- ``driven_m``, ``time_s``: the team's distance and the mission clock at the round's
  end (``plan.json``'s ``explore`` block).

Rounds before the last are read from ``results/<run>/rounds/<k>/`` (map/, floorplan/);
the last round's map and floor plan are the mission's own.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from pipeline.config import Config
from pipeline.evaluate.floorplan import wall_metrics
from pipeline.io import read_json, read_ply_points

BAND_M = (0.2, 2.0)
STEP_M = 0.1
TOLERANCE_M = 0.10


def wall_surface(world: dict, band=BAND_M, step: float = STEP_M) -> np.ndarray:
    """(N, 3) points every ``step`` over the GT wall faces, between ``band`` heights."""
    out = []
    for w in world["walls"]:
        p0, p1 = np.array(w["p0"], dtype=float), np.array(w["p1"], dtype=float)
        length = float(np.linalg.norm(p1 - p0))
        n = max(1, int(round(length / step)))
        t = (np.arange(n) + 0.5) / n
        xy = p0 + t[:, None] * (p1 - p0)
        top = min(band[1], float(w.get("height", band[1])))
        z = np.arange(band[0] + step / 2, top, step)
        out.append(np.column_stack([np.repeat(xy, len(z), 0), np.tile(z, len(xy))]))
    return np.vstack(out) if out else np.empty((0, 3))


def wall_completeness(map_pts: np.ndarray, surface: np.ndarray, tol: float = TOLERANCE_M):
    """Share of the ``surface`` points within ``tol`` of a map point."""
    if not len(map_pts) or not len(surface):
        return 0.0
    d, _ = cKDTree(map_pts).query(surface, distance_upper_bound=tol)
    return float(np.isfinite(d).mean())


def round_scores(map_dir, floorplan_dir, surface: np.ndarray, gt_walls) -> dict:
    """A round's map against the building: wall completeness and the floor plan's wall F1."""
    info = read_json(map_dir / "integrate.json")
    if info.get("status") == "failed":
        return {"status": "failed", "reason": info.get("reason"), "wall_completeness_10cm": 0.0}
    pts, _ = read_ply_points(map_dir / "global.ply", colours=False)
    plan = read_json(floorplan_dir / "floorplan.json")
    f1 = None
    if plan.get("status") != "failed":
        walls = wall_metrics(plan["walls"], gt_walls)
        f1 = next(r["f1"] for r in walls["tolerances"] if r["tolerance_m"] == TOLERANCE_M)
    return {
        "status": "ok",
        "reason": None,
        "wall_completeness_10cm": wall_completeness(pts, surface),
        "wall_f1_10cm": f1,
    }


def explore_metrics(cfg: Config) -> dict:
    """Per round: its stations, the map's wall completeness and wall F1, distance and time."""
    rec = read_json(cfg.plan_dir / "plan.json")
    floorplan = read_json(cfg.floorplan_dir / "floorplan.json")
    if floorplan.get("status") == "skipped":  # a planning-only mission: no map
        return {"status": "skipped", "reason": floorplan["reason"]}
    world = read_json(cfg.world_dir / "world.json")
    surface = wall_surface(world)
    gt_walls = read_json(cfg.world_dir / "floorplan_gt.json")["walls"]
    rounds = rec.get("explore", {}).get("rounds") or [
        {"round": 0, "stations": None, "driven_m": rec["team_cost"], "time_s": rec["makespan"]}
    ]
    # a round that ended the exploration without stations left the last round's map as it was
    mapped = [r for r in rounds if r["stations"] or r["round"] == 0]
    out = []
    for i, r in enumerate(mapped):
        last = i == len(mapped) - 1
        where = None if last else cfg.rounds_dir / str(r["round"])
        scores = round_scores(
            cfg.map_dir if last else where / "map",
            cfg.floorplan_dir if last else where / "floorplan",
            surface,
            gt_walls,
        )
        out.append(
            {
                "round": r["round"],
                "stations": len(r["stations"]) if r["stations"] is not None else None,
                "driven_m": r["driven_m"],
                "time_s": r["time_s"],
                **scores,
            }
        )
    final = out[-1]
    return {
        "status": "ok",
        "reason": None,
        "knowledge": rec.get("knowledge", {}).get("mode", "oracle"),
        "num_rounds": len(out),
        "stop": rec.get("explore", {}).get("stop"),
        "wall_completeness_10cm": final["wall_completeness_10cm"],
        "wall_f1_10cm": final.get("wall_f1_10cm"),
        "driven_m": final["driven_m"],
        "time_s": final["time_s"],
        "rounds": out,
    }
