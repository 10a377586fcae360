"""Each robot's camera mount from the pairs' floors: its height, and its pitch and roll.

Heights. Where the mounts may be off (the stations' ``dz_max``), a pair's calibration sets its
scale so that its two cameras' mean height over the floor is the nominal one
(``calib.json`` ``floor_plane``): its metres are the true ones times
``2 h / (h_left + h_right)``, and pairs of different robots disagree by their robots'
height errors. Their ratio is free of that scale: the left camera stands ``d_l``
(``floor_plane.height_m``) over the floor, the right one ``d_r = d_l + up · t``, and
``d_r / d_l = h_right / h_left``. Least squares over every pair that fitted its floor
gives each robot's ``log h`` up to one common offset, which the robots' prior (the
nominal height, with the mount's height std) fixes; each pair's translation and cloud
are then scaled by ``(h_left + h_right) / (2 h)``. What stays is the robots' mean
height error, one scale for the whole map instead of one per pair.

That one scale the robots' odometry measures: every pair's translation is scaled by a
common ``g``, and ``g`` is the one that minimises the pose graph's error (its pairs,
odometry and priors; `common_scale`) plus its prior, the std of the robots' mean height
over the nominal one.

Pitch and roll. A mount built off true tilts its camera the same way at every viewpoint,
so a robot's odometry between two of them, believed through the nominal mount, is off
by that tilt turned through the robot's turns (up to twice it after a half turn): a
bias shared by all of that robot's odometry factors, not noise. Each camera whose pair
fitted the floor sees the world's up in its own frame, which gives its pitch and roll;
the floor's own tilt under it turns with the robot's heading and averages out over the
robot's views, and `robot_tilts` takes the mean, shrunk toward the nominal mount by the
mount's stds.
"""

from __future__ import annotations

import math

import numpy as np

from pipeline.integrate.graph import PoseGraph, optimise

#: std of one pair's log height ratio (its floor's normal and its direction to a few
#: hundredths of a degree put the right camera's height over the left one to about a
#: millimetre over a metre's baseline, of a 0.4 m height)
RATIO_SIGMA = 0.0025


def robot_heights(calibs: dict, stations: dict, nominal: float, dz_std: float) -> dict:
    """Each robot's estimated camera height (m) from the pairs that fitted their floor.

    Robots no such pair sees keep the nominal height.
    """
    robots = sorted({st[side]["robot"] for st in stations.values() for side in ("left", "right")})
    index = {r: n for n, r in enumerate(robots)}
    rows, rhs, weights = [], [], []
    for sid, c in calibs.items():
        plane = c.get("floor_plane") or {}
        if c["status"] != "ok" or plane.get("source", "mount") == "mount":
            continue
        if c.get("scale_source") != "ground_plane":
            continue
        T = np.asarray(c["T_left_right"], float)
        d_left = float(plane["height_m"])
        d_right = d_left + float(np.asarray(plane["up_left"], float) @ T[:3, 3])
        if d_left <= 0 or d_right <= 0:
            continue
        row = np.zeros(len(robots))
        row[index[stations[sid]["right"]["robot"]]] += 1.0
        row[index[stations[sid]["left"]["robot"]]] -= 1.0
        rows.append(row)
        rhs.append(math.log(d_right / d_left))
        weights.append(1.0 / RATIO_SIGMA)
    prior = 1.0 / max(dz_std / nominal, 1e-9)
    A = np.vstack(
        [
            np.array(rows).reshape(-1, len(robots)) * np.array(weights)[:, None],
            prior * np.eye(len(robots)),
        ]
    )
    b = np.concatenate([np.array(rhs) * np.array(weights), np.zeros(len(robots))])
    x = np.linalg.lstsq(A, b, rcond=None)[0]
    return {r: nominal * math.exp(x[index[r]]) for r in robots}


