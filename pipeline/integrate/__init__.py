"""Integrate stage (paper §7): one map from the pair maps, through a GTSAM pose graph.

``colony integrate --config F`` reads the plan (stations, tours, paths, starts),
every station's ``calib.json`` and dense cloud, and writes ``results/<run>/map/``:

- ``posegraph.g2o``: the graph's between factors and the optimised poses (g2o ids
  in ``poses.json``);
- ``poses.json``: ``{"schema": 1, "views": {"<station>/left": 4x4 T_world_cam, ...}}``,
  optimised, views of failed stations absent (docs/DESIGN.md), plus the robots' starts
  and the g2o ids;
- ``global.ply``: every pair cloud moved into the world by its optimised left pose,
  merged and voxel-downsampled with normals and colours;
- ``integrate.json``: status, reason, factors, ICP edges, graph error before and
  after, the factors the robust optimiser rejected, timings.

Variables are the camera poses of both viewpoints of every calibrated station,
and (auction missions) each robot's start. Factors:

- a tight prior on each robot's start, where its dead reckoning begins;
- odometry between a robot's consecutive viewpoints (skipping failed stations'),
  the relative motion its dead reckoning believes, with the plan's noise model
  (``plan.odometry``) grown with the distance and the angle its odometer counted
  over every leg between them (``plan.json``'s ``odometry`` log);
  missions with hand-placed stations have no odometry chain, and each viewpoint
  gets an absolute prior with ``plan.prior_xy_std`` and ``plan.prior_yaw_std_deg``
  instead, which is how their priors were drawn;
- a pair factor from each calibrated station's ``T_left_right``;
- map-to-map factors from ICP between stations whose clouds overlap under the
  poses optimised without them.

``colony integrate --g2o IN.g2o --out OUT.g2o`` optimises any 2-D or 3-D g2o pose
graph with the same robust machinery.
"""

from __future__ import annotations

import itertools
import logging
import math
import time
from pathlib import Path

import gtsam
import numpy as np

from pipeline import conventions as cv
from pipeline.config import Config, IntegrateConfig
from pipeline.integrate.graph import Factor, PoseGraph, optimise, optimise_g2o
from pipeline.io import InputError, read_json, read_station, staged_outputs, write_json, write_ply

log = logging.getLogger(__name__)

#: std of what a robot on a flat floor knows well: roll, pitch (rad) and height (m)
PLANAR_SIGMA = 1e-3
#: std of a robot's start pose, where its dead reckoning begins
START_SIGMA = 1e-3
#: the inlier count the pair sigmas are given at
PAIR_REFERENCE_INLIERS = 200
#: points this close to the floor are left out of ICP, m
FLOOR_CLEARANCE = 0.05
#: stations farther apart than this are not tested for overlap, m
MAX_OVERLAP_DISTANCE = 15.0
#: why a mission without stereo stations has no map
PLANNING_ONLY = "the plan has no stereo stations (a planning-only mission): no map to build"


def mount(cfg: Config) -> np.ndarray:
    """``T_base_cam``: the camera in the robot's base frame (x forward, z up)."""
    return cv.robot_to_camera_pose(0.0, 0.0, 0.0, cfg.camera.mount_height, cfg.camera.pitch)


def planar_covariance(
    var_yaw: float, var_xy, T_base_cam: np.ndarray, direction: float = 0.0
) -> np.ndarray:
    """Camera-frame covariance of a base-frame planar error (yaw, x, y; the rest tight).

    ``var_xy`` is one variance (isotropic) or ``(along, across)`` variances of the
    displacement whose heading in the base frame is ``direction``.
    """
    p2 = PLANAR_SIGMA**2
    along, across = (var_xy, var_xy) if np.isscalar(var_xy) else var_xy
    c, s = math.cos(direction), math.sin(direction)
    R = np.array([[c, -s], [s, c]])
    xy = R @ np.diag([max(along, 1e-12), max(across, 1e-12)]) @ R.T
    base = np.diag([p2, p2, max(var_yaw, 1e-12), 0.0, 0.0, p2])
    base[3:5, 3:5] = xy
    Ad = gtsam.Pose3(cv.invert_pose(T_base_cam)).AdjointMap()
    return Ad @ base @ Ad.T


