"""One pair's cooperative calibration, end to end (pure: arrays in, a result out).

1. Interest points and descriptors in both images (Harris + Schmid-Mohr
   invariants, or SIFT).
2. Descriptor distances (Mahalanobis for invariants, L2 for SIFT), restricted to
   the pose-prior gating region when gating is on.
3. Mutual ratio-test matches.
4. Essential matrix (MAGSAC++), then the planar refinement with the prior as a
   weak factor, at the prior baseline's scale.
5. Sanity: enough inliers, and an estimate inside the prior's bounds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from pipeline import conventions as cv
from pipeline.calibrate import gating, invariants, pose
from pipeline.calibrate.features import harris_points
from pipeline.calibrate.matching import match


@dataclass(frozen=True)
class CalibParams:
    """Parameters of the calibration."""

    descriptor: str = "invariants"  #: "invariants" | "sift"
    num_features: int = 2000  #: interest points per image
    ratio: float = 0.8  #: Lowe's ratio
    gated: bool = True  #: restrict matches to the pose-prior region
    threshold_px: float = 1.0  #: MAGSAC++ inlier threshold
    min_inliers: int = 30  #: fewer inliers fail the pair
    bound_slack: float = 1.5  #: an estimate beyond this times the prior bounds fails the pair


@dataclass
class CalibResult:
    """The outcome of one pair."""

    status: str
    reason: str | None
    T_left_right: np.ndarray | None
    keypoints: tuple[np.ndarray, np.ndarray]
    matches: np.ndarray
    inliers: np.ndarray
    num_candidates: int
    extra: dict = field(default_factory=dict)


def _features(grey: np.ndarray, params: CalibParams):
    if params.descriptor == "sift":
        sift = cv2.SIFT_create(nfeatures=params.num_features)
        kps, desc = sift.detectAndCompute(grey, None)
        pts = np.array([k.pt for k in kps], dtype=np.float64).reshape(-1, 2)
        return pts, (desc if desc is not None else np.zeros((0, 128), np.float32)).astype(
            np.float64
        )
    if params.descriptor != "invariants":
        raise ValueError(f"descriptor: expected 'invariants' or 'sift', got {params.descriptor!r}")
    pts, _, _ = harris_points(grey, num=params.num_features)
    return pts, invariants.descriptors(grey.astype(np.float64) / 255.0, pts)


def calibrate_pair(
    grey_left: np.ndarray,
    grey_right: np.ndarray,
    K: np.ndarray,
    T_left_right_prior: np.ndarray,
    up_left: np.ndarray,
    bounds: dict,
    mount: tuple[float, float],
    params: CalibParams,
) -> CalibResult:
    """Calibrate one robot pair.

    Args:
        grey_left: (H, W) uint8 left image.
        grey_right: (H, W) uint8 right image.
        K: (3, 3) intrinsics.
        T_left_right_prior: (4, 4) relative pose from the robots' beliefs.
        up_left: (3,) world up in the left camera frame.
        bounds: ``{"dtheta_max": rad, "dT_max": m}``.
        mount: camera height (m) and pitch (rad).
        params: calibration parameters.
    """
    pl, dl = _features(grey_left, params)
    pr, dr = _features(grey_right, params)
    empty = np.zeros((0, 2), np.int64)
    if len(pl) < 8 or len(pr) < 8:
        return CalibResult(
            "failed",
            "too few features (textureless images?)",
            None,
            (pl, pr),
            empty,
            np.zeros(0, bool),
            0,
        )
    if params.descriptor == "invariants":
        cov = invariants.descriptor_covariance(dl, dr)
        dist = invariants.mahalanobis_sq(dl, dr, cov)
        ratio = params.ratio**2
    else:
        dist = np.sqrt(
            np.maximum(((dl**2).sum(1)[:, None] + (dr**2).sum(1)[None] - 2 * dl @ dr.T), 0)
        )
        ratio = params.ratio
    allowed = None
    if params.gated:
        allowed = gating.inside_region(
            pl, pr, K, T_left_right_prior, up_left, bounds["dtheta_max"], bounds["dT_max"]
        )
    n_cand = int(allowed.sum()) if allowed is not None else int(dist.size)
    matches = match(dist, allowed, ratio=ratio)
    if len(matches) < params.min_inliers:
        return CalibResult(
            "failed",
            f"too few matches ({len(matches)})",
            None,
            (pl, pr),
            matches,
            np.zeros(len(matches), bool),
            n_cand,
        )
    ml, mr = pl[matches[:, 0]], pr[matches[:, 1]]
    est = pose.essential(ml, mr, K, params.threshold_px)
    if est is None:
        return CalibResult(
            "failed",
            "essential matrix estimation failed",
            None,
            (pl, pr),
            matches,
            np.zeros(len(matches), bool),
            n_cand,
        )
    _, _, inl = est
    if inl.sum() < params.min_inliers:
        return CalibResult(
            "failed", f"too few inliers ({int(inl.sum())})", None, (pl, pr), matches, inl, n_cand
        )
    height, pitch = mount
    prior = pose.robot_offset(T_left_right_prior, height, pitch)
    baseline = math.hypot(prior[0], prior[1])
    sigma = (bounds["dtheta_max"] / 3.0, bounds["dT_max"] / 3.0)
    (dx, dy, dyaw), _ = pose.refine_planar(
        ml[inl], mr[inl], K, height, pitch, prior, sigma, baseline
    )
    T = pose.planar_relative_pose(dx, dy, dyaw, height, pitch)
    dtheta = abs(math.remainder(dyaw - prior[2], 2 * math.pi))
    dT = math.hypot(dx - prior[0], dy - prior[1])
    extra = {"dtheta_from_prior": dtheta, "dT_from_prior": dT, "baseline": baseline}
    slack = params.bound_slack
    if dtheta > slack * bounds["dtheta_max"] or dT > slack * bounds["dT_max"]:
        return CalibResult(
            "failed",
            f"estimate contradicts the prior: dtheta {math.degrees(dtheta):.2f} deg, dT {dT:.3f} m "
            f"beyond {slack} x bounds",
            None,
            (pl, pr),
            matches,
            inl,
            n_cand,
            extra,
        )
    # 6. Metric scale from the floor when enough floor points are seen, else the prior's.
    unit = T.copy()
    unit[:3, 3] /= np.linalg.norm(unit[:3, 3])
    pts = triangulate(ml[inl], mr[inl], K, unit)
    scale, n_floor = pose.scale_from_floor(pts[pts[:, 2] > 0], up_left, height)
    extra["floor_points"] = n_floor
    if scale is not None and abs(scale / baseline - 1.0) < 0.5:
        T = unit.copy()
        T[:3, 3] *= scale
        extra["scale_source"] = "ground_plane"
    else:
        extra["scale_source"] = "prior"
    return CalibResult("ok", None, T, (pl, pr), matches, inl, n_cand, extra)


def triangulate(
    m_left: np.ndarray, m_right: np.ndarray, K: np.ndarray, T_left_right: np.ndarray
) -> np.ndarray:
    """(N, 3) points in the left camera frame from matched pixels (linear, OpenCV)."""
    T_rl = cv.invert_pose(T_left_right)
    P_l = K @ np.eye(4)[:3]
    P_r = K @ T_rl[:3]
    X = cv2.triangulatePoints(P_l, P_r, m_left.T.astype(np.float64), m_right.T.astype(np.float64))
    return (X[:3] / X[3]).T
