"""The integrate stage's driver: build the graph, add map-to-map factors, solve, fuse, write."""

from __future__ import annotations

import logging
import time
from pathlib import Path

import gtsam
import numpy as np

from pipeline import conventions as cv
from pipeline.config import Config, IntegrateConfig
from pipeline.integrate.factors import build_graph
from pipeline.integrate.graph import PoseGraph, optimise, optimise_g2o
from pipeline.integrate.maps import fuse, map_to_map_factors, visual_factors
from pipeline.io import staged_outputs, write_json, write_ply

log = logging.getLogger(__name__)

PLANNING_ONLY = "the plan has no stereo stations (a planning-only mission): no map to build"


def pair_cloud_scales(calibs: dict) -> dict[str, float]:
    """The factor each pair's cloud takes to the robots' heights (`build_graph`)."""
    return {sid: c["scale_from_heights"] for sid, c in calibs.items() if "scale_from_heights" in c}


def unscaled(calibs: dict) -> list[str]:
    """Calibrated pairs whose scale is the prior's baseline, not a measurement.

    Their clouds and SIFT maps are off by the dead reckoning's baseline error (2-12 % on
    the evaluation missions), so they locate no other station; their pair factor is
    loosened along the baseline (`pipeline.integrate.factors`), and their cloud joins the
    map at the baseline the graph gives (`graph_scales`).
    """
    return [
        sid for sid, c in calibs.items() if c["status"] == "ok" and c.get("scale_source") == "prior"
    ]


def graph_scales(calibs: dict, by_name: dict, sids) -> dict[str, float]:
    """Per pair of ``sids``, its optimised baseline over its calibrated one.

    The two robots' odometry and the other stations' pairs measure the baseline that the
    floor could not: on corridor_102 and branched_105 the nine such pairs' baseline errors
    went from 0.05-12.2 % (median 2.7 %) to 0.07-1.7 % (median 0.56 %).
    """
    out = {}
    for sid in sids:
        T = cv.relative_pose(by_name[f"{sid}/left"], by_name[f"{sid}/right"])
        calibrated = np.linalg.norm(np.asarray(calibs[sid]["T_left_right"], float)[:3, 3])
        out[sid] = float(np.linalg.norm(T[:3, 3]) / calibrated)
    return out


def solve(cfg: Config, graph: PoseGraph, keys: dict, calibs: dict) -> tuple[dict, dict]:
    """Optimise the graph, add the map-to-map factors under that estimate, optimise again.

    Returns:
        (poses ``{key: 4x4}``, record: the graph summary, the edges tried, timings).
    """
    p = cfg.integrate
    ok = [sid for sid, c in calibs.items() if c["status"] == "ok"]
    scaled = [sid for sid in ok if sid not in unscaled(calibs)]
    scales = pair_cloud_scales(calibs)
    t1 = time.perf_counter()
    poses, first = optimise(graph, p.robust, p.huber_k, p.gnc_inlier_probability)
    rec = {"without_map_to_map": {k: first[k] for k in ("error_before", "error_after")}}
    rec["visual_edges"], rec["icp_edges"] = [], []
    if p.visual:
        t2 = time.perf_counter()
        rec["visual_edges"] = visual_factors(cfg, graph, keys, poses, calibs, ok, unscaled(calibs))
        rec["seconds_visual"] = time.perf_counter() - t2
    if p.icp:
        t2 = time.perf_counter()
        rec["icp_edges"] = map_to_map_factors(cfg, graph, keys, poses, scaled, scales)
        rec["seconds_icp"] = time.perf_counter() - t2
    poses, summary = optimise(graph, p.robust, p.huber_k, p.gnc_inlier_probability)
    spent = time.perf_counter() - t1
    rec["seconds_optimise"] = spent - rec.get("seconds_icp", 0.0) - rec.get("seconds_visual", 0.0)
    return poses, {**rec, **summary}