def odometry_covariance(
    ds: float, turned: float, odometry, T_base_cam, direction: float = 0.0
) -> np.ndarray:
    """Covariance of the believed motion over ``ds`` metres and ``turned`` radians.

    The plan's dead-reckoning model (``pipeline.plan.odometry``): heading error
    variance ``yaw_per_m^2 ds + yaw_per_rad^2 turned``; along the displacement
    (heading ``direction`` in the first pose's base frame) the distance error
    ``trans^2 ds``; across it, the heading error of the turns (made before the
    straights) and half the drift of the straights, acting over the distance.
    """
    yaw_m = math.radians(odometry.yaw_std_per_m_deg)
    yaw_r = math.radians(odometry.yaw_std_per_rad_deg)
    var_turn, var_drift = yaw_r**2 * turned, yaw_m**2 * ds
    along = odometry.trans_std**2 * ds
    across = (var_turn + var_drift / 4.0) * ds**2
    return planar_covariance(var_turn + var_drift, (along, across), T_base_cam, direction)


def pair_covariance(num_inliers: int, params: IntegrateConfig) -> np.ndarray:
    """Isotropic pair-factor covariance, growing as 1/sqrt(inliers) below the reference count."""
    k = math.sqrt(PAIR_REFERENCE_INLIERS / max(num_inliers, 1))
    rot = math.radians(params.pair_rot_sigma_deg) * k
    trans = params.pair_trans_sigma_m * k
    return np.diag([rot**2] * 3 + [trans**2] * 3)


def build_graph(cfg: Config) -> tuple[PoseGraph, dict[str, int], dict]:
    """The pose graph of the mission without map-to-map factors.

    Returns:
        (graph, key of each named variable, per-station calibration records).
    """
    plan = read_json(cfg.plan_dir / "plan.json")
    stations = {s["id"]: s for s in read_json(cfg.plan_dir / "stations.json")["stations"]}
    calibs = {}
    for sid in stations:
        path = cfg.pairs_dir / sid / "calib.json"
        if not path.is_file():
            raise InputError(f"{path}: not found (run the calibrate stage first)")
        calibs[sid] = read_json(path)
    ok = [sid for sid in stations if calibs[sid]["status"] == "ok"]
    graph, keys = PoseGraph(), {}

    def key(name: str, T: np.ndarray) -> int:
        if name not in keys:
            keys[name] = len(keys)
            graph.initial[keys[name]] = np.asarray(T, float)
        return keys[name]

    M = mount(cfg)
    for sid in ok:
        for side in ("left", "right"):
            key(f"{sid}/{side}", stations[sid][side]["T_world_cam_prior"])
    if plan.get("mode") == "auction":
        _odometry_chains(cfg, plan, stations, set(ok), graph, key, M)
    else:
        yaw = math.radians(cfg.plan.prior_yaw_std_deg)
        cov = planar_covariance(yaw**2, cfg.plan.prior_xy_std**2, M)
        for sid in ok:
            for side in ("left", "right"):
                name = f"{sid}/{side}"
                T = np.asarray(stations[sid][side]["T_world_cam_prior"])
                graph.add(Factor("prior", keys[name], None, T, cov, {"view": name}))
    for sid in ok:
        c = calibs[sid]
        graph.add(
            Factor(
                "pair",
                keys[f"{sid}/left"],
                keys[f"{sid}/right"],
                np.asarray(c["T_left_right"]),
                pair_covariance(c["num_inliers"], cfg.integrate),
                {"station": sid, "inliers": c["num_inliers"]},
            )
        )
    return graph, keys, calibs


def _odometry_chains(cfg, plan, stations, ok, graph, key, M) -> None:
    """Start priors and the odometry factors of every robot's drive.

    The chain follows each robot's odometer log leg by leg (``plan.json``'s
    ``odometry``): legs cut short at a stop or spent waiting for a partner, cities, and
    viewpoints of stations that were not captured or not calibrated all add their
    distance and turn to the next factor. The noise grows with what the robot
    *believes* it drove, its odometer's readings; the true path is not read.
    """
    starts = {r["id"]: r["start"] for r in plan["robots"]}
    start_cov = np.diag([START_SIGMA**2] * 6)
    for robot, legs in plan["odometry"].items():
        x, y, yaw = starts[robot]
        T_start = cv.robot_to_camera_pose(x, y, yaw, cfg.camera.mount_height, cfg.camera.pitch)
        prev = key(f"start/{robot}", T_start)
        graph.add(Factor("prior", prev, None, T_start, start_cov, {"view": f"start/{robot}"}))
        prev_T, ds, turned = T_start, 0.0, 0.0
        for leg in legs:
            ds, turned = ds + leg["distance_m"], turned + leg["turned_rad"]
            sid, side = leg["task"], leg["side"]
            if side is None or sid not in ok:
                continue  # a stop, a wait, a city or an unusable station: the chain runs on
            view = f"{sid}/{side}"
            T_prior = np.asarray(stations[sid][side]["T_world_cam_prior"])
            cur = key(view, T_prior)
            rel = cv.relative_pose(prev_T, T_prior)
            step = (M @ rel @ cv.invert_pose(M))[:2, 3]  # in the first pose's base frame
            graph.add(
                Factor(
                    "odometry",
                    prev,
                    cur,
                    rel,
                    odometry_covariance(
                        ds, turned, cfg.plan.odometry, M, math.atan2(step[1], step[0])
                    ),
                    {"robot": robot, "view": view, "distance_m": ds, "turned_rad": turned},
                )
            )
            prev, prev_T, ds, turned = cur, T_prior, 0.0, 0.0


