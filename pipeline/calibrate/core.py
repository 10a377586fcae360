"""One pair's cooperative calibration, end to end (pure: arrays in, a result out).

1. Interest points and descriptors in both images (Harris + Schmid-Mohr
   invariants, or SIFT).
2. Descriptor distances (Mahalanobis for invariants, L2 for SIFT), restricted to
   the pose-prior gating region when gating is on.
3. Mutual ratio-test matches.
4. Essential matrix (MAGSAC++), then the rig refinement with the prior as a
   weak factor, at the prior baseline's scale: planar for exact mounts, with the
   cameras' tilts and heights free within their bounds otherwise (`pose.Mount`).
5. Dense epipolar refinement (`refine`): the vertical offsets of the dense
   matches refit heading and baseline direction, which the features pin only to
   about 0.03°.
6. The floor plane: the nominal mount's for exact mounts; otherwise fitted to where
   patches of the floor line up (`pose.floor_from_sweep`), since a camera tilted off
   its mount sees the floor tilted.
7. Metric scale from the known camera height: the floor plane is swept over
   trial baselines until it lines up in both images; else the prior baseline's.
   Where the mounts may be off, the scale puts the two cameras' mean height at the
   nominal one.
8. Sanity: enough inliers, a pose the dense refinement confirmed (where it is on and
   ``calibrate.require_refined_pose``), and an estimate inside the prior's bounds (the
   metric estimate, so a wrong scale also fails the pair); where the mounts may be
   off, also the right camera's height over the left and its tilt from it inside the
   mounts' bounds.
9. Fallback: a pair the configured descriptor fails (repetitive brick defeats the
   invariants' ratio test) runs again with ``fallback``'s (SIFT), through the
   same gating and checks.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from pipeline.calibrate import gating, invariants, pose, refine
from pipeline.calibrate.features import harris_points
from pipeline.config import CalibrateConfig
from pipeline.vision.epipolar import essential
from pipeline.vision.features import sift
from pipeline.vision.matching import match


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
    descriptors: tuple | None = None  #: (left (N, D), right (M, D)) of ``keypoints``


def _features(grey: np.ndarray, descriptor: str, num: int):
    if descriptor == "sift":
        found = sift(grey, num)
        return found.keypoints, found.descriptors.astype(np.float64)
    if descriptor != "invariants":
        raise ValueError(f"descriptor: expected 'invariants' or 'sift', got {descriptor!r}")
    pts, _, _ = harris_points(grey, num=num)
    return pts, invariants.descriptors(grey.astype(np.float64) / 255.0, pts)


def calibrate_pair(
    grey_left: np.ndarray,
    grey_right: np.ndarray,
    K: np.ndarray,
    T_left_right_prior: np.ndarray,
    up_left: np.ndarray,
    bounds: dict,
    mount: pose.Mount,
    params: CalibrateConfig,
    features: tuple | None = None,
) -> CalibResult:
    """Calibrate one robot pair.

    With the configured descriptor first; where that fails the pair and
    ``params.fallback`` names another descriptor, again with it, through the same
    gating, estimation and checks. The result is the attempt that succeeded (its
    ``extra["descriptor"]``; ``extra["fallback_from"]``: the first attempt's
    descriptor and reason), or the configured descriptor's failure with the
    fallback's reason appended.

    Args:
        grey_left: (H, W) uint8 left image.
        grey_right: (H, W) uint8 right image.
        K: (3, 3) intrinsics.
        T_left_right_prior: (4, 4) relative pose from the robots' beliefs.
        up_left: (3,) world up in the left camera frame.
        bounds: ``{"dtheta_max": rad, "dT_max": m}``, and ``tilt_max`` (rad), ``dz_max``
            (m) where the mounts are not exact (the station's ``prior_bounds``).
        mount: what is known of the cameras' mounts.
        params: calibration parameters (``params.refine_stereo``: the dense refinement's
            matcher, run where ``params.dense_refine``).
        features: ``((points, descriptors) left, (points, descriptors) right)`` computed
            before with the same ``params.descriptor`` (e.g. another gating setting on the
            same pair); None computes them.
    """
    args = (grey_left, grey_right, K, T_left_right_prior, up_left, bounds, mount, params)
    first = _attempt(*args, params.descriptor, features)
    fallback = params.fallback
    if first.status == "ok" or fallback is None or fallback == params.descriptor:
        return first
    second = _attempt(*args, fallback, None)
    if second.status == "ok":
        second.extra["fallback_from"] = {"descriptor": params.descriptor, "reason": first.reason}
        second.extra["seconds_first_attempt"] = sum(
            v for k, v in first.extra.items() if k.startswith("seconds_")
        )
        return second
    first.reason = f"{first.reason}; {fallback} fallback: {second.reason}"
    return first


def _attempt(
    grey_left,
    grey_right,
    K,
    T_left_right_prior,
    up_left,
    bounds,
    mount,
    params,
    descriptor: str,
    features,
) -> CalibResult:
    """`calibrate_pair` with one descriptor (``features``: its points and descriptors, or None)."""
    t0 = time.perf_counter()
    if features is None:
        n = params.num_features
        pl, dl = _features(grey_left, descriptor, n)
        pr, dr = _features(grey_right, descriptor, n)
    else:
        (pl, dl), (pr, dr) = features
    extra: dict = {"descriptor": descriptor, "seconds_features": time.perf_counter() - t0}
    matches = np.zeros((0, 2), np.int64)
    inl = np.zeros(0, bool)
    n_cand = 0

    def failed(reason: str) -> CalibResult:
        return CalibResult("failed", reason, None, (pl, pr), matches, inl, n_cand, extra, (dl, dr))

    if len(pl) < 8 or len(pr) < 8:
        return failed(f"too few features ({len(pl)} left, {len(pr)} right; textureless images?)")
    t0 = time.perf_counter()
    if descriptor == "invariants":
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
            pl,
            pr,
            K,
            T_left_right_prior,
            up_left,
            bounds["dtheta_max"],
            bounds["dT_max"],
            tilt_max=mount.tilt_max,
            dz_max=mount.dz_max,
        )
    n_cand = int(allowed.sum()) if allowed is not None else int(dist.size)
    matches = match(dist, allowed, ratio=ratio)
    inl = np.zeros(len(matches), bool)
    extra["seconds_matching"] = time.perf_counter() - t0
    if len(matches) < params.min_inliers:
        return failed(f"too few matches ({len(matches)} < {params.min_inliers})")
    t0 = time.perf_counter()
    ml, mr = pl[matches[:, 0]], pr[matches[:, 1]]
    est = essential(ml, mr, K, params.threshold_px)
    if est is None:
        return failed("essential matrix estimation failed")
    inl = est[2]
    if inl.sum() < params.min_inliers:
        return failed(f"too few inliers ({int(inl.sum())} < {params.min_inliers})")
    height, pitch = mount.height, mount.pitch
    prior = pose.robot_offset(T_left_right_prior, height, pitch)
    baseline = math.hypot(prior[0], prior[1])
    # Start from the essential matrix's pose, so a wrong prior cannot hold the search;
    # the prior is a weak factor with its bounds as the standard deviation.
    T_e = np.eye(4)
    T_e[:3, :3], T_e[:3, 3] = est[0], est[1] * baseline
    start = pose.planar_params(pose.robot_offset(T_e, height, pitch))
    sigma = (bounds["dtheta_max"], bounds["dT_max"])
    p, _ = pose.refine_pose(ml[inl], mr[inl], K, mount, prior, sigma, baseline, start)
    extra["T_features"] = pose.rig_pose(p, baseline, mount)
    if params.dense_refine:
        t1 = time.perf_counter()
        p, extra["dense_refinement"] = refine.refine_dense(
            grey_left,
            grey_right,
            K,
            p,
            baseline,
            ml[inl],
            mr[inl],
            mount,
            prior,
            sigma,
            params.refine_stereo,
            params.dense_refine_iterations,
        )
        extra["seconds_dense_refinement"] = time.perf_counter() - t1
        if params.require_refined_pose and not extra["dense_refinement"]["applied"]:
            # the features alone pin the heading to tenths of a degree at best
            why = extra["dense_refinement"]["reason"]
            return failed(f"the dense refinement could not confirm the pose ({why})")
    T = pose.rig_pose(p, baseline, mount)
    reach = params.bound_slack * bounds["dT_max"]
    scale_range = (max(0.3 * baseline, baseline - reach), baseline + reach)
    # Scale: the refinement ran at the prior baseline; the floor gives the metric one.
    unit = T.copy()
    unit[:3, 3] /= np.linalg.norm(unit[:3, 3])
    up_floor, extra["floor_plane"] = _floor_plane(
        grey_left, grey_right, K, unit, up_left, mount, scale_range
    )
    floor = pose.scale_from_floor_sweep(
        grey_left, grey_right, K, unit, up_floor, height, scale_range
    )
    extra["floor"] = floor
    if floor["scale"] is not None and floor["score"] >= params.min_floor_score:
        scale = floor["scale"]
        if not mount.exact:
            # Both cameras stand at the nominal height, each off it by its own error: the
            # scale that puts their mean over the floor at it halves the error's variance.
            d_left = height / scale  # the floor below the left camera, unit baseline
            d_right = d_left + float(up_floor @ unit[:3, 3])
            scale = 2.0 * height / (d_left + d_right)
            extra["floor_plane"]["height_m"] = d_left * scale
            floor["scale_two_cameras"] = scale  # "scale": the left camera's alone
        T = unit.copy()
        T[:3, 3] *= scale
        extra["scale_source"] = "ground_plane"
    else:
        extra["scale_source"] = "prior"
    # the feature estimate at the same scale, for comparison
    extra["T_features"][:3, 3] *= np.linalg.norm(T[:3, 3]) / baseline
    extra["seconds_pose"] = time.perf_counter() - t0
    est_offset = pose.robot_offset(T, height, pitch)
    dtheta = abs(math.remainder(est_offset[2] - prior[2], 2 * math.pi))
    dT = math.hypot(est_offset[0] - prior[0], est_offset[1] - prior[1])
    extra.update(dtheta_from_prior=dtheta, dT_from_prior=dT, prior_baseline=baseline)
    slack = params.bound_slack
    if dtheta > slack * bounds["dtheta_max"] or dT > slack * bounds["dT_max"]:
        return failed(
            f"estimate contradicts the prior: dtheta {math.degrees(dtheta):.2f} deg, dT {dT:.3f} m "
            f"beyond {slack} x the bounds ({math.degrees(bounds['dtheta_max']):.2f} deg, "
            f"{bounds['dT_max']:.3f} m)"
        )
    if not mount.exact:
        dz, tilt, reason = mount_check(T, up_floor, up_left, mount, slack)
        extra.update(dz_from_left=dz, tilt_from_left=tilt)
        if reason:
            return failed(reason)
    return CalibResult("ok", None, T, (pl, pr), matches, inl, n_cand, extra, (dl, dr))


def mount_check(
    T: np.ndarray, up_floor: np.ndarray, up_left: np.ndarray, mount: pose.Mount, slack: float
) -> tuple[float, float, str | None]:
    """Whether an estimate fits the mounts: the right camera's height over the left and tilt.

    Each camera is within ``mount.dz_max`` of the nominal height and ``mount.tilt_max``
    of the nominal attitude, so at the same confidence their difference is within
    ``sqrt(2)`` times that; an estimate beyond ``slack`` times it is wrong (a wrong
    match set can pass the planar bounds with the right camera metres off the floor).

    Args:
        T: (4, 4) metric ``T_left_right``.
        up_floor: (3,) the floor's up in the left camera (the fitted plane's).
        up_left: (3,) world up in the left camera at the nominal mount, the prior's; at
            the nominal mounts the right camera's up maps onto it.
        mount: the mounts' nominal values and bounds.
        slack: the multiple of the bounds allowed.

    Returns:
        (height of the right camera over the left along ``up_floor``, m; the angle
        between their ups, rad; the reason the estimate fails, or None).
    """
    dz = float(up_floor @ T[:3, 3])
    tilt = math.acos(min(1.0, float((T[:3, :3] @ up_left) @ up_left)))
    dz_bound, tilt_bound = (slack * math.sqrt(2.0) * b for b in (mount.dz_max, mount.tilt_max))
    if abs(dz) <= dz_bound and tilt <= tilt_bound:
        return dz, tilt, None
    return (
        dz,
        tilt,
        f"estimate contradicts the mounts: the right camera {1000 * dz:+.1f} mm above the "
        f"left and tilted {math.degrees(tilt):.2f} deg from it, beyond {slack} x sqrt(2) x "
        f"each camera's bounds ({1000 * dz_bound:.1f} mm, {math.degrees(tilt_bound):.2f} deg)",
    )


def _floor_plane(grey_left, grey_right, K, unit, up_nominal, mount, scale_range):
    """The floor's up direction in the left camera, and its record for calib.json.

    Exact mounts: the nominal one. Otherwise `pose.floor_from_sweep`; where it cannot
    find the floor, the nominal one, with the reason. The floor lies the nominal
    ``height_m`` below the left camera in the calibrated pose's metres (the floor sweep
    sets the scale by it).
    """
    nominal = {"source": "mount", "up_left": up_nominal, "height_m": mount.height}
    if mount.exact:
        return up_nominal, {**nominal, "reason": None}
    fit = pose.floor_from_sweep(
        grey_left, grey_right, K, unit, up_nominal, mount.height, scale_range, mount.tilt_max
    )
    if fit["up"] is None:
        return up_nominal, {**nominal, "patches": fit["patches"], "reason": fit["reason"]}
    tilt = math.degrees(math.acos(min(1.0, float(fit["up"] @ up_nominal))))
    return fit["up"], {
        **nominal,
        "source": "floor patches",
        "up_left": fit["up"],
        "patches": fit["patches"],
        "tilt_from_nominal_deg": tilt,
        "reason": None,
    }
