"""Frames, poses, intrinsics and depth: the one place that defines them.

Every stage imports this module instead of re-deriving a camera matrix.

* World frame: right-handed, metres, z up, floor at z = 0; floor plans are x-y.
* Robot pose: ``(x, y, yaw)`` on the floor, yaw in radians counter-clockwise
  from +x. The camera is mounted at ``height`` metres, pitched by ``pitch``
  radians (positive looks up), looking along the robot's heading.
* Camera frame: OpenCV (x right, y down, z forward). Poses are 4x4
  ``T_world_cam`` (camera-to-world) matrices.
* Pixels: OpenCV convention, pixel ``(u, v)`` has its centre at integer
  coordinates, so the optical axis of a centred pinhole passes through
  ``((W - 1) / 2, (H - 1) / 2)``.
* Depth maps: float32 z-depth along the camera axis, metres, invalid = 0.
* Occupancy grids: ``grid[iy, ix]``, cell centre at
  ``origin + (ix + 0.5, iy + 0.5) * resolution``; 0 is free (`FREE`), 1 occupied
  (`OCCUPIED`), and a map's grid marks what it has not seen 2 (`UNKNOWN`). A
  planner (`pipeline.vision.routes.GridCosts`) drives on free cells only.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

FREE, OCCUPIED, UNKNOWN = 0, 1, 2  #: occupancy grid cells

_MITSUBA_FROM_OPENCV = np.diag([-1.0, -1.0, 1.0, 1.0])

#: COLMAP puts the top-left pixel's centre at (0.5, 0.5), OpenCV (and colony) at (0, 0):
#: add it to colony's pixel coordinates and principal point to get COLMAP's
COLMAP_PIXEL_SHIFT = 0.5


def _check_matrix(name: str, m: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    m = np.asarray(m, dtype=np.float64)
    if m.shape != shape:
        raise ValueError(f"{name}: expected shape {shape}, got {m.shape}")
    return m


def intrinsics_from_fov(width: int, height: int, hfov_rad: float) -> np.ndarray:
    """Pinhole K for a distortion-free camera with square pixels.

    Args:
        width: image width in pixels.
        height: image height in pixels.
        hfov_rad: horizontal field of view in radians, in (0, pi).

    Returns:
        (3, 3) float64 intrinsic matrix with the principal point at the image centre.
    """
    if width <= 0 or height <= 0:
        raise ValueError(f"image size must be positive, got {width}x{height}")
    if not 0.0 < hfov_rad < np.pi:
        raise ValueError(f"hfov_rad must lie in (0, pi), got {hfov_rad}")
    f = (width / 2.0) / np.tan(hfov_rad / 2.0)
    return np.array([[f, 0.0, (width - 1) / 2.0], [0.0, f, (height - 1) / 2.0], [0.0, 0.0, 1.0]])


def hfov_from_intrinsics(K: np.ndarray, width: int) -> float:
    """Horizontal field of view (rad) of a centred pinhole K of the given width."""
    K = _check_matrix("K", K, (3, 3))
    return float(2.0 * np.arctan((width / 2.0) / K[0, 0]))


def robot_to_camera_pose(
    x: float,
    y: float,
    yaw: float,
    height: float,
    pitch: float,
    roll: float = 0.0,
    tilt: tuple[float, float] = (0.0, 0.0),
) -> np.ndarray:
    """Camera pose of a robot at ``(x, y, yaw)`` with the camera mount ``(height, pitch)``.

    ``roll`` turns the camera about its optical axis (positive: its x axis toward its y
    axis, the image's right side down), as a mount built off true does. ``tilt``
    ``(a, b)`` stands the robot on ground tilted by ``a`` about the world's x axis and
    ``b`` about its y axis (``R = Rx(a) Ry(b)``), turning it about its contact point
    ``(x, y, 0)``.

    Returns:
        (4, 4) float64 ``T_world_cam`` in the OpenCV camera convention.
    """
    heading = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    up = np.array([0.0, 0.0, 1.0])
    z_cam = np.cos(pitch) * heading + np.sin(pitch) * up
    y_cam = np.sin(pitch) * heading - np.cos(pitch) * up
    x_cam = np.cross(y_cam, z_cam)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2] = x_cam, y_cam, z_cam
    if roll:
        c, s = np.cos(roll), np.sin(roll)
        T[:3, :2] = T[:3, :2] @ np.array([[c, -s], [s, c]])
    T[:3, 3] = (x, y, height)
    a, b = tilt
    if a or b:
        ca, sa, cb, sb = np.cos(a), np.sin(a), np.cos(b), np.sin(b)
        R = np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]]) @ np.array(
            [[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]]
        )
        T[:3, :3] = R @ T[:3, :3]
        T[:3, 3] = (x, y, 0.0) + R @ np.array([0.0, 0.0, height])
    return T


def camera_to_robot_pose(T_world_cam: np.ndarray) -> tuple[float, float, float]:
    """Planar robot pose ``(x, y, yaw)`` of a camera pose made by `robot_to_camera_pose`."""
    T = _check_matrix("T_world_cam", T_world_cam, (4, 4))
    x_cam = T[:3, 0]
    if abs(x_cam[2]) > 1e-6:
        raise ValueError("T_world_cam has roll: its x axis is not horizontal")
    # x_cam = (sin yaw, -cos yaw, 0): the camera's right is 90 deg clockwise of the heading.
    yaw = float(np.arctan2(x_cam[0], -x_cam[1]))
    return float(T[0, 3]), float(T[1, 3]), yaw


def mitsuba_to_world(T_world_cam: np.ndarray) -> np.ndarray:
    """Mitsuba sensor ``to_world`` matrix for an OpenCV ``T_world_cam``.

    Mitsuba's camera looks along its local +z like OpenCV, but its image x runs
    along local -x and its image y along local +y (up); flipping the x and y
    axes maps one convention onto the other.
    """
    T = _check_matrix("T_world_cam", T_world_cam, (4, 4))
    return T @ _MITSUBA_FROM_OPENCV


def opencv_from_mitsuba(to_world: np.ndarray) -> np.ndarray:
    """Inverse of `mitsuba_to_world`: an OpenCV ``T_world_cam`` from a Mitsuba ``to_world``."""
    T = _check_matrix("to_world", to_world, (4, 4))
    return T @ _MITSUBA_FROM_OPENCV


def invert_pose(T: np.ndarray) -> np.ndarray:
    """Inverse of a rigid 4x4 transform."""
    T = _check_matrix("T", T, (4, 4))
    out = np.eye(4)
    R = T[:3, :3]
    out[:3, :3] = R.T
    out[:3, 3] = -R.T @ T[:3, 3]
    return out


def skew(v: np.ndarray) -> np.ndarray:
    """(3, 3) cross-product matrix: ``skew(a) @ b == np.cross(a, b)``."""
    x, y, z = np.asarray(v, dtype=np.float64).reshape(3)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def relative_pose(T_world_a: np.ndarray, T_world_b: np.ndarray) -> np.ndarray:
    """``T_a_b``: frame b expressed in frame a (e.g. ``T_left_right``)."""
    return invert_pose(T_world_a) @ _check_matrix("T_world_b", T_world_b, (4, 4))


def pixel_rays(K: np.ndarray, width: int, height: int) -> np.ndarray:
    """Unnormalised camera-frame rays ``K^-1 [u, v, 1]`` of every pixel centre.

    Returns:
        (H, W, 3) float64 rays whose z component is 1.
    """
    K = _check_matrix("K", K, (3, 3))
    u, v = np.meshgrid(np.arange(width, dtype=np.float64), np.arange(height, dtype=np.float64))
    x = (u - K[0, 2] - K[0, 1] * (v - K[1, 2]) / K[1, 1]) / K[0, 0]
    y = (v - K[1, 2]) / K[1, 1]
    return np.stack([x, y, np.ones_like(x)], axis=-1)


def ray_distance_to_z_depth(
    distance: np.ndarray, K: np.ndarray, near_clip: float = 0.0
) -> np.ndarray:
    """Convert a renderer's distance-along-the-ray map to z-depth.

    Mitsuba's ``depth`` AOV for a perspective sensor measures the distance from the
    point where each pixel's ray crosses the near-clip plane (pinned by
    ``tests/test_conventions.py``), hence ``near_clip``.

    Args:
        distance: (H, W) ray distances; 0 (or non-finite) marks pixels with no hit.
        K: (3, 3) intrinsics of the image.
        near_clip: z of the plane the rays start on, metres.

    Returns:
        (H, W) float32 z-depth in metres, 0 where invalid.
    """
    distance = np.asarray(distance, dtype=np.float64)
    if distance.ndim != 2:
        raise ValueError(f"distance: expected an (H, W) array, got shape {distance.shape}")
    h, w = distance.shape
    norm = np.linalg.norm(pixel_rays(K, w, h), axis=-1)
    valid = np.isfinite(distance) & (distance > 0)
    z = np.where(valid, distance / norm + near_clip, 0.0)
    return z.astype(np.float32)


def backproject_depth(depth: np.ndarray, K: np.ndarray, T_world_cam: np.ndarray | None = None):
    """Lift a z-depth map to 3-D points.

    Args:
        depth: (H, W) z-depth in metres, 0 = invalid.
        K: (3, 3) intrinsics.
        T_world_cam: optional (4, 4) pose; points stay in the camera frame without it.

    Returns:
        (points, pixels): (N, 3) float64 points of the valid pixels and their
        (N, 2) int pixel coordinates ``(u, v)``.
    """
    depth = np.asarray(depth)
    if depth.ndim != 2:
        raise ValueError(f"depth: expected an (H, W) array, got shape {depth.shape}")
    h, w = depth.shape
    rays = pixel_rays(K, w, h)
    valid = depth > 0
    v, u = np.nonzero(valid)
    points = rays[valid] * depth[valid][:, None].astype(np.float64)
    if T_world_cam is not None:
        T = _check_matrix("T_world_cam", T_world_cam, (4, 4))
        points = points @ T[:3, :3].T + T[:3, 3]
    return points, np.stack([u, v], axis=1)


def project_points(points_world: np.ndarray, K: np.ndarray, T_world_cam: np.ndarray):
    """Project world points into a camera.

    Args:
        points_world: (N, 3) points in the world frame.
        K: (3, 3) intrinsics.
        T_world_cam: (4, 4) camera pose.

    Returns:
        (uv, z): (N, 2) float64 pixel coordinates and (N,) z-depths in the camera.
    """
    pts = np.asarray(points_world, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ValueError(f"points_world: expected (N, 3), got {pts.shape}")
    K = _check_matrix("K", K, (3, 3))
    T_cam_world = invert_pose(T_world_cam)
    pc = pts @ T_cam_world[:3, :3].T + T_cam_world[:3, 3]
    z = pc[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        uvw = pc @ K.T
        uv = uvw[:, :2] / uvw[:, 2:3]
    return uv, z


def stereo_rectification(
    K: np.ndarray, width: int, height: int, T_left_right: np.ndarray, alpha: float = -1.0
):
    """Rectifying rotations and projections of a pair (OpenCV ``stereoRectify``).

    After rectification both cameras look along the same axis and the baseline
    runs along rectified x. The principal points may differ (verged cameras), so
    a point's disparity is ``u_left - u_right = f B / Z + (cx_left - cx_right)``,
    negative for far points of a converging pair. ``alpha`` is OpenCV's free
    scaling (-1: its default; 0: only valid pixels; 1: every source pixel).

    Returns:
        (R1, R2, P1, P2): rotations taking left/right camera coordinates to the
        rectified frames, and their (3, 4) projections (``P2[0, 3] = -f B``).
    """
    K = _check_matrix("K", K, (3, 3))
    T_rl = invert_pose(T_left_right)  # x_right = R x_left + t, OpenCV's convention
    R1, R2, P1, P2, *_ = cv2.stereoRectify(
        K,
        np.zeros(5),
        K,
        np.zeros(5),
        (int(width), int(height)),
        T_rl[:3, :3].copy(),
        T_rl[:3, 3].reshape(3, 1).copy(),
        alpha=alpha,
        flags=0,
    )
    return R1, R2, P1, P2


def rectified_x(points_left: np.ndarray, R1: np.ndarray, P: np.ndarray) -> np.ndarray:
    """Rectified column (px) under projection ``P`` (``P1``, ``P2``) of left-frame points."""
    pts = np.asarray(points_left, dtype=np.float64) @ np.asarray(R1).T
    z = pts[:, 2]
    return (P[0, 0] * pts[:, 0] + P[0, 2] * z + P[0, 3]) / z


def rectified_disparity(points_left: np.ndarray, R1: np.ndarray, P1: np.ndarray, P2: np.ndarray):
    """Disparities (px) in the rectified pair of points given in the left camera frame."""
    return rectified_x(points_left, R1, P1) - rectified_x(points_left, R1, P2)


def pixels_to_rectified(uv: np.ndarray, K: np.ndarray, R: np.ndarray, P: np.ndarray) -> np.ndarray:
    """(N, 2) pixels of one camera of a pair, in its rectified image (``R``, ``P``)."""
    pts = np.asarray(uv, dtype=np.float64).reshape(-1, 1, 2)
    return cv2.undistortPoints(pts, K, None, R=R, P=P).reshape(-1, 2)


def rectified_to_pixels(uv: np.ndarray, K: np.ndarray, R: np.ndarray, P: np.ndarray) -> np.ndarray:
    """Inverse of `pixels_to_rectified`: (N, 2) rectified pixels in the original image."""
    rays = np.c_[np.asarray(uv, dtype=np.float64).reshape(-1, 2), np.ones(len(uv))]
    p = (rays @ np.linalg.inv(P[:3, :3]).T @ R) @ K.T  # R maps camera to rectified frame
    return p[:, :2] / p[:, 2:3]


def nearest_pixel(uv: np.ndarray, shape) -> tuple[np.ndarray, np.ndarray]:
    """Column and row indices ``(iu, iv)`` of the pixel centres nearest to (N, 2) ``uv``.

    Indices are clipped to an image of ``shape`` (H, W, ...).
    """
    h, w = shape[:2]
    uv = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
    iu = np.clip(np.round(uv[:, 0]).astype(np.int64), 0, w - 1)
    iv = np.clip(np.round(uv[:, 1]).astype(np.int64), 0, h - 1)
    return iu, iv


def rotation_angle_deg(R: np.ndarray) -> float:
    """Angle of the rotation ``R`` (3x3), degrees."""
    return math.degrees(math.acos(float(np.clip((np.trace(np.asarray(R)[:3, :3]) - 1) / 2, -1, 1))))


def wrap_angle(a):
    """Wrap angles (rad) to [-pi, pi)."""
    return (np.asarray(a) + np.pi) % (2.0 * np.pi) - np.pi


def in_floor_polygon(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Which points (N, 2 or 3) stand over a floor-plan polygon (M, 2), at any height."""
    from matplotlib.path import Path

    points = np.asarray(points, dtype=np.float64)
    if len(points) == 0:
        return np.zeros(0, bool)
    return Path(np.asarray(polygon, dtype=np.float64)).contains_points(points[:, :2])


