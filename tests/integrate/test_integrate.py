"""Pose-graph integration: noise models, robust optimisation, ICP factors, g2o files."""

import itertools
import math

import gtsam
import numpy as np
import open3d as o3d
import pytest

from pipeline import cli
from pipeline import config as config_mod
from pipeline import conventions as cv
from pipeline.calibrate import pose
from pipeline.evaluate.integrate import ate, rigid_align
from pipeline.integrate import mount, odometry_covariance, planar_covariance
from pipeline.integrate.graph import Factor, PoseGraph, check_g2o, optimise
from pipeline.integrate.registration import register, to_right_perturbation
from pipeline.io import InputError
from pipeline.plan.odometry import OdometryNoise, dead_reckon

from ..conftest import REPO

CFG = config_mod.from_dict({"run": "t"})
M = mount(CFG)
ODO = CFG.plan.odometry


def _cam(x, y, yaw):
    return cv.robot_to_camera_pose(x, y, yaw, CFG.camera.mount_height, CFG.camera.pitch)


@pytest.mark.parametrize("length, turn", [(3.0, math.pi / 2), (8.0, 0.3), (1.0, math.pi)])
def test_odometry_covariance_matches_the_dead_reckoning_it_models(length, turn):
    # the plan's own dead reckoning: turn in place, then one straight
    noise = OdometryNoise(
        ODO.trans_std, math.radians(ODO.yaw_std_per_m_deg), math.radians(ODO.yaw_std_per_rad_deg)
    )
    end_xy = np.array([length * math.cos(turn), length * math.sin(turn)])
    (leg,) = dead_reckon(
        (0.0, 0.0, 0.0),
        [(np.array([[0.0, 0.0], end_xy]), turn)],
        noise,
        np.random.default_rng(0),
        20000,
    )
    end = leg.ends
    cov = odometry_covariance(length, turn, ODO, M, direction=turn)
    Ad = gtsam.Pose3(M).AdjointMap()  # back to the base frame
    base = Ad @ cov @ Ad.T
    assert math.sqrt(base[2, 2]) == pytest.approx(cv.wrap_angle(end[:, 2] - turn).std(), rel=0.05)
    seen = np.cov((end[:, :2] - end_xy).T)
    model = base[3:5, 3:5]
    for u in (
        np.array([math.cos(turn), math.sin(turn)]),
        np.array([-math.sin(turn), math.cos(turn)]),
    ):
        assert math.sqrt(u @ model @ u) == pytest.approx(math.sqrt(u @ seen @ u), rel=0.15)


def test_right_perturbation_information_is_the_same_quadratic_form():
    rng = np.random.default_rng(1)
    T = _cam(1.0, 2.0, 0.7)
    A = rng.normal(size=(6, 6))
    info_left = A @ A.T
    xi_r = 1e-3 * rng.normal(size=6)
    xi_l = gtsam.Pose3(T).AdjointMap() @ xi_r
    # exp(xi_l) T == T exp(xi_r)
    lhs = gtsam.Pose3.Expmap(xi_l).matrix() @ T
    rhs = T @ gtsam.Pose3.Expmap(xi_r).matrix()
    assert np.allclose(lhs, rhs, atol=1e-9)
    info_right = to_right_perturbation(info_left, T)
    assert xi_r @ info_right @ xi_r == pytest.approx(xi_l @ info_left @ xi_l, rel=1e-9)


STOPS = 16


def _two_robot_graph(rng, wrong_pair: bool = False, noise=(1.0, 0.1)):
    """Two robots driving side by side and paired at each stop; r1's odometry is 10x better.

    ``noise``: each robot's odometry noise over the default's.

    The pair factors carry r1's accuracy over to r0, so the optimum beats the odometry.
    """
    gt, graph = {}, PoseGraph()
    cov_start = np.diag([1e-6] * 6)
    for r, y0, scale in ((0, 0.0, noise[0]), (1, 1.0, noise[1])):
        poses = [(0.0, y0, 0.0)] + [
            (1.5 * (k + 1), y0 + 0.3 * math.sin(k), 0.1 * k) for k in range(STOPS)
        ]
        prev_key = None
        for k, p in enumerate(poses):
            key = 100 * r + k
            gt[key] = _cam(*p)
            if k:
                d = np.array(p) - np.array(poses[k - 1])
                ds = float(np.hypot(d[0], d[1]))
                # the robot's belief drifts: heading and distance errors
                yaw_err = rng.normal(0, scale * math.radians(0.5) * math.sqrt(ds))
                c, s = math.cos(yaw_err), math.sin(yaw_err)
                rel = cv.relative_pose(_cam(*poses[k - 1]), _cam(*p))
                base_rel = M @ rel @ np.linalg.inv(M)  # T_ci_cj = M^-1 T_bi_bj M
                R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
                noisy = base_rel.copy()
                noisy[:3, :3] = R @ base_rel[:3, :3]
                noisy[:2, 3] += rng.normal(0, scale * 0.02 * math.sqrt(ds), 2)
                meas = np.linalg.inv(M) @ noisy @ M
                belief_T = graph.initial[prev_key] @ meas
                graph.initial[key] = belief_T
                var_yaw = (scale * math.radians(0.5)) ** 2 * ds
                cov = planar_covariance(var_yaw, (scale * 0.02) ** 2 * ds + var_yaw * ds**2, M)
                graph.add(Factor("odometry", prev_key, key, meas, cov))
            else:
                graph.initial[key] = gt[key]
                graph.add(Factor("prior", key, None, gt[key], cov_start))
            prev_key = key
    for k in range(1, STOPS + 1):
        T = cv.relative_pose(gt[k], gt[100 + k])
        if wrong_pair and k == 5:
            T = T @ _cam(1.0, 0.8, math.radians(30)) @ np.linalg.inv(_cam(0, 0, 0))
        graph.add(Factor("pair", k, 100 + k, T, np.diag([1e-6] * 3 + [1e-4] * 3)))
    return graph, gt


