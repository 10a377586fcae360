"""The pose graph (paper §7): factors with their noise, robust optimisation, g2o files.

Poses are 4x4 ``T_world_cam`` (OpenCV camera frame, docs/DESIGN.md). A between
factor's measurement is ``T_i_j = T_world_i^-1 T_world_j``, and every
covariance is in GTSAM's Pose3 tangent order ``(rotation, translation)``,
perturbing on the right (in frame ``j``), the convention of
``gtsam.BetweenFactorPose3`` and ``gtsam.PriorFactorPose3``.

An attitude factor holds a camera's tilt to the floor its pair saw: ``up`` is the
world's up measured in the camera frame, its covariance (2, 2) that of the
direction's error (``gtsam.AttitudeFactorPose3``). A height factor holds a camera's
height over the floor, ``z`` (world z, the floor at 0), its covariance (1, 1): a robot
drives on the floor, so its camera's height does not drift as its dead reckoning does
(``gtsam.PoseTranslationPrior3D``, the position's error in the world frame, with x and
y free).

Start priors, odometry and heights are *known inliers*; pair, attitude and map-to-map
factors can be wrong (a bad calibration, ICP sliding along a corridor, a box's top
taken for the floor), so they go through GTSAM's graduated non-convexity
(truncated least squares) or a Huber kernel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import gtsam
import numpy as np
from scipy.special import gammaincinv

from pipeline.io import InputError

#: kinds of factor that are trusted (not robustified)
KNOWN_INLIER_KINDS = ("prior", "odometry", "height")
WORLD_UP = gtsam.Unit3(np.array([0.0, 0.0, 1.0]))
#: std of a height factor's x and y, m: free (a building is not a million metres across)
FREE_SIGMA = 1e6


@dataclass
class Factor:
    """One factor: a prior on ``i`` (``j`` None) or a between factor ``i -> j``."""

    kind: str  #: prior | odometry | pair | icp | attitude | height
    i: int
    j: int | None
    T: np.ndarray | None  #: 4x4 measurement (None for an attitude or height factor)
    #: 6x6 covariance, (rotation, translation), right perturbation; 2x2 of ``up``; 1x1 of ``z``
    cov: np.ndarray
    info: dict = field(default_factory=dict)  #: what the report shows about it
    up: np.ndarray | None = None  #: an attitude factor's world up in the camera frame
    z: float | None = None  #: a height factor's camera height over the floor, m

    @property
    def dim(self) -> int:
        """Dimension of the factor's error."""
        return {"attitude": 2, "height": 1}.get(self.kind, 6)


@dataclass
class PoseGraph:
    """Factors and the initial estimate of every key."""

    factors: list[Factor] = field(default_factory=list)
    initial: dict[int, np.ndarray] = field(default_factory=dict)

    def add(self, factor: Factor) -> None:
        """Append a factor after checking its covariance."""
        cov = np.asarray(factor.cov, float)
        if cov.shape != (factor.dim, factor.dim) or not np.all(np.isfinite(cov)):
            raise ValueError(f"{factor.kind} factor {factor.i}->{factor.j}: bad covariance")
        factor.cov = 0.5 * (cov + cov.T)
        self.factors.append(factor)

    def gtsam_graph(self, robust: str = "none", huber_k: float = 1.345):
        """The ``gtsam.NonlinearFactorGraph``; ``robust`` = huber wraps the untrusted factors."""
        graph = gtsam.NonlinearFactorGraph()
        for f in self.factors:
            noise = gtsam.noiseModel.Gaussian.Covariance(f.cov)
            if robust == "huber" and f.kind not in KNOWN_INLIER_KINDS:
                noise = gtsam.noiseModel.Robust.Create(
                    gtsam.noiseModel.mEstimator.Huber.Create(huber_k), noise
                )
            if f.kind == "attitude":
                graph.add(gtsam.AttitudeFactorPose3(f.i, WORLD_UP, noise, gtsam.Unit3(f.up)))
            elif f.kind == "height":
                sigmas = np.array([FREE_SIGMA, FREE_SIGMA, math.sqrt(f.cov[0, 0])])
                noise = gtsam.noiseModel.Diagonal.Sigmas(sigmas)
                graph.add(gtsam.PoseTranslationPrior3D(f.i, gtsam.Point3(0.0, 0.0, f.z), noise))
            elif f.j is None:
                graph.add(gtsam.PriorFactorPose3(f.i, gtsam.Pose3(f.T), noise))
            else:
                graph.add(gtsam.BetweenFactorPose3(f.i, f.j, gtsam.Pose3(f.T), noise))
        return graph

    def values(self, poses: dict[int, np.ndarray] | None = None) -> gtsam.Values:
        """``gtsam.Values`` of ``poses`` (default: the initial estimate)."""
        v = gtsam.Values()
        for k, T in (poses if poses is not None else self.initial).items():
            v.insert(k, gtsam.Pose3(T))
        return v

    def known_inliers(self) -> list[int]:
        """Indices of the trusted factors."""
        return [n for n, f in enumerate(self.factors) if f.kind in KNOWN_INLIER_KINDS]


