"""Map-to-map factors between stations, and the fusion of the pair clouds into one map.

The factors come from PnP on SIFT maps and from ICP on the dense clouds.
"""

from __future__ import annotations

import itertools
import logging
import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from pipeline import conventions as cv
from pipeline.config import Config
from pipeline.integrate.factors import pair_covariance
from pipeline.integrate.graph import Factor, PoseGraph
from pipeline.io import read_json, read_open3d_cloud, read_station

log = logging.getLogger(__name__)

FLOOR_CLEARANCE = 0.05
#: threads of the stage's per-station work (the workflow's integrate rule gives it these)
THREADS = 2
#: stations farther apart than this are not tested for overlap, m
MAX_OVERLAP_DISTANCE = 15.0


def without_floor(cloud, T_world_cam: np.ndarray, clearance: float = FLOOR_CLEARANCE):
    """The cloud less its points within ``clearance`` of the floor (z = 0 in the world).

    The floor looks the same wherever ICP slides it: left in, it matches at any
    horizontal offset, dominates the fitness and hides whether the walls agree.
    It constrains only height, roll and pitch, which the robots know anyway.
    """
    z = np.asarray(cloud.points) @ T_world_cam[2, :3] + T_world_cam[2, 3]
    return cloud.select_by_index(np.flatnonzero(z > clearance))


def map_to_map_factors(
    cfg: Config, graph: PoseGraph, keys, poses, stations_ok, scales: dict | None = None
) -> list[dict]:
    """ICP between every two stations whose clouds overlap under ``poses``; adds the good ones.

    ``scales``: the factor a pair's cloud takes (`pipeline.integrate.mounts`; absent: 1).
    """
    from pipeline.integrate.registration import load_cloud, overlap, register

    p = cfg.integrate
    clouds = {}
    for sid in stations_ok:
        path = cfg.pairs_dir / sid / "dense.ply"
        if path.is_file():
            cloud = load_cloud(path, p.icp_voxel_m, (scales or {}).get(sid, 1.0))
            c = without_floor(cloud, poses[keys[f"{sid}/left"]])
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


def visual_factors(
    cfg: Config, graph: PoseGraph, keys, poses, calibs, stations_ok, unscaled=()
) -> list[dict]:
    """PnP map-to-map factors between stations whose SIFT maps the other's left camera sees.

    A station in ``unscaled`` (its metric scale not measured) is located in other maps,
    but its own map, triangulated at a believed baseline, locates nothing.
    """
    from pipeline.integrate.visual import sift, station_map, visible_share

    p = cfg.integrate

    def station(sid):  # its left view's SIFT, its image size, and its map
        pair = read_station(cfg.renders_dir / sid)
        cams, K = pair["cameras"], pair["K"]
        views = [sift(pair["grey"][s]) for s in ("left", "right")]
        size = (K, cams["left"]["width"], cams["left"]["height"])
        if sid in unscaled:
            return views[0], size, None
        T_lr = np.asarray(calibs[sid]["T_left_right"])
        m = station_map(*views, K, T_lr, p.visual_ratio)
        # the pair factor's translation std over its baseline: the map's scale's
        trans_sigma = math.sqrt(pair_covariance(calibs[sid]["num_inliers"], p)[5, 5])
        m.scale_sigma = trans_sigma / float(np.linalg.norm(T_lr[:3, 3]))
        return views[0], size, m

    # OpenCV's SIFT lets go of the GIL: the stations two at a time, in order
    with ThreadPoolExecutor(max_workers=THREADS) as pool:
        done = dict(zip(stations_ok, pool.map(station, stations_ok), strict=True))
    lefts = {sid: d[0] for sid, d in done.items()}
    size = {sid: d[1] for sid, d in done.items()}
    maps = {sid: d[2] for sid, d in done.items() if d[2] is not None}
    edges = []
    for a, b in itertools.combinations(sorted(lefts), 2):
        T_ab = cv.relative_pose(poses[keys[f"{a}/left"]], poses[keys[f"{b}/left"]])
        tries = []  # (share, map's station, camera's station, T map -> camera)
        for i, j, T_ij in ((a, b, T_ab), (b, a, cv.invert_pose(T_ab))):
            if i in maps:
                K, w, h = size[j]
                tries.append((visible_share(maps[i], K, w, h, T_ij), i, j, T_ij))
        # the map the other camera sees more of first; the other way round where it fails
        for share, i, j, T_ij in sorted(tries, key=lambda t: -t[0]):
            if share < p.visual_min_visible:
                continue
            edge, res = _pnp_edge(p, maps[i], lefts[j], size[j][0], T_ij, share)
            edges.append({"from": i, "to": j, **edge})
            if edge["accepted"]:
                _add_map_to_map(graph, keys, "visual", i, j, res, inliers=res["inliers"])
                break
    return edges