def _ate(graph, poses, gt):
    keys = sorted(gt)
    return ate(np.array([poses[k][:3, 3] for k in keys]), np.array([gt[k][:3, 3] for k in keys]))[
        "rmse_m"
    ]


@pytest.mark.parametrize("robust", ["gnc", "huber"])
def test_a_wrong_pair_factor_does_not_bend_the_map(robust):
    clean, gt = _two_robot_graph(np.random.default_rng(2))
    bad, _ = _two_robot_graph(np.random.default_rng(2), wrong_pair=True)
    odometry = _ate(clean, clean.initial, gt)
    p_clean, s_clean = optimise(clean, robust, 1.345, 0.99)
    p_bad, s_bad = optimise(bad, robust, 1.345, 0.99)
    p_plain, _ = optimise(bad, "none", 1.345, 0.99)
    a_clean, a_bad, a_plain = (_ate(clean, p, gt) for p in (p_clean, p_bad, p_plain))
    assert a_clean < 0.5 * odometry
    assert s_clean["error_after"] < s_clean["error_before"]
    assert a_plain > 2.0 * a_clean  # plain least squares bends
    if robust == "gnc":  # the default: within 10 % of the clean run, the factor named
        assert a_bad <= 1.1 * a_clean
        assert [o["j"] for o in s_bad["outliers"]] == [105]
    else:  # Huber bounds the wrong factor's pull without removing it
        assert a_bad < 0.5 * a_plain


def _room_corner(rng, n=6000):
    """Points on two walls and a ceiling patch of a room corner (camera frame), with normals."""
    k = n // 3
    wall_a = np.c_[rng.uniform(-2, 2, k), rng.uniform(-1, 1.4, k), np.full(k, 4.0)]
    wall_b = np.c_[np.full(k, 2.0), rng.uniform(-1, 1.4, k), rng.uniform(1, 4, k)]
    ceil = np.c_[rng.uniform(-2, 2, k), np.full(k, -1.0), rng.uniform(1, 4, k)]
    normals = np.r_[
        np.tile([0, 0, -1.0], (k, 1)), np.tile([-1.0, 0, 0], (k, 1)), np.tile([0, 1.0, 0], (k, 1))
    ]
    return np.r_[wall_a, wall_b, ceil], normals


def _cloud(pts, normals):
    c = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts))
    c.normals = o3d.utility.Vector3dVector(normals)
    return c


def test_icp_recovers_a_known_motion_between_two_scans_of_a_corner():
    rng = np.random.default_rng(3)
    pts_t, n_t = _room_corner(rng)
    pts_s, n_s = _room_corner(rng)
    T_true = _cam(0.3, -0.2, 0.2) @ np.linalg.inv(_cam(0, 0, 0))  # some rigid motion
    # the source is the same surfaces seen from the moved frame: x_t = T_true x_s
    inv = np.linalg.inv(T_true)
    src = _cloud(pts_s @ inv[:3, :3].T + inv[:3, 3], n_s @ inv[:3, :3].T)
    src.points = o3d.utility.Vector3dVector(
        np.asarray(src.points) + rng.normal(0, 0.003, (len(pts_s), 3))
    )
    tgt = _cloud(pts_t, n_t)
    T_init = T_true @ gtsam.Pose3.Expmap(np.r_[0.004, -0.003, 0.005, 0.03, -0.02, 0.02]).matrix()
    res = register(src, tgt, T_init, 0.1, CFG.integrate)
    assert res["ok"], res["reason"]
    d = np.linalg.inv(T_true) @ res["T"]
    assert np.linalg.norm(d[:3, 3]) < 0.005
    assert math.degrees(math.acos(np.clip((np.trace(d[:3, :3]) - 1) / 2, -1, 1))) < 0.1
    assert res["constrained_dof"] == 6


def test_icp_on_one_flat_wall_claims_nothing_along_it():
    rng = np.random.default_rng(4)
    k = 3000
    wall = np.c_[rng.uniform(-2, 2, k), rng.uniform(-1, 1, k), np.full(k, 4.0)]
    normals = np.tile([0, 0, -1.0], (k, 1))
    src = _cloud(wall + rng.normal(0, 0.003, wall.shape), normals)
    tgt = _cloud(np.c_[rng.uniform(-2, 2, k), rng.uniform(-1, 1, k), np.full(k, 4.0)], normals)
    res = register(src, tgt, np.eye(4), 0.1, CFG.integrate)
    assert res["constrained_dof"] == 3  # depth and the two tilts
    assert res["ok"], res["reason"]
    sigma = np.sqrt(np.diag(res["cov"]))
    assert sigma[3] > 1.0 and sigma[4] > 1.0  # along the wall: unconstrained
    assert sigma[5] < 0.01  # across it: pinned


def test_rigid_alignment_undoes_a_rigid_motion():
    rng = np.random.default_rng(5)
    gt = rng.uniform(-5, 5, (20, 3))
    T = _cam(1.0, -2.0, 0.4)
    est = gt @ T[:3, :3].T + T[:3, 3]
    R, t = rigid_align(est, gt)
    assert np.allclose(est @ R.T + t, gt, atol=1e-9)
    assert ate(est, gt)["aligned_rmse_m"] < 1e-9 and ate(est, gt)["rmse_m"] > 1.0


