"""The degraded-camera model applied to renders (failures.cameras)."""

import numpy as np
import pytest
import yaml

from pipeline import config as config_mod
from pipeline.config import CameraFaultConfig
from pipeline.render import sensor

from ..conftest import TINY


def _fault(**kw):
    base = dict(robot="r1", noise_std=0.0, blur_sigma_px=0.0, dead_pixels=0.0, exposure_drift=0.0)
    return CameraFaultConfig(**{**base, **kw})


def test_noise_has_the_configured_std_and_is_new_in_every_image():
    img = np.full((200, 200, 3), 128, np.uint8)
    f = _fault(noise_std=6.0)
    a, b = sensor.degrade_8bit(img, f, seed=1), sensor.degrade_8bit(img, f, seed=2)
    assert (a.astype(float) - 128).std() == pytest.approx(6.0, rel=0.05)
    assert not np.array_equal(a, b)
    assert np.array_equal(a, sensor.degrade_8bit(img, f, seed=1))  # seeded


def test_dead_pixels_are_the_same_pixels_in_every_image_of_a_camera():
    rng = np.random.default_rng(0)
    f = _fault(dead_pixels=0.01)
    a = sensor.degrade_8bit(rng.integers(1, 255, (120, 160, 3)).astype(np.uint8), f, seed=1)
    b = sensor.degrade_8bit(rng.integers(1, 255, (120, 160, 3)).astype(np.uint8), f, seed=2)
    stuck_a = np.all(a == 0, axis=2) | np.all(a == 255, axis=2)
    stuck_b = np.all(b == 0, axis=2) | np.all(b == 255, axis=2)
    assert stuck_a.mean() == pytest.approx(0.01, abs=0.003)
    assert np.array_equal(stuck_a, stuck_b)
    other = sensor.dead_pixel_mask(_fault(robot="r2", dead_pixels=0.01), (120, 160))[0]
    assert not np.array_equal(other, stuck_a)  # another robot, other pixels


def test_exposure_drifts_with_mission_time_and_blur_smooths():
    f = _fault(exposure_drift=1.0, blur_sigma_px=2.0)
    assert sensor.exposure_gain(f, 60.0) == pytest.approx(2.0)
    assert sensor.exposure_gain(f, 0.0) == pytest.approx(1.0)
    rng = np.random.default_rng(1)
    rgb = rng.uniform(0, 0.5, (100, 100, 3))
    out = sensor.degrade_linear(rgb, f, 60.0)
    assert out.mean() == pytest.approx(2 * rgb.mean(), rel=0.01)
    assert np.abs(np.diff(out, axis=1)).mean() < 0.3 * np.abs(np.diff(2 * rgb, axis=1)).mean()


def test_a_fault_on_an_unknown_robot_is_named(tmp_path):
    cfg = yaml.safe_load(TINY.read_text())
    cfg["failures"] = {"cameras": [{"robot": "r7", "noise_std": 4}]}
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(cfg))
    with pytest.raises(config_mod.ConfigError, match=r"failures.cameras\[0\].robot: 'r7'"):
        config_mod.load(tmp_path / "c.yaml")
