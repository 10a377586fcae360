"""Each robot's camera as mounted, and the viewpoint records of the plan.

The estimators know the nominal mount (``camera.mount_height``, ``mount_pitch_deg``,
no roll). With ``camera.mount_error`` each robot's camera is mounted off that by a
seeded draw (height, pitch, and roll about the optical axis), fixed for the mission:
the GT poses (``stations_gt.json``, then the renders) use the mount as built, the
priors (``stations.json``) the nominal one.
"""

from __future__ import annotations

import math
import zlib

import numpy as np

from pipeline import conventions as cv
from pipeline.config import Config

#: the mount draws' own stream of ``plan.seed``, one per robot
MOUNT_STREAM = 3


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


def viewpoint_record(cfg: Config, robot: str, pose, prior) -> dict:
    """A station's viewpoint: the robot, its GT and believed planar poses and camera poses.

    ``mount`` (the camera as mounted) is ground truth, like ``pose`` and ``T_world_cam``.
    """
    cam = cfg.camera
    mount = mount_of(cfg, robot)
    return {
        "robot": robot,
        "pose": list(map(float, pose)),
        "pose_prior": list(map(float, prior)),
        "mount": {
            "height_m": mount[0],
            "pitch_deg": math.degrees(mount[1]),
            "roll_deg": math.degrees(mount[2]),
        },
        "T_world_cam": cv.robot_to_camera_pose(*pose, *mount),
        "T_world_cam_prior": cv.robot_to_camera_pose(*prior, cam.mount_height, cam.pitch),
    }