def _write_square_g2o(path, wrong_loop=False):
    """A 2-D square of 8 poses, noisy odometry, true loop closures (and optionally a wrong one)."""
    rng = np.random.default_rng(6)
    truth = [
        (0, 0, 0),
        (1, 0, 0),
        (2, 0, math.pi / 2),
        (2, 1, math.pi / 2),
        (2, 2, math.pi),
        (1, 2, math.pi),
        (0, 2, -math.pi / 2),
        (0, 1, -math.pi / 2),
    ]
    P = [gtsam.Pose2(*p) for p in truth]
    lines, est = [], gtsam.Pose2(*truth[0])
    info = "100 0 0 100 0 400"
    odo = []
    for i in range(len(P) - 1):
        rel = P[i].between(P[i + 1])
        noisy = gtsam.Pose2(
            rel.x() + rng.normal(0, 0.05),
            rel.y() + rng.normal(0, 0.05),
            rel.theta() + rng.normal(0, 0.05),
        )
        odo.append((i, i + 1, noisy))
    poses = [est]
    for _, _, m in odo:
        poses.append(poses[-1].compose(m))
    for i, p in enumerate(poses):
        lines.append(f"VERTEX_SE2 {i} {p.x()} {p.y()} {p.theta()}")
    for i, j, m in odo:
        lines.append(f"EDGE_SE2 {i} {j} {m.x()} {m.y()} {m.theta()} {info}")
    for i, j in ((7, 0), (6, 1), (5, 2)):
        m = P[i].between(P[j])
        lines.append(f"EDGE_SE2 {i} {j} {m.x()} {m.y()} {m.theta()} {info}")
    if wrong_loop:
        lines.append(f"EDGE_SE2 4 0 0.5 0.5 1.0 {info}")
    path.write_text("\n".join(lines) + "\n")
    return truth


def _optimise_file(tmp_path, name, wrong_loop):
    truth = _write_square_g2o(tmp_path / f"{name}.g2o", wrong_loop)
    out = tmp_path / f"{name}_out.g2o"
    assert cli.main(["integrate", "--g2o", str(tmp_path / f"{name}.g2o"), "--out", str(out)]) == 0
    graph, values = gtsam.readG2o(str(out), False)
    _, before = gtsam.readG2o(str(tmp_path / f"{name}.g2o"), False)

    def err(v):
        return math.sqrt(
            np.mean(
                [
                    (v.atPose2(i).x() - x) ** 2 + (v.atPose2(i).y() - y) ** 2
                    for i, (x, y, _) in enumerate(truth)
                ]
            )
        )

    return graph, values, err(before), err(values)


def test_g2o_round_trip_optimises_a_2d_graph_and_rejects_a_wrong_loop(tmp_path):
    graph, values, before, clean = _optimise_file(tmp_path, "clean", False)
    assert values.size() == 8 and graph.size() == 7 + 3  # every vertex and edge written back
    assert clean < 0.6 * before
    graph, values, _, wrong = _optimise_file(tmp_path, "wrong", True)
    assert graph.size() == 7 + 3 + 1
    assert wrong <= 1.1 * clean


def test_g2o_round_trip_keeps_a_3d_graph(tmp_path):
    graph, values = gtsam.NonlinearFactorGraph(), gtsam.Values()
    noise = gtsam.noiseModel.Diagonal.Sigmas(np.array([0.01] * 3 + [0.05] * 3))
    for i in range(5):
        values.insert(i, gtsam.Pose3(_cam(0.5 * i, 0.1 * i, 0.2 * i)))
        if i:
            graph.add(
                gtsam.BetweenFactorPose3(
                    i - 1,
                    i,
                    gtsam.Pose3(
                        cv.relative_pose(
                            _cam(0.5 * (i - 1), 0.1 * (i - 1), 0.2 * (i - 1)),
                            _cam(0.5 * i, 0.1 * i, 0.2 * i),
                        )
                    ),
                    noise,
                )
            )
    gtsam.writeG2o(graph, values, str(tmp_path / "in.g2o"))
    assert check_g2o(tmp_path / "in.g2o") is True
    assert (
        cli.main(
            ["integrate", "--g2o", str(tmp_path / "in.g2o"), "--out", str(tmp_path / "out.g2o")]
        )
        == 0
    )
    g2, v2 = gtsam.readG2o(str(tmp_path / "out.g2o"), True)
    assert v2.size() == 5 and g2.size() == 4
    for i in range(5):
        assert np.allclose(v2.atPose3(i).matrix(), values.atPose3(i).matrix(), atol=1e-5)


@pytest.mark.parametrize(
    "text, words",
    [
        ("VERTEX_SE2 0 0 0\n", "needs 4 fields"),
        ("VERTEX_SE2 0 0 0 x\n", "not a number"),
        ("POINT 0 1 2\n", "unknown record"),
        ("VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n", "not defined"),
        ("# only a comment\n", "no VERTEX"),
        ("VERTEX_SE2 0 0 0 0\nVERTEX_SE3:QUAT 1 0 0 0 0 0 0 1\n", "mixes"),
    ],
)
def test_a_g2o_file_that_does_not_parse_is_bad_input(tmp_path, capsys, text, words):
    (tmp_path / "bad.g2o").write_text(text)
    with pytest.raises(InputError, match=words):
        check_g2o(tmp_path / "bad.g2o")
    code = cli.main(
        ["integrate", "--g2o", str(tmp_path / "bad.g2o"), "--out", str(tmp_path / "out.g2o")]
    )
    assert code == cli.EXIT_BAD_INPUT
    assert "bad.g2o" in capsys.readouterr().err
    assert not (tmp_path / "out.g2o").exists()


