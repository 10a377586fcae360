"""The pose graph's own factors: start priors, odometry chains, pair and attitude factors.

Their covariances come from the mount's planar motion and each robot's dead reckoning.
Where the stations' prior bounds say the cameras tilt off their mounts (mount errors,
an uneven floor: ``tilt_max``, ``dz_max``), the priors' and odometry's roll, pitch and
height loosen to those stds, and each calibrated camera gets an attitude factor: the
world's up as the floor its pair fitted shows it (``calib.json`` ``floor_plane``).
On a robot's drive each camera also gets a height factor, its robot's estimated camera
height with the height std: the floor does not rise with the distance driven, so the
loosened odometry must not let the heights random-walk (stations planned by hand
have a prior on every view, which holds the height already).
"""

from __future__ import annotations

import logging
import math

import gtsam
import numpy as np

from pipeline import conventions as cv
from pipeline.config import Config, IntegrateConfig
from pipeline.integrate.graph import Factor, PoseGraph
from pipeline.integrate.mounts import common_scale, pair_scales, robot_heights, robot_tilts
from pipeline.io import InputError, read_json

log = logging.getLogger(__name__)

PLANAR_SIGMA = 1e-3
#: std of the world's up in a camera from its pair's floor fit, rad (a few thousand
#: triangulated floor points pin the normal to hundredths of a degree; the rest is the
#: relative rotation's error, carried into the right camera)
FLOOR_UP_SIGMA = math.radians(0.05)
#: std of a robot's start pose, where its dead reckoning begins
START_SIGMA = 1e-3
#: the inlier count the pair sigmas are given at
PAIR_REFERENCE_INLIERS = 200
#: points this close to the floor are left out of ICP, m


def mount(cfg: Config) -> np.ndarray:
    """``T_base_cam``: the camera in the robot's base frame (x forward, z up)."""
    return cv.robot_to_camera_pose(0.0, 0.0, 0.0, cfg.camera.mount_height, cfg.camera.pitch)


def planar_covariance(
    var_yaw: float,
    var_xy,
    T_base_cam: np.ndarray,
    direction: float = 0.0,
    var_tilt: float = 0.0,
    var_z: float = 0.0,
) -> np.ndarray:
    """Camera-frame covariance of a base-frame planar error (yaw, x, y; the rest tight).

    ``var_xy`` is one variance (isotropic) or ``(along, across)`` variances of the
    displacement whose heading in the base frame is ``direction``. ``var_tilt`` and
    ``var_z`` loosen roll and pitch, and height, beyond the planar model's tightness.
    """
    p2 = PLANAR_SIGMA**2
    along, across = (var_xy, var_xy) if np.isscalar(var_xy) else var_xy
    c, s = math.cos(direction), math.sin(direction)
    R = np.array([[c, -s], [s, c]])
    xy = R @ np.diag([max(along, 1e-12), max(across, 1e-12)]) @ R.T
    base = np.diag([p2 + var_tilt, p2 + var_tilt, max(var_yaw, 1e-12), 0.0, 0.0, p2 + var_z])
    base[3:5, 3:5] = xy
    Ad = gtsam.Pose3(cv.invert_pose(T_base_cam)).AdjointMap()
    return Ad @ base @ Ad.T


def tilt_stds(cfg: Config, stations: dict) -> tuple[float, float]:
    """Each camera's tilt (rad) and height (m) stds off its mount, from the prior bounds."""
    bounds = [s["prior_bounds"] for s in stations.values()]
    k = cfg.plan.bound_sigma
    return (
        max((b.get("tilt_max", 0.0) for b in bounds), default=0.0) / k,
        max((b.get("dz_max", 0.0) for b in bounds), default=0.0) / k,
    )


def odometry_covariance(
    ds: float, turned: float, odometry, T_base_cam, direction: float = 0.0, tilt: float = 0.0
) -> np.ndarray:
    """Covariance of the believed motion over ``ds`` metres and ``turned`` radians.

    The plan's dead-reckoning model (``pipeline.plan.odometry``): heading error
    variance ``yaw_per_m^2 ds + yaw_per_rad^2 turned``; along the displacement
    (heading ``direction`` in the first pose's base frame) the distance error
    ``trans^2 ds``; across it, the heading error of the turns (made before the
    straights) and half the drift of the straights, acting over the distance. A
    camera tilt of std ``tilt`` at either end turns the motion's roll and pitch by
    ``sqrt(2)`` times it and lifts the displacement by the tilt over the distance.
    """
    yaw_m = math.radians(odometry.yaw_std_per_m_deg)
    yaw_r = math.radians(odometry.yaw_std_per_rad_deg)
    var_turn, var_drift = yaw_r**2 * turned, yaw_m**2 * ds
    along = odometry.trans_std**2 * ds
    across = (var_turn + var_drift / 4.0) * ds**2
    return planar_covariance(
        var_turn + var_drift,
        (along, across),
        T_base_cam,
        direction,
        var_tilt=2 * tilt**2,
        var_z=(tilt * ds) ** 2,
    )


