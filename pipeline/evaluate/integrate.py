"""Integration metrics: trajectory error and map quality against ground truth.

Trajectory: ATE RMSE of the camera positions of every view in ``poses.json``,
for the robots' odometry priors and for the optimised poses. It is given raw
(the start priors fix the gauge, so no alignment is owed) and after the best
rigid alignment (rotation and translation, no scale; Kabsch), the usual ATE.

Map (ETH3D's definitions): accuracy at a tolerance is the share of map points
within it of the GT mesh (distances by Open3D's ``RaycastingScene``);
completeness is the share of the *observed* GT surface within it of a map
point, where the observed surface is the GT depth of every planned view of the
mission (failed stations included: what they lose counts against the map),
back-projected and thinned to the map's voxel; F1 is their harmonic mean.
"""

from __future__ import annotations

import logging

import numpy as np

from pipeline import conventions as cv
from pipeline.config import Config
from pipeline.evaluate.render import MeshDistance
from pipeline.io import (
    gt_depth_path,
    read_cameras,
    read_depth,
    read_json,
    read_ply_mesh,
    read_ply_points,
    read_stations,
)

log = logging.getLogger(__name__)

TOLERANCES_M = (0.05, 0.10, 0.20)
#: every this many pixels (both ways) of a GT depth map go into the observed surface
GT_STRIDE = 2