def without_floor(cloud, T_world_cam: np.ndarray, clearance: float = FLOOR_CLEARANCE):
    """The cloud less its points within ``clearance`` of the floor (z = 0 in the world).

    The floor looks the same wherever ICP slides it: left in, it matches at any
    horizontal offset, dominates the fitness and hides whether the walls agree.
    It constrains only height, roll and pitch, which the robots know anyway.
    """
    z = np.asarray(cloud.points) @ T_world_cam[2, :3] + T_world_cam[2, 3]
    return cloud.select_by_index(np.flatnonzero(z > clearance))


def map_to_map_factors(cfg: Config, graph: PoseGraph, keys, poses, stations_ok) -> list[dict]:
    """ICP between every two stations whose clouds overlap under ``poses``; adds the good ones."""
    from pipeline.integrate.registration import load_cloud, overlap, register

    p = cfg.integrate
    clouds = {}
    for sid in stations_ok:
        path = cfg.pairs_dir / sid / "dense.ply"
        if path.is_file():
            c = without_floor(load_cloud(path, p.icp_voxel_m), poses[keys[f"{sid}/left"]])
            if len(c.points) >= 100:
                clouds[sid] = c
    edges = []
    for a, b in itertools.combinations(sorted(clouds), 2):
        Ta, Tb = poses[keys[f"{a}/left"]], poses[keys[f"{b}/left"]]
        if np.linalg.norm(Ta[:3, 3] - Tb[:3, 3]) > MAX_OVERLAP_DISTANCE:
            continue
        T_ab = cv.relative_pose(Ta, Tb)  # b's cloud into a's frame
        near = 0.5 * p.icp_max_distance_m
        share = max(
            overlap(clouds[b], clouds[a], T_ab, near),
            overlap(clouds[a], clouds[b], cv.invert_pose(T_ab), near),
        )
        if share < p.icp_min_overlap:
            continue
        res = register(clouds[b], clouds[a], T_ab, p.icp_max_distance_m, p)
        edge = {
            "from": a,
            "to": b,
            "overlap": share,
            **{k: res[k] for k in ("fitness", "rmse_m", "correspondences", "moved_m")},
            "turned_deg": res["turned_deg"],
            "accepted": res["ok"],
            "reason": res["reason"],
        }
        edges.append(edge)
        if res["ok"]:
            _add_map_to_map(graph, keys, "icp", a, b, res, fitness=res["fitness"])
    return edges


def _add_map_to_map(graph: PoseGraph, keys, kind: str, a: str, b: str, res: dict, **info):
    """A between factor of stations ``a`` and ``b``'s left views from a registration result."""
    factor = Factor(kind, keys[f"{a}/left"], keys[f"{b}/left"], res["T"], res["cov"])
    factor.info = {"from": a, "to": b, **info}
    graph.add(factor)


def pose_change(T_a: np.ndarray, T_b: np.ndarray) -> tuple[float, float]:
    """(translation m, rotation deg) between two poses."""
    d = cv.invert_pose(T_a) @ T_b
    return float(np.linalg.norm(d[:3, 3])), cv.rotation_angle_deg(d)