def test_integrate_needs_config_or_g2o(capsys):
    assert cli.main(["integrate"]) == cli.EXIT_BAD_INPUT
    assert "--g2o" in capsys.readouterr().err


def _scene_points(rng, n=300):
    """Points 2-6 m in front of a camera at the origin, spread over its view."""
    z = rng.uniform(2, 6, n)
    x = rng.uniform(-0.5, 0.5, n) * z
    y = rng.uniform(-0.35, 0.35, n) * z
    return np.c_[x, y, z]


K_TEST = cv.intrinsics_from_fov(640, 480, math.radians(60))


def test_station_map_triangulates_metric_points_and_drops_off_epipolar_matches():
    from pipeline.integrate.visual import station_map
    from pipeline.vision.features import ViewFeatures

    rng = np.random.default_rng(7)
    X = _scene_points(rng)
    T_lr = pose.planar_relative_pose(0.0, -1.0, 0.1, 0.4, 0.0)  # right camera, 1 m aside
    ul, _ = cv.project_points(X, K_TEST, np.eye(4))
    ur, _ = cv.project_points(X, K_TEST, T_lr)
    ur[:20, 1] += 8.0  # 20 matches off their epipolar lines
    desc = rng.uniform(0, 1, (len(X), 128)).astype(np.float32)
    m = station_map(ViewFeatures(ul, desc), ViewFeatures(ur, desc), K_TEST, T_lr, 0.8)
    assert len(m.points) == len(X) - 20
    assert np.allclose(m.points, X[20:], atol=1e-6)


def test_pnp_factor_locates_a_camera_and_its_information_is_the_reprojection_one():
    from pipeline.integrate.graph import whitened_errors
    from pipeline.integrate.visual import StationMap, pnp_factor, pnp_information
    from pipeline.vision.features import ViewFeatures

    rng = np.random.default_rng(8)
    X = _scene_points(rng)
    T_ij = pose.planar_relative_pose(0.4, 0.3, 0.15, 0.4, 0.0)  # camera j in frame i
    uv, _ = cv.project_points(X, K_TEST, T_ij)
    uv += rng.normal(0, 0.3, uv.shape)
    desc = rng.uniform(0, 1, (len(X), 128)).astype(np.float32)
    res = pnp_factor(StationMap(X, desc), ViewFeatures(uv, desc), K_TEST, 0.8, 2.0, 20)
    assert res["ok"] and res["inliers"] >= 0.95 * len(X)
    d = np.linalg.inv(T_ij) @ res["T"]
    assert np.linalg.norm(d[:3, 3]) < 0.01
    # the truth sits within the stated uncertainty
    g = PoseGraph(initial={0: np.eye(4), 1: T_ij})
    g.add(Factor("visual", 0, 1, res["T"], res["cov"]))
    assert whitened_errors(g, g.initial)[0] < 6.0
    # the analytic Jacobian against finite differences of the reprojection
    Y = X @ np.linalg.inv(T_ij)[:3, :3].T + np.linalg.inv(T_ij)[:3, 3]

    def project(xi):
        T = T_ij @ gtsam.Pose3.Expmap(xi).matrix()
        return cv.project_points(X, K_TEST, T)[0].ravel()

    J = np.zeros((2 * len(X), 6))
    for k in range(6):
        e = np.zeros(6)
        e[k] = 1e-6
        J[:, k] = (project(e) - project(-e)) / 2e-6
    JtJ = J.T @ J
    assert np.allclose(pnp_information(Y, K_TEST, 1.0), JtJ, rtol=1e-4, atol=1e-7 * abs(JtJ).max())


def test_a_pnp_factor_on_a_map_scaled_off_true_covers_the_truth_with_the_map_scale_std():
    """A map 2 % too large (its pair's scale off) puts the camera 2 % too far: stated with
    the map's 2 % scale std the truth is inside the factor's uncertainty, without it far
    outside (the factors were 10-80 sigma off on corridor_102 before)."""
    from pipeline.integrate.graph import whitened_errors
    from pipeline.integrate.visual import StationMap, pnp_factor
    from pipeline.vision.features import ViewFeatures

    rng = np.random.default_rng(11)
    X = _scene_points(rng)
    T_ij = pose.planar_relative_pose(1.5, 0.8, 0.3, 0.4, 0.0)
    uv, _ = cv.project_points(X, K_TEST, T_ij)
    uv += rng.normal(0, 0.3, uv.shape)
    desc = rng.uniform(0, 1, (len(X), 128)).astype(np.float32)
    errors = {}
    for scale_sigma in (0.0, 0.02):
        wrong = StationMap(1.02 * X, desc, scale_sigma=scale_sigma)
        res = pnp_factor(wrong, ViewFeatures(uv, desc), K_TEST, 0.8, 2.0, 20)
        assert res["ok"]
        g = PoseGraph(initial={0: np.eye(4), 1: T_ij})
        g.add(Factor("visual", 0, 1, res["T"], res["cov"]))
        errors[scale_sigma] = whitened_errors(g, g.initial)[0]
    assert errors[0.02] < 3.0 < 20.0 < errors[0.0], errors


