"""The camera and depth conventions, pinned numerically and against Mitsuba itself."""

import math

import numpy as np
import pytest

from pipeline import conventions as cv


def test_intrinsics_from_fov_centres_the_principal_point():
    K = cv.intrinsics_from_fov(640, 480, math.radians(60))
    assert K[0, 0] == pytest.approx(320 / math.tan(math.radians(30)))
    assert K[1, 1] == K[0, 0]
    assert (K[0, 2], K[1, 2]) == (319.5, 239.5)
    assert cv.hfov_from_intrinsics(K, 640) == pytest.approx(math.radians(60))


@pytest.mark.parametrize(
    "bad", [dict(width=0, height=10, hfov_rad=1.0), dict(width=10, height=10, hfov_rad=3.2)]
)
def test_intrinsics_reject_bad_input(bad):
    with pytest.raises(ValueError):
        cv.intrinsics_from_fov(**bad)


def test_robot_pose_gives_opencv_axes():
    T = cv.robot_to_camera_pose(1.0, 2.0, math.radians(90), 0.4, 0.0)
    R = T[:3, :3]
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(T[:3, 2], [0, 1, 0], atol=1e-12)  # z forward = heading (+y)
    np.testing.assert_allclose(T[:3, 1], [0, 0, -1], atol=1e-12)  # y down
    np.testing.assert_allclose(T[:3, 0], [1, 0, 0], atol=1e-12)  # x right of a robot facing +y
    np.testing.assert_allclose(T[:3, 3], [1.0, 2.0, 0.4])


def test_pitch_up_tilts_the_optical_axis_up():
    T = cv.robot_to_camera_pose(0, 0, 0.0, 0.4, math.radians(10))
    assert T[2, 2] == pytest.approx(math.sin(math.radians(10)))


@pytest.mark.parametrize("yaw", [-3.0, -1.2, 0.0, 0.7, 2.9])
def test_camera_to_robot_pose_inverts(yaw):
    T = cv.robot_to_camera_pose(3.0, -1.0, yaw, 0.4, math.radians(5))
    x, y, yaw2 = cv.camera_to_robot_pose(T)
    assert (x, y) == pytest.approx((3.0, -1.0))
    assert float(cv.wrap_angle(yaw2 - yaw)) == pytest.approx(0.0, abs=1e-12)


def test_project_backproject_round_trip():
    K = cv.intrinsics_from_fov(160, 120, math.radians(60))
    T = cv.robot_to_camera_pose(0.5, 0.5, 0.3, 0.4, 0.1)
    rng = np.random.default_rng(0)
    depth = rng.uniform(1.0, 5.0, size=(120, 160)).astype(np.float32)
    pts, pix = cv.backproject_depth(depth, K, T)
    uv, z = cv.project_points(pts, K, T)
    np.testing.assert_allclose(uv, pix, atol=1e-6)
    np.testing.assert_allclose(z, depth[pix[:, 1], pix[:, 0]], rtol=1e-6)


def test_mitsuba_conversion_is_an_involution():
    T = cv.robot_to_camera_pose(1, 2, 0.5, 0.4, 0.1)
    np.testing.assert_allclose(cv.opencv_from_mitsuba(cv.mitsuba_to_world(T)), T)


# ------------------------------------------------------------------ against Mitsuba


@pytest.fixture(scope="module")
def mi():
    from pipeline.render.mitsuba_backend import select_variant

    return select_variant("auto")


