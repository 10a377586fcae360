"""Schmid & Mohr invariants: derivatives, rotation invariance, photometric invariance."""

import math

import numpy as np
import pytest

from pipeline.calibrate import invariants as inv


def _blobs(size, angle=0.0, seed=0, centre=None):
    """A smooth image of random Gaussian blobs, rotated by ``angle`` about ``centre`` (analytic)."""
    rng = np.random.default_rng(seed)
    cx, cy = centre if centre is not None else ((size - 1) / 2, (size - 1) / 2)
    y, x = np.mgrid[0:size, 0:size].astype(float)
    ca, sa = math.cos(angle), math.sin(angle)
    # sample the unrotated image at the inversely rotated coordinates
    xr = ca * (x - cx) + sa * (y - cy) + cx
    yr = -sa * (x - cx) + ca * (y - cy) + cy
    img = np.zeros_like(x)
    for _ in range(60):
        mx, my = rng.uniform(0, size, 2)
        s = rng.uniform(3, 9)
        img += rng.uniform(-1, 1) * np.exp(-((xr - mx) ** 2 + (yr - my) ** 2) / (2 * s * s))
    return img


def test_jet_derivatives_have_the_right_sign_and_scale():
    y, x = np.mgrid[0:64, 0:64].astype(float)
    sigma = 2.0
    jet = inv.local_jet(x, sigma)
    assert jet[1, 0][32, 32] == pytest.approx(sigma, rel=1e-6)  # d/dx of x, times sigma
    assert abs(jet[0, 1][32, 32]) < 1e-9
    jet2 = inv.local_jet(0.5 * x**2 + x * y, sigma)
    assert jet2[2, 0][32, 32] == pytest.approx(sigma**2, rel=1e-4)
    assert jet2[1, 1][32, 32] == pytest.approx(sigma**2, rel=1e-4)
    jet3 = inv.local_jet(y**3 / 6.0, sigma)
    assert jet3[0, 3][32, 32] == pytest.approx(sigma**3, rel=1e-4)


def test_each_invariant_is_unchanged_by_a_quarter_turn():
    img = _blobs(96)
    rot = np.rot90(img)  # exact: pixel (x, y) -> (y, W-1-x)
    pts = np.array([[x, y] for x in range(30, 66, 6) for y in range(30, 66, 6)])
    w = img.shape[1]
    pts_rot = np.stack([pts[:, 1], w - 1 - pts[:, 0]], axis=1)
    a = inv.invariants(img, pts, sigmas=(2.0, 3.0))
    b = inv.invariants(rot, pts_rot, sigmas=(2.0, 3.0))
    scale = np.abs(a).max(axis=0) + 1e-12
    assert (np.abs(a - b) / scale).max() < 1e-9


@pytest.mark.parametrize("angle_deg", [17.0, 30.0, 135.0])
def test_each_invariant_is_unchanged_by_any_rotation(angle_deg):
    size, angle = 129, math.radians(angle_deg)
    pts = [(50, 52), (64, 64), (75, 58), (58, 77)]
    a = np.vstack([inv.invariants(_blobs(size), np.array([p]), sigmas=(3.0,))[:, 0] for p in pts])
    # the same image turned about each test point, so the point maps onto itself
    b = np.vstack(
        [
            inv.invariants(_blobs(size, angle, centre=p), np.array([p]), sigmas=(3.0,))[:, 0]
            for p in pts
        ]
    )
    spread = np.abs(a).max(axis=0) + 1e-12
    err = np.abs(a - b) / spread
    # a pixel grid is not rotation invariant: third derivatives at sigma = 3 px differ ~1 %
    assert err.max() < 0.03, err.max(axis=0)


def test_the_rotation_check_catches_a_wrong_invariant():
    """A common slip, v3 without its cross term (Lx Lx Lxx + Ly Ly Lyy), is not invariant."""
    size, angle = 129, math.radians(30.0)
    pts = [(50, 52), (64, 64), (75, 58), (58, 77)]

    def wrong(img, p):
        jet = inv.local_jet(img, 3.0)
        lx, ly = jet[1, 0][p[1], p[0]], jet[0, 1][p[1], p[0]]
        return lx * lx * jet[2, 0][p[1], p[0]] + ly * ly * jet[0, 2][p[1], p[0]]

    a = np.array([wrong(_blobs(size), p) for p in pts])
    b = np.array([wrong(_blobs(size, angle, centre=p), p) for p in pts])
    assert (np.abs(a - b) / np.abs(a).max()).max() > 0.1


def test_descriptors_ignore_brightness_offset_and_contrast_gain():
    img = _blobs(96, seed=3)
    pts = np.array([[40, 40], [50, 55], [60, 45]])
    d0 = inv.descriptors(img, pts)
    d1 = inv.descriptors(2.5 * img + 0.3, pts)
    np.testing.assert_allclose(d0, d1, rtol=1e-6, atol=1e-9)
    assert d0.shape == (3, 4 * 8)


def test_mahalanobis_matches_the_identity_case_and_finds_the_same_point():
    rng = np.random.default_rng(0)
    a = rng.normal(size=(50, 6))
    d = inv.mahalanobis_sq(a, a, np.eye(6))
    np.testing.assert_allclose(np.diag(d), 0, atol=1e-9)
    assert (np.argmin(d, axis=1) == np.arange(50)).all()
    direct = ((a[:, None] - a[None]) ** 2).sum(-1)
    np.testing.assert_allclose(d, direct, atol=1e-9)