def world_to_grid(xy: np.ndarray, origin: np.ndarray, resolution: float) -> np.ndarray:
    """Occupancy-grid indices ``(ix, iy)`` of world points ``(N, 2)``."""
    xy = np.asarray(xy, dtype=np.float64)
    return np.floor((xy - np.asarray(origin, dtype=np.float64)) / resolution).astype(np.int64)


def grid_to_world(ij: np.ndarray, origin: np.ndarray, resolution: float) -> np.ndarray:
    """World coordinates of the centres of grid cells ``(ix, iy)`` ``(N, 2)``."""
    ij = np.asarray(ij, dtype=np.float64)
    return np.asarray(origin, dtype=np.float64) + (ij + 0.5) * resolution


CORNER_TOL = 1e-9  #: `segment_cells`: crossings this near (in a segment's length) meet at a corner


def segment_cells(a, b, origin, resolution: float) -> tuple[np.ndarray, np.ndarray]:
    """Every grid cell a straight segment passes through, and its length in each.

    Exact: the segment is cut where it crosses a grid line. Where it passes through
    a corner of four cells, the two it only touches are included too (length 0), as
    a diagonal grid step may not cut a corner. The cells come in the order the
    segment meets them (a touched corner's two at the corner).

    Returns:
        ((N, 2) cell indices ``(ix, iy)``, (N,) metres of the segment in each).
    """
    p0 = (np.asarray(a, dtype=np.float64) - origin) / resolution
    p1 = (np.asarray(b, dtype=np.float64) - origin) / resolution
    d = p1 - p0
    cuts = [np.array([0.0, 1.0])]
    per_axis = []
    for k in (0, 1):
        if d[k] == 0:
            per_axis.append(np.empty(0))
            continue
        lines = np.arange(np.ceil(min(p0[k], p1[k])), np.floor(max(p0[k], p1[k])) + 1)
        t = (lines - p0[k]) / d[k]
        per_axis.append(t[(t > 0) & (t < 1)])
        cuts.append(per_axis[-1])
    t = np.unique(np.concatenate(cuts))
    mids = 0.5 * (t[:-1] + t[1:])
    cells = np.floor(p0 + mids[:, None] * d).astype(np.int64)
    lengths = np.diff(t) * float(np.linalg.norm(d)) * resolution
    if len(t) == 1:  # a point
        cells, lengths = np.floor(p0)[None].astype(np.int64), np.zeros(1)
    # a corner: both grid lines crossed at once, to round-off (a leg at 45 degrees
    # through cell corners, cut short by a stop, shifts by 1e-12 m either side of them)
    tx, ty = per_axis
    near = np.abs(tx[:, None] - ty[None]) <= CORNER_TOL if len(tx) and len(ty) else None
    corners = tx[near.any(axis=1)] if near is not None else np.empty(0)
    if len(corners):
        eps = 2 * CORNER_TOL
        before = np.floor(p0 + (corners - eps)[:, None] * d).astype(np.int64)
        after = np.floor(p0 + (corners + eps)[:, None] * d).astype(np.int64)
        touched = np.vstack(
            [np.stack([after[:, 0], before[:, 1]], 1), np.stack([before[:, 0], after[:, 1]], 1)]
        )
        cells = np.vstack([cells, touched])
        lengths = np.concatenate([lengths, np.zeros(len(touched))])
        met = np.concatenate([t[:-1], corners, corners])  # where the segment meets each
        touched_first = np.concatenate([np.ones(len(t) - 1), np.zeros(2 * len(corners))])
        order = np.lexsort((touched_first, met))
        cells, lengths = cells[order], lengths[order]
    return cells, lengths


