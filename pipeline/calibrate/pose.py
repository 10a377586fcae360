"""Relative pose of a robot pair from matches (paper §4.1).

1. Essential matrix with OpenCV's USAC MAGSAC++, cheirality by ``recoverPose``
   (`pipeline.vision.epipolar.essential`): rotation and translation direction,
   and the inliers.
2. Rig refinement: both cameras sit on robots on one floor with a known nominal
   mount (`Mount`). Exactly mounted on a flat floor, the pair has three degrees of
   freedom, the right robot's planar offset and heading in the left robot's frame;
   with the mount's and the floor's errors each camera may also tilt off its mount
   and the right one sit higher or lower, with those stds as weak priors (`rig_pose`).
   Least squares on the inliers' Sampson errors, with the prior pose as a weak
   factor.
3. The floor plane in the left camera: the nominal mount's when it is exact, else
   fitted to where patches of the floor line up (`floor_from_sweep`).
4. Metric scale: from the known camera height, by sweeping that floor plane
   (`scale_from_floor_sweep`), or from the prior baseline.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from scipy.optimize import least_squares

from pipeline import conventions as cv
from pipeline.vision.epipolar import sampson
from pipeline.vision.floor import floor_region, floor_zncc


def planar_relative_pose(
    dx: float, dy: float, dyaw: float, height: float, pitch: float
) -> np.ndarray:
    """``T_left_right`` of two robots' cameras, the right robot at ``(dx, dy, dyaw)``."""
    left = cv.robot_to_camera_pose(0.0, 0.0, 0.0, height, pitch)
    right = cv.robot_to_camera_pose(dx, dy, dyaw, height, pitch)
    return cv.relative_pose(left, right)


def robot_offset(
    T_left_right: np.ndarray, height: float, pitch: float
) -> tuple[float, float, float]:
    """Inverse of `planar_relative_pose`; a pose that is not planar is projected onto the plane.

    The heading is that of the right camera's optical axis seen from above, the
    offset is its centre's horizontal position, both in the left robot's frame.
    """
    left = cv.robot_to_camera_pose(0.0, 0.0, 0.0, height, pitch)
    T = left @ T_left_right
    axis = T[:3, 2]
    return float(T[0, 3]), float(T[1, 3]), float(math.atan2(axis[1], axis[0]))


@dataclass(frozen=True)
class Mount:
    """What the estimators know of a pair's cameras.

    The nominal mount, and bounds on each camera's tilt off it about any horizontal
    axis (the mount's pitch and roll errors and the floor's slope) and on its height
    off it (the stations' ``prior_bounds`` ``tilt_max`` and ``dz_max``). Zero bounds:
    exact mounts on a flat floor, the planar model.
    """

    height: float  #: nominal camera height, m
    pitch: float  #: nominal pitch, rad
    tilt_max: float = 0.0  #: bound on each camera's tilt, rad
    dz_max: float = 0.0  #: bound on each camera's height error, m

    @property
    def exact(self) -> bool:
        """Whether the planar model holds exactly."""
        return not (self.tilt_max or self.dz_max)

    def free(self) -> list[int]:
        """Indices of the `rig_pose` parameters a refinement estimates."""
        return [0, 1] + ([2, 3, 4, 5] if self.tilt_max else []) + ([6] if self.dz_max else [])


def planar_params(offset: tuple[float, float, float]) -> np.ndarray:
    """`rig_pose` parameters of a planar offset ``(dx, dy, dyaw)``: no tilt, no height offset."""
    return np.array([math.atan2(offset[1], offset[0]), offset[2], 0, 0, 0, 0, 0], float)


