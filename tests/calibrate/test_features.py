"""Multi-scale Harris points: on corners, spread over the image, deterministic."""

import numpy as np

from pipeline.calibrate.features import anms, harris_points


def _checkerboard(h=240, w=320, cell=20):
    y, x = np.mgrid[0:h, 0:w]
    return (((x // cell) + (y // cell)) % 2 * 200 + 25).astype(np.uint8)


def test_points_sit_on_checkerboard_corners():
    img = _checkerboard()
    pts, scale, resp = harris_points(img, num=200)
    assert len(pts) >= 100
    # distance to the nearest corner of the 20 px grid (between pixels 19 and 20: at 19.5)
    # (Harris peaks sit about a pixel off an X-junction, symmetrically, at these scales)
    d = np.abs((pts + 0.5 + 10) % 20 - 10)
    assert np.median(np.hypot(d[:, 0], d[:, 1])) <= 2.0
    assert len(scale) == len(resp) == len(pts)


def test_points_are_spread_over_a_textured_image():
    rng = np.random.default_rng(0)
    img = (rng.uniform(0, 1, (60, 80)) > 0.5).astype(np.uint8) * 255
    img = np.kron(img, np.ones((4, 4), np.uint8))  # 240 x 320, blocky texture
    img[:, :160] //= 4  # the left half has a quarter of the contrast
    pts, _, _ = harris_points(img, num=400)
    cells = {(int(x // 40), int(y // 40)) for x, y in pts}
    assert len(cells) >= 0.8 * (320 // 40) * (240 // 40)  # nearly every 40 px cell has points
    left = (pts[:, 0] < 160).mean()
    assert 0.3 < left < 0.7  # ANMS does not let the high-contrast half take them all


def test_anms_keeps_the_strongest_and_spreads_the_rest():
    pts = np.array([[0, 0], [1, 0], [50, 50], [51, 50], [100, 0]], dtype=float)
    resp = np.array([10.0, 5.0, 8.0, 4.0, 1.0])
    keep = anms(pts, resp, 3)
    assert list(keep) == [0, 2, 4]


def test_same_image_same_points():
    img = _checkerboard()
    a, b = harris_points(img, num=100), harris_points(img, num=100)
    np.testing.assert_array_equal(a[0], b[0])