def visual_factors(cfg: Config, graph: PoseGraph, keys, poses, calibs, stations_ok) -> list[dict]:
    """PnP map-to-map factors between stations whose SIFT maps the other's left camera sees."""
    from pipeline.integrate.visual import pnp_factor, sift, station_map, visible_share

    p = cfg.integrate
    maps, lefts, size = {}, {}, {}
    for sid in stations_ok:
        pair = read_station(cfg.renders_dir / sid)
        cams, K = pair["cameras"], pair["K"]
        views = [sift(pair["grey"][s]) for s in ("left", "right")]
        lefts[sid] = views[0]
        size[sid] = (K, cams["left"]["width"], cams["left"]["height"])
        maps[sid] = station_map(*views, K, np.asarray(calibs[sid]["T_left_right"]), p.visual_ratio)
    edges = []
    for a, b in itertools.combinations(sorted(maps), 2):
        T_ab = cv.relative_pose(poses[keys[f"{a}/left"]], poses[keys[f"{b}/left"]])
        K, w, h = size[b]
        share_ab = visible_share(maps[a], K, w, h, T_ab)
        share_ba = visible_share(maps[b], K, w, h, cv.invert_pose(T_ab))
        if max(share_ab, share_ba) < p.visual_min_visible:
            continue
        # the map the other camera sees more of, located in that camera
        i, j = (a, b) if share_ab >= share_ba else (b, a)
        res = pnp_factor(
            maps[i],
            lefts[j],
            size[j][0],
            p.visual_ratio,
            p.visual_threshold_px,
            p.visual_min_inliers,
        )
        edge = {
            "from": i,
            "to": j,
            "visible": max(share_ab, share_ba),
            "map_points": len(maps[i].points),
        }
        edge.update(
            {k: res[k] for k in ("matches", "inliers", "rmse_px")},
            accepted=res["ok"],
            reason=res["reason"],
        )
        if res["ok"]:
            T_ij = cv.relative_pose(poses[keys[f"{i}/left"]], poses[keys[f"{j}/left"]])
            moved, turned = pose_change(T_ij, res["T"])
            edge.update(moved_m=moved, turned_deg=turned)
            if moved > p.visual_max_correction_m or turned > p.visual_max_correction_deg:
                # the prior gates the correspondences' answer, as it gates the pair's matches:
                # repeated posters and textures in other rooms give confident, wrong poses
                edge.update(
                    accepted=False,
                    reason=f"contradicts the poses: {moved:.2f} m, {turned:.1f} deg from them",
                )
        edges.append(edge)
        if edge["accepted"]:
            _add_map_to_map(graph, keys, "visual", i, j, res, inliers=res["inliers"])
    return edges


def fuse(cfg: Config, poses_by_name: dict[str, np.ndarray], stations_ok) -> tuple:
    """Every dense-ok station's cloud in the world, merged and voxel-downsampled."""
    import open3d as o3d

    merged = o3d.geometry.PointCloud()
    used = []
    for sid in stations_ok:
        info_path = cfg.pairs_dir / sid / "dense.json"
        if not info_path.is_file() or read_json(info_path)["status"] != "ok":
            continue
        pcd = o3d.io.read_point_cloud(str(cfg.pairs_dir / sid / "dense.ply"))
        pcd.transform(poses_by_name[f"{sid}/left"])
        merged += pcd
        used.append(sid)
    merged = merged.voxel_down_sample(cfg.integrate.fuse_voxel_m)
    pts = np.asarray(merged.points)
    normals = np.asarray(merged.normals) if merged.has_normals() else np.zeros_like(pts)
    colours = (
        np.clip(np.asarray(merged.colors) * 255 + 0.5, 0, 255).astype(np.uint8)
        if merged.has_colors()
        else np.zeros((len(pts), 3), np.uint8)
    )
    return pts, normals, colours, used


def solve(cfg: Config, graph: PoseGraph, keys: dict, calibs: dict) -> tuple[dict, dict]:
    """Optimise the graph, add the map-to-map factors under that estimate, optimise again.

    Returns:
        (poses ``{key: 4x4}``, record: the graph summary, the edges tried, timings).
    """
    p = cfg.integrate
    ok = [sid for sid, c in calibs.items() if c["status"] == "ok"]
    t1 = time.perf_counter()
    poses, first = optimise(graph, p.robust, p.huber_k, p.gnc_inlier_probability)
    rec = {"without_map_to_map": {k: first[k] for k in ("error_before", "error_after")}}
    rec["visual_edges"], rec["icp_edges"] = [], []
    if p.visual:
        t2 = time.perf_counter()
        rec["visual_edges"] = visual_factors(cfg, graph, keys, poses, calibs, ok)
        rec["seconds_visual"] = time.perf_counter() - t2
    if p.icp:
        t2 = time.perf_counter()
        rec["icp_edges"] = map_to_map_factors(cfg, graph, keys, poses, ok)
        rec["seconds_icp"] = time.perf_counter() - t2
    poses, summary = optimise(graph, p.robust, p.huber_k, p.gnc_inlier_probability)
    spent = time.perf_counter() - t1
    rec["seconds_optimise"] = spent - rec.get("seconds_icp", 0.0) - rec.get("seconds_visual", 0.0)
    return poses, {**rec, **summary}


def run(cfg: Config) -> Path:
    """Build, optimise and fuse; returns the map directory."""
    t0 = time.perf_counter()
    graph, keys, calibs = build_graph(cfg)
    ok = [sid for sid, c in calibs.items() if c["status"] == "ok"]
    rec: dict = {"status": "ok", "reason": None, "stations_used": ok}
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
        pts, normals, colours, used = fuse(cfg, by_name, ok)
    else:
        pts = normals = np.zeros((0, 3))
        colours, used = np.zeros((0, 3), np.uint8), []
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
        write_ply(tmp / "global.ply", pts, normals=normals, colors=colours)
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