def rigid_align(est: np.ndarray, gt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation R and translation t minimising ||R est + t - gt|| (Kabsch, no scale)."""
    me, mg = est.mean(axis=0), gt.mean(axis=0)
    U, _, Vt = np.linalg.svd((gt - mg).T @ (est - me))
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    R = U @ D @ Vt
    return R, mg - R @ me


def ate(est: np.ndarray, gt: np.ndarray) -> dict:
    """Raw and rigidly aligned ATE RMSE (m) of (N, 3) positions."""
    if len(est) == 0:
        return {"rmse_m": None, "aligned_rmse_m": None, "max_m": None}
    raw = np.linalg.norm(est - gt, axis=1)
    out = {"rmse_m": float(np.sqrt(np.mean(raw**2))), "max_m": float(raw.max())}
    if len(est) >= 3:
        R, t = rigid_align(est, gt)
        al = np.linalg.norm(est @ R.T + t - gt, axis=1)
        out["aligned_rmse_m"] = float(np.sqrt(np.mean(al**2)))
    else:
        out["aligned_rmse_m"] = out["rmse_m"]
    return out


def yaw_errors_deg(est: list[np.ndarray], gt: list[np.ndarray]) -> np.ndarray:
    """Heading error of each camera (its optical axis projected on the floor), deg."""
    out = []
    for a, b in zip(est, gt, strict=True):
        ya, yb = np.arctan2(a[1, 2], a[0, 2]), np.arctan2(b[1, 2], b[0, 2])
        out.append(abs(np.degrees(cv.wrap_angle(ya - yb))))
    return np.array(out)


def observed_surface(cfg: Config, voxel: float) -> np.ndarray:
    """GT surface points every planned view saw (world frame), thinned to ``voxel``."""
    import open3d as o3d

    pts = []
    for st in read_stations(cfg.plan_dir, truth=True)["stations"]:
        sdir = cfg.renders_dir / st["id"]
        cams = read_cameras(sdir, truth=True)
        for side in ("left", "right"):
            depth = read_depth(gt_depth_path(sdir, side))
            sub = np.zeros_like(depth)
            sub[::GT_STRIDE, ::GT_STRIDE] = depth[::GT_STRIDE, ::GT_STRIDE]
            p, _ = cv.backproject_depth(
                sub, np.array(cams[side]["K"]), np.array(cams[side]["T_world_cam"])
            )
            pts.append(p)
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.concatenate(pts)))
    return np.asarray(cloud.voxel_down_sample(voxel).points)


def map_metrics(
    map_pts: np.ndarray, mesh_distance, reference: np.ndarray, tolerances=TOLERANCES_M
) -> dict:
    """Accuracy, completeness and F1 at each tolerance, plus distance percentiles."""
    import open3d as o3d

    out = {"num_map_points": int(len(map_pts)), "num_reference_points": int(len(reference))}
    if len(map_pts) == 0:
        out["tolerances"] = [
            {"tolerance_m": t, "accuracy": 0.0, "completeness": 0.0, "f1": 0.0} for t in tolerances
        ]
        return out
    d_acc = mesh_distance(map_pts)
    ref = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(reference))
    mp = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(map_pts))
    d_comp = np.asarray(ref.compute_point_cloud_distance(mp))
    rows = []
    for t in tolerances:
        a, c = float(np.mean(d_acc < t)), float(np.mean(d_comp < t))
        rows.append(
            {
                "tolerance_m": t,
                "accuracy": a,
                "completeness": c,
                "f1": 2 * a * c / (a + c) if a + c > 0 else 0.0,
            }
        )
    out["tolerances"] = rows
    out["accuracy_median_m"] = float(np.median(d_acc))
    out["completeness_median_m"] = float(np.median(d_comp))
    return out


def integrate_metrics(cfg: Config) -> dict:
    """Trajectory and map metrics of the integrate stage."""
    info = read_json(cfg.map_dir / "integrate.json")
    if info["status"] == "skipped":  # a planning-only mission: no map, nothing to score
        return {"status": "skipped", "reason": info["reason"]}
    poses = read_json(cfg.map_dir / "poses.json")["views"]
    stations = {s["id"]: s for s in read_stations(cfg.plan_dir, truth=True)["stations"]}
    names = sorted(poses)
    T_est = [np.array(poses[n]) for n in names]
    T_gt, T_odo = [], []
    for n in names:
        sid, side = n.split("/")
        T_gt.append(np.array(stations[sid][side]["T_world_cam"]))
        T_odo.append(np.array(stations[sid][side]["T_world_cam_prior"]))
    pos = lambda Ts: np.array([T[:3, 3] for T in Ts]).reshape(-1, 3)  # noqa: E731
    traj = {
        "views": len(names),
        "odometry": ate(pos(T_odo), pos(T_gt)),
        "optimised": ate(pos(T_est), pos(T_gt)),
    }
    if names:
        traj["odometry"]["yaw_error_median_deg"] = float(np.median(yaw_errors_deg(T_odo, T_gt)))
        traj["optimised"]["yaw_error_median_deg"] = float(np.median(yaw_errors_deg(T_est, T_gt)))
    o, e = traj["odometry"]["aligned_rmse_m"], traj["optimised"]["aligned_rmse_m"]
    traj["ate_ratio"] = e / o if o and e is not None else None
    traj["per_view"] = [
        {
            "view": n,
            "gt": T_gt[i][:3, 3].tolist(),
            "odometry": T_odo[i][:3, 3].tolist(),
            "optimised": T_est[i][:3, 3].tolist(),
            # position errors before any alignment, as a user reading poses.json sees them
            "odometry_error_m": float(np.linalg.norm(T_odo[i][:3, 3] - T_gt[i][:3, 3])),
            "optimised_error_m": float(np.linalg.norm(T_est[i][:3, 3] - T_gt[i][:3, 3])),
        }
        for i, n in enumerate(names)
    ]
    V, F = read_ply_mesh(cfg.world_dir / "mesh.ply")
    map_pts, _ = read_ply_points(cfg.map_dir / "global.ply", colours=False)
    reference = observed_surface(cfg, cfg.integrate.fuse_voxel_m)
    m = map_metrics(map_pts, MeshDistance(V, F), reference)
    f1_10 = next(r["f1"] for r in m["tolerances"] if r["tolerance_m"] == 0.10)
    log.info(
        "evaluate integrate: ATE %.3f m (odometry %.3f m, ratio %.2f), map F1@10cm %.3f",
        e or float("nan"),
        o or float("nan"),
        traj["ate_ratio"] or float("nan"),
        f1_10,
    )
    return {
        "status": info["status"],
        "reason": info["reason"],
        "ate_odometry_m": o,
        "ate_optimised_m": e,
        "ate_ratio": traj["ate_ratio"],
        "map_f1_10cm": f1_10,
        "graph_error_before": info.get("error_before"),
        "graph_error_after": info.get("error_after"),
        "factors": info.get("factors"),
        "outliers": info.get("outliers", []),
        "icp_edges": info.get("icp_edges", []),
        "visual_edges": info.get("visual_edges", []),
        "stations_used": info.get("stations_used", []),
        "stations_failed": info.get("stations_failed", {}),
        "trajectory": traj,
        "map": m,
        "seconds": {
            k: info.get(k)
            for k in (
                "seconds",
                "seconds_visual",
                "seconds_icp",
                "seconds_optimise",
                "seconds_fuse",
            )
        },
    }
