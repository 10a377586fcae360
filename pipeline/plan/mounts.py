"""Each robot's camera as mounted, the ground under it, and the viewpoint records of the plan.

The estimators know the nominal mount (``camera.mount_height``, ``mount_pitch_deg``,
no roll) on a flat floor. With ``camera.mount_error`` each robot's camera is mounted
off that by a seeded draw (height, pitch, and roll about the optical axis), fixed for
the mission; with ``world.floor_tilt_std_deg`` (recorded in ``world.json``) the ground
under each viewpoint tilts the robot about its contact point. The GT poses
(``stations_gt.json``, then the renders) use both, the priors (``stations.json``) the
nominal mount on a flat floor. What the robots know of the errors is their standard
deviations: each station's prior bounds (`error_bounds`).
"""

from __future__ import annotations

import math
import zlib

import numpy as np

from pipeline import conventions as cv
from pipeline.config import Config

#: the mount draws' own stream of ``plan.seed``, one per robot
MOUNT_STREAM = 3
#: the floor's slope field's own stream of the world's seed
FLOOR_TILT_STREAM = 3
#: plane waves summed into each tilt component of the slope field
FLOOR_WAVES = 16
#: their wavelengths' range, m (a robot's footprint is about 0.3 m)
FLOOR_WAVELENGTHS = (1.0, 4.0)


def mount_of(cfg: Config, robot: str) -> tuple[float, float, float]:
    """``(height m, pitch rad, roll rad)`` of ``robot``'s camera as mounted."""
    cam, err = cfg.camera, cfg.camera.mount_error
    if not (err.height_std_m or err.pitch_std_deg or err.roll_std_deg):
        return cam.mount_height, cam.pitch, 0.0
    rng = np.random.default_rng([cfg.plan.seed, MOUNT_STREAM, zlib.crc32(robot.encode())])
    dh, dp, dr = rng.normal(0.0, 1.0, 3)
    return (
        cam.mount_height + err.height_std_m * dh,
        cam.pitch + math.radians(err.pitch_std_deg) * dp,
        math.radians(err.roll_std_deg) * dr,
    )


def floor_tilt(world: dict, x: float, y: float) -> tuple[float, float]:
    """The ground's tilt at ``(x, y)``: rotations about the world's x and y axes, rad.

    A smooth random field: each component is a sum of ``FLOOR_WAVES`` plane waves of
    random direction, phase and wavelength, scaled to the std ``floor_tilt_std_deg``
    of ``world.json`` (absent: a flat floor), from the world's seed.
    """
    std = math.radians(world.get("floor_tilt_std_deg", 0.0))
    if not std:
        return 0.0, 0.0
    rng = np.random.default_rng([world["seed"], FLOOR_TILT_STREAM])
    out = []
    for _ in range(2):
        angle = rng.uniform(0.0, 2 * math.pi, FLOOR_WAVES)
        k = 2 * math.pi / rng.uniform(*FLOOR_WAVELENGTHS, FLOOR_WAVES)
        phase = rng.uniform(0.0, 2 * math.pi, FLOOR_WAVES)
        arg = k * (np.cos(angle) * x + np.sin(angle) * y) + phase
        out.append(std * math.sqrt(2.0 / FLOOR_WAVES) * float(np.cos(arg).sum()))
    return out[0], out[1]


def error_bounds(cfg: Config, world: dict) -> tuple[dict, dict]:
    """What the robots know of their cameras' errors: ``(bounds, stds)`` of a station.

    ``tilt``: each camera's tilt off the nominal about any horizontal axis, from the
    mount's larger pitch or roll std and the floor's; ``dz``: its height off the
    nominal. Bounds are ``plan.bound_sigma`` times the stds. Both empty for exact
    mounts on a flat floor (the priors' records as before these errors existed).
    """
    err = cfg.camera.mount_error
    tilt = math.hypot(
        math.radians(max(err.pitch_std_deg, err.roll_std_deg)),
        math.radians(world.get("floor_tilt_std_deg", 0.0)),
    )
    if not (tilt or err.height_std_m):
        return {}, {}
    k = cfg.plan.bound_sigma
    return (
        {"tilt_max": k * tilt, "dz_max": k * err.height_std_m},
        {"tilt": tilt, "dz": err.height_std_m},
    )


def viewpoint_record(cfg: Config, world: dict, robot: str, pose, prior) -> dict:
    """A station's viewpoint: the robot, its GT and believed planar poses and camera poses.

    ``mount`` (the camera as mounted) and ``floor_tilt_deg`` (the ground under the
    robot) are ground truth, like ``pose`` and ``T_world_cam``.
    """
    cam = cfg.camera
    mount = mount_of(cfg, robot)
    tilt = floor_tilt(world, pose[0], pose[1])
    rec = {
        "robot": robot,
        "pose": list(map(float, pose)),
        "pose_prior": list(map(float, prior)),
        "mount": {
            "height_m": mount[0],
            "pitch_deg": math.degrees(mount[1]),
            "roll_deg": math.degrees(mount[2]),
        },
        "T_world_cam": cv.robot_to_camera_pose(*pose, *mount, tilt=tilt),
        "T_world_cam_prior": cv.robot_to_camera_pose(*prior, cam.mount_height, cam.pitch),
    }
    if any(tilt):
        rec["floor_tilt_deg"] = [math.degrees(t) for t in tilt]
    return rec