def test_station_map_points_carry_their_stereo_depth_std():
    from pipeline.integrate.visual import station_map
    from pipeline.vision.features import ViewFeatures

    rng = np.random.default_rng(12)
    X = _scene_points(rng)
    T_lr = pose.planar_relative_pose(0.0, -1.0, 0.0, 0.4, 0.0)
    ul, _ = cv.project_points(X, K_TEST, np.eye(4))
    ur, _ = cv.project_points(X, K_TEST, T_lr)
    desc = rng.uniform(0, 1, (len(X), 128)).astype(np.float32)
    m = station_map(ViewFeatures(ul, desc), ViewFeatures(ur, desc), K_TEST, T_lr, 0.8, 0.5)
    Z, r = m.points[:, 2], np.linalg.norm(m.points, axis=1)
    # sigma_Z = Z^2 sigma_d / (B f) along the depth, times |X| / Z along the ray
    assert np.allclose(m.ray_sigma, r * Z * 0.5 / (1.0 * K_TEST[0, 0]))


def test_gated_pnp_matches_a_repeated_texture_where_the_poses_predict_it():
    """Every map point's descriptor shows twice in the image (a poster in two rooms), the
    copy 200 px off: a ratio test over the whole image keeps no match; gated by a pose a
    few centimetres off, each point matches its own keypoint and PnP locates the camera."""
    from pipeline.integrate.visual import StationMap, gated_matches, pnp_factor
    from pipeline.vision.features import ViewFeatures

    rng = np.random.default_rng(10)
    X = _scene_points(rng)
    T_ij = pose.planar_relative_pose(0.4, 0.3, 0.15, 0.4, 0.0)
    uv, _ = cv.project_points(X, K_TEST, T_ij)
    desc = rng.uniform(0, 1, (len(X), 128)).astype(np.float32)
    view = ViewFeatures(np.r_[uv, uv + [200.0, 0.0]], np.r_[desc, desc])
    guess = T_ij.copy()
    guess[:3, 3] += [0.03, 0.0, -0.02]
    gated = gated_matches(StationMap(X, desc), view, K_TEST, guess, 40.0, 0.8)
    assert len(gated) == len(X) and (gated[:, 0] == gated[:, 1]).all()
    res = pnp_factor(StationMap(X, desc), view, K_TEST, 0.8, 2.0, 20)
    assert not res["ok"] and res["matches"] == 0
    res = pnp_factor(StationMap(X, desc), view, K_TEST, 0.8, 2.0, 20, guess, 40.0)
    assert res["ok"] and np.linalg.norm((np.linalg.inv(T_ij) @ res["T"])[:3, 3]) < 0.01


def test_ratio_matches_are_one_to_one():
    from pipeline.vision.features import ratio_matches

    rng = np.random.default_rng(9)
    d2 = rng.uniform(0, 1, (50, 128)).astype(np.float32)
    d1 = np.r_[d2[:10], d2[[3, 3, 3]] + 0.01 * np.arange(1, 4)[:, None]].astype(np.float32)
    m = ratio_matches(d1, d2, 0.8, one_to_one=True)
    assert len(np.unique(m[:, 1])) == len(m) == 10
    assert (m[:, 0] == m[:, 1]).all()  # the exact copies keep their matches


def test_plain_ratio_matches_keep_every_query_that_passes_in_query_order():
    """Without one_to_one (the reference calibrations' SIFT), a shared match is not thinned."""
    from pipeline.vision.features import ratio_matches

    rng = np.random.default_rng(9)
    d2 = rng.uniform(0, 1, (50, 128)).astype(np.float32)
    d1 = np.r_[d2[[3, 3, 3]] + 0.01 * np.arange(1, 4)[:, None], d2[:10]].astype(np.float32)
    m = ratio_matches(d1, d2, 0.8)
    assert m.tolist() == [[0, 3], [1, 3], [2, 3]] + [[3 + k, k] for k in range(10)]


#: a default-mission PnP attempt (fresh-clone draw) on which SQPnP raised: map points
#: (station frame) and the view's keypoints they matched, five of them to one keypoint
PNP_RAISED_OBJ = [
    [-1.638, -0.294, 3.989], [-0.925, -0.473, 5.38], [-0.71, -1.096, 5.537],
    [-0.47, -0.673, 5.305], [-0.441, -0.272, 5.303], [-0.372, 0.678, 5.308],
    [-0.341, -0.503, 5.433], [-0.306, 0.708, 5.382], [-0.282, -0.328, 5.494],
    [-0.101, 0.483, 5.632], [-0.098, 0.577, 5.618], [0.0, -0.46, 5.835],
    [0.0, -0.46, 5.835], [1.468, -0.655, 5.828], [1.469, -0.482, 5.814],
    [1.865, -0.692, 5.493], [2.01, 0.184, 5.292], [2.052, -0.884, 5.342],
    [2.138, -0.902, 5.27], [2.133, -0.014, 5.192], [2.14, 0.53, 5.135],
    [2.278, 0.249, 5.082], [2.512, -1.018, 5.435], [2.568, 0.417, 5.261],
]  # fmt: skip
PNP_RAISED_IMG = [
    [549.6, 192.1], [393.6, 208.6], [414.8, 169.9], [464.0, 141.1], [427.5, 210.9],
    [178.0, 338.5], [234.0, 341.9], [178.0, 338.5], [316.5, 451.3], [178.0, 338.5],
    [178.0, 338.5], [472.7, 188.9], [472.7, 188.9], [177.3, 328.9], [472.7, 188.9],
    [230.7, 313.8], [171.2, 344.7], [177.3, 328.9], [223.2, 335.2], [178.0, 338.5],
    [421.4, 337.3], [538.2, 194.6], [414.8, 169.9], [618.9, 125.3],
]  # fmt: skip