def _render_marker_scene(mi, T, K, w, h, marker):
    """A lit grey plane at z = 0 seen from above, and a small emissive sphere at ``marker``."""
    from pipeline.render.mitsuba_backend import sensor_dict

    scene = mi.load_dict(
        {
            "type": "scene",
            "floor": {
                "type": "rectangle",
                "to_world": mi.ScalarTransform4f().scale([20, 20, 1]),
                "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": 0.2}},
            },
            "marker": {
                "type": "sphere",
                "center": list(marker),
                "radius": 0.01,
                "emitter": {"type": "area", "radiance": {"type": "rgb", "value": 50.0}},
            },
        }
    )
    hfov = math.degrees(cv.hfov_from_intrinsics(K, w))
    sensor = mi.load_dict(sensor_dict(T, hfov, w, h, 64, 0.01))
    rgb = np.array(
        mi.render(scene, sensor=sensor, integrator=mi.load_dict({"type": "direct"}), spp=64)
    )
    depth_sensor = mi.load_dict(sensor_dict(T, hfov, w, h, 1, 0.01, depth_pass=True))
    dist = np.array(
        mi.render(
            scene, sensor=depth_sensor, integrator=mi.load_dict({"type": "aov", "aovs": "d:depth"})
        )
    )
    return rgb[..., :3].mean(axis=2), dist[..., 0]


def test_known_point_renders_where_it_projects(mi):
    w, h = 160, 120
    K = cv.intrinsics_from_fov(w, h, math.radians(60))
    # Camera 2 m above the floor looking straight down, image x along world +x.
    T = np.eye(4)
    T[:3, :3] = np.array([[1, 0, 0], [0, -1, 0], [0, 0, -1]], dtype=float)
    T[:3, 3] = [0, 0, 2]
    marker = np.array([0.35, 0.2, 0.3])  # right of and above the optical axis in the image
    img, _ = _render_marker_scene(mi, T, K, w, h, marker)
    bright = img > 0.5 * img.max()
    v, u = np.nonzero(bright)
    wts = img[bright]
    centroid = np.array([np.average(u, weights=wts), np.average(v, weights=wts)])
    uv, z = cv.project_points(marker[None], K, T)
    assert z[0] == pytest.approx(1.7)
    assert uv[0, 0] > K[0, 2] and uv[0, 1] < K[1, 2]  # the marker is right of and above centre
    np.testing.assert_allclose(centroid, uv[0], atol=0.35)


def test_depth_aov_converts_to_z_depth(mi):
    w, h = 160, 120
    K = cv.intrinsics_from_fov(w, h, math.radians(70))
    T = np.eye(4)
    T[:3, :3] = np.array([[1, 0, 0], [0, -1, 0], [0, 0, -1]], dtype=float)
    T[:3, 3] = [0.1, -0.2, 3.0]
    _, dist = _render_marker_scene(mi, T, K, w, h, np.array([5.0, 5.0, 0.5]))  # marker out of view
    z = cv.ray_distance_to_z_depth(dist, K, near_clip=0.01)
    assert (z > 0).all()
    np.testing.assert_allclose(
        z, 3.0, atol=2e-4
    )  # the floor plane is 3 m along the axis everywhere
    # The raw AOV is not z-depth: it grows toward the corners and starts at the near plane.
    assert dist[0, 0] - dist[h // 2, w // 2] > 0.3
    assert dist[h // 2, w // 2] == pytest.approx(2.99, abs=2e-3)


def test_skew_is_the_cross_product():
    a, b = np.array([1.0, -2.0, 0.5]), np.array([0.3, 0.7, -1.1])
    np.testing.assert_allclose(cv.skew(a) @ b, np.cross(a, b))


def test_a_tilted_robot_turns_about_its_contact_point():
    flat = cv.robot_to_camera_pose(1.0, 2.0, 0.7, 0.4, math.radians(5))
    a, b = math.radians(2.0), math.radians(-1.0)
    T = cv.robot_to_camera_pose(1.0, 2.0, 0.7, 0.4, math.radians(5), tilt=(a, b))
    Rx = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    Ry = np.array([[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]])
    np.testing.assert_allclose(T[:3, :3], Rx @ Ry @ flat[:3, :3], atol=1e-12)
    # the contact point stays; the camera sits 0.4 m from it along the tilted vertical
    np.testing.assert_allclose(T[:3, 3] - [1.0, 2.0, 0.0], Rx @ Ry @ [0, 0, 0.4], atol=1e-12)
    assert np.linalg.norm(T[:3, 3] - [1.0, 2.0, 0.0]) == pytest.approx(0.4)