def pair_scales(calibs: dict, stations: dict, heights: dict, nominal: float) -> dict:
    """The factor each pair's translation and cloud take to the robots' estimated heights."""
    out = {}
    for sid, c in calibs.items():
        if c["status"] != "ok" or c.get("scale_source") != "ground_plane":
            continue
        h_l, h_r = (heights[stations[sid][side]["robot"]] for side in ("left", "right"))
        out[sid] = (h_l + h_r) / (2.0 * nominal)
    return out


def common_scale(graph: PoseGraph, prior_std: float, span: float = 4.0, steps: int = 17) -> float:
    """The factor on every pair factor's translation that the rest of the graph supports.

    The Gaussian graph error after optimisation, plus ``((g - 1) / prior_std)^2 / 2``,
    over ``g`` within ``span`` prior stds of 1; the parabola through the best grid
    point and its neighbours. The pair factors are left as they were.
    """
    pairs = [f for f in graph.factors if f.kind == "pair"]
    if not pairs or prior_std <= 0:
        return 1.0
    base = [f.T.copy() for f in pairs]
    grid = 1.0 + prior_std * np.linspace(-span, span, steps)
    cost = []
    try:
        for g in grid:
            for f, T in zip(pairs, base, strict=True):
                f.T = T.copy()
                f.T[:3, 3] *= g
            cost.append(optimise(graph, "none", 1.345, 0.99)[1]["error_after"])
    finally:
        for f, T in zip(pairs, base, strict=True):
            f.T = T
    cost = np.array(cost) + 0.5 * ((grid - 1.0) / prior_std) ** 2
    k = int(np.argmin(cost))
    if k in (0, steps - 1):
        return float(grid[k])
    y0, y1, y2 = cost[k - 1 : k + 2]
    step = grid[1] - grid[0]
    denom = y0 - 2 * y1 + y2
    return float(grid[k] + (0.5 * (y0 - y2) / denom * step if denom > 0 else 0.0))


def camera_tilt(up: np.ndarray) -> tuple[float, float]:
    """A camera's pitch and roll (rad) from the world's up in its own (OpenCV) frame.

    The inverse of `pipeline.conventions.robot_to_camera_pose` on a level floor: its up
    in the camera is ``(-sin(roll) cos(pitch), -cos(roll) cos(pitch), sin(pitch))``.
    """
    u = np.asarray(up, float) / np.linalg.norm(up)
    return math.asin(float(np.clip(u[2], -1.0, 1.0))), math.atan2(-u[0], -u[1])


def robot_tilts(
    calibs: dict, stations: dict, nominal_pitch: float, prior_std: float, view_std: float
) -> dict:
    """Each robot's camera pitch and roll off the nominal (rad): ``{robot: (pitch, roll)}``.

    The mean of the pitch and roll that its calibrated views' floors give (each view's
    std ``view_std``: the floor's tilt and the fit's), shrunk toward the nominal mount
    by the prior's std ``prior_std``. A robot no fitted floor sees keeps the nominal.
    """
    seen: dict[str, list] = {}
    for sid, c in calibs.items():
        plane = c.get("floor_plane") or {}
        if c["status"] != "ok" or plane.get("source", "mount") == "mount":
            continue
        up_left = np.asarray(plane["up_left"], float)
        R = np.asarray(c["T_left_right"], float)[:3, :3]
        for side, up in (("left", up_left), ("right", R.T @ up_left)):
            pitch, roll = camera_tilt(up)
            seen.setdefault(stations[sid][side]["robot"], []).append((pitch - nominal_pitch, roll))
    robots = sorted({st[side]["robot"] for st in stations.values() for side in ("left", "right")})
    out = {}
    for r in robots:
        views = np.array(seen.get(r, []), float).reshape(-1, 2)
        shrink = len(views) / (len(views) + (view_std / prior_std) ** 2)
        mean = views.mean(axis=0) if len(views) else np.zeros(2)
        out[r] = (float(shrink * mean[0]), float(shrink * mean[1]))
    return out