def test_pnp_factor_where_sqpnp_raises_fails_with_the_reason(monkeypatch):
    """Fed many-to-one matches, SQPnP asserts on a sample; the factor says so instead."""
    from pipeline.integrate import visual

    obj, img = np.array(PNP_RAISED_OBJ), np.array(PNP_RAISED_IMG)
    n = len(obj)
    monkeypatch.setattr(
        visual, "ratio_matches", lambda a, b, r, **_: np.c_[np.arange(n), np.arange(n)]
    )
    desc = np.zeros((n, 128), np.float32)
    K = cv.intrinsics_from_fov(640, 480, math.radians(60))
    res = visual.pnp_factor(
        visual.StationMap(obj, desc), visual.ViewFeatures(img, desc), K, 0.8, 2.0, 20
    )
    assert not res["ok"] and "PnP refused" in res["reason"]


def test_odometry_factors_carry_the_legs_driven_between_their_viewpoints(in_tmp):
    """A failure stops every robot mid-leg; each factor still gets its own viewpoints' legs."""
    from pipeline import plan as plan_stage
    from pipeline import world
    from pipeline.integrate import build_graph
    from pipeline.io import read_json, write_json

    cfg = config_mod.load(REPO / "configs" / "tiny_auction.yaml")
    world.run(cfg)
    plan_stage.run(cfg)
    rec = read_json(cfg.plan_dir / "plan.json")
    stations = {s["id"]: s for s in read_json(cfg.plan_dir / "stations.json")["stations"]}
    cut = [leg for legs in rec["odometry"].values() for leg in legs if leg["task"] is None]
    assert cut, "the failure must stop a robot between two viewpoints"
    ok = sorted(stations)[1:]  # one station failed calibration: the chain runs through it
    for sid, st in stations.items():
        rel = cv.relative_pose(
            np.array(st["left"]["T_world_cam_prior"]), np.array(st["right"]["T_world_cam_prior"])
        )
        write_json(
            cfg.pairs_dir / sid / "calib.json",
            {
                "status": "ok" if sid in ok else "failed",
                "reason": None,
                "T_left_right": rel,
                "num_inliers": 200,
            },
        )
    graph, keys, _, mounts = build_graph(cfg)
    assert mounts == {"height_m": {}, "tilt_deg": {}}  # exact mounts
    names = {k: name for name, k in keys.items()}
    factors = {names[f.j]: f for f in graph.factors if f.kind == "odometry"}
    # the true drive between consecutive calibrated viewpoints, from the GT paths
    expected = {}
    for robot, legs in rec["odometry"].items():
        length = 0.0
        for leg, path in zip(legs, rec["paths"][robot], strict=True):
            length += float(np.linalg.norm(np.diff(np.asarray(path), axis=0), axis=1).sum())
            if leg["side"] is not None and leg["task"] in ok:
                expected[f"{leg['task']}/{leg['side']}"] = (robot, length)
                length = 0.0
    assert sorted(factors) == sorted(expected)
    trans_std = cfg.plan.odometry.trans_std
    for view, (robot, true_length) in expected.items():
        f = factors[view]
        assert f.info["robot"] == robot
        # the odometer's count of those legs, within 4 sigma of its noise
        assert (
            abs(f.info["distance_m"] - true_length) < 4 * trans_std * math.sqrt(true_length) + 1e-9
        )
        sigma_along = math.sqrt(np.linalg.eigvalsh(f.cov[3:, 3:]).max())
        assert sigma_along >= 0.5 * trans_std * math.sqrt(true_length)  # no trusted long drive


def test_attitude_factors_level_cameras_whose_mounts_tilt(tmp_path):
    """A chain whose priors carry the nominal mount: the floors the pairs saw tilt each camera
    to its true attitude, within the loosened roll and pitch, and g2o files still write."""
    rng = np.random.default_rng(4)
    graph, truth = PoseGraph(), {}
    tilt = math.radians(0.5)
    for k in range(5):
        a, b = rng.normal(0, tilt, 2)
        truth[k] = cv.robot_to_camera_pose(
            1.0 * k, 0.0, 0.1 * k, CFG.camera.mount_height, CFG.camera.pitch, tilt=(a, b)
        )
        nominal = _cam(1.0 * k, 0.0, 0.1 * k)
        graph.initial[k] = nominal
        cov = planar_covariance(1e-4, 1e-4, M, var_tilt=(3 * tilt) ** 2, var_z=1e-4)
        graph.add(Factor("prior", k, None, nominal, cov))
        up = truth[k][:3, :3].T @ [0, 0, 1.0]
        graph.add(Factor("attitude", k, None, None, np.eye(2) * math.radians(0.05) ** 2, up=up))
    poses, summary = optimise(graph, "gnc", 1.345, 0.99)
    assert summary["factors"]["attitude"] == 5 and not summary["outliers"]
    for k, T in poses.items():
        up_est = T[:3, :3].T @ [0, 0, 1.0]
        up_true = truth[k][:3, :3].T @ [0, 0, 1.0]
        up_nominal = graph.initial[k][:3, :3].T @ [0, 0, 1.0]
        err = math.degrees(math.acos(min(1.0, up_est @ up_true)))
        before = math.degrees(math.acos(min(1.0, up_nominal @ up_true)))
        assert err < 0.1 and (before < 0.2 or err < before / 3), (err, before)
    gtsam.writeG2o(graph.gtsam_graph("none"), graph.values(poses), str(tmp_path / "g.g2o"))
    assert check_g2o(tmp_path / "g.g2o")


