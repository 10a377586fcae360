"""Periodic noise fields: band-limited fractal noise, white noise, grain and spots.

All of it is built in the frequency domain or blurred with wrap-around, so every
field tiles exactly.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import scipy.fft
from scipy import ndimage

from pipeline.world.textures.pixels import smoothstep


@functools.lru_cache(maxsize=8)
def _freq_grid(size: int) -> tuple[np.ndarray, np.ndarray]:
    """Frequency coordinates (cycles / px) of an ``rfft2`` spectrum, read-only."""
    fy = np.fft.fftfreq(size).astype(np.float32)[:, None]
    fx = np.fft.rfftfreq(size).astype(np.float32)[None, :]
    fy.flags.writeable = False
    fx.flags.writeable = False
    return fy, fx


def periodic_noise(
    size: int,
    rng: np.random.Generator,
    lo: float,
    hi: float,
    *,
    beta: float = 1.0,
    aniso: float = 1.0,
    angle: float = 0.0,
) -> np.ndarray:
    """Band-limited, periodic fractal noise.

    White noise is shaped in the frequency domain by ``f**-beta`` between the
    wavelengths ``hi`` and ``lo`` pixels (soft edges), so the result tiles exactly.

    Args:
        size: side of the square field, px.
        rng: random generator.
        lo: longest feature wavelength, px.
        hi: shortest feature wavelength, px.
        beta: spectral slope of the amplitude; 1 gives equal energy per octave.
        aniso: stretch factor (> 1 elongates features along ``angle``).
        angle: direction of elongation, radians from +x towards +y.

    Returns:
        (size, size) float32 field with zero mean and unit standard deviation.
    """
    fy, fx = _freq_grid(size)
    if aniso != 1.0:
        c, s = math.cos(angle), math.sin(angle)
        along = fx * c + fy * s
        across = fy * c - fx * s
        f = np.sqrt((along * aniso) ** 2 + across**2)
    else:
        f = np.sqrt(fx * fx + fy * fy)
    f[0, 0] = 1.0
    fmin, fmax = 1.0 / lo, 1.0 / hi
    w = f ** np.float32(-beta) * np.exp(-((f / fmax) ** 2)) * -np.expm1(-((f / fmin) ** 2))
    w[0, 0] = 0.0
    spec = rng.standard_normal((size, size // 2 + 1, 2), dtype=np.float32).view(np.complex64)
    spec = spec[..., 0] * w
    out = scipy.fft.irfft2(spec, s=(size, size))
    out -= out.mean()
    std = float(out.std())
    if std > 0:
        out /= std
    return out.astype(np.float32, copy=False)


def white_noise(size: int, rng: np.random.Generator, sigma: float = 0.0) -> np.ndarray:
    """Unit-std white noise, optionally blurred with a periodic Gaussian.

    Args:
        size: side of the square field, px.
        rng: random generator.
        sigma: blur radius, px (0 for none).

    Returns:
        (size, size) float32 field, zero mean, unit std.
    """
    n = rng.standard_normal((size, size), dtype=np.float32)
    if sigma > 0:
        n = ndimage.gaussian_filter(n, sigma, mode="wrap")
        n /= max(float(n.std()), 1e-6)
    return n


def fine_grain(size: int, rng: np.random.Generator) -> np.ndarray:
    """Millimetre-scale grain: white noise mixed with slightly blurred white noise."""
    return 0.6 * white_noise(size, rng) + 0.8 * white_noise(size, rng, 0.8)


def spots(
    size: int,
    rng: np.random.Generator,
    lo: float,
    hi: float,
    thr: float,
    width: float = 0.3,
    *,
    beta: float = 0.5,
    aniso: float = 1.0,
    angle: float = 0.0,
) -> np.ndarray:
    """Patches where band-limited noise exceeds a threshold (soft-edged, periodic).

    Args:
        size: side of the square field, px.
        rng: random generator.
        lo: longest feature wavelength, px.
        hi: shortest feature wavelength, px.
        thr: threshold in noise standard deviations; higher gives fewer, smaller spots.
        width: width of the soft edge, in noise standard deviations.
        beta: spectral slope, see :func:`periodic_noise`.
        aniso: stretch factor, see :func:`periodic_noise`.
        angle: direction of elongation, radians.

    Returns:
        (size, size) float32 mask in [0, 1].
    """
    n = periodic_noise(size, rng, lo, hi, beta=beta, aniso=aniso, angle=angle)
    return smoothstep(thr, thr + width, n)
