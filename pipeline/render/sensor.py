"""A degraded camera: what a robot's damaged or drifting sensor does to its images.

Applied after rendering, to the linear radiance and then the 8-bit image, in the
order a camera would: exposure drift (a gain that grows with mission time, in
stops per minute), defocus blur (Gaussian), sensor noise (Gaussian, in grey
levels), and dead pixels stuck black or white. The dead pixels are a property of
the camera: the same pixels in every image of that robot (seeded by the robot
id); the noise is new in every image (seeded by the render seed and the image).
"""

from __future__ import annotations

import zlib

import cv2
import numpy as np

from pipeline.config import CameraFaultConfig


def exposure_gain(fault: CameraFaultConfig, capture_time_s: float) -> float:
    """Gain on the linear radiance at a capture time."""
    return float(2.0 ** (fault.exposure_drift * capture_time_s / 60.0))


def dead_pixel_mask(fault: CameraFaultConfig, shape) -> tuple[np.ndarray, np.ndarray]:
    """(stuck (H, W) bool, stuck value (H, W) uint8: 0 or 255) of the robot's camera."""
    h, w = shape
    rng = np.random.default_rng(zlib.crc32(f"dead-pixels/{fault.robot}".encode()))
    stuck = rng.random((h, w)) < fault.dead_pixels
    value = np.where(rng.random((h, w)) < 0.5, 0, 255).astype(np.uint8)
    return stuck, value


def degrade_linear(rgb: np.ndarray, fault: CameraFaultConfig, capture_time_s: float) -> np.ndarray:
    """Exposure drift and blur on linear radiance (H, W, 3)."""
    out = np.asarray(rgb, np.float64) * exposure_gain(fault, capture_time_s)
    if fault.blur_sigma_px > 0:
        out = cv2.GaussianBlur(out, (0, 0), fault.blur_sigma_px)
    return out


def degrade_8bit(img: np.ndarray, fault: CameraFaultConfig, seed: int) -> np.ndarray:
    """Sensor noise and dead pixels on an 8-bit (H, W, 3) image."""
    out = img.astype(np.float64)
    if fault.noise_std > 0:
        out += np.random.default_rng(seed).normal(0.0, fault.noise_std, out.shape)
    out = np.clip(np.round(out), 0, 255).astype(np.uint8)
    if fault.dead_pixels > 0:
        stuck, value = dead_pixel_mask(fault, img.shape[:2])
        out[stuck] = value[stuck, None]
    return out


def describe(fault: CameraFaultConfig, capture_time_s: float) -> dict:
    """What was done to one image, for ``cameras.json`` and the report."""
    return {
        "noise_std": fault.noise_std,
        "blur_sigma_px": fault.blur_sigma_px,
        "dead_pixels": fault.dead_pixels,
        "exposure_drift": fault.exposure_drift,
        "exposure_gain": exposure_gain(fault, capture_time_s),
    }