def test_height_factors_keep_a_loosened_chain_on_the_floor(tmp_path):
    """Odometry whose height is loosened (a tilt over the distance) lets the camera climb
    along the chain when each step's measurement lifts it; a height factor on every view
    holds it at its robot's height, leaves x and y to the odometry, and writes to g2o."""
    tilt, h, dz = math.radians(0.5), CFG.camera.mount_height, 0.003
    truth = {k: _cam(2.0 * k, 0.0, 0.0) for k in range(8)}

    def chain(with_heights: bool) -> dict:
        graph = PoseGraph()
        graph.initial = {k: T.copy() for k, T in truth.items()}
        graph.add(Factor("prior", 0, None, truth[0], np.eye(6) * 1e-8))
        for k in range(1, 8):
            step = cv.relative_pose(truth[k - 1], truth[k])
            lift = np.eye(4)
            lift[:3, 3] = truth[k - 1][:3, :3].T @ [0.0, 0.0, 0.01]  # 1 cm up per step
            cov = odometry_covariance(2.0, 0.0, ODO, M, 0.0, tilt)
            graph.add(Factor("odometry", k - 1, k, lift @ step, cov))
            if with_heights:
                graph.add(Factor("height", k, None, None, np.array([[dz**2]]), z=h))
        poses, summary = optimise(graph, "gnc", 1.345, 0.99)
        assert not summary["outliers"]
        if with_heights:
            assert summary["factors"]["height"] == 7
            gtsam.writeG2o(graph.gtsam_graph("none"), graph.values(poses), str(tmp_path / "g.g2o"))
            assert check_g2o(tmp_path / "g.g2o")
        return poses

    loose, held = chain(False), chain(True)
    assert loose[7][2, 3] - h > 0.05  # climbed 7 cm
    for k, T in held.items():
        assert abs(T[2, 3] - h) < 0.002
        assert np.linalg.norm(T[:2, 3] - truth[k][:2, 3]) < 0.005  # x, y: the odometry's


def test_a_pair_scaled_by_its_prior_is_loosened_along_its_baseline_alone():
    """A pair whose length is the robots' belief (the floor did not line up): a 10 % longer
    length than the graph's costs little, a sideways offset as much as before; the map
    takes its cloud at the optimised baseline."""
    from pipeline.integrate import pair_covariance
    from pipeline.integrate.factors import along_baseline
    from pipeline.integrate.stage import graph_scales, unscaled

    T = cv.relative_pose(_cam(0.0, 0.0, 0.0), _cam(0.1, -1.0, 0.2))
    R, t = T[:3, :3], T[:3, 3]
    cov = pair_covariance(200, CFG.integrate)
    loose = along_baseline(cov, T, 0.06)

    def whitened(c, dt):
        e = R.T @ dt  # the between factor's translation error, in the right camera
        return math.sqrt(e @ np.linalg.solve(c[3:, 3:], e))

    longer = 0.1 * t
    side = (
        0.1
        * np.linalg.norm(t)
        * np.cross(t, [0.0, 1.0, 0.0])
        / np.linalg.norm(np.cross(t, [0, 1.0, 0]))
    )
    assert whitened(cov, longer) > 5 and whitened(loose, longer) < 2
    assert whitened(loose, side) == pytest.approx(whitened(cov, side), rel=1e-6)
    np.testing.assert_allclose(loose[:3, :3], cov[:3, :3])
    calibs = {
        "s00": {"status": "ok", "scale_source": "prior", "T_left_right": T},
        "s01": {"status": "ok", "scale_source": "ground_plane", "T_left_right": T},
        "s02": {"status": "failed", "scale_source": "prior", "T_left_right": T},
    }
    assert unscaled(calibs) == ["s00"]
    by_name = {"s00/left": _cam(0.0, 0.0, 0.0), "s00/right": _cam(0.1, -1.0, 0.2)}
    by_name["s00/right"][:3, 3] += 0.05 * (by_name["s00/right"][:3, 3] - by_name["s00/left"][:3, 3])
    assert graph_scales(calibs, by_name, ["s00"]) == {"s00": pytest.approx(1.05)}


def test_robot_heights_come_from_the_pairs_floors_up_to_one_common_offset():
    from pipeline.integrate.mounts import pair_scales, robot_heights

    nominal, true = 0.4, {"r0": 0.401, "r1": 0.392, "r2": 0.405, "r3": 0.397}
    up = np.array([0.0, -math.cos(0.1), math.sin(0.1)])
    side = np.array([1.0, 0.0, 0.0])
    stations, calibs = {}, {}
    for n, (a, b) in enumerate([("r0", "r1"), ("r1", "r2"), ("r2", "r3"), ("r3", "r0")]):
        k = 2 * nominal / (true[a] + true[b])  # the pair's metres over the true ones
        d_l, d_r = k * true[a], k * true[b]
        T = np.eye(4)
        T[:3, 3] = k * side + (d_r - d_l) * up
        sid = f"s{n}"
        stations[sid] = {"left": {"robot": a}, "right": {"robot": b}}
        calibs[sid] = {
            "status": "ok",
            "scale_source": "ground_plane",
            "T_left_right": T,
            "floor_plane": {"source": "floor patches", "height_m": d_l, "up_left": up},
        }
    est = robot_heights(calibs, stations, nominal, 0.01)
    for a, b in [("r0", "r1"), ("r0", "r2"), ("r1", "r3")]:
        # the prior shrinks the differences a little (its std is 10x the ratios')
        assert est[b] / est[a] == pytest.approx(true[b] / true[a], rel=2e-4)
    # the common offset is the prior's: the geometric mean at the nominal height
    assert math.exp(np.mean(np.log(list(est.values())))) == pytest.approx(nominal, rel=1e-6)
    # each pair's scale then agrees with the others': one factor for the whole map
    scales = pair_scales(calibs, stations, est, nominal)
    common = {
        sid: scales[sid] * 2 * nominal / (true[st["left"]["robot"]] + true[st["right"]["robot"]])
        for sid, st in stations.items()
    }
    assert max(common.values()) - min(common.values()) < 1e-4  # the prior's shrinkage
    # a pair that kept the nominal floor does not count
    calibs["s0"]["floor_plane"]["source"] = "mount"
    assert robot_heights(calibs, stations, nominal, 0.01)["r0"] != est["r0"]