def run(cfg: Config) -> Path:
    """Build, optimise and fuse; returns the map directory."""
    t0 = time.perf_counter()
    graph, keys, calibs, mounts = build_graph(cfg)
    ok = [sid for sid, c in calibs.items() if c["status"] == "ok"]
    rec: dict = {"status": "ok", "reason": None, "stations_used": ok}
    rec["robot_heights_m"] = mounts["height_m"]
    rec["robot_tilts_deg"] = mounts["tilt_deg"]
    rec["pair_scales_from_heights"] = pair_cloud_scales(calibs)
    rec["stations_failed"] = {sid: c["reason"] for sid, c in calibs.items() if sid not in ok}
    poses = {}
    if not calibs:
        rec.update(status="skipped", reason=PLANNING_ONLY)
        rec["icp_edges"], rec["visual_edges"] = [], []
    elif not ok:
        rec.update(status="failed", reason="no station was calibrated: nothing to integrate")
        rec["icp_edges"], rec["visual_edges"] = [], []
    else:
        poses, solved = solve(cfg, graph, keys, calibs)
        rec.update(solved)
    names = {k: n for n, k in keys.items()}
    by_name = {names[k]: T for k, T in poses.items()}
    t3 = time.perf_counter()
    if poses:
        rec["pair_scales_from_graph"] = graph_scales(calibs, by_name, unscaled(calibs))
        scales = {**pair_cloud_scales(calibs), **rec["pair_scales_from_graph"]}
        pts, normals, colours, used, station = fuse(cfg, by_name, ok, scales)
    else:
        pts = normals = np.zeros((0, 3))
        colours, used, station = np.zeros((0, 3), np.uint8), [], np.zeros(0, np.uint16)
    rec["seconds_fuse"] = time.perf_counter() - t3
    rec["stations_in_map"] = used
    rec["num_points"] = int(len(pts))
    views = {n: T for n, T in by_name.items() if not n.startswith("start/")}
    starts = {n.split("/")[1]: T for n, T in by_name.items() if n.startswith("start/")}
    with staged_outputs(cfg.map_dir) as tmp:
        gtsam.writeG2o(graph.gtsam_graph("none"), graph.values(poses), str(tmp / "posegraph.g2o"))
        write_json(
            tmp / "poses.json",
            {"schema": 1, "views": views, "starts": starts, "g2o_ids": keys},
        )
        write_ply(
            tmp / "global.ply", pts, normals=normals, colors=colours, scalars={"station": station}
        )
        rec["seconds"] = time.perf_counter() - t0
        write_json(tmp / "integrate.json", {"schema": 1, **rec})
    if rec["status"] == "ok":
        log.info(
            "integrate: %d views, %s factors (%d of %d PnP and %d of %d ICP map-to-map edges "
            "kept), graph error %.1f -> %.1f, %d outliers, %d map points",
            len(views),
            rec["factors"],
            sum(e["accepted"] for e in rec["visual_edges"]),
            len(rec["visual_edges"]),
            sum(e["accepted"] for e in rec["icp_edges"]),
            len(rec["icp_edges"]),
            rec["error_before"],
            rec["error_after"],
            len(rec["outliers"]),
            len(pts),
        )
    else:
        log.warning("integrate: failed: %s", rec["reason"])
    return cfg.map_dir


def run_standalone(in_path: str, out_path: str, params: IntegrateConfig) -> Path:
    """``colony integrate --g2o IN --out OUT``: robust optimisation of a g2o file."""
    summary = optimise_g2o(
        in_path, out_path, params.robust, params.huber_k, params.gnc_inlier_probability
    )
    log.info(
        "integrate: %s: %d-D, %d vertices, %d edges (%d odometry), error %.3g -> %.3g, "
        "%d edges rejected -> %s",
        in_path,
        summary["dimension"],
        summary["vertices"],
        summary["edges"],
        summary["odometry_edges"],
        summary["error_before"],
        summary["error_after"],
        len(summary["rejected_edges"]),
        out_path,
    )
    return Path(out_path)