def whitened_errors(graph: PoseGraph, poses: dict[int, np.ndarray]) -> np.ndarray:
    """Per factor, the Mahalanobis norm of its error at ``poses``."""
    out = []
    for f in graph.factors:
        Ti = gtsam.Pose3(poses[f.i])
        if f.kind == "attitude":
            # the tangent error of the predicted up against the world's (AttitudeFactor's)
            e = WORLD_UP.errorVector(gtsam.Unit3(poses[f.i][:3, :3] @ f.up))
        elif f.kind == "height":
            e = np.array([poses[f.i][2, 3] - f.z])
        elif f.j is None:
            e = gtsam.Pose3.Logmap(gtsam.Pose3(f.T).between(Ti))
        else:
            Tij = Ti.between(gtsam.Pose3(poses[f.j]))
            e = gtsam.Pose3.Logmap(gtsam.Pose3(f.T).between(Tij))
        out.append(math.sqrt(float(e @ np.linalg.solve(f.cov, e))))
    return np.array(out)


def _lm_params() -> gtsam.LevenbergMarquardtParams:
    p = gtsam.LevenbergMarquardtParams()
    p.setMaxIterations(100)
    p.setRelativeErrorTol(1e-7)
    p.setAbsoluteErrorTol(1e-9)
    return p


def optimise_values(graph, initial, robust, known_inliers, huber_k=1.345, inlier_p=0.99):
    """Optimise a GTSAM graph: GNC (TLS) over the untrusted factors, or LM.

    ``graph`` is Gaussian for ``gnc`` and ``none``, already Huber-wrapped for ``huber``.

    Returns:
        (result ``gtsam.Values``, per-factor GNC weights or None).
    """
    if robust == "gnc" and graph.size() > len(known_inliers):
        params = gtsam.GncLMParams(_lm_params())
        params.setKnownInliers(known_inliers)
        opt = gtsam.GncLMOptimizer(graph, initial, params)
        opt.setInlierCostThresholdsAtProbability(inlier_p)
        result = opt.optimize()
        return result, np.asarray(opt.getWeights(), float)
    result = gtsam.LevenbergMarquardtOptimizer(graph, initial, _lm_params()).optimize()
    return result, None


def optimise(graph: PoseGraph, robust: str, huber_k: float, inlier_p: float):
    """Robust optimisation of the pose graph.

    Returns:
        (optimised poses ``{key: 4x4}``, summary dict: graph errors before and after,
        factors per kind, and the outliers: the factors GNC dropped, or without GNC those
        whose whitened error ends beyond the ``inlier_p`` chi-square quantile).
    """
    gaussian = graph.gtsam_graph("none")
    initial = graph.values()
    working = graph.gtsam_graph(robust, huber_k) if robust == "huber" else gaussian
    result, weights = optimise_values(
        working, initial, robust, graph.known_inliers(), huber_k, inlier_p
    )
    poses = {k: result.atPose3(k).matrix() for k in graph.initial}
    errors = whitened_errors(graph, poses)
    kinds = sorted({f.kind for f in graph.factors})
    # GNC says which factors it dropped; without it, those beyond the inlier quantile
    rejected = []
    for n, f in enumerate(graph.factors):
        # the chi-square quantile (scipy.stats takes 0.8 s to import, on the mission's serial tail)
        limit = math.sqrt(2.0 * gammaincinv(0.5 * f.dim, inlier_p))
        out = weights[n] < 0.5 if weights is not None else errors[n] > limit
        if f.kind not in KNOWN_INLIER_KINDS and out:
            rejected.append(
                {"kind": f.kind, "i": f.i, "j": f.j, "whitened_error": float(errors[n]), **f.info}
            )
    summary = {
        "robust": robust,
        "error_before": float(gaussian.error(initial)),
        "error_after": float(gaussian.error(result)),
        "factors": {k: sum(f.kind == k for f in graph.factors) for k in kinds},
        "variables": len(graph.initial),
        "outliers": rejected,
        "gnc_weights": weights.tolist() if weights is not None else None,
    }
    return poses, summary


# ------------------------------------------------------------------ g2o files