def test_the_common_scale_of_the_pairs_is_the_one_the_odometry_supports():
    from pipeline.integrate.mounts import common_scale

    graph, _ = _two_robot_graph(np.random.default_rng(3), noise=(0.1, 0.1))
    for f in graph.factors:
        if f.kind == "pair":
            f.T[:3, 3] *= 1.02  # every pair 2 % long, as from robots mounted 2 % low
    # (a loose prior: the side-by-side pairs leave the robots' lateral drift some play)
    before = [f.T.copy() for f in graph.factors if f.kind == "pair"]
    g = common_scale(graph, prior_std=0.05)
    assert g == pytest.approx(1 / 1.02, abs=0.004)
    after = [f.T for f in graph.factors if f.kind == "pair"]
    assert all(np.array_equal(a, b) for a, b in zip(before, after, strict=True))


def test_camera_tilt_inverts_the_mount():
    from pipeline.integrate.mounts import camera_tilt

    for pitch, roll, yaw in [(0.087, 0.0, 0.0), (0.1, 0.012, 2.0), (-0.05, -0.02, -1.0)]:
        R = cv.robot_to_camera_pose(1.0, 2.0, yaw, 0.4, pitch, roll)[:3, :3]
        assert camera_tilt(R.T @ np.array([0.0, 0.0, 1.0])) == pytest.approx((pitch, roll))


def _tilted_mission(rng, mounts, floor_std, stations=12):
    """Pairs of two robots mounted off true on a floor tilted per viewpoint: GT cameras,
    and calib.json records whose fitted floors are the true ones."""
    cam = CFG.camera
    truth, records, calibs = {}, {}, {}
    for n in range(stations):
        sid, views = f"s{n:02d}", {}
        for side, robot in (("left", "r0"), ("right", "r1")):
            dp, dr = mounts[robot]
            pose = (rng.uniform(0, 10), rng.uniform(0, 5), rng.uniform(-math.pi, math.pi))
            tilt = tuple(rng.normal(0.0, floor_std, 2))
            T = cv.robot_to_camera_pose(*pose, cam.mount_height, cam.pitch + dp, dr, tilt=tilt)
            truth[(sid, side)] = (pose, T)
            views[side] = {"robot": robot}
        records[sid] = views
        T_l, T_r = truth[(sid, "left")][1], truth[(sid, "right")][1]
        calibs[sid] = {
            "status": "ok",
            "T_left_right": cv.relative_pose(T_l, T_r),
            "floor_plane": {"source": "floor patches", "up_left": T_l[:3, :3].T @ [0, 0, 1]},
        }
    return truth, records, calibs


def test_each_robots_mount_tilt_comes_from_its_views_floors():
    from pipeline.integrate.mounts import robot_tilts

    mounts = {"r0": (math.radians(-0.8), math.radians(0.6)), "r1": (math.radians(0.4), 0.0)}
    floor = math.radians(0.3)
    _, stations, calibs = _tilted_mission(np.random.default_rng(5), mounts, floor)
    prior = math.radians(0.42)
    est = robot_tilts(calibs, stations, CFG.camera.pitch, prior, math.hypot(prior, 1e-3))
    for r, true in mounts.items():
        # 12 views of 0.3 deg floor tilts: their mean to 0.09 deg; the prior shrinks it 8 %
        assert np.degrees(np.abs(np.subtract(est[r], true))).max() < 0.2
    # a pair that kept the nominal floor does not count; a robot no floor sees is nominal
    for c in calibs.values():
        c["floor_plane"]["source"] = "mount"
    assert robot_tilts(calibs, stations, CFG.camera.pitch, prior, prior) == {
        "r0": (0.0, 0.0),
        "r1": (0.0, 0.0),
    }


def test_odometry_through_the_estimated_mount_is_the_true_motion():
    """A robot mounted 1 deg off true: its believed motion through the nominal mount is off
    by up to twice that after a half turn; through the mount its floors give, it is not."""
    from pipeline.integrate.factors import robot_mounts

    mounts = {"r0": (math.radians(-0.8), math.radians(0.6)), "r1": (0.0, 0.0)}
    truth, stations, calibs = _tilted_mission(np.random.default_rng(6), mounts, 0.0, 20)
    D = robot_mounts(CFG, calibs, stations, M, math.radians(0.42))["r0"][0]
    views = [T for (sid, side), (_, T) in sorted(truth.items()) if side == "left"]
    poses = [p for (sid, side), (p, _) in sorted(truth.items()) if side == "left"]
    for (p1, T1), (p2, T2) in itertools.pairwise(zip(poses, views, strict=True)):
        true_rel = cv.relative_pose(T1, T2)
        believed = cv.relative_pose(_cam(*p1), _cam(*p2))  # the odometer is exact here
        corrected = cv.invert_pose(D) @ believed @ D
        off = cv.rotation_angle_deg(believed[:3, :3].T @ true_rel[:3, :3])
        left = cv.rotation_angle_deg(corrected[:3, :3].T @ true_rel[:3, :3])
        assert left < 0.1 and left < 0.1 * off + 0.01
    assert cv.rotation_angle_deg(D[:3, :3]) == pytest.approx(1.0, abs=0.1)
