"""Map-to-map registration of two pair clouds with Open3D ICP (paper §7).

Point-to-plane ICP with a Tukey kernel, from the current pose estimates, in
three rounds of shrinking correspondence distance. A result becomes a pose-graph
factor only when enough of the source found a partner (fitness) and the
partners agree (inlier RMSE).

Its information matrix is the point-to-plane one, ``sum J^T J / rmse^2`` with
``J = [(p x n)^T, n^T]`` over the last round's correspondences (target point
``p``, target normal ``n``), moved into GTSAM's right-perturbation convention.
Open3D's ``get_information_matrix_from_point_clouds`` is the point-to-point
form, isotropic in translation whatever the geometry: two clouds of one flat
wall would claim millimetres along the wall, where ICP can slide freely. The
sum is also scaled down to ``effective_points`` independent constraints:
neighbouring points of a dense cloud share their stereo errors.
"""

from __future__ import annotations

import gtsam
import numpy as np
import open3d as o3d

from pipeline import conventions as cv
from pipeline.io import read_open3d_cloud

ROUNDS = (1.0, 0.5, 0.25)  #: correspondence distance of each ICP round, share of the first
#: an information eigenvalue below this share of the largest marks an unconstrained direction
DEGENERACY_RATIO = 0.01
#: the information left along an unconstrained direction, share of the largest eigenvalue
UNCONSTRAINED = 1e-8
#: fewer constrained directions than this and the result is not worth a factor
MIN_CONSTRAINED_DOF = 3


def load_cloud(path, voxel: float, scale: float = 1.0):
    """A pair cloud (its own left camera frame, times ``scale``) downsampled to ``voxel``."""
    pcd = read_open3d_cloud(path)
    pcd.scale(scale, center=np.zeros(3))
    pcd = pcd.voxel_down_sample(voxel)
    if len(pcd.points) > 20:  # stray wrong-depth points make overlap where there is none
        pcd, _ = pcd.remove_statistical_outlier(nb_neighbors=20, std_ratio=2.0)
    if len(pcd.points) >= 3 and not pcd.has_normals():
        pcd.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=3 * voxel, max_nn=30))
    return pcd


def overlap(source, target, T_target_source: np.ndarray, distance: float) -> float:
    """Share of ``source`` within ``distance`` of ``target`` when moved by ``T_target_source``."""
    if len(source.points) == 0 or len(target.points) == 0:
        return 0.0
    moved = o3d.geometry.PointCloud(source)
    moved.transform(T_target_source)
    d = np.asarray(moved.compute_point_cloud_distance(target))
    return float(np.mean(d < distance))


def to_right_perturbation(info_left: np.ndarray, T: np.ndarray) -> np.ndarray:
    """Information of ``T`` perturbed on the left (Open3D) as one perturbed on the right (GTSAM).

    Open3D linearises ``exp(xi) T``; GTSAM's between factor ``T exp(xi')``, so
    ``xi = Ad_T xi'`` and the information becomes ``Ad_T^T I Ad_T``.
    """
    Ad = gtsam.Pose3(T).AdjointMap()
    return Ad.T @ info_left @ Ad


def point_to_plane_information(source, target, T, correspondences) -> np.ndarray:
    """``sum J^T J`` of the point-to-plane residuals, left perturbation (Open3D's order)."""
    pairs = np.asarray(correspondences)
    if len(pairs) == 0:
        return np.zeros((6, 6))
    src = np.asarray(source.points)[pairs[:, 0]] @ T[:3, :3].T + T[:3, 3]
    n = np.asarray(target.normals)[pairs[:, 1]]
    J = np.c_[np.cross(src, n), n]
    return J.T @ J