def _pnp_edge(p, map_i, view_j, K, T_ij, share: float) -> tuple[dict, dict]:
    """PnP of a station's map in another's camera, checked against the poses' ``T_ij``.

    Returns:
        (the edge's record, `pipeline.integrate.visual.pnp_factor`'s result).
    """
    from pipeline.integrate.visual import pnp_factor

    res = pnp_factor(
        map_i,
        view_j,
        K,
        p.visual_ratio,
        p.visual_threshold_px,
        p.visual_min_inliers,
        T_ij,
        p.visual_gate_px,
    )
    edge = {"visible": share, "map_points": len(map_i.points)}
    edge.update(
        {k: res[k] for k in ("matches", "inliers", "rmse_px")},
        accepted=res["ok"],
        reason=res["reason"],
    )
    if res["ok"]:
        moved, turned = pose_change(T_ij, res["T"])
        edge.update(moved_m=moved, turned_deg=turned)
        if moved > p.visual_max_correction_m or turned > p.visual_max_correction_deg:
            # the prior gates the correspondences' answer, as it gates the pair's matches:
            # repeated posters and textures in other rooms give confident, wrong poses
            edge.update(
                accepted=False,
                reason=f"contradicts the poses: {moved:.2f} m, {turned:.1f} deg from them",
            )
    return edge, res


def fuse(
    cfg: Config, poses_by_name: dict[str, np.ndarray], stations_ok, scales: dict | None = None
) -> tuple:
    """Every dense-ok station's cloud in the world, merged and voxel-downsampled.

    ``scales``: the factor a pair's cloud takes (`pipeline.integrate.mounts`; absent: 1).

    Returns:
        (points, normals, uint8 colours, the stations used, and per point the index in
        them of the station whose cloud gave its nearest merged point: whose cameras
        saw it, which the floor plan's sight lines need).
    """
    import open3d as o3d
    from scipy.spatial import cKDTree

    merged = o3d.geometry.PointCloud()
    used, owner = [], []
    for sid in stations_ok:
        info_path = cfg.pairs_dir / sid / "dense.json"
        if not info_path.is_file() or read_json(info_path)["status"] != "ok":
            continue
        pcd = read_open3d_cloud(cfg.pairs_dir / sid / "dense.ply")
        pcd.scale((scales or {}).get(sid, 1.0), center=np.zeros(3))
        pcd.transform(poses_by_name[f"{sid}/left"])
        merged += pcd
        owner.append(np.full(len(pcd.points), len(used), np.uint16))
        used.append(sid)
    source = np.asarray(merged.points).copy()
    merged = merged.voxel_down_sample(cfg.integrate.fuse_voxel_m)
    pts = np.asarray(merged.points)
    station = np.zeros(len(pts), np.uint16)
    if len(pts):
        station = np.concatenate(owner)[cKDTree(source).query(pts, workers=THREADS)[1]]
    normals = np.asarray(merged.normals) if merged.has_normals() else np.zeros_like(pts)
    colours = (
        np.clip(np.asarray(merged.colors) * 255 + 0.5, 0, 255).astype(np.uint8)
        if merged.has_colors()
        else np.zeros((len(pts), 3), np.uint8)
    )
    return pts, normals, colours, used, station