def pair_covariance(num_inliers: int, params: IntegrateConfig) -> np.ndarray:
    """Isotropic pair-factor covariance, growing as 1/sqrt(inliers) below the reference count."""
    k = math.sqrt(PAIR_REFERENCE_INLIERS / max(num_inliers, 1))
    rot = math.radians(params.pair_rot_sigma_deg) * k
    trans = params.pair_trans_sigma_m * k
    return np.diag([rot**2] * 3 + [trans**2] * 3)


def along_baseline(cov: np.ndarray, T_left_right: np.ndarray, std: float) -> np.ndarray:
    """A pair covariance loosened by ``std`` (m) along its baseline.

    A between factor's translation error is ``R^T (t - t_measured)``, in the right
    camera's frame, so a wrong length moves it along ``R^T t``.
    """
    R, t = T_left_right[:3, :3], T_left_right[:3, 3]
    d = R.T @ t / max(np.linalg.norm(t), 1e-12)
    out = cov.copy()
    out[3:, 3:] += std**2 * np.outer(d, d)
    return out


def build_graph(cfg: Config) -> tuple[PoseGraph, dict[str, int], dict, dict]:
    """The pose graph of the mission without map-to-map factors.

    Where the mounts' heights may be off, each pair's translation is first scaled to the
    robots' heights its floors give (`pipeline.integrate.mounts`; in the returned
    records, with the factor as ``scale_from_heights``). Where their pitch and roll may
    be off, each robot's odometry and start prior take the mount its views' floors give.

    Returns:
        (graph, key of each named variable, per-station calibration records, the robots'
        estimated mounts: ``{"height_m": {robot: m}, "tilt_deg": {robot: [pitch, roll]}}``,
        the tilts off the nominal mount; each empty where that part of the mount is exact).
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
    tilt, dz = tilt_stds(cfg, stations)
    mounts = robot_mounts(cfg, calibs, stations, M, tilt)
    heights = {}
    if dz:
        heights = robot_heights(calibs, stations, cfg.camera.mount_height, dz)
        for sid, c in pair_scales(calibs, stations, heights, cfg.camera.mount_height).items():
            T = np.array(calibs[sid]["T_left_right"], float)
            T[:3, 3] *= c
            calibs[sid] = {**calibs[sid], "T_left_right": T, "scale_from_heights": c}
    for sid in ok:
        for side in ("left", "right"):
            key(f"{sid}/{side}", stations[sid][side]["T_world_cam_prior"])
    if plan.get("mode") == "auction":
        _odometry_chains(cfg, plan, stations, set(ok), graph, key, M, (tilt, dz), mounts)
    else:
        yaw = math.radians(cfg.plan.prior_yaw_std_deg)
        cov = planar_covariance(yaw**2, cfg.plan.prior_xy_std**2, M, var_tilt=tilt**2, var_z=dz**2)
        for sid in ok:
            for side in ("left", "right"):
                name = f"{sid}/{side}"
                D = mounts[stations[sid][side]["robot"]][0]
                T = np.asarray(stations[sid][side]["T_world_cam_prior"]) @ D
                graph.add(Factor("prior", keys[name], None, T, cov, {"view": name}))
    for sid in ok:
        c = calibs[sid]
        T = np.array(c["T_left_right"], float)  # a copy: the common scale may change it
        cov = pair_covariance(c["num_inliers"], cfg.integrate)
        if c.get("scale_source") == "prior":  # its length is the belief's: loosen it
            cov = along_baseline(cov, T, stations[sid]["prior_bounds"]["dT_max"])
        graph.add(
            Factor(
                "pair",
                keys[f"{sid}/left"],
                keys[f"{sid}/right"],
                T,
                cov,
                {"station": sid, "inliers": c["num_inliers"], "scale": c.get("scale_source")},
            )
        )
        _attitude_factors(graph, keys, sid, c)
    if heights:
        # the robots' mean height error: one scale, which the odometry and priors measure
        robots = len(heights)
        g = common_scale(graph, dz / cfg.camera.mount_height / math.sqrt(robots))
        for f in graph.factors:
            if f.kind == "pair":
                f.T[:3, 3] *= g
        for sid, c in calibs.items():
            if "scale_from_heights" in c:
                T = np.array(c["T_left_right"], float)
                T[:3, 3] *= g
                calibs[sid] = {
                    **c,
                    "T_left_right": T,
                    "scale_from_heights": c["scale_from_heights"] * g,
                }
        heights = {r: h * g for r, h in heights.items()}
    if dz and plan.get("mode") == "auction":
        for sid in ok:
            for side in ("left", "right"):
                view = f"{sid}/{side}"
                z = heights[stations[sid][side]["robot"]]
                cov = np.array([[dz**2]])
                graph.add(Factor("height", keys[view], None, None, cov, {"view": view}, z=z))
    tilts = {r: list(map(math.degrees, a)) for r, (_, a) in mounts.items() if a is not None}
    return graph, keys, calibs, {"height_m": heights, "tilt_deg": tilts}


def robot_mounts(cfg: Config, calibs: dict, stations: dict, M: np.ndarray, tilt: float) -> dict:
    """Each robot's mount correction ``D`` (its ``T_base_cam`` is ``M @ D``) and tilt.

    Where the cameras may tilt (``tilt``, each camera's std off its mount from the
    stations' bounds: the mount's and the floor's, which the plan does not split), ``D``
    turns the nominal camera to the pitch and roll its views' floors give
    (`pipeline.integrate.mounts.robot_tilts`, with ``tilt`` as both the prior's and each
    view's std), and the tilt is that pitch and roll off the nominal (rad); elsewhere
    ``D`` is the identity and the tilt None. The odometry's tilt std stays ``tilt``: the
    floor under either end of a leg still tilts it.
    """
    robots = sorted({st[side]["robot"] for st in stations.values() for side in ("left", "right")})
    if not tilt:
        return {r: (np.eye(4), None) for r in robots}
    view = math.hypot(tilt, FLOOR_UP_SIGMA)
    out = {}
    for r, (d_pitch, d_roll) in robot_tilts(calibs, stations, cfg.camera.pitch, tilt, view).items():
        T = cv.robot_to_camera_pose(
            0.0, 0.0, 0.0, cfg.camera.mount_height, cfg.camera.pitch + d_pitch, d_roll
        )
        out[r] = (cv.invert_pose(M) @ T, (d_pitch, d_roll))
    return out


def _attitude_factors(graph: PoseGraph, keys: dict, sid: str, calib: dict) -> None:
    """The world's up in both cameras of a pair whose floor was fitted (not the mount's)."""
    plane = calib.get("floor_plane") or {}
    if plane.get("source", "mount") == "mount":
        return
    up_left = np.asarray(plane["up_left"], float)
    R = np.asarray(calib["T_left_right"], float)[:3, :3]
    cov = np.eye(2) * FLOOR_UP_SIGMA**2
    for side, up in (("left", up_left), ("right", R.T @ up_left)):
        view = f"{sid}/{side}"
        graph.add(Factor("attitude", keys[view], None, None, cov, {"view": view}, up=up))


def _odometry_chains(cfg, plan, stations, ok, graph, key, M, tilt, mounts) -> None:
    """Start priors and the odometry factors of every robot's drive.

    The chain follows each robot's odometer log leg by leg (``plan.json``'s
    ``odometry``): legs cut short at a stop or spent waiting for a partner, cities, and
    viewpoints of stations that were not captured or not calibrated all add their
    distance and turn to the next factor. The noise grows with what the robot
    *believes* it drove, its odometer's readings; the true path is not read. ``tilt``:
    each camera's tilt and height stds off its mount (they loosen the start priors and
    the odometry's roll, pitch and height). ``mounts``: each robot's mount correction
    (`robot_mounts`): the believed motion is the base's, seen through the robot's mount.
    """
    starts = {r["id"]: r["start"] for r in plan["robots"]}
    tilt_std, dz_std = tilt
    start_cov = planar_covariance(START_SIGMA**2, START_SIGMA**2, M, 0.0, tilt_std**2, dz_std**2)
    if not (tilt_std or dz_std):
        start_cov = np.diag([START_SIGMA**2] * 6)
    for robot, legs in plan["odometry"].items():
        x, y, yaw = starts[robot]
        D = mounts[robot][0] if robot in mounts else np.eye(4)  # in no station: nominal
        T_start = cv.robot_to_camera_pose(x, y, yaw, cfg.camera.mount_height, cfg.camera.pitch)
        prev = key(f"start/{robot}", T_start @ D)
        graph.add(Factor("prior", prev, None, T_start @ D, start_cov, {"view": f"start/{robot}"}))
        prev_T, ds, turned = T_start, 0.0, 0.0
        for leg in legs:
            ds, turned = ds + leg["distance_m"], turned + leg["turned_rad"]
            sid, side = leg["task"], leg["side"]
            if side is None or sid not in ok:
                continue  # a stop, a wait, a city or an unusable station: the chain runs on
            view = f"{sid}/{side}"
            T_prior = np.asarray(stations[sid][side]["T_world_cam_prior"])
            cur = key(view, T_prior)
            rel = cv.relative_pose(prev_T, T_prior)  # through the nominal mount
            step = (M @ rel @ cv.invert_pose(M))[:2, 3]  # in the first pose's base frame
            graph.add(
                Factor(
                    "odometry",
                    prev,
                    cur,
                    cv.invert_pose(D) @ rel @ D,
                    odometry_covariance(
                        ds, turned, cfg.plan.odometry, M, math.atan2(step[1], step[0]), tilt_std
                    ),
                    {"robot": robot, "view": view, "distance_m": ds, "turned_rad": turned},
                )
            )
            prev, prev_T, ds, turned = cur, T_prior, 0.0, 0.0