G2O_TAGS = {  # tag: number of fields after the tag
    "VERTEX_SE2": 4,
    "EDGE_SE2": 11,
    "VERTEX_SE3:QUAT": 8,
    "EDGE_SE3:QUAT": 30,
}


def check_g2o(path: str | Path) -> bool:
    """Validate a g2o pose graph; returns whether it is 3-D.

    Raises:
        InputError: missing file, unknown or malformed line, 2-D and 3-D mixed,
            no vertex, or an edge to an unknown vertex.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: file not found")
    dims, vertices, edges = set(), set(), []
    for n, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
        words = line.split()
        if not words or words[0].startswith("#"):
            continue
        tag = words[0]
        if tag == "FIX":
            continue
        if tag not in G2O_TAGS:
            raise InputError(
                f"{path}:{n}: unknown record {tag!r}; expected one of {', '.join(G2O_TAGS)}"
            )
        if len(words) - 1 != G2O_TAGS[tag]:
            raise InputError(
                f"{path}:{n}: {tag} needs {G2O_TAGS[tag]} fields, got {len(words) - 1}"
            )
        try:
            ids = [int(w) for w in words[1 : 2 if tag.startswith("VERTEX") else 3]]
            values = [float(w) for w in words[1:]]
        except ValueError as exc:
            raise InputError(f"{path}:{n}: {tag}: not a number: {exc}") from exc
        if not np.all(np.isfinite(values)):
            raise InputError(f"{path}:{n}: {tag}: non-finite value")
        dims.add("3" if tag.endswith("QUAT") else "2")
        if tag.startswith("VERTEX"):
            vertices.add(ids[0])
        else:
            edges.append((n, *ids))
    if not vertices:
        raise InputError(f"{path}: no VERTEX_SE2 or VERTEX_SE3:QUAT records")
    if len(dims) > 1:
        raise InputError(f"{path}: mixes 2-D (SE2) and 3-D (SE3:QUAT) records")
    for n, i, j in edges:
        if i not in vertices or j not in vertices:
            raise InputError(f"{path}:{n}: edge {i} -> {j} names a vertex that is not defined")
    return dims == {"3"}


def optimise_g2o(in_path: str | Path, out_path: str | Path, robust: str, huber_k, inlier_p):
    """Robustly optimise any g2o pose graph; writes ``out_path`` (g2o) and returns a summary.

    The first vertex is held by a prior (the gauge). Edges between consecutive
    vertex ids are taken as odometry (trusted); all others (loop closures) are
    robustified, as in ``optimise``.
    """
    is3d = check_g2o(in_path)
    graph, initial = gtsam.readG2o(str(in_path), is3d)
    keys = sorted(initial.keys())
    first = keys[0]
    odometry = []
    robust_graph = gtsam.NonlinearFactorGraph()
    for n in range(graph.size()):
        f = graph.at(n)
        ks = f.keys()
        if len(ks) == 2 and abs(int(ks[0]) - int(ks[1])) == 1:
            odometry.append(n)
        if robust == "huber" and n not in odometry:
            noise = gtsam.noiseModel.Robust.Create(
                gtsam.noiseModel.mEstimator.Huber.Create(huber_k), f.noiseModel()
            )
            f = f.__class__(ks[0], ks[1], f.measured(), noise)
        robust_graph.add(f)
    if is3d:
        prior = gtsam.PriorFactorPose3(
            first, initial.atPose3(first), gtsam.noiseModel.Isotropic.Sigma(6, 1e-6)
        )
    else:
        prior = gtsam.PriorFactorPose2(
            first, initial.atPose2(first), gtsam.noiseModel.Isotropic.Sigma(3, 1e-6)
        )
    gaussian = gtsam.NonlinearFactorGraph(graph)
    gaussian.add(prior)
    robust_graph.add(prior)
    trusted = [*odometry, robust_graph.size() - 1]
    working = robust_graph if robust == "huber" else gaussian
    result, weights = optimise_values(working, initial, robust, trusted, huber_k, inlier_p)
    out_path = Path(out_path)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    tmp = out_path.with_name(f".{out_path.name}.tmp")
    gtsam.writeG2o(graph, result, str(tmp))
    tmp.replace(out_path)
    rejected = [] if weights is None else [int(n) for n in np.flatnonzero(weights < 0.5)]
    return {
        "dimension": 3 if is3d else 2,
        "vertices": len(keys),
        "edges": int(graph.size()),
        "odometry_edges": len(odometry),
        "error_before": float(gaussian.error(initial)),
        "error_after": float(gaussian.error(result)),
        "rejected_edges": rejected,
    }
