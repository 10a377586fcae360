"""Dead reckoning along a robot's actual path: the pose priors of its viewpoints.

The robot turns in place to face each path segment, then drives straight. Each
straight of length ``ds`` gets a distance error of std ``trans_std * sqrt(ds)``
and a heading drift of std ``yaw_std_per_m * sqrt(ds)``; each turn of ``dpsi``
gets a heading error of std ``yaw_std_per_rad * sqrt(|dpsi|)``. Errors
accumulate, so consecutive viewpoints of one robot share correlated drift.
Many noise draws are integrated at once: draw 0 is the robot's belief, the
rest give the error statistics for the prior bounds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pipeline import conventions as cv


@dataclass(frozen=True)
class OdometryNoise:
    """Per-metre and per-radian noise of the dead reckoning."""

    trans_std: float  # m per sqrt(m) travelled
    yaw_std_per_m: float  # rad per sqrt(m) travelled
    yaw_std_per_rad: float  # rad per sqrt(rad) turned


def _simplify(path: np.ndarray) -> np.ndarray:
    """Drop waypoints where the direction does not change."""
    if len(path) < 3:
        return path
    d = np.diff(path, axis=0)
    keep = [0]
    for i in range(1, len(path) - 1):
        a, b = d[i - 1], d[i]
        if abs(a[0] * b[1] - a[1] * b[0]) > 1e-9 or a @ b < 0:
            keep.append(i)
    keep.append(len(path) - 1)
    return path[keep]


@dataclass(frozen=True)
class LegBelief:
    """What the robot knows of one leg it drove: its believed end pose and its odometer.

    ``distance`` and ``turned`` are the readings of draw 0, the robot's own: what it
    believes it drove, not the true path's length and turns.
    """

    ends: np.ndarray  #: (draws, 3) believed (x, y, yaw) at the end of the leg
    pose: np.ndarray  #: (3,) the true pose there
    distance: float  #: metres the odometer counted over the leg (draw 0)
    turned: float  #: radians the robot believes it turned over the leg, in absolute value


def dead_reckon(
    start: tuple[float, float, float],
    legs: list[tuple[np.ndarray, float | None]],
    noise: OdometryNoise,
    rng: np.random.Generator,
    draws: int = 256,
    belief: np.ndarray | None = None,
) -> list[LegBelief]:
    """Believed poses at the end of each leg, for ``draws`` noise realisations.

    Args:
        start: true (and believed) start pose ``(x, y, yaw)``.
        legs: per leg, the (M, 2) polyline driven and the yaw the robot turns to
            at its end (None: keep the driving direction).
        noise: noise model.
        rng: seeded generator.
        draws: number of realisations; draw 0 is the one reported as the belief.
        belief: (draws, 3) believed start poses, where the robot does not know its start
            exactly (a later round's: the last round's believed end); None: ``start``.

    Returns:
        Per leg, its believed end poses and draw 0's odometer readings.
    """
    true_pose = np.array(start, dtype=np.float64)
    belief = np.tile(true_pose, (draws, 1)) if belief is None else np.array(belief, dtype=float)
    out = []
    distance = turned = 0.0

    def turn(to_yaw: float):
        nonlocal true_pose, turned
        dpsi = float(cv.wrap_angle(to_yaw - true_pose[2]))
        err = rng.normal(0.0, noise.yaw_std_per_rad * math.sqrt(abs(dpsi)), draws)
        belief[:, 2] += dpsi + err
        turned += abs(dpsi + err[0])
        true_pose[2] = to_yaw

    for path, final_yaw in legs:
        pts = _simplify(np.asarray(path, dtype=np.float64))
        for a, b in zip(pts[:-1], pts[1:], strict=True):
            seg = b - a
            ds = float(np.hypot(*seg))
            if ds < 1e-9:
                continue
            turn(math.atan2(seg[1], seg[0]))
            ds_err = rng.normal(0.0, noise.trans_std * math.sqrt(ds), draws)
            drift = rng.normal(0.0, noise.yaw_std_per_m * math.sqrt(ds), draws)
            heading = belief[:, 2] + drift / 2  # drift accrues over the straight
            belief[:, 0] += (ds + ds_err) * np.cos(heading)
            belief[:, 1] += (ds + ds_err) * np.sin(heading)
            belief[:, 2] += drift
            distance += max(ds + ds_err[0], 0.0)
            true_pose[:2] = b
        if final_yaw is not None:
            turn(final_yaw)
        ends = belief.copy()
        ends[:, 2] = cv.wrap_angle(ends[:, 2])
        out.append(LegBelief(ends, true_pose.copy(), distance, turned))
        distance = turned = 0.0
    return out


def relative_error_std(
    true_left: np.ndarray, true_right: np.ndarray, belief_left: np.ndarray, belief_right: np.ndarray
) -> tuple[float, float]:
    """Std of the error of the prior relative pose of a pair, over noise draws.

    Returns:
        (yaw std, rad; per-axis planar translation std, m), translation
        expressed in the left robot's believed frame.
    """

    def rel(left, right):
        d = right[..., :2] - left[..., :2]
        c, s = np.cos(left[..., 2]), np.sin(left[..., 2])
        return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], -1), right[
            ..., 2
        ] - left[..., 2]

    t_true, y_true = rel(true_left, true_right)
    t_bel, y_bel = rel(belief_left, belief_right)
    dtheta = cv.wrap_angle(y_bel - y_true)
    dT = t_bel - t_true
    return float(np.sqrt(np.mean(dtheta**2))), float(np.sqrt(np.mean((dT**2).sum(-1)) / 2))