def register(source, target, T_init: np.ndarray, max_distance: float, params) -> dict:
    """ICP of ``source`` onto ``target`` from ``T_init`` (``T_target_source``).

    Returns:
        dict with ``ok``, ``T`` (4x4), ``fitness``, ``rmse_m``, ``correspondences``,
        ``cov`` (6x6, GTSAM convention, only when ok) and ``reason`` (when not).
    """
    reg = o3d.pipelines.registration
    T = np.asarray(T_init, float)
    res = None
    for share in ROUNDS:
        d = max_distance * share
        method = reg.TransformationEstimationPointToPlane(reg.TukeyLoss(k=d))
        res = reg.registration_icp(
            source, target, d, T, method, reg.ICPConvergenceCriteria(max_iteration=50)
        )
        T = np.asarray(res.transformation)
    out = {
        "T": T,
        "fitness": float(res.fitness),
        "rmse_m": float(res.inlier_rmse),
        "correspondences": int(len(res.correspondence_set)),
    }
    # information first: it says which directions the overlap actually pins down
    info = point_to_plane_information(source, target, T, res.correspondence_set)
    n = max(out["correspondences"], 1)
    sigma2 = max(res.inlier_rmse, 1e-3) ** 2
    info = to_right_perturbation(info, T) * (params.icp_effective_points / n) / sigma2
    info = 0.5 * (info + info.T)
    # eigen-directions in common units: rotation times the cloud's size is a displacement
    size = max(float(np.sqrt(np.mean(np.sum(np.asarray(source.points) ** 2, axis=1)))), 1e-3)
    S = np.diag([1 / size] * 3 + [1.0] * 3)
    lam, vec = np.linalg.eigh(S @ info @ S)
    if lam.max() <= 0:
        out.update(ok=False, reason="no correspondences")
        return out
    strong = lam >= DEGENERACY_RATIO * lam.max()
    out["constrained_dof"] = int(strong.sum())
    # Degeneracy-aware update (Zhang et al., ICRA 2016): along directions the geometry does
    # not constrain (a corridor's length, a flat wall's plane) ICP slides on noise; keep the
    # initial estimate there and let the factor say nothing about them.
    xi = gtsam.Pose3.Logmap(gtsam.Pose3(cv.invert_pose(np.asarray(T_init)) @ T))
    keep = vec[:, strong] @ vec[:, strong].T  # projector, in the scaled coordinates
    Si = np.linalg.inv(S)
    T = np.asarray(T_init) @ gtsam.Pose3.Expmap(S @ keep @ Si @ xi).matrix()
    out["T"] = T
    info = Si @ ((vec * np.where(strong, lam, UNCONSTRAINED * lam.max())) @ vec.T) @ Si
    delta = cv.invert_pose(np.asarray(T_init)) @ T
    src = np.asarray(source.points)
    shift = np.linalg.norm(src @ (delta[:3, :3] - np.eye(3)).T + delta[:3, 3], axis=1)
    out["moved_m"] = float(np.percentile(shift, 95)) if len(shift) else 0.0
    out["turned_deg"] = cv.rotation_angle_deg(delta)
    if res.fitness < params.icp_min_fitness:
        out.update(ok=False, reason=f"fitness {res.fitness:.2f} < {params.icp_min_fitness}")
        return out
    if res.inlier_rmse > params.icp_max_rmse_m:
        out.update(
            ok=False, reason=f"inlier RMSE {res.inlier_rmse:.3f} m > {params.icp_max_rmse_m} m"
        )
        return out
    if out["moved_m"] > max_distance:
        # correspondences were only sought within max_distance: a result farther than that
        # left ICP's capture range and slid onto other surfaces
        out.update(ok=False, reason=f"moved the cloud {out['moved_m']:.2f} m > {max_distance} m")
        return out
    if out["constrained_dof"] < MIN_CONSTRAINED_DOF:
        out.update(
            ok=False,
            reason=f"degenerate overlap: {out['constrained_dof']} of 6 directions constrained",
        )
        return out
    out.update(ok=True, reason=None, cov=np.linalg.inv(info))
    return out
