"""Map-to-map factors from image correspondences (paper §7: poses between maps from matches).

Each calibrated station is a metric stereo rig, so its SIFT features matched
between its left and right images, checked against the calibrated epipolar
geometry and triangulated with the calibrated ``T_left_right``, are a small
metric map in its left camera frame, each point with a descriptor. When another
station's left camera looks at the same surfaces, its SIFT features matched to
that map give the camera's pose in the map's frame by PnP (RANSAC, then
Levenberg–Marquardt on the inliers): a between factor of the two stations' left
views. Its information is the reprojection one, ``sum J^T J / sigma^2`` over the
inliers, with ``sigma`` their RMS reprojection error (at least 1 px), in GTSAM's
right-perturbation convention.

Unlike ICP on the dense clouds, a PnP solution is pinned in all six directions
by points spread over the image, and does not slide along a flat wall.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from scipy.spatial import cKDTree

from pipeline import conventions as cv
from pipeline.integrate.factors import along_baseline
from pipeline.vision import features
from pipeline.vision.epipolar import sampson
from pipeline.vision.features import ViewFeatures, ratio_matches
from pipeline.vision.matching import match

#: SIFT keypoints kept per image, the strongest
NUM_FEATURES = 4000
#: epipolar distance a left-right SIFT match may have under the calibrated pose, px
EPIPOLAR_PX = 1.5
#: triangulated points farther than this are too uncertain to anchor a pose, m
MAX_DEPTH = 12.0
#: a point's reprojection in either view must be within this, px
TRIANGULATION_PX = 1.5
#: matching noise of a map point's left-right match, for its depth std, px (the sparse
#: stage's default ``disparity_sigma_px``)
MATCH_SIGMA_PX = 0.5


@dataclass
class StationMap:
    """SIFT points triangulated by one station, in its left camera frame."""

    points: np.ndarray  #: (N, 3)
    descriptors: np.ndarray  #: (N, 128) float32
    #: (N,) each point's std along its ray from the left camera (its stereo depth's), m;
    #: None: exact points
    ray_sigma: np.ndarray | None = None
    #: relative std of the map's scale (its pair's baseline's); 0: exact
    scale_sigma: float = 0.0


def sift(grey: np.ndarray) -> ViewFeatures:
    """SIFT of a grey image, its strongest ``NUM_FEATURES`` keypoints."""
    return features.sift(grey, NUM_FEATURES)


def station_map(
    left: ViewFeatures,
    right: ViewFeatures,
    K,
    T_left_right,
    ratio: float,
    sigma_d: float = MATCH_SIGMA_PX,
) -> StationMap:
    """The station's metric SIFT map from its two views and its calibration.

    Each point's std along its ray is its stereo depth's, ``sigma_Z = Z^2 sigma_d / (B f)``
    (``sigma_d``: the matching noise, px), times ``|X| / Z``.
    """
    m = ratio_matches(left.descriptors, right.descriptors, ratio, one_to_one=True)
    if len(m) == 0:
        return StationMap(np.zeros((0, 3)), np.zeros((0, 128), np.float32))
    Kinv = np.linalg.inv(K)
    xl = np.c_[left.keypoints[m[:, 0]], np.ones(len(m))] @ Kinv.T
    xr = np.c_[right.keypoints[m[:, 1]], np.ones(len(m))] @ Kinv.T
    m = m[np.abs(sampson(T_left_right, xl, xr)) * K[0, 0] < EPIPOLAR_PX]
    if len(m) == 0:
        return StationMap(np.zeros((0, 3)), np.zeros((0, 128), np.float32))
    T_rl = cv.invert_pose(T_left_right)
    P1 = K @ np.eye(3, 4)
    P2 = K @ T_rl[:3]
    ul, ur = left.keypoints[m[:, 0]], right.keypoints[m[:, 1]]
    Xh = cv2.triangulatePoints(P1, P2, ul.T, ur.T)
    X = (Xh[:3] / Xh[3]).T
    uv_l, z_l = cv.project_points(X, K, np.eye(4))
    uv_r, z_r = cv.project_points(X, K, T_left_right)
    ok = (z_l > 0) & (z_r > 0) & (z_l < MAX_DEPTH)
    ok &= np.linalg.norm(uv_l - ul, axis=1) < TRIANGULATION_PX
    ok &= np.linalg.norm(uv_r - ur, axis=1) < TRIANGULATION_PX
    X = X[ok]
    baseline = float(np.linalg.norm(T_left_right[:3, 3]))
    ray_sigma = np.linalg.norm(X, axis=1) * X[:, 2] * sigma_d / (baseline * K[0, 0])
    return StationMap(X, left.descriptors[m[ok, 0]], ray_sigma)


def pnp_information(
    points_j: np.ndarray, K: np.ndarray, sigma_px: float, spread_j: np.ndarray | None = None
) -> np.ndarray:
    """``sum J^T C^-1 J`` of the reprojection residuals of points in camera j's frame.

    For ``T_i_j exp(xi)`` the point in camera j moves by ``[Y]x omega - v``, so
    ``J = J_proj [[Y]x, -I]``. Each residual's covariance ``C`` is ``sigma_px^2 I``, plus,
    with ``spread_j`` (N, 3: each point's std along its map ray, in camera j's frame),
    that std's image in camera j: a map point triangulated 5 m away by a 1 m baseline is
    a few centimetres uncertain along its ray, which another view sees across.
    """
    info = np.zeros((6, 6))
    fx, fy = K[0, 0], K[1, 1]
    for k, Y in enumerate(points_j):
        x, y, z = Y
        Jp = np.array([[fx / z, 0, -fx * x / z**2], [0, fy / z, -fy * y / z**2]])
        J = Jp @ np.c_[cv.skew(Y), -np.eye(3)]
        C = sigma_px**2 * np.eye(2)
        if spread_j is not None:
            v = Jp @ spread_j[k]
            C += np.outer(v, v)
        info += J.T @ np.linalg.solve(C, J)
    return info


def gated_matches(
    map_i: StationMap, view_j: ViewFeatures, K, T_i_j: np.ndarray, gate_px: float, ratio: float
) -> np.ndarray:
    """Mutual ratio-test matches of map points to keypoints near their predicted position.

    A map point's candidates are the keypoints within ``gate_px`` of where the pose
    ``T_i_j`` projects it: the poses gate the matches as the prior gates a pair's.
    Repeated textures (one brick, one poster in several rooms) defeat a ratio test over
    the whole image; among the keypoints near the predicted position they do not.
    """
    uv, z = cv.project_points(map_i.points, K, T_i_j)
    near = cKDTree(view_j.keypoints).query_ball_point(uv, gate_px)
    allowed = np.zeros((len(uv), len(view_j.keypoints)), bool)
    for row, cols in enumerate(near):
        if z[row] > 0 and cols:
            allowed[row, cols] = True
    a, b = map_i.descriptors.astype(np.float64), view_j.descriptors.astype(np.float64)
    d2 = (a**2).sum(1)[:, None] + (b**2).sum(1)[None] - 2.0 * a @ b.T
    return match(np.sqrt(np.maximum(d2, 0.0)), allowed, ratio=ratio)


def pnp_factor(
    map_i: StationMap,
    view_j: ViewFeatures,
    K,
    ratio,
    threshold_px,
    min_inliers,
    T_i_j: np.ndarray | None = None,
    gate_px: float | None = None,
):
    """Camera j's pose in station i's left frame (``T_i_j``) from the map's points it sees.

    With ``T_i_j`` and ``gate_px``, a map point matches only keypoints within ``gate_px``
    of its projection under that pose (`gated_matches`); else any keypoint.

    Returns:
        dict with ``ok``, ``reason``, ``matches``, ``inliers``, ``rmse_px`` and, when ok,
        ``T`` and ``cov`` (6x6, GTSAM convention).
    """
    if T_i_j is not None and gate_px:
        m = gated_matches(map_i, view_j, K, T_i_j, gate_px, ratio)
    else:
        m = ratio_matches(map_i.descriptors, view_j.descriptors, ratio, one_to_one=True)
    out = {"matches": int(len(m)), "inliers": 0, "rmse_px": None}
    if len(m) < min_inliers:
        return {**out, "ok": False, "reason": f"{len(m)} matches < {min_inliers}"}
    obj = map_i.points[m[:, 0]].astype(np.float64)
    img = view_j.keypoints[m[:, 1]].astype(np.float64)
    cv2.setRNGSeed(0)
    try:
        found, rvec, tvec, inl = cv2.solvePnPRansac(
            obj,
            img,
            K,
            None,
            iterationsCount=2000,
            reprojectionError=threshold_px,
            confidence=0.999,
            flags=cv2.SOLVEPNP_SQPNP,
        )
    except cv2.error as exc:  # SQPnP refuses a sample of points that (nearly) coincide
        why = str(exc).strip().splitlines()[-1]
        return {**out, "ok": False, "reason": f"PnP refused the matched points: {why}"}
    if not found or inl is None or len(inl) < min_inliers:
        n = 0 if inl is None else len(inl)
        return {**out, "ok": False, "reason": f"PnP found {n} inliers < {min_inliers}"}
    inl = inl.ravel()
    rvec, tvec = cv2.solvePnPRefineLM(obj[inl], img[inl], K, None, rvec, tvec)
    R, _ = cv2.Rodrigues(rvec)
    T_j_i = np.eye(4)
    T_j_i[:3, :3], T_j_i[:3, 3] = R, tvec.ravel()
    Y = obj[inl] @ R.T + tvec.ravel()
    proj = Y[:, :2] / Y[:, 2:] * [K[0, 0], K[1, 1]] + K[:2, 2]
    rmse = float(np.sqrt(np.mean(np.sum((proj - img[inl]) ** 2, axis=1))))
    out.update(inliers=int(len(inl)), rmse_px=rmse)
    spread = None
    if map_i.ray_sigma is not None:
        X = obj[inl]
        rays = X / np.linalg.norm(X, axis=1, keepdims=True)
        spread = (rays * map_i.ray_sigma[m[inl, 0], None]) @ R.T
    info = pnp_information(Y, K, max(rmse, 1.0), spread)
    T = cv.invert_pose(T_j_i)
    # a map scaled by (1 + s) about its camera puts camera j at (1 + s) t, turned the same
    cov = along_baseline(np.linalg.inv(info), T, map_i.scale_sigma * np.linalg.norm(T[:3, 3]))
    out.update(ok=True, reason=None, T=T, cov=cov)
    return out


def visible_share(map_i: StationMap, K, width: int, height: int, T_i_j: np.ndarray) -> float:
    """Share of station i's map points in front of and inside camera j (pose ``T_i_j``)."""
    if len(map_i.points) == 0:
        return 0.0
    uv, z = cv.project_points(map_i.points, K, T_i_j)
    inside = (z > 0) & (uv[:, 0] >= 0) & (uv[:, 0] < width) & (uv[:, 1] >= 0) & (uv[:, 1] < height)
    return float(inside.mean())