def rig_pose(p: np.ndarray, baseline: float, mount: Mount) -> np.ndarray:
    """``T_left_right`` of a pair with parameters ``p`` (7,) at ``baseline`` metres.

    ``p``: the right robot's direction ``phi`` and heading ``dyaw`` in the left robot's
    frame, the left and the right robots' tilts ``(a, b)`` about that frame's x and y
    axes (`pipeline.conventions.robot_to_camera_pose`), and the right camera's height
    offset, m. With the last five zero it is `planar_relative_pose`.
    """
    phi, dyaw = p[0], p[1]
    left = cv.robot_to_camera_pose(0.0, 0.0, 0.0, mount.height, mount.pitch, tilt=(p[2], p[3]))
    right = cv.robot_to_camera_pose(
        baseline * math.cos(phi),
        baseline * math.sin(phi),
        dyaw,
        mount.height + p[6],
        mount.pitch,
        tilt=(p[4], p[5]),
    )
    return cv.relative_pose(left, right)


def refine_pose(
    m_left: np.ndarray,
    m_right: np.ndarray,
    K: np.ndarray,
    mount: Mount,
    prior: tuple[float, float, float],
    prior_sigma: tuple[float, float],
    baseline: float,
    start: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """`rig_pose` parameters that best explain the matches, scale fixed to ``baseline``.

    The direction ``phi`` and heading ``dyaw`` are free, and, where the mount is not
    exact, the cameras' tilts and height offset (`Mount.free`). The prior enters as
    weak residuals ``(value - prior) / sigma``: the planar prior pose with its bounds,
    zero tilts and offset with the mount's (the two cameras' height difference has
    ``sqrt(2)`` times one camera's bound). The search starts from the prior and, if
    given, from ``start`` (e.g. the essential matrix's pose); the lower robust cost
    wins, so neither a wrong prior nor a poor essential matrix can hold it in a local
    minimum.

    Returns:
        (parameters (7,), final residuals).
    """
    Kinv = np.linalg.inv(K)
    xl = np.c_[m_left, np.ones(len(m_left))] @ Kinv.T
    xr = np.c_[m_right, np.ones(len(m_right))] @ Kinv.T
    pdx, pdy, pyaw = prior
    phi0 = math.atan2(pdy, pdx)
    yaw_sigma, t_sigma = prior_sigma
    phi_sigma = max(t_sigma / max(baseline, 1e-9), 1e-6)
    free = mount.free()
    weak_sigma = np.array([mount.tilt_max] * 4 + [math.sqrt(2.0) * mount.dz_max])[
        [i - 2 for i in free[2:]]
    ]

    def params(q):
        p = np.zeros(7)
        p[free] = q
        return p

    def residuals(q):
        p = params(q)
        r = sampson(rig_pose(p, baseline, mount), xl, xr) * K[0, 0]  # pixels
        weak = [
            (cv.wrap_angle(p[0] - phi0)) / phi_sigma,
            cv.wrap_angle(p[1] - pyaw) / max(yaw_sigma, 1e-6),
        ]
        return np.concatenate([r, weak, p[free[2:]] / weak_sigma])

    starts = [planar_params((pdx, pdy, pyaw))[free]]
    if start is not None:
        starts.append(np.asarray(start, float)[free])
    sol = min(
        (least_squares(residuals, x0=x0, loss="huber", f_scale=1.0, x_scale=0.01) for x0 in starts),
        key=lambda r: r.cost,
    )
    return params(sol.x), sol.fun


def _patches(region: np.ndarray, rows: int = 3, cols: int = 6, min_share: float = 0.005):
    """Label map (H, W) of the floor region cut into ``rows`` x ``cols`` blocks (-1: none).

    Rows split the region's image rows (near to far), columns the image's width; blocks
    with fewer floor pixels than ``min_share`` of the image are left out.
    """
    h, w = region.shape
    ys = np.nonzero(region.any(1))[0]
    labels = np.full((h, w), -1, np.int32)
    if not len(ys):
        return labels, 0
    row_edges = np.linspace(ys[0], ys[-1] + 1, rows + 1).astype(int)
    col_edges = np.linspace(0, w, cols + 1).astype(int)
    n = 0
    for i in range(rows):
        for j in range(cols):
            block = np.zeros_like(region)
            block[row_edges[i] : row_edges[i + 1], col_edges[j] : col_edges[j + 1]] = True
            block &= region
            if block.sum() >= min_share * h * w:
                labels[block] = n
                n += 1
    return labels, n


def floor_from_sweep(
    grey_left: np.ndarray,
    grey_right: np.ndarray,
    K: np.ndarray,
    T_unit: np.ndarray,
    up_nominal: np.ndarray,
    height: float,
    scale_range: tuple[float, float],
    tilt_max: float,
    steps: int = 41,
    win: int = 15,
    passes: int = 2,
    min_score: float = 0.5,
) -> dict:
    """The floor plane in the left camera of a pair whose cameras may tilt off their mounts.

    The floor sweep (`scale_from_floor_sweep`) with the plane's normal fixed lines the
    whole floor up at one trial baseline. Over a patch of the floor, a plane of slightly
    the wrong normal still lines up, at the baseline that puts it through the patch: so
    the sweep's ZNCC maps, averaged per patch (`_patches`: near to far, left to right),
    give each patch's best baseline, hence the floor's point at the patch's centre
    pixel (unit-baseline frame). A plane fitted to those points (least squares, patches
    3 mm or more off dropped, at least four kept) gives the normal; a second pass with
    it, over a narrower range, refines both. The metric scale is left to the final
    sweep with this normal.

    Returns:
        ``{"up": (3,) or None, "patches": patches used, "reason": str | None}``.
    """
    h, w = grey_left.shape
    up0 = np.asarray(up_nominal, float) / np.linalg.norm(up_nominal)
    a = cv2.GaussianBlur(grey_left.astype(np.float64), (0, 0), 1.0)
    b = cv2.GaussianBlur(grey_right.astype(np.float64), (0, 0), 1.0)
    rays = cv.pixel_rays(K, w, h)
    up, lo, hi = up0, *scale_range
    used = 0
    for _ in range(passes):
        region = floor_region(K, (h, w), up, height)
        labels, n = _patches(region)
        if n < 4:
            return {"up": None, "patches": n, "reason": f"the floor shows in {n} patches (< 4)"}
        flat = labels.ravel()
        sizes = np.bincount(flat[flat >= 0], minlength=n)
        scales = np.linspace(lo, hi, steps)
        curves = np.full((n, steps), np.nan)
        for k, sc in enumerate(scales):
            T = T_unit.copy()
            T[:3, 3] = T_unit[:3, 3] * sc
            ncc = floor_zncc(a, b, K, T, up, height, region, win).ravel()
            good = np.isfinite(ncc) & (flat >= 0)
            sums = np.bincount(flat[good], ncc[good], minlength=n)
            counts = np.bincount(flat[good], minlength=n)
            seen = counts > 0.3 * sizes  # most of the patch inside the right image
            curves[seen, k] = sums[seen] / counts[seen]
        points = []
        step = scales[1] - scales[0]
        for i in range(n):
            c = curves[i]
            if not np.isfinite(c).any():
                continue
            k = int(np.nanargmax(c))
            if c[k] < min_score or k in (0, steps - 1) or not np.isfinite(c[k - 1 : k + 2]).all():
                continue
            y0, y1, y2 = c[k - 1 : k + 2]
            denom = y0 - 2 * y1 + y2
            best = scales[k] + (0.5 * (y0 - y2) / denom * step if denom < 0 else 0.0)
            ys, xs = np.nonzero(labels == i)
            r = rays[int(round(ys.mean())), int(round(xs.mean()))]
            points.append(r * (height / best) / -(r @ up))  # on the plane up.X = -height/best
        points = np.array(points)
        keep = np.ones(len(points), bool)
        for _ in range(3):
            if keep.sum() < 4:
                return {
                    "up": None,
                    "patches": int(keep.sum()),
                    "reason": f"{int(keep.sum())} floor patches line up (< 4)",
                }
            centre = points[keep].mean(0)
            normal = np.linalg.svd(points[keep] - centre)[2][2]
            normal *= np.sign(normal @ up0)
            off = np.abs((points - centre) @ normal)
            # 3 mm at the metric scale, in the unit-baseline frame
            keep = off < 0.003 / (0.5 * (lo + hi))
        if math.acos(min(1.0, float(normal @ up0))) > 1.5 * tilt_max + math.radians(0.2):
            return {
                "up": None,
                "patches": int(keep.sum()),
                "reason": "the floor patches' plane tilts beyond the mount's bound",
            }
        up, used = normal, int(keep.sum())
        mid = height / -(centre @ normal)
        lo, hi = mid * 0.97, mid * 1.03
    return {"up": up, "patches": used, "reason": None}


def scale_from_floor_sweep(
    grey_left: np.ndarray,
    grey_right: np.ndarray,
    K: np.ndarray,
    T_unit: np.ndarray,
    up_left: np.ndarray,
    height: float,
    scale_range: tuple[float, float],
    steps: int = 81,
    fine_steps: int = 21,
    win: int = 15,
    min_fraction: float = 0.02,
) -> dict:
    """Metric scale of a unit-baseline pose by sweeping the known floor plane.

    The camera height fixes the floor plane in metres; for a trial baseline
    ``s`` the floor homography maps the left image's floor onto the right one.
    The right image is warped by it and compared with the left in windows
    (ZNCC) over the left pixels that look at the floor. The floor is the one
    surface that lines up at the true ``s``; furniture and walls line up at no
    common ``s``, so the score over the region peaks at the metric baseline.
    The coarse peak is swept again finely between its neighbours (``fine_steps``),
    and that peak refined by a parabola through its neighbours.

    Returns:
        ``{"scale": float | None, "score": peak mean ZNCC, "pixels": floor pixels scored,
        "reason": str | None}``; no scale when the floor is seen by both cameras in
        fewer than ``min_fraction`` of the pixels, or the peak is at the range's edge.
    """
    h, w = grey_left.shape
    min_pixels = int(min_fraction * h * w)
    region = floor_region(K, (h, w), up_left, height)
    a = cv2.GaussianBlur(grey_left.astype(np.float64), (0, 0), 1.0)
    b = cv2.GaussianBlur(grey_right.astype(np.float64), (0, 0), 1.0)

    def sweep(scales):
        scores, counts = np.full(len(scales), np.nan), np.zeros(len(scales), int)
        for i, sc in enumerate(scales):
            T = T_unit.copy()
            T[:3, 3] = T_unit[:3, 3] * sc
            ncc = floor_zncc(a, b, K, T, up_left, height, region, win)
            good = np.isfinite(ncc)
            counts[i] = int(good.sum())
            if counts[i] >= min_pixels:
                scores[i] = float(np.mean(ncc[good]))
        return scores, counts

    scales = np.linspace(*scale_range, steps)
    scores, counts = sweep(scales)
    if not np.isfinite(scores).any():
        return {
            "scale": None,
            "score": None,
            "pixels": int(counts.max()),
            "reason": f"the floor is seen by both cameras in fewer than {min_pixels} pixels",
        }
    k = int(np.nanargmax(scores))
    if k in (0, steps - 1):
        return {
            "scale": None,
            "score": float(scores[k]),
            "pixels": int(counts[k]),
            "reason": "floor alignment peaks at the edge of the scale range",
        }
    # a fine sweep over the coarse peak's neighbours (a coarse step is about 1 % of the
    # baseline; the parabola through coarse samples is biased by the peak's asymmetry)
    step = scales[1] - scales[0]
    fine = np.linspace(scales[k] - step, scales[k] + step, fine_steps)
    f_scores, f_counts = sweep(fine)
    if np.isfinite(f_scores).any():
        scales, scores, counts, step = fine, f_scores, f_counts, fine[1] - fine[0]
        k = int(np.nanargmax(scores))
    best = float(scales[k])
    if 0 < k < len(scales) - 1 and np.isfinite(scores[k - 1 : k + 2]).all():
        y0, y1, y2 = scores[k - 1 : k + 2]
        denom = y0 - 2 * y1 + y2
        if denom < 0:
            best += 0.5 * (y0 - y2) / denom * step
    return {"scale": best, "score": float(scores[k]), "pixels": int(counts[k]), "reason": None}
