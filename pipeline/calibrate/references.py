"""Reference calibrations the compare rule runs beside ours on the same pairs.

- ``opencv_sift``: OpenCV SIFT, Lowe's ratio test (brute force,
  `pipeline.vision.features.sift_matches`), essential matrix by RANSAC and
  ``recoverPose`` — the textbook two-view pipeline.
- ``pycolmap_sift``: the same SIFT matches through COLMAP's
  ``estimate_calibrated_two_view_geometry`` (LO-RANSAC on E, its own
  degeneracy checks and relative pose).

Neither knows the camera height, so both take the metric scale from the prior
baseline; neither is gated.
"""

from __future__ import annotations

import time

import cv2
import numpy as np

from pipeline import conventions as cv
from pipeline.calibrate.core import CalibResult
from pipeline.vision.features import sift_matches

#: COLMAP two-view configurations that come with a relative pose
POSED_CONFIGS = ("CALIBRATED", "PLANAR", "PLANAR_OR_PANORAMIC")


def _finish(T_rl, T_prior) -> np.ndarray:
    """``T_left_right`` from ``x_right = R x_left + t``, at the prior's baseline."""
    T = cv.invert_pose(T_rl)
    T[:3, 3] *= np.linalg.norm(T_prior[:3, 3]) / max(np.linalg.norm(T[:3, 3]), 1e-12)
    return T


def _two_view(estimate, grey_l, grey_r, K, T_prior, ratio, threshold_px, min_inliers, sift):
    """SIFT matches (given or computed), then ``estimate``: (T_rl or a reason, inliers)."""
    t0 = time.perf_counter()
    pl, pr, m = sift if sift is not None else sift_matches(grey_l, grey_r, ratio)
    extra = {"scale_source": "prior", "seconds_matching": time.perf_counter() - t0}
    n_cand = len(pl) * len(pr)
    if len(m) < min_inliers:
        inl = np.zeros(len(m), bool)
        return CalibResult(
            "failed", f"too few matches ({len(m)})", None, (pl, pr), m, inl, n_cand, extra
        )
    t0 = time.perf_counter()
    T_rl, inl = estimate(pl, pr, m, extra)
    extra["seconds_pose"] = time.perf_counter() - t0
    if isinstance(T_rl, str):
        return CalibResult("failed", T_rl, None, (pl, pr), m, inl, n_cand, extra)
    if inl.sum() < min_inliers:
        reason = f"too few inliers ({int(inl.sum())})"
        return CalibResult("failed", reason, None, (pl, pr), m, inl, n_cand, extra)
    return CalibResult("ok", None, _finish(T_rl, T_prior), (pl, pr), m, inl, n_cand, extra)


def opencv_sift(
    grey_l, grey_r, K, T_prior, ratio=0.8, threshold_px=1.0, min_inliers=30, sift=None
) -> CalibResult:
    """SIFT + ratio test + RANSAC essential matrix, scale from the prior baseline."""

    def estimate(pl, pr, m, extra):
        a, b = pl[m[:, 0]], pr[m[:, 1]]
        cv2.setRNGSeed(0)  # reproducible RANSAC
        try:
            E, mask = cv2.findEssentialMat(
                a, b, K, method=cv2.RANSAC, prob=0.999, threshold=threshold_px
            )
        except cv2.error:  # the five-point solver meets a degenerate sample
            E = None
        if E is None or E.shape != (3, 3):
            return "essential matrix estimation failed", np.zeros(len(m), bool)
        _, R_rl, t_rl, mask2 = cv2.recoverPose(E, a, b, K, mask=mask.copy())
        T_rl = np.eye(4)
        T_rl[:3, :3], T_rl[:3, 3] = R_rl, t_rl.ravel()
        return T_rl, (mask2.ravel() > 0) & (mask.ravel() > 0)

    return _two_view(estimate, grey_l, grey_r, K, T_prior, ratio, threshold_px, min_inliers, sift)


def pycolmap_sift(
    grey_l, grey_r, K, T_prior, ratio=0.8, threshold_px=1.0, min_inliers=30, sift=None
) -> CalibResult:
    """SIFT matches through pycolmap's calibrated two-view geometry, scale from the prior."""
    import pycolmap

    def estimate(pl, pr, m, extra):
        h, w = grey_l.shape
        # COLMAP puts pixel centres at +0.5; shift the points and the principal point alike.
        cam = pycolmap.Camera(
            model="PINHOLE",
            width=w,
            height=h,
            params=[K[0, 0], K[1, 1], K[0, 2] + 0.5, K[1, 2] + 0.5],
        )
        opts = pycolmap.TwoViewGeometryOptions()
        opts.compute_relative_pose = True
        opts.min_num_inliers = min_inliers
        opts.ransac.max_error = threshold_px
        opts.ransac.random_seed = 0  # COLMAP seeds from the clock by default (-1)
        opts.ransac.num_threads = 1
        geom = pycolmap.estimate_calibrated_two_view_geometry(
            cam, pl + 0.5, cam, pr + 0.5, m.astype(np.uint32), opts
        )
        pairs = np.asarray(geom.inlier_matches).reshape(-1, 2)
        index = {(int(a), int(b)): k for k, (a, b) in enumerate(m)}
        inl = np.zeros(len(m), bool)
        inl[[index[(int(a), int(b))] for a, b in pairs]] = True
        names = {int(v): k for k, v in pycolmap.TwoViewGeometryConfiguration.__members__.items()}
        config = names.get(int(geom.config), str(geom.config))
        extra["colmap_config"] = config
        if config not in POSED_CONFIGS:
            return f"two-view geometry {config} with {len(pairs)} inliers", inl
        T_rl = np.eye(4)
        T_rl[:3, :4] = np.asarray(geom.cam2_from_cam1.matrix())  # x_right = R x_left + t
        return T_rl, inl

    return _two_view(estimate, grey_l, grey_r, K, T_prior, ratio, threshold_px, min_inliers, sift)