def cell_values(grid: np.ndarray, cells: np.ndarray, outside: int) -> np.ndarray:
    """An occupancy grid's value at each cell ``(ix, iy)`` ``(N, 2)``; ``outside`` off it."""
    ix, iy = cells[:, 0], cells[:, 1]
    inside = (ix >= 0) & (iy >= 0) & (ix < grid.shape[1]) & (iy < grid.shape[0])
    out = np.full(len(cells), outside, dtype=np.int64)
    out[inside] = grid[iy[inside], ix[inside]]
    return out


def cell_centres(shape, origin: np.ndarray, resolution: float) -> np.ndarray:
    """World x-y of the centre of every cell of a grid of ``shape`` (H, W): (H, W, 2)."""
    h, w = shape
    iy, ix = np.mgrid[0:h, 0:w]
    ij = np.stack([ix.ravel(), iy.ravel()], axis=1)
    return grid_to_world(ij, origin, resolution).reshape(h, w, 2)


def resampled(source: dict, like: dict, outside: int) -> np.ndarray:
    """``source``'s value at the centre of each cell of ``like``'s grid, shaped like it.

    Both are occupancy grids as `pipeline.io.read_occupancy` gives them (``grid``,
    ``origin``, ``resolution``); centres off ``source`` get ``outside``.
    """
    h, w = like["grid"].shape
    xy = cell_centres((h, w), like["origin"], like["resolution"]).reshape(-1, 2)
    cells = world_to_grid(xy, source["origin"], source["resolution"])
    return cell_values(source["grid"], cells, outside).reshape(h, w)
