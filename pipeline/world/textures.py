"""Deterministic procedural textures for the synthetic building interior.

Every texture is an ``(size, size, 3)`` uint8 RGB image built from numpy, OpenCV and
scipy only, with no file I/O. All randomness comes from the ``numpy.random.Generator``
passed in, so the same seed always gives byte-identical images.

The textures exist to give stereo matching and feature detection something to lock
onto: one tile covers roughly 2.5 m x 2.5 m of surface at ``size = 1024`` (about
2.4 mm per texel), seen from 1-8 m away by a 640 px camera whose pixel covers 5-11 mm
of a wall 3-6 m off. What a detector such as SIFT finds there is contrast at the
1-10 cm scale (5-40 texels), so the wall finishes (see ``WALL_KINDS``: painted and
repaired plaster, printed wallpaper, brick, formwork concrete) and floors put their
strongest marks at that scale: paint mottling, filler patches, holes, motifs,
per-brick and per-tile tone, blowholes, stains. Detail finer than about 5 mm is
removed from the walls again (:func:`_soften`): it cannot be resolved and only turns
into sampling noise that differs between two views. Nothing repeats with a period
shorter than the tile except the brick, plank and tile layouts themselves, and every
brick, plank and tile gets its own tone and marks, because repeated patterns make
false matches. Each kind also carries coarse variation of tens of centimetres.

The kinds used on big surfaces (see ``TILEABLE_KINDS``) wrap around seamlessly: their
noise is FFT-filtered white noise, which is periodic by construction, their layouts
(planks, tiles, bricks, panels) repeat an integer number of times per tile, and shapes
are drawn onto a 3 x 3 canvas that is folded back onto the torus.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence

import cv2
import numpy as np
import scipy.fft
from scipy import ndimage

KINDS: tuple[str, ...] = (
    "plaster",
    "wallpaper",
    "brick",
    "concrete",
    "wood_floor",
    "tiles",
    "carpet",
    "ceiling",
    "wood",
    "painted_metal",
    "bookshelf",
    "cardboard",
    "poster",
    "picture",
)

#: Kinds whose textures wrap around seamlessly (used on large surfaces).
TILEABLE_KINDS: tuple[str, ...] = (
    "plaster",
    "wallpaper",
    "brick",
    "concrete",
    "wood_floor",
    "tiles",
    "carpet",
    "ceiling",
    "wood",
    "painted_metal",
    "cardboard",
)

#: Wall finishes a room may get (one per room, seeded).
WALL_KINDS: tuple[str, ...] = ("plaster", "wallpaper", "brick", "concrete")

#: Floor finishes a room may get.
FLOOR_KINDS: tuple[str, ...] = ("wood_floor", "tiles", "carpet")

_MIN_SIZE = 16
_REF_SIZE = 1024.0  # the size at which pixel scales below are tuned (2.5 m / 1024 px)

_FONTS = (
    cv2.FONT_HERSHEY_SIMPLEX,
    cv2.FONT_HERSHEY_DUPLEX,
    cv2.FONT_HERSHEY_COMPLEX,
    cv2.FONT_HERSHEY_TRIPLEX,
    cv2.FONT_HERSHEY_PLAIN,
)
_LETTERS = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"


# ------------------------------------------------------------------ generic helpers


@functools.lru_cache(maxsize=8)
def _freq_grid(size: int) -> tuple[np.ndarray, np.ndarray]:
    """Frequency coordinates (cycles / px) of an ``rfft2`` spectrum, read-only."""
    fy = np.fft.fftfreq(size).astype(np.float32)[:, None]
    fx = np.fft.rfftfreq(size).astype(np.float32)[None, :]
    fy.flags.writeable = False
    fx.flags.writeable = False
    return fy, fx


def _periodic_noise(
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


def _fbm(size: int, rng: np.random.Generator, lo: float, hi: float = 1.0) -> np.ndarray:
    """Isotropic multi-octave (pink) noise, see :func:`_periodic_noise`.

    Args:
        size: side of the square field, px.
        rng: random generator.
        lo: longest feature wavelength, px.
        hi: shortest feature wavelength, px.

    Returns:
        (size, size) float32 field, zero mean, unit std.
    """
    return _periodic_noise(size, rng, lo, hi, beta=1.0)


def _white(size: int, rng: np.random.Generator, sigma: float = 0.0) -> np.ndarray:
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


def _smoothstep(e0: float, e1: float, x: np.ndarray) -> np.ndarray:
    """Hermite step from 0 at ``e0`` to 1 at ``e1``, elementwise."""
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def _coords(size: int) -> tuple[np.ndarray, np.ndarray]:
    """Pixel-centre coordinates: ``yy`` is (size, 1), ``xx`` is (1, size), float32."""
    c = np.arange(size, dtype=np.float32) + 0.5
    return c[:, None], c[None, :]


def _dist_to_lines(coord: np.ndarray, period: float, offset: float = 0.0) -> np.ndarray:
    """Signed distance from ``coord`` to the nearest of lines ``offset + k * period``."""
    return (coord - offset + period / 2) % period - period / 2


def _shade(height: np.ndarray, strength: float, angle: float = -2.3) -> np.ndarray:
    """Lambert-like relief shading of a periodic height field (central differences).

    Args:
        height: (H, W) height field, wraps around.
        strength: gain from slope to brightness.
        angle: direction the light comes from, radians (default: upper left).

    Returns:
        (H, W) float32 brightness offset, zero where the field is flat.
    """
    gx = np.roll(height, -1, axis=1) - np.roll(height, 1, axis=1)
    gy = np.roll(height, -1, axis=0) - np.roll(height, 1, axis=0)
    lx, ly = math.cos(angle), math.sin(angle)
    return (-(gx * lx + gy * ly) * (0.5 * strength)).astype(np.float32)


def _wrap_mask(size: int, draw: Callable[[np.ndarray, int], None]) -> np.ndarray:
    """Rasterise shapes periodically.

    ``draw(canvas, offset)`` paints 0-255 values on a (3 size, 3 size) uint8 canvas,
    adding ``offset`` to its own coordinates (which lie in ``[0, size)``); shapes may
    spill up to ``size`` pixels past the tile. The canvas is folded onto the torus
    with a maximum, so the result tiles seamlessly.

    Args:
        size: tile side, px.
        draw: callback that paints the shapes.

    Returns:
        (size, size) float32 mask in [0, 1].
    """
    canvas = np.zeros((3 * size, 3 * size), np.uint8)
    draw(canvas, size)
    folded = canvas.reshape(3, size, 3, size).max(axis=(0, 2))
    return folded.astype(np.float32) * np.float32(1.0 / 255.0)


def _pick(
    rng: np.random.Generator, palette: Sequence[Sequence[float]], jitter: float
) -> np.ndarray:
    """One palette colour, jittered per channel, as a float32 RGB triple in [0, 1]."""
    c = np.asarray(palette[int(rng.integers(len(palette)))], np.float32)
    c = c * np.float32(1.0 + rng.normal(0.0, jitter)) + rng.normal(0.0, jitter / 4, 3)
    return np.clip(c, 0.02, 0.98).astype(np.float32)


def _lerp(a: np.ndarray, b: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Blend images/colours ``a`` and ``b`` by the (H, W) weight ``t``."""
    out = np.multiply(np.subtract(b, a, dtype=np.float32), t[..., None], dtype=np.float32)
    out += a
    return out


def _to_uint8(img: np.ndarray) -> np.ndarray:
    """Convert a float RGB image in [0, 1] to contiguous uint8."""
    return np.ascontiguousarray(np.clip(img * 255.0 + 0.5, 0, 255).astype(np.uint8))


def _random_text(rng: np.random.Generator, n_words: int, upper: bool = False) -> str:
    """Random pseudo-words joined by spaces."""
    words = []
    for _ in range(n_words):
        n = int(rng.integers(2, 9))
        w = "".join(_LETTERS[int(i)] for i in rng.integers(0, 52, n))
        words.append(w.upper() if upper else w.capitalize())
    return " ".join(words)


def _grain(size: int, rng: np.random.Generator) -> np.ndarray:
    """Millimetre-scale grain: white noise mixed with slightly blurred white noise."""
    return 0.6 * _white(size, rng) + 0.8 * _white(size, rng, 0.8)


def _spots(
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
        beta: spectral slope, see :func:`_periodic_noise`.
        aniso: stretch factor, see :func:`_periodic_noise`.
        angle: direction of elongation, radians.

    Returns:
        (size, size) float32 mask in [0, 1].
    """
    n = _periodic_noise(size, rng, lo, hi, beta=beta, aniso=aniso, angle=angle)
    return _smoothstep(thr, thr + width, n)


def _blob_polygons(
    rng: np.random.Generator,
    centres: np.ndarray,
    radii: np.ndarray,
    *,
    aspect: np.ndarray | float = 1.0,
    rough: float = 0.25,
    k: int = 10,
    shift: int = 2,
) -> np.ndarray:
    """Irregular star-shaped polygons (one per centre), in fixed point for ``cv2.fillPoly``.

    Args:
        rng: random generator.
        centres: (n, 2) blob centres (x, y), px.
        radii: (n,) mean radii, px.
        aspect: minor / major axis ratio, scalar or (n,).
        rough: relative jitter of the vertex radii.
        k: vertices per polygon.
        shift: fixed-point fractional bits of the returned coordinates.

    Returns:
        (n, k, 2) int32 vertex coordinates scaled by ``2**shift``.
    """
    n = len(radii)
    a = np.linspace(0, 2 * np.pi, k, endpoint=False)[None, :] + rng.uniform(-0.25, 0.25, (n, k))
    r = radii[:, None] * np.clip(1.0 + rough * rng.standard_normal((n, k)), 0.35, 2.0)
    x = r * np.cos(a)
    y = r * np.sin(a) * np.broadcast_to(np.asarray(aspect, np.float64), (n,))[:, None]
    rot = rng.uniform(0, np.pi, n)[:, None]
    c, s = np.cos(rot), np.sin(rot)
    px = centres[:, :1] + x * c - y * s
    py = centres[:, 1:] + x * s + y * c
    return np.round(np.stack([px, py], -1) * (1 << shift)).astype(np.int32)


def _draw_polygons(
    size: int, polys: np.ndarray, values: np.ndarray | None = None, shift: int = 2
) -> np.ndarray:
    """Rasterise polygons periodically (see :func:`_wrap_mask`), later ones on top.

    Args:
        size: tile side, px.
        polys: (n, k, 2) fixed-point vertices from :func:`_blob_polygons`.
        values: optional (n,) fill values in 1..255 (default 255).
        shift: fixed-point fractional bits of ``polys``.

    Returns:
        (size, size) float32 mask in [0, 1].
    """
    vals = np.full(len(polys), 255) if values is None else np.asarray(values)

    def draw(canvas: np.ndarray, off: int) -> None:
        o = off << shift
        for poly, v in zip(polys, vals, strict=True):
            cv2.fillPoly(canvas, [poly + o], int(v), cv2.LINE_AA, shift)

    return _wrap_mask(size, draw)


def _scatter(
    size: int,
    rng: np.random.Generator,
    n: int,
    r_lo: float,
    r_hi: float,
    *,
    aspect: tuple[float, float] = (0.5, 1.0),
    rough: float = 0.25,
    k: int = 10,
    values: tuple[int, int] = (255, 256),
) -> np.ndarray:
    """Irregular blobs at uniform random places with log-uniform radii (periodic mask).

    Args:
        size: tile side, px.
        rng: random generator.
        n: number of blobs.
        r_lo: smallest mean radius, px.
        r_hi: largest mean radius, px.
        aspect: range of the minor / major axis ratio.
        rough: relative jitter of the outline.
        k: polygon vertices.
        values: range of fill values (opacity * 255), upper bound exclusive.

    Returns:
        (size, size) float32 mask in [0, 1].
    """
    if n <= 0:
        return np.zeros((size, size), np.float32)
    centres = rng.uniform(0, size, (n, 2))
    radii = np.exp(rng.uniform(math.log(max(r_lo, 0.5)), math.log(max(r_hi, 0.6)), n))
    asp = rng.uniform(aspect[0], aspect[1], n)
    polys = _blob_polygons(rng, centres, radii, aspect=asp, rough=rough, k=k)
    return _draw_polygons(size, polys, rng.integers(values[0], values[1], n))


def _cracks(size: int, rng: np.random.Generator, n: int, length: float, width: float) -> np.ndarray:
    """Branching hairline cracks as jittered random walks (periodic mask).

    Args:
        size: tile side, px.
        rng: random generator.
        n: number of cracks.
        length: typical crack length, px.
        width: line width, px (at least 1).

    Returns:
        (size, size) float32 mask in [0, 1].
    """
    paths = []
    for _ in range(n):
        p = rng.uniform(0, size, 2)
        heading = rng.uniform(0, 2 * np.pi)
        seg = max(2.0, length / 25)
        for _branch in range(int(rng.integers(1, 4))):
            pts = [p.copy()]
            q, h = p.copy(), heading
            for _step in range(int(rng.uniform(0.4, 1.0) * length / seg)):
                h += rng.normal(0, 0.18)
                q = q + seg * np.array([math.cos(h), math.sin(h)])
                pts.append(q.copy())
            paths.append(np.round(np.array(pts) * 4).astype(np.int32))
            p = pts[int(rng.integers(len(pts)))]
            heading = h + rng.choice([-1.0, 1.0]) * rng.uniform(0.5, 1.2)
    th = max(1, int(round(width)))

    def draw(canvas: np.ndarray, off: int) -> None:
        for pts in paths:
            cv2.polylines(canvas, [pts + (off << 2)], False, 255, th, cv2.LINE_AA, 2)

    return _wrap_mask(size, draw)


def _soften(img: np.ndarray, u: float, grain: np.ndarray | None = None) -> np.ndarray:
    """Periodic low-pass of a finished wall image, with optional fine grain added back.

    Detail finer than about 5 mm is far below a camera pixel at the distances the
    walls are seen from (5-11 mm per pixel at 3-6 m); rendered with a few samples per
    pixel it only turns into sampling noise that differs between two views. The blur
    removes it; a faint grain keeps close-ups from looking airbrushed.

    Args:
        img: (size, size, 3) float32 image.
        u: pixel scale factor (``size / 1024``).
        grain: optional (size, size) field added with a small weight after the blur.

    Returns:
        (size, size, 3) float32 image.
    """
    out = ndimage.gaussian_filter(img, (2.5 * u, 2.5 * u, 0), mode="wrap")
    if grain is not None:
        out += (0.01 * grain)[..., None]
    return out


# ------------------------------------------------------------------ wood grain


def _ring_field(size: int, rng: np.random.Generator, ring_px: float, warp: float) -> np.ndarray:
    """Periodic growth-ring coordinate for grain running along x.

    ``frac`` of the result gives position inside a ring; it grows by an integer
    number of rings down the tile, plus a low-frequency warp that bends rings into
    cathedral arches.

    Args:
        size: side, px.
        rng: random generator.
        ring_px: mean ring spacing across the grain, px.
        warp: warp amplitude, in rings.

    Returns:
        (size, size) float32 ring coordinate.
    """
    yy, _ = _coords(size)
    n_rings = max(1, round(size / ring_px))
    big = _periodic_noise(size, rng, size / 2, size / 10, beta=1.5, aniso=6.0)
    small = _periodic_noise(size, rng, size / 16, size / 160, beta=1.0, aniso=10.0)
    return yy * np.float32(n_rings / size) + warp * big + 0.15 * small


def _ring_profile(t: np.ndarray) -> np.ndarray:
    """Latewood darkness in [0, 1] from a ring coordinate (sharp edge each ring)."""
    p = t - np.floor(t)
    return _smoothstep(0.45, 1.0, p) ** 2


def _pores(size: int, rng: np.random.Generator, u: float) -> np.ndarray:
    """Fine streaky pores along x, zero mean, roughly unit std."""
    a = _periodic_noise(size, rng, 16 * u, 1.0, beta=0.6, aniso=10.0)
    b = _periodic_noise(size, rng, 60 * u, 4 * u, beta=1.0, aniso=14.0)
    return 0.8 * a + 0.6 * b


_WOOD_COLOURS = (
    (0.66, 0.47, 0.29),  # oak
    (0.55, 0.34, 0.19),  # cherry
    (0.38, 0.25, 0.15),  # walnut
    (0.76, 0.62, 0.45),  # maple / birch
    (0.60, 0.40, 0.24),  # teak
    (0.62, 0.55, 0.47),  # grey-washed oak
    (0.47, 0.30, 0.18),  # mahogany
)


# ------------------------------------------------------------------ kinds


def _plaster(size: int, rng: np.random.Generator) -> np.ndarray:
    """Painted plaster: trowel relief, limewash mottling, filler patches, holes, scuffs (tileable).

    The wall of a building in use: over a skim coat with trowel smears the paint is
    cloudy at the 5-50 cm scale, filled and sanded repairs and touch-up patches of a
    slightly different shade sit on it, old nail and plug holes (some filled) dot it,
    and scuffs, dirt specks, hairline cracks and water stains add marks of 1-20 cm.

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / _REF_SIZE
    palette = (
        (0.90, 0.88, 0.83),
        (0.86, 0.80, 0.70),
        (0.80, 0.80, 0.78),
        (0.80, 0.85, 0.78),
        (0.79, 0.83, 0.87),
        (0.90, 0.80, 0.72),
        (0.88, 0.85, 0.70),
        (0.84, 0.74, 0.66),
    )
    base = _pick(rng, palette, 0.025)
    base *= min(1.0, 0.80 / float(base.max()))  # leave head-room for light patches and relief

    # trowel strokes: overlapping flat smears (later ones cover earlier ones)
    n_strokes = int(rng.integers(260, 360))
    cx = rng.uniform(0, size, n_strokes)
    cy = rng.uniform(0, size, n_strokes)
    ax = rng.uniform(30, 90, n_strokes) * u
    ay = ax * rng.uniform(0.25, 0.6, n_strokes)
    ang = rng.normal(rng.uniform(0, 180), 40, n_strokes)
    a0 = rng.uniform(0, 360, n_strokes)
    span = rng.uniform(150, 300, n_strokes)
    val = rng.integers(20, 256, n_strokes)

    def draw(canvas: np.ndarray, off: int) -> None:
        for i in range(n_strokes):
            cv2.ellipse(
                canvas,
                (int(cx[i]) + off, int(cy[i]) + off),
                (max(1, int(ax[i])), max(1, int(ay[i]))),
                float(ang[i]),
                float(a0[i]),
                float(a0[i] + span[i]),
                int(val[i]),
                -1,
                cv2.LINE_AA,
            )

    trowel = ndimage.gaussian_filter(_wrap_mask(size, draw), 2.5 * u, mode="wrap")
    stucco = _periodic_noise(size, rng, 40 * u, 2.5 * u + 0.5, beta=0.9)
    pits = _periodic_noise(size, rng, 6 * u, 1.0, beta=0.0)
    height = 0.6 * trowel + 0.06 * stucco - 0.02 * np.maximum(pits - 1.5, 0)
    relief = _shade(height, 3.0)

    # limewash-like cloudy paint at several scales, with brush-mark patches
    coarse = _periodic_noise(size, rng, size / 2, size / 14, beta=1.3)
    cloud = _periodic_noise(size, rng, 120 * u, 10 * u, beta=1.0)
    mottle = _periodic_noise(size, rng, 40 * u, 8 * u, beta=1.0)
    brush = _spots(size, rng, 50 * u, 6 * u, 0.6, 0.5, beta=0.8, aniso=2.5, angle=rng.uniform(0, 3))
    fine = _grain(size, rng)
    wash = 0.9 + 0.35 * np.clip(coarse, -1.5, 1.5)  # how patchy the paint is, varies slowly
    lum = (
        1.0
        + 0.05 * coarse
        + 0.075 * cloud
        + 0.07 * mottle * wash
        + 0.09 * (brush - 0.3) * wash
        + relief
        + 0.015 * fine
    )
    img = base * lum[..., None]
    for ch in range(3):  # subtle hue drift
        img[..., ch] += 0.006 * _periodic_noise(size, rng, size / 3, size / 20, beta=1.5)

    # touch-up paint: patches of a slightly different shade with a soft roller edge
    n_touch = int(rng.integers(25, 45))
    touch = ndimage.gaussian_filter(
        _scatter(size, rng, n_touch, 25 * u, 90 * u, aspect=(0.4, 1.0), rough=0.15, k=8),
        2.0 * u + 0.3,
        mode="wrap",
    )
    shade_col = np.clip(base * rng.uniform(0.86, 0.92) + rng.normal(0, 0.012, 3), 0, 1)
    img = _lerp(img, shade_col * lum[..., None], touch * 0.8)

    # filled and sanded repairs: white filler with a faint sanding halo
    n_fill = int(rng.integers(20, 45))
    filler = _scatter(size, rng, n_fill, 5 * u, 30 * u, aspect=(0.35, 1.0), rough=0.35, k=9)
    filler = ndimage.gaussian_filter(filler, 1.0 * u + 0.3, mode="wrap")
    halo = np.clip(ndimage.gaussian_filter(filler, 7 * u + 0.5, mode="wrap") * 1.6 - filler, 0, 1)
    white = np.float32([0.93, 0.92, 0.89]) * (1.0 + 0.04 * mottle + 0.03 * fine)[..., None]
    img = _lerp(img, img * 1.06, halo)
    img = _lerp(img, white, filler * rng.uniform(0.55, 0.8))

    # old nail and plug holes (dark cores), some filled and sanded (light rings)
    n_holes = int(rng.integers(60, 140))
    hole_c = rng.uniform(0, size, (n_holes, 2))
    hole_r = rng.uniform(1.2, 4.0, n_holes) * u + 0.4
    filled = rng.random(n_holes) < 0.35
    ring_poly = _blob_polygons(
        rng, hole_c[filled], hole_r[filled] * rng.uniform(2.5, 5.0, int(filled.sum())), rough=0.3
    )
    ring = ndimage.gaussian_filter(_draw_polygons(size, ring_poly), 1.2 * u + 0.3, mode="wrap")
    core_poly = _blob_polygons(rng, hole_c, hole_r, rough=0.2, k=7)
    core = _draw_polygons(size, core_poly, rng.integers(120, 256, n_holes))
    core = ndimage.gaussian_filter(core, 0.6 * u + 0.2, mode="wrap")
    img = _lerp(img, white, ring * 0.7)
    hole_col = base * np.float32([0.35, 0.33, 0.32])
    img = _lerp(img, np.broadcast_to(hole_col, img.shape), core)

    # scuffs and smudges (elongated, grey-brown) and dirt specks
    n_scuff = int(rng.integers(30, 60))
    scuff = _scatter(
        size, rng, n_scuff, 8 * u, 40 * u, aspect=(0.12, 0.4), rough=0.3, values=(60, 200)
    )
    scuff = ndimage.gaussian_filter(scuff, 2.0 * u + 0.4, mode="wrap")
    dirt_col = _pick(rng, ((0.42, 0.38, 0.33), (0.35, 0.35, 0.36), (0.45, 0.40, 0.30)), 0.04)
    img = _lerp(img, img * dirt_col * 1.4, scuff)
    specks = _spots(size, rng, 14 * u, 2 * u, 2.2, 0.4, beta=0.3)
    img = _lerp(img, img * 0.6, specks * 0.8)

    # hairline cracks
    cracks = _cracks(size, rng, int(rng.integers(2, 6)), 120 * u, 1.0)
    img = _lerp(img, img * 0.55, cracks * 0.8)

    # water stains: soft blotches with darker tide-marks
    s_field = _periodic_noise(size, rng, size / 3, size / 30, beta=1.4)
    thr = float(rng.uniform(1.3, 1.9))
    stain = _smoothstep(thr, thr + 0.6, s_field)
    tide = np.exp(-(((s_field - thr) / 0.06) ** 2)) * 0.5
    stain_col = _pick(rng, ((0.75, 0.65, 0.45), (0.6, 0.6, 0.58), (0.7, 0.6, 0.5)), 0.03)
    amount = (0.3 * stain + 0.25 * tide) * (0.7 + 0.3 * mottle.clip(-1, 1))
    img = _lerp(img, img * stain_col, amount.astype(np.float32))
    return _soften(img, u, fine)


def _hsv(h: float, s: float, v: float) -> np.ndarray:
    """RGB float32 triple in [0, 1] from OpenCV-style HSV (hue 0-180, s and v in [0, 1])."""
    hsv = np.uint8([[[int(h) % 180, int(np.clip(s, 0, 1) * 255), int(np.clip(v, 0, 1) * 255)]]])
    return cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)[0, 0].astype(np.float32) / 255.0


def _floral_layers(
    size: int, rng: np.random.Generator, u: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Scattered flowers, leaves on vines and buds: masks of the three inks."""
    n_fl = int(rng.integers(70, 120))
    fc = rng.uniform(0, size, (n_fl, 2))
    fr = np.exp(rng.uniform(math.log(14 * u + 2), math.log(48 * u + 3), n_fl))
    n_pet = rng.integers(4, 9, n_fl)
    rot = rng.uniform(0, 2 * np.pi, n_fl)
    pet_w = rng.uniform(0.22, 0.42, n_fl)
    open_ = rng.random(n_fl) < 0.35  # outlined petals instead of filled
    # leaves: 2-4 per flower along a curved stem
    leaves, stems, buds = [], [], []
    for i in range(n_fl):
        a = rng.uniform(0, 2 * np.pi)
        p = fc[i].copy()
        stem = [p.copy()]
        for _ in range(int(rng.integers(3, 7))):
            a += rng.normal(0, 0.5)
            p = p + fr[i] * 0.5 * np.array([math.cos(a), math.sin(a)])
            stem.append(p.copy())
            if rng.random() < 0.6:
                side = a + rng.choice([-1.0, 1.0]) * rng.uniform(0.6, 1.2)
                ln = fr[i] * rng.uniform(0.45, 0.8)
                leaves.append((p + 0.5 * ln * np.array([math.cos(side), math.sin(side)]), ln, side))
        stems.append(np.round(np.array(stem) * 4).astype(np.int32))
        if rng.random() < 0.5:
            buds.append((p, fr[i] * rng.uniform(0.15, 0.3)))
    n_dots = int(rng.integers(100, 200))
    dots = rng.uniform(0, size, (n_dots, 2))
    dot_r = rng.uniform(4.0, 9.0, n_dots) * u + 0.5
    stem_w = max(1, round(2.5 * u))

    def draw_petals(canvas: np.ndarray, off: int) -> None:
        for i in range(n_fl):
            k = int(n_pet[i])
            for j in range(k):
                aj = rot[i] + 2 * np.pi * j / k
                c = fc[i] + off + 0.55 * fr[i] * np.array([math.cos(aj), math.sin(aj)])
                axes = (max(1, int(0.5 * fr[i])), max(1, int(pet_w[i] * fr[i])))
                th = -1 if not open_[i] else max(1, int(0.09 * fr[i]))
                cv2.ellipse(
                    canvas,
                    (int(c[0]), int(c[1])),
                    axes,
                    math.degrees(aj),
                    0,
                    360,
                    255,
                    th,
                    cv2.LINE_AA,
                )

    def draw_leaves(canvas: np.ndarray, off: int) -> None:
        for pts in stems:
            cv2.polylines(canvas, [pts + (off << 2)], False, 255, stem_w, cv2.LINE_AA, 2)
        for c, ln, a in leaves:
            t = np.linspace(0, np.pi, 7)
            along = np.concatenate([np.cos(t), np.cos(t[::-1])]) * 0.5 * ln
            across = np.concatenate([np.sin(t), -np.sin(t[::-1])]) * 0.18 * ln
            x = c[0] + off + along * math.cos(a) - across * math.sin(a)
            y = c[1] + off + along * math.sin(a) + across * math.cos(a)
            poly = np.round(np.stack([x, y], 1) * 4).astype(np.int32)
            cv2.fillPoly(canvas, [poly], 255, cv2.LINE_AA, 2)

    def draw_centres(canvas: np.ndarray, off: int) -> None:
        for i in range(n_fl):
            c = (int(fc[i, 0]) + off, int(fc[i, 1]) + off)
            cv2.circle(canvas, c, max(1, int(0.22 * fr[i])), 255, -1, cv2.LINE_AA)
        for p, r in buds:
            cv2.circle(canvas, (int(p[0]) + off, int(p[1]) + off), max(1, int(r)), 255, -1)
        for (x, y), r in zip(dots, dot_r, strict=True):
            cv2.circle(canvas, (int(x) + off, int(y) + off), max(1, int(r)), 255, -1, cv2.LINE_AA)

    return (
        _wrap_mask(size, draw_petals),
        _wrap_mask(size, draw_leaves),
        _wrap_mask(size, draw_centres),
    )


def _leaf_polygon(c: np.ndarray, length: float, width: float, angle: float) -> np.ndarray:
    """Pointed leaf outline (two circular arcs) in 2-bit fixed point, ``(2 n, 2)`` int32."""
    t = np.linspace(0, np.pi, 9)
    along = np.concatenate([np.cos(t), np.cos(t[::-1])]) * 0.5 * length
    across = np.concatenate([np.sin(t), -np.sin(t[::-1])]) * 0.5 * width
    ca, sa = math.cos(angle), math.sin(angle)
    x = c[0] + along * ca - across * sa
    y = c[1] + along * sa + across * ca
    return np.round(np.stack([x, y], 1) * 4).astype(np.int32)


def _foliage_layers(
    size: int, rng: np.random.Generator, u: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Botanical print: overlapping leaves of many sizes in two tones, with veins."""
    n = int(rng.integers(180, 300))
    c = rng.uniform(0, size, (n, 2))
    length = np.exp(rng.uniform(math.log(20 * u + 3), math.log(90 * u + 4), n))
    width = length * rng.uniform(0.25, 0.5, n)
    ang = rng.normal(rng.uniform(0, np.pi), 0.9, n)
    tone = rng.random(n) < 0.5
    th = max(1, round(2 * u))

    def draw_layer(which: int) -> Callable[[np.ndarray, int], None]:
        def draw(canvas: np.ndarray, off: int) -> None:
            for i in range(n):
                ci = c[i] + off
                if which < 2:
                    if tone[i] == (which == 0):
                        poly = _leaf_polygon(ci, length[i], width[i], ang[i])
                        cv2.fillPoly(canvas, [poly], 255, cv2.LINE_AA, 2)
                else:  # veins: midrib and a few side veins
                    d = np.array([math.cos(ang[i]), math.sin(ang[i])]) * 0.45 * length[i]
                    a, b = ci - d, ci + d
                    pts = np.round(np.stack([a, b]) * 4).astype(np.int32)
                    cv2.polylines(canvas, [pts], False, 255, th, cv2.LINE_AA, 2)
                    for f in (-0.25, 0.05, 0.3):
                        p0 = ci + 2 * f * d
                        for sgn in (-1, 1):
                            va = ang[i] + sgn * 0.8
                            q = p0 + np.array([math.cos(va), math.sin(va)]) * 0.35 * width[i]
                            seg = np.round(np.stack([p0, q]) * 4).astype(np.int32)
                            cv2.polylines(canvas, [seg], False, 255, 1, cv2.LINE_AA, 2)

        return draw

    return tuple(_wrap_mask(size, draw_layer(k)) for k in range(3))  # type: ignore[return-value]


def _geometric_layers(
    size: int, rng: np.random.Generator, u: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mid-century print: scattered discs, rings, lozenges and boomerang arcs."""
    n = int(rng.integers(120, 200))
    c = rng.uniform(0, size, (n, 2))
    r = np.exp(rng.uniform(math.log(8 * u + 2), math.log(40 * u + 3), n))
    kind = rng.integers(0, 4, n)
    layer = rng.integers(0, 3, n)
    ang = rng.uniform(0, 360, n)
    th = np.maximum(1, (r * rng.uniform(0.12, 0.3, n)).astype(int))

    def draw_layer(which: int) -> Callable[[np.ndarray, int], None]:
        def draw(canvas: np.ndarray, off: int) -> None:
            for i in np.nonzero(layer == which)[0]:
                p = (int(c[i, 0]) + off, int(c[i, 1]) + off)
                ri = max(1, int(r[i]))
                if kind[i] == 0:
                    cv2.circle(canvas, p, ri, 255, -1, cv2.LINE_AA)
                elif kind[i] == 1:
                    cv2.circle(canvas, p, ri, 255, int(th[i]), cv2.LINE_AA)
                elif kind[i] == 2:
                    box = cv2.boxPoints(((p[0], p[1]), (2.0 * ri, 0.8 * ri), ang[i]))
                    cv2.fillConvexPoly(canvas, np.round(box).astype(np.int32), 255, cv2.LINE_AA)
                else:
                    cv2.ellipse(
                        canvas,
                        p,
                        (ri, max(1, ri // 2)),
                        ang[i],
                        0,
                        200,
                        255,
                        int(th[i]),
                        cv2.LINE_AA,
                    )

        return draw

    return tuple(_wrap_mask(size, draw_layer(k)) for k in range(3))  # type: ignore[return-value]


def _wallpaper(size: int, rng: np.random.Generator) -> np.ndarray:
    """Printed wallpaper: floral, foliage or geometric motifs, none repeating (tileable).

    Three inks over a grasscloth-like or sponged paper ground with a faint all-over
    background print; each motif is drawn with its own random shape, so no two are
    alike. The busy ground matters: on a plain ground every motif is so distinctive
    that its copy one tile (2.5 m) along the wall still passes the ratio test when the
    true match is not in view. The print has misregistered inks, uneven ink density
    and small voids; the paper has an embossed grain, slight fading, yellowed
    patches, scuffs and faint seams between the strips.

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / _REF_SIZE
    yy, xx = _coords(size)
    dark_ground = rng.random() < 0.3
    hue = float(rng.uniform(0, 180))
    if dark_ground:
        paper = _hsv(hue, rng.uniform(0.25, 0.5), rng.uniform(0.25, 0.4))
        inks = [
            _hsv(hue + rng.normal(0, 8), rng.uniform(0.1, 0.35), rng.uniform(0.5, 0.72)),
            _hsv(hue + rng.uniform(20, 90), rng.uniform(0.3, 0.55), rng.uniform(0.45, 0.65)),
            _hsv(hue + rng.normal(0, 10), rng.uniform(0.1, 0.3), rng.uniform(0.6, 0.8)),
        ]
    else:
        paper = _hsv(hue, rng.uniform(0.04, 0.18), rng.uniform(0.8, 0.92))
        inks = [
            _hsv(hue + rng.normal(0, 8), rng.uniform(0.2, 0.4), rng.uniform(0.5, 0.7)),
            _hsv(hue + rng.uniform(20, 90), rng.uniform(0.2, 0.4), rng.uniform(0.55, 0.78)),
            _hsv(hue + rng.normal(0, 10), rng.uniform(0.25, 0.45), rng.uniform(0.35, 0.55)),
        ]
    style = int(rng.integers(3))
    if style == 0:
        layers = _floral_layers(size, rng, u)
    elif style == 1:
        layers = _foliage_layers(size, rng, u)
    else:
        layers = _geometric_layers(size, rng, u)

    emboss = _shade(_periodic_noise(size, rng, 12 * u, 1.5 * u + 0.5, beta=0.6), 0.06)
    fade = _periodic_noise(size, rng, size / 2, size / 12, beta=1.3)
    if rng.random() < 0.5:  # grasscloth-like ground: streaky fibres
        ground = _periodic_noise(size, rng, 80 * u, 3 * u, beta=0.7, aniso=8.0)
    else:  # sponged ground
        ground = _periodic_noise(size, rng, 40 * u, 4 * u, beta=0.6)
    img = paper * (1.0 + emboss + 0.04 * fade + 0.07 * ground)[..., None]
    # faint all-over background print ("ditsy" sprigs) behind the main motifs
    ditsy = _scatter(
        size,
        rng,
        int(rng.integers(1200, 1800)),
        3 * u + 0.5,
        7 * u + 0.7,
        aspect=(0.3, 0.9),
        rough=0.3,
        k=7,
        values=(60, 110),
    )
    img = _lerp(img, np.broadcast_to(inks[int(rng.integers(3))], img.shape), ditsy)
    for k, (mask, ink) in enumerate(zip(layers, inks, strict=True)):
        shift = rng.integers(-2, 3, 2) * u if k > 0 else np.zeros(2)  # misregistration
        m = np.roll(mask, (round(shift[0]), round(shift[1])), axis=(0, 1))
        m = ndimage.gaussian_filter(m, 0.6 * u + 0.2, mode="wrap")
        density = 0.85 + 0.12 * _periodic_noise(size, rng, 30 * u, 3 * u, beta=0.8)
        voids = _spots(size, rng, 8 * u + 1, 2 * u, 2.4, 0.4, beta=0.3)
        ink_img = ink * (1.0 + 0.03 * _white(size, rng, 1.0))[..., None]
        img = _lerp(img, ink_img, np.clip(m * density * (1.0 - 0.7 * voids), 0, 1))

    # strip seams (whole number of strips per tile) and slight per-strip tone
    n_strips = int(rng.choice([4, 5]))
    pw = size / n_strips
    strip = np.minimum((xx / pw).astype(np.int32), n_strips - 1)
    tone = rng.normal(1.0, 0.015, n_strips).astype(np.float32)[strip]
    seam = np.exp(-((_dist_to_lines(xx, pw, pw / 3) / (0.8 * u + 0.3)) ** 2))
    img = img * np.broadcast_to(tone * (1.0 - 0.12 * seam), (size, size))[..., None]
    # yellowed patches and a few scuffs
    stain = _spots(size, rng, size / 4, size / 30, 1.4, 0.8, beta=1.3)
    img = _lerp(img, img * np.float32([0.92, 0.86, 0.72]), stain * 0.4)
    scuff = _scatter(
        size, rng, int(rng.integers(15, 40)), 6 * u, 30 * u, aspect=(0.1, 0.3), values=(40, 140)
    )
    scuff = ndimage.gaussian_filter(scuff, 2 * u + 0.4, mode="wrap")
    return _soften(_lerp(img, img * 0.7, scuff), u, _grain(size, rng))


def _brick(size: int, rng: np.random.Generator) -> np.ndarray:
    """Brick wall in running bond, raw or painted, with per-brick variation and chips (tileable).

    Bricks of about 23 x 7.5 cm (whole numbers per tile) with wobbly recessed mortar
    joints. Raw bricks vary in tone and colour from brick to brick (some burnt dark,
    some pale), carry sandy pits, iron spots, lime nodules and fire flashes, with
    remnants of old plaster here and there; painted walls show the paint over the
    same relief, the brick tone faintly through it, and flaked patches. Chipped
    arrises show as dark notches along the bed joints; damp patches and
    efflorescence span several bricks.

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / _REF_SIZE
    yy, xx = _coords(size)
    n_rows = 2 * max(1, round(int(rng.choice([32, 34])) * size / 2048))  # even: running bond
    n_cols = max(1, int(rng.choice([10, 11, 12])) * size // 1024)
    ph, pw = size / n_rows, size / n_cols
    # joint wobble: brick edges are not ruler-straight
    wob_y = 0.03 * ph * _periodic_noise(size, rng, 80 * u, 10 * u, beta=1.0)
    wob_x = 0.015 * pw * _periodic_noise(size, rng, 80 * u, 10 * u, beta=1.0)
    y = yy + wob_y + ph / 2  # bed joints (and head joints, below) clear of the tile edge
    row = np.floor(y / ph).astype(np.int32)
    x = xx + wob_x + (row % 2) * (pw / 2) + rng.uniform(0.15, 0.35) * pw
    col = np.floor(x / pw).astype(np.int32)
    bid = (row % n_rows) * n_cols + (col % n_cols)
    fy = y / ph - row  # position inside the brick, 0..1
    fx = x / pw - col
    dy_edge = np.minimum(fy, 1.0 - fy) * ph  # px to the nearest bed joint
    dx_edge = np.minimum(fx, 1.0 - fx) * pw
    joint = max(1.2, rng.uniform(0.1, 0.15) * ph) / 2  # half joint width
    d_edge = np.minimum(dy_edge, dx_edge)
    rough = 0.6 * u * _periodic_noise(size, rng, 12 * u, 2 * u, beta=0.5)
    face = _smoothstep(joint - 0.6, joint + 0.6, d_edge + rough)  # 1 on brick, 0 in mortar

    n_b = n_rows * n_cols
    painted = rng.random() < 0.35
    brick_pal = (
        (0.70, 0.36, 0.24),
        (0.62, 0.30, 0.21),
        (0.78, 0.50, 0.33),
        (0.56, 0.34, 0.26),
        (0.78, 0.66, 0.48),
        (0.66, 0.43, 0.31),
    )
    main = int(rng.integers(len(brick_pal)))
    pick = np.where(rng.random(n_b) < 0.8, main, rng.integers(0, len(brick_pal), n_b))
    cols = np.asarray(brick_pal, np.float32)[pick]
    cols *= rng.lognormal(0.0, 0.16, n_b).astype(np.float32)[:, None]  # burnt / pale bricks
    cols += rng.normal(0.0, 0.012, (n_b, 3)).astype(np.float32)
    brick = cols[bid]

    # per-brick texture: sandy pits, fire flash across the face, lime bloom
    sand = _periodic_noise(size, rng, 8 * u, 1.0, beta=0.4)
    pits = _spots(size, rng, 10 * u + 1, 2 * u, 2.0, 0.3, beta=0.3)
    flash = _periodic_noise(size, rng, 120 * u, 16 * u, beta=1.0)
    flash_amt = rng.uniform(-0.18, 0.18, n_b).astype(np.float32)[bid]
    speck = _spots(size, rng, 16 * u, 4 * u, 1.8, 0.4, beta=0.3)
    iron = _spots(size, rng, 24 * u, 3 * u, 2.0, 0.3, beta=0.4)
    lime = _spots(size, rng, 20 * u, 3 * u, 2.3, 0.3, beta=0.4)
    lum = 1.0 + 0.06 * sand + flash_amt * np.clip(flash, -1.5, 1.5) - 0.35 * pits
    brick = brick * lum[..., None]
    brick = _lerp(brick, brick * 0.55, np.maximum(speck * 0.8, iron * 0.7))
    brick = _lerp(brick, np.broadcast_to(np.float32([0.85, 0.82, 0.75]), brick.shape), lime * 0.7)

    # chipped corners and arrises: dark notches that eat into the face
    n_chip = int(rng.integers(120, 240))
    cy_ = (rng.integers(0, n_rows, n_chip) + rng.choice([0.0, 1.0], n_chip) - 0.5) * ph
    cx_ = rng.uniform(0, size, n_chip)
    chip = _draw_polygons(
        size,
        _blob_polygons(
            rng,
            np.stack([cx_, cy_], 1),
            rng.uniform(3, 9, n_chip) * u + 0.5,
            aspect=rng.uniform(0.4, 0.8, n_chip),
            rough=0.35,
            k=7,
        ),
    )
    chip = chip * _smoothstep(joint + 2.5, joint - 0.5, dy_edge)  # only along bed joints
    brick = _lerp(brick, brick * 0.55, chip)

    mortar_col = _pick(rng, ((0.70, 0.68, 0.62), (0.60, 0.58, 0.55), (0.78, 0.75, 0.68)), 0.03)
    mortar = mortar_col * (1.0 + 0.1 * sand + 0.06 * _white(size, rng, 0.8))[..., None]
    # relief: bricks stand proud of the recessed joints
    relief = _shade(ndimage.gaussian_filter(face, 1.2 * u + 0.3, mode="wrap") * 3.0, 0.35)
    img = _lerp(mortar * (0.8 + 0.2 * face)[..., None], brick, face)
    img = img * (1.0 + relief)[..., None]

    if painted:
        paint = _pick(
            rng,
            ((0.88, 0.87, 0.83), (0.82, 0.80, 0.74), (0.66, 0.68, 0.66), (0.74, 0.78, 0.72)),
            0.02,
        )
        under = np.mean(img, axis=2, keepdims=True)  # brick tone shows through thin paint
        painted_img = paint * (0.7 + 0.45 * under / max(float(under.mean()), 1e-3))
        recess = 0.72 + 0.28 * ndimage.gaussian_filter(face, 1.5 * u + 0.3, mode="wrap")
        painted_img = painted_img * (recess * (1.0 + 1.4 * relief + 0.04 * sand))[..., None]
        flake = _spots(size, rng, 80 * u, 6 * u, 1.1, 0.12, beta=0.9)
        flake = flake * _smoothstep(-0.3, 0.6, _periodic_noise(size, rng, size / 3, size / 20))
        img = _lerp(painted_img, img, flake)
        edge = _smoothstep(0.05, 0.4, flake) * (1 - _smoothstep(0.6, 0.95, flake))
        img = img * (1.0 - 0.25 * edge)[..., None]
    else:  # remnants of old plaster and mortar smears on exposed brick
        residue = _spots(size, rng, 150 * u, 6 * u, 0.8, 0.2, beta=1.0)
        residue = residue * _smoothstep(0.0, 0.8, _periodic_noise(size, rng, size / 2, size / 12))
        plaster = _pick(rng, ((0.82, 0.80, 0.75), (0.74, 0.72, 0.68), (0.86, 0.82, 0.72)), 0.03)
        plaster = plaster * (1.0 + 0.08 * sand + 0.05 * flash)[..., None]
        img = _lerp(img, plaster, residue * rng.uniform(0.7, 0.95))

    # soot / damp patches and white efflorescence over several bricks
    damp = _spots(size, rng, size / 4, size / 25, 1.0, 1.0, beta=1.3)
    img = _lerp(img, img * 0.7, damp * 0.5)
    bloom = _spots(size, rng, 60 * u, 6 * u, 1.6, 0.6, beta=0.9)
    img = _lerp(img, np.broadcast_to(np.float32([0.88, 0.87, 0.84]), img.shape), bloom * 0.45)
    return _soften(img, u, _grain(size, rng))


def _concrete(size: int, rng: np.random.Generator) -> np.ndarray:
    """Fair-faced formwork concrete: panels or boards, tie holes, blowholes, stains (tileable).

    Either plywood formwork panels (seams, a regular pattern of tie holes, some
    plugged) or board-marked concrete (horizontal boards with a wood-grain imprint).
    Both carry per-pour tone differences, release-agent clouding, blowholes of a few
    millimetres to 2 cm, exposed aggregate, grout leaks at the seams and water
    streaks.

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / _REF_SIZE
    yy, xx = _coords(size)
    base = _pick(
        rng,
        ((0.62, 0.62, 0.60), (0.66, 0.64, 0.60), (0.56, 0.57, 0.58), (0.70, 0.69, 0.66)),
        0.03,
    )
    boards = rng.random() < 0.4
    if boards:
        nx, ny = 1, int(rng.choice([16, 18, 20]))
    else:
        nx, ny = ((2, 1), (1, 2), (2, 2))[int(rng.integers(3))]
    px, py = size / nx, size / ny
    tid = np.minimum((yy / py).astype(np.int32), ny - 1) * nx + np.minimum(
        (xx / px).astype(np.int32), nx - 1
    )
    tone = rng.normal(1.0, 0.05, nx * ny).astype(np.float32)[tid]

    coarse = _periodic_noise(size, rng, size / 2, size / 12, beta=1.3)
    cloud = _periodic_noise(size, rng, 100 * u, 8 * u, beta=1.0)
    cloud2 = _spots(size, rng, 50 * u, 8 * u, 0.8, 0.5, beta=0.8)
    sand = _periodic_noise(size, rng, 6 * u, 1.0, beta=0.3)
    trowel = _periodic_noise(size, rng, 30 * u, 4 * u, beta=0.6)  # fine laitance mottling
    lum = tone * (1.0 + 0.05 * coarse + 0.09 * cloud + 0.05 * sand + 0.06 * trowel)
    lum = lum - 0.11 * cloud2
    if boards:
        grain = _periodic_noise(size, rng, 60 * u, 2 * u, beta=0.8, aniso=12.0)
        lum = lum + 0.05 * grain
        # board edges a little proud or sunk, alternately
        dy_b = _dist_to_lines(yy, py)
        lip = np.exp(-(((dy_b - 1.5 * u) / (1.5 * u + 0.3)) ** 2)) * rng.choice([-1.0, 1.0])
        lum = lum + 0.06 * lip
    img = base * lum[..., None]

    # seams between panels / boards: a dark line with a fin of leaked grout
    d_seam = np.minimum(
        np.abs(_dist_to_lines(yy, py)), np.abs(_dist_to_lines(xx, px)) if nx > 1 else 1e6
    )
    d_seam = np.broadcast_to(d_seam, (size, size))
    wig = 1.2 * u * _periodic_noise(size, rng, 40 * u, 4 * u, beta=0.8)
    seam = np.exp(-(((d_seam + wig) / (1.0 * u + 0.4)) ** 2))
    leak = _smoothstep(0.3, 1.2, _periodic_noise(size, rng, 30 * u, 3 * u, beta=0.7))
    leak = leak * np.exp(-((d_seam / (8 * u + 1)) ** 2))
    img = img * (1.0 - 0.35 * seam - 0.15 * leak)[..., None]

    # tie holes in a grid on each panel: dark cone or a grey plug with a ring
    if not boards:
        hx = round(4 / nx) + int(rng.integers(0, 2)) * (2 // nx)
        hy = round(4 / ny)
        centres, plugged = [], []
        for r in range(ny):
            for c in range(nx):
                for j in range(hy):
                    for i in range(hx):
                        centres.append(((c + (i + 0.5) / hx) * px, (r + (j + 0.5) / hy) * py))
                        plugged.append(rng.random() < 0.5)
        cen = np.asarray(centres) + rng.normal(0, 2 * u, (len(centres), 2))
        plug = np.asarray(plugged)
        rad = rng.uniform(7, 10, len(cen)) * u + 0.8
        ring = _draw_polygons(size, _blob_polygons(rng, cen, rad * 1.5, rough=0.05, k=16))
        hole = _draw_polygons(size, _blob_polygons(rng, cen, rad, rough=0.05, k=16))
        plug_m = _draw_polygons(
            size, _blob_polygons(rng, cen[plug], rad[plug] * 0.95, rough=0.05, k=16)
        )
        img = img * (1.0 - 0.2 * np.clip(ring - hole, 0, 1))[..., None]
        img = _lerp(img, img * 0.25, hole)
        plug_col = base * rng.uniform(0.75, 0.95)
        img = _lerp(img, np.broadcast_to(plug_col, img.shape), plug_m)

    # blowholes (bug holes): many small dark pits with a light lower lip, denser in places
    n_bh = int(rng.integers(700, 1100))
    dens = _periodic_noise(size, rng, size / 3, size / 20, beta=1.2)
    cand = rng.uniform(0, size, (4 * n_bh, 2))
    keep = rng.random(4 * n_bh) < 0.06 + 0.94 * _smoothstep(
        -0.5, 1.5, dens[cand[:, 1].astype(int) % size, cand[:, 0].astype(int) % size]
    )
    cen = cand[keep][:n_bh]
    rad = np.exp(rng.normal(math.log(3.0 * u + 0.5), 0.35, len(cen)))
    big = rng.random(len(cen)) < 0.2
    rad = np.where(big, rng.uniform(5, 9, len(cen)) * u + 0.8, np.minimum(rad, 6 * u + 1))
    bh = _draw_polygons(
        size,
        _blob_polygons(rng, cen, rad, aspect=rng.uniform(0.65, 1.0, len(cen)), rough=0.15, k=10),
        rng.integers(150, 256, len(cen)),
    )
    lip = np.clip(np.roll(bh, (max(1, round(1.5 * u)), 0), axis=(0, 1)) - bh, 0, 1)
    img = img * (1.0 + 0.25 * lip)[..., None]
    img = _lerp(img, img * 0.4, bh)

    # exposed aggregate and fine pits
    agg = _spots(size, rng, 30 * u, 5 * u, 1.9, 0.3, beta=0.5)
    agg_col = _pick(rng, ((0.45, 0.44, 0.42), (0.78, 0.76, 0.72), (0.55, 0.50, 0.45)), 0.05)
    img = _lerp(img, np.broadcast_to(agg_col, img.shape), agg * 0.6)
    # rust / water streaks running down, and efflorescence
    streak_src = _spots(size, rng, 40 * u, 6 * u, 2.0, 0.5, beta=0.8)
    streak = streak_src.copy()
    step = max(1, int(4 * u))
    for k in range(1, 16):
        streak = np.maximum(streak, np.roll(streak_src, k * step, axis=0) * (0.9**k))
    streak = streak * _smoothstep(-0.8, 0.6, _periodic_noise(size, rng, 8 * u, 2, aniso=0.15))
    img = _lerp(img, img * np.float32([0.78, 0.72, 0.64]), streak * 0.45)
    bloom = _spots(size, rng, size / 5, size / 40, 1.4, 0.8, beta=1.2)
    img = _lerp(img, np.broadcast_to(np.float32([0.85, 0.85, 0.83]), img.shape), bloom * 0.35)
    img = np.roll(img, (round(py / 2), round(px / 2)), axis=(0, 1))  # seams off the tile edge
    return _soften(img, u, _grain(size, rng))


def _wood_floor(size: int, rng: np.random.Generator) -> np.ndarray:
    """Plank floor: staggered planks with rings, pores, knots, per-plank tone, seams (tileable).

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / _REF_SIZE
    yy, xx = _coords(size)
    n_rows = int(rng.choice([10, 12, 14, 16]))
    pitch = size / n_rows
    # plank end joints per row (repeat exactly once per tile)
    max_seg = 3
    joints = np.zeros((n_rows, max_seg), np.float32)
    n_seg = rng.integers(1, max_seg + 1, n_rows)
    for r in range(n_rows):
        m = int(n_seg[r])
        base = rng.uniform(0, size)
        js = base + np.arange(m) * size / m + rng.uniform(-0.15, 0.15, m) * size / m
        js = js % size
        margin = 6 * u + 2  # keep joints off the wrap line so the tile edge is plain wood
        js = np.where(np.abs(_dist_to_lines(js, size)) < margin, js + 2 * margin, js)
        js = np.sort(js % size)
        joints[r, :m] = js
        joints[r, m:] = js[-1]
    seg = np.zeros((size, size), np.int32)
    dx_joint = np.full((size, size), 1e6, np.float32)
    for r in range(n_rows):
        m = int(n_seg[r])
        js = joints[r, :m]
        rows = slice(int(round(r * pitch)), int(round((r + 1) * pitch)))
        k = np.searchsorted(js, xx[0], side="right") % m
        seg[rows] = (r * max_seg + k)[None, :]
        d = np.min(np.abs(_dist_to_lines(xx[0][None, :], size, js[:, None])), axis=0)
        dx_joint[rows] = d[None, :]
    n_planks = n_rows * max_seg

    tone = rng.normal(1.0, 0.12, n_planks).astype(np.float32)
    warmth = rng.normal(0.0, 0.02, n_planks).astype(np.float32)
    hue = warmth[:, None] * np.float32([1.0, 0.2, -0.8])
    shift = rng.integers(0, size, n_planks)
    field_pick = rng.integers(0, 2, n_planks)

    base = _pick(rng, _WOOD_COLOURS[:2] + _WOOD_COLOURS[3:6], 0.04)
    ring_px = float(rng.uniform(9, 16)) * u
    fields = [_ring_field(size, rng, ring_px * f, float(rng.uniform(2.0, 5.0))) for f in (1.0, 1.3)]
    pores = _pores(size, rng, u)
    ys = (np.broadcast_to(yy.astype(np.int32), (size, size)) + shift[seg]) % size
    xs = np.broadcast_to(xx.astype(np.int32), (size, size))
    t = np.where(field_pick[seg] == 0, fields[0][ys, xs], fields[1][ys, xs])
    p = pores[ys, xs]
    fleck_field = _periodic_noise(size, rng, 24 * u, 3 * u, beta=0.4, aniso=3.0)
    fleck = _smoothstep(2.0, 2.6, fleck_field[ys, xs])

    # knots: rings swirl around a dark core
    knot_core = np.zeros((size, size), np.float32)
    for _ in range(int(rng.integers(6, 14))):
        r = int(rng.integers(n_rows))
        ky = (r + 0.5 + rng.uniform(-0.2, 0.2)) * pitch
        kx = rng.uniform(0, size)
        sy = pitch * rng.uniform(0.06, 0.14)
        sx = sy * rng.uniform(1.3, 2.5)
        dy = _dist_to_lines(yy, size, ky) / sy
        dxk = _dist_to_lines(xx, size, kx) / sx
        r2 = dy * dy + dxk * dxk
        t = t + rng.uniform(1.5, 3.5) * np.exp(-0.35 * r2)
        knot_core = np.maximum(knot_core, np.exp(-1.2 * r2 * r2))

    late = _ring_profile(t)
    figure = _periodic_noise(size, rng, pitch, 6 * u, beta=1.0, aniso=4.0)
    lum = (1.12 - 0.42 * late) * (1.0 + 0.15 * p + 0.09 * figure)
    lum *= (1.0 - 0.55 * knot_core) * (1.0 - 0.4 * fleck)
    coarse = _periodic_noise(size, rng, size / 2, size / 10, beta=1.2)
    lum *= 1.0 + 0.04 * coarse
    img = (base * tone[seg][..., None] + hue[seg]) * lum[..., None]

    # wear: dark scuffs, dents and dark flecks of dirt in the grain
    scuff = _scatter(
        size,
        rng,
        int(rng.integers(80, 160)),
        6 * u + 0.5,
        30 * u + 1,
        aspect=(0.1, 0.35),
        values=(50, 160),
    )
    img = _lerp(img, img * 0.6, ndimage.gaussian_filter(scuff, 1.5 * u + 0.3, mode="wrap"))
    dents = _spots(size, rng, 16 * u, 3 * u, 2.1, 0.3, beta=0.4)
    img = _lerp(img, img * 0.65, dents * 0.8)

    # seams between planks and at the end joints, with a small bevel highlight
    dy_row = _dist_to_lines(yy, pitch)
    w = max(0.8, 1.4 * u)
    seam = np.maximum(np.exp(-((dy_row / w) ** 2)), np.exp(-((dx_joint / w) ** 2)))
    bevel = np.exp(-(((dy_row - 2.2 * w) / w) ** 2)) * 0.08
    img *= (1.0 - 0.6 * seam + bevel)[..., None]
    img += 0.02 * _grain(size, rng)[..., None]
    return np.roll(img, round(pitch / 2), axis=0)  # plank seams away from the tile edge


def _tiles(size: int, rng: np.random.Generator) -> np.ndarray:
    """Floor tiles: terrazzo/granite/stone faces, per-tile tone, bevels, grout (tileable).

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / _REF_SIZE
    yy, xx = _coords(size)
    n = int(rng.choice([4, 5, 6, 8]))
    pitch = size / n
    iy = np.minimum((yy / pitch).astype(np.int32), n - 1)
    ix = np.minimum((xx / pitch).astype(np.int32), n - 1)
    tid = iy * n + ix
    palette = (
        (0.72, 0.71, 0.68),
        (0.82, 0.76, 0.66),
        (0.68, 0.42, 0.30),
        (0.86, 0.86, 0.84),
        (0.45, 0.46, 0.48),
        (0.62, 0.64, 0.60),
        (0.78, 0.70, 0.56),
    )
    base = _pick(rng, palette, 0.03)
    tone = rng.normal(1.0, 0.12, n * n).astype(np.float32)
    hue = (rng.normal(0.0, 0.012, n * n)[:, None] * np.float32([1.0, 0.3, -0.7])).astype(np.float32)
    img = np.broadcast_to(base * tone[tid][..., None] + hue[tid], (size, size, 3)).copy()

    mottle = _periodic_noise(size, rng, pitch / 2, 8 * u, beta=1.0)
    fine = _grain(size, rng)
    speck = _periodic_noise(size, rng, 5 * u, 1.0, beta=0.2)
    img *= (1.0 + 0.1 * mottle + 0.04 * fine + 0.03 * speck)[..., None]

    chip_palette = (
        (0.12, 0.12, 0.13),
        (0.95, 0.94, 0.90),
        (0.55, 0.30, 0.22),
        (0.50, 0.50, 0.50),
        (0.85, 0.78, 0.62),
        (0.30, 0.34, 0.30),
        (0.70, 0.62, 0.55),
    )
    style = int(rng.integers(3))
    if style == 0:  # terrazzo: stone chips of several sizes and colours
        layers = ((26 * u, 1.3), (14 * u, 1.45), (8 * u, 1.6), (4 * u, 1.8))
    elif style == 1:  # granite-like dense speckle
        layers = ((32 * u, 1.5), (16 * u, 1.4), (8 * u, 1.4), (4 * u, 1.6))
    else:  # marble-like stone with veins and sparse inclusions
        layers = ((24 * u, 1.8), (12 * u, 1.8), (5 * u, 1.9))
        vein = np.zeros((size, size), np.float32)
        for lo, width, amp in ((size / 3, 0.06, 1.0), (size / 8, 0.05, 0.7), (60 * u, 0.06, 0.5)):
            v_field = _periodic_noise(size, rng, lo, 6 * u, beta=1.2)
            v_field += 0.3 * _periodic_noise(size, rng, 40 * u, 3 * u, beta=0.8)
            vein = np.maximum(vein, amp * np.exp(-((v_field / width) ** 2)))
        vein_col = base * (0.45 if float(base.mean()) > 0.5 else 1.8)
        img = _lerp(img, np.broadcast_to(vein_col, img.shape), vein * 0.7)
        img *= (1.0 + 0.08 * _periodic_noise(size, rng, 60 * u, 6 * u, beta=1.0))[..., None]
    for lo, thr in layers:
        n_k = _periodic_noise(size, rng, lo, max(1.0, lo / 5), beta=0.3)
        chip = _smoothstep(thr, thr + 0.2, n_k)
        col = _pick(rng, chip_palette, 0.04)
        chip_img = col * (1.0 + 0.15 * fine)[..., None]
        img = _lerp(img, chip_img, chip * 0.85)

    # grout and tile bevel
    dy = np.abs(_dist_to_lines(yy, pitch))
    dx = np.abs(_dist_to_lines(xx, pitch))
    d = np.minimum(dy, dx)
    gw = max(1.0, 2.2 * u)
    grout = 1.0 - _smoothstep(gw, gw + 1.0, d)
    bevel = 1.0 - 0.15 * np.exp(-(((d - gw) / (2.5 * u + 0.5)) ** 2))
    img *= bevel[..., None]
    grout_col = _pick(rng, ((0.55, 0.54, 0.52), (0.70, 0.68, 0.64), (0.30, 0.30, 0.31)), 0.03)
    grout_img = grout_col * (1.0 + 0.12 * fine)[..., None]
    out = _lerp(img, grout_img, grout)
    return np.roll(out, (round(pitch / 2), round(pitch / 2)), axis=(0, 1))


def _carpet(size: int, rng: np.random.Generator) -> np.ndarray:
    """Carpet: fibres, tufts, heathered flecks over a woven pattern (tileable).

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / _REF_SIZE
    yy, xx = _coords(size)
    palette = (
        (0.30, 0.31, 0.33),
        (0.22, 0.28, 0.42),
        (0.42, 0.18, 0.20),
        (0.62, 0.56, 0.46),
        (0.25, 0.35, 0.28),
        (0.38, 0.42, 0.48),
        (0.45, 0.36, 0.28),
    )
    c1 = _pick(rng, palette, 0.04)
    c2 = np.clip(
        c1 * rng.choice([0.5, 0.6, 1.5, 1.7]) + rng.normal(0, 0.025, 3), 0.03, 0.95
    ).astype(np.float32)

    style = int(rng.integers(4))
    if style == 0:  # carpet tiles, quarter turned: streaky pile, a tone per tile
        n = 5
        pitch = size / n
        iy = np.minimum((yy / pitch).astype(np.int32), n - 1)
        ix = np.minimum((xx / pitch).astype(np.int32), n - 1)
        parity = (iy + ix) % 2
        sx = _periodic_noise(size, rng, 40 * u, 3 * u, beta=0.8, aniso=6.0, angle=0.0)
        sy = _periodic_noise(size, rng, 40 * u, 3 * u, beta=0.8, aniso=6.0, angle=np.pi / 2)
        tile_tone = rng.normal(0.0, 0.15, n * n).astype(np.float32)[iy * n + ix]
        pattern = 0.45 + 0.3 * np.where(parity == 0, sx, sy) + tile_tone
        seam = np.minimum(np.abs(_dist_to_lines(yy, pitch)), np.abs(_dist_to_lines(xx, pitch)))
        pattern = np.maximum(pattern * 0.9, np.exp(-((seam / (1.5 * u + 0.3)) ** 2)))
    elif style == 1:  # contract carpet with a scattered dash ("confetti") pattern
        dashes = _scatter(
            size,
            rng,
            int(rng.integers(700, 1100)),
            4 * u + 0.5,
            16 * u + 1,
            aspect=(0.15, 0.45),
            rough=0.2,
            k=8,
            values=(150, 256),
        )
        pattern = 0.25 * _smoothstep(-1.0, 1.5, _periodic_noise(size, rng, 60 * u, 8 * u)) + dashes
    elif style == 2:  # irregular stripes
        k = int(rng.integers(3, 9))
        phase = _periodic_noise(
            size, rng, size / 2, size / 10, beta=1.5, aniso=3.0, angle=np.pi / 2
        )
        s = np.sin(2 * np.pi * (xx * k / size + 0.05 * phase))
        s2 = np.sin(2 * np.pi * (xx * 3 * k / size + 0.15 * phase + rng.uniform()))
        pattern = _smoothstep(0.2, 0.5, s) + 0.6 * _smoothstep(0.6, 0.8, s2) * (s < 0)
        if rng.random() < 0.5:
            pattern = pattern.T
    else:  # mottled blobs
        blob = _periodic_noise(size, rng, 40 * u, 8 * u, beta=0.8)
        pattern = _smoothstep(0.2, 0.9, blob)
    pattern = np.broadcast_to(pattern, (size, size)).astype(np.float32)
    # two-tone heathered yarn: irregular flecks of 1-4 cm in the second colour
    heather = _spots(size, rng, 60 * u, 8 * u, 0.9, 0.4, beta=0.7, aniso=1.5) * 0.7
    pattern = np.clip(pattern, 0, 1)
    pattern = pattern + heather * (1.0 - 2.0 * pattern)

    img = _lerp(
        np.broadcast_to(c1, (size, size, 3)),
        np.broadcast_to(c2, (size, size, 3)),
        np.clip(pattern, 0, 1),
    )
    fibres = sum(
        _periodic_noise(size, rng, 6 * u, 1.0, beta=0.2, aniso=3.0, angle=a)
        for a in (0.3, 1.35, 2.4)
    )
    tufts_per = size / max(8, round(size / (5 * u)))
    tufts = np.sin(np.pi * xx / tufts_per) ** 2 * np.sin(np.pi * yy / tufts_per) ** 2
    wear = _periodic_noise(size, rng, size / 2, size / 12, beta=1.3)
    medium = _periodic_noise(size, rng, 30 * u, 5 * u, beta=1.0)
    lum = 1.0 + 0.08 * fibres + 0.12 * (tufts - 0.25) + 0.06 * wear + 0.1 * medium
    img = img * lum[..., None]
    # heathered yarn: tufts of lighter / darker / accent colour, a few mm to a few cm
    accents = (
        (0.85, 0.80, 0.68),
        (0.08, 0.08, 0.10),
        (0.62, 0.22, 0.20),
        (0.30, 0.50, 0.72),
        (0.75, 0.62, 0.25),
    )
    for lo, thr, amt in ((36 * u, 1.5, 0.6), (16 * u, 1.4, 0.7), (8 * u, 1.5, 0.7)):
        blob = _periodic_noise(
            size, rng, lo, max(1.0, lo / 4), beta=0.3, aniso=1.6, angle=float(rng.uniform(0, np.pi))
        )
        m = _smoothstep(thr, thr + 0.35, blob)
        if rng.random() < 0.5:
            col = np.broadcast_to(_pick(rng, accents, 0.05), img.shape)
        else:
            col = img * np.float32(rng.choice([0.45, 1.6]))
        img = _lerp(img, col, m * amt * (1.0 + 0.3 * fibres.clip(-1, 1)))
    img = img + (0.02 * fibres)[..., None]
    return np.roll(img, (size // 10, size // 10), axis=(0, 1))


def _ceiling(size: int, rng: np.random.Generator) -> np.ndarray:
    """Acoustic ceiling: tegular tiles with fissures and pinholes in a T-bar grid (tileable).

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / _REF_SIZE
    yy, xx = _coords(size)
    nx = 4
    ny = int(rng.choice([2, 4]))
    px, py = size / nx, size / ny
    tid = np.minimum((yy / py).astype(np.int32), ny - 1) * nx + np.minimum(
        (xx / px).astype(np.int32), nx - 1
    )
    base = _pick(rng, ((0.86, 0.86, 0.84), (0.88, 0.87, 0.82), (0.83, 0.84, 0.85)), 0.02)
    tone = rng.normal(1.0, 0.025, nx * ny).astype(np.float32)
    yellow = np.clip(rng.normal(0, 0.02, nx * ny), 0, None).astype(np.float32)

    # fissures: worm-like grooves along the zero set of band-passed noise
    f1 = _periodic_noise(size, rng, 26 * u, 3 * u, beta=0.5)
    f2 = _periodic_noise(size, rng, 14 * u, 2 * u, beta=0.5)
    patch = _periodic_noise(size, rng, 50 * u, 10 * u)
    fissure = np.maximum(
        np.exp(-((f1 / 0.12) ** 2)) * _smoothstep(-0.3, 0.4, patch),
        np.exp(-((f2 / 0.09) ** 2)) * _smoothstep(0.2, 0.9, -patch),
    )
    # perforation pinholes
    holes = rng.random((size, size), dtype=np.float32) < 0.012 / (u * u + 1e-6) * u * u
    holes_f = ndimage.gaussian_filter(holes.astype(np.float32), 0.7 * u + 0.3, mode="wrap")
    holes_f /= max(float(holes_f.max()), 1e-6)
    speck = _grain(size, rng)
    relief = _shade(_periodic_noise(size, rng, 10 * u, 1.2, beta=0.6), 0.05)
    coarse = _periodic_noise(size, rng, size / 2, size / 12, beta=1.3)
    lum = (1.0 + 0.03 * speck + relief + 0.02 * coarse) * tone[tid]
    lum *= 1.0 - 0.35 * fissure - 0.55 * holes_f
    img = base * lum[..., None]
    img[..., 2] -= yellow[tid] * 2.0

    # water stain on some tiles
    s = _periodic_noise(size, rng, size / 3, size / 25, beta=1.4)
    thr = float(rng.uniform(1.6, 2.4))
    stain = _smoothstep(thr, thr + 0.4, s) * 0.12 + np.exp(-(((s - thr) / 0.05) ** 2)) * 0.1
    img = _lerp(img, img * np.array([0.85, 0.72, 0.5], np.float32), stain)

    # tegular edges and the T-bar grid
    dy = _dist_to_lines(yy, py)
    dx = _dist_to_lines(xx, px)
    d = np.minimum(np.abs(dy), np.abs(dx))
    bw = 5.0 * u + 0.5
    bevel = np.where(np.abs(dy) < np.abs(dx), np.sign(dy), np.sign(dx))
    edge = np.exp(-(((d - bw - 3 * u) / (3 * u + 0.5)) ** 2))
    img *= (1.0 + 0.08 * bevel * edge)[..., None]
    bar = 1.0 - _smoothstep(bw - 0.5, bw + 0.5, d)
    bar_lum = 0.95 + 0.05 * np.cos(np.pi * d / bw) - 0.15 * np.exp(-(((d - bw + 1) / 1.0) ** 2))
    bar_lum = bar_lum + 0.02 * speck
    bar_img = np.array([0.93, 0.93, 0.92], np.float32) * bar_lum[..., None]
    return _lerp(img, bar_img, bar)


def _wood(size: int, rng: np.random.Generator) -> np.ndarray:
    """Furniture veneer: leaves of figured grain with rings, pores and flecks (tileable).

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / _REF_SIZE
    yy, _ = _coords(size)
    base = _pick(rng, _WOOD_COLOURS, 0.04)
    n_leaves = int(rng.choice([2, 3, 4]))
    leaf_h = size / n_leaves
    leaf = np.minimum((yy / leaf_h).astype(np.int32), n_leaves - 1)
    ring_px = float(rng.uniform(7, 14)) * u
    t = _ring_field(size, rng, ring_px, float(rng.uniform(3.0, 7.0)))
    late = _ring_profile(t)
    pores = _pores(size, rng, u)
    figure = _periodic_noise(size, rng, size / 8, 8 * u, beta=1.0, aniso=6.0)
    flake = _smoothstep(1.2, 1.8, _periodic_noise(size, rng, 12 * u, 2 * u, beta=0.5, aniso=4.0))
    coarse = _periodic_noise(size, rng, size / 2, size / 10, beta=1.2)
    leaf_tone = rng.normal(1.0, 0.04, n_leaves).astype(np.float32)[leaf]
    lum = (1.1 - 0.38 * late) * (1.0 + 0.11 * pores + 0.06 * figure + 0.05 * coarse)
    lum = lum * leaf_tone + 0.06 * flake
    joint = np.exp(-((_dist_to_lines(yy, leaf_h) / (0.8 * u + 0.4)) ** 2))
    fleck_field = _periodic_noise(size, rng, 24 * u, 3 * u, beta=0.4, aniso=3.0)
    lum = lum * (1.0 - 0.25 * joint) * (1.0 - 0.35 * _smoothstep(2.1, 2.7, fleck_field))
    img = base * lum[..., None]
    img += (0.018 * _grain(size, rng) + 0.02 * pores)[..., None]  # shows on dark woods too
    img = np.roll(img, round(leaf_h / 2), axis=0)
    if rng.random() < 0.4:
        img = np.ascontiguousarray(img.transpose(1, 0, 2))
    return img


def _painted_metal(size: int, rng: np.random.Generator) -> np.ndarray:
    """Cabinet: painted panels with vents, handles, labels, scratches, chips, rust (tileable).

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / _REF_SIZE
    yy, xx = _coords(size)
    palette = (
        (0.62, 0.63, 0.62),
        (0.78, 0.75, 0.66),
        (0.42, 0.50, 0.58),
        (0.40, 0.52, 0.42),
        (0.86, 0.86, 0.83),
        (0.62, 0.22, 0.18),
        (0.30, 0.32, 0.35),
        (0.70, 0.72, 0.74),
        (0.55, 0.58, 0.52),
    )
    base = _pick(rng, palette, 0.03)
    ncol = int(rng.choice([1, 2, 3, 4]))
    nrow = int(rng.choice([1, 2, 3]))
    pxp, pyp = size / ncol, size / nrow

    # relief: orange peel, dents, panel grooves
    peel = _periodic_noise(size, rng, 10 * u, 2 * u, beta=0.6)
    n_dents = int(rng.integers(6, 18))
    dx_, dy_ = rng.uniform(0, size, n_dents), rng.uniform(0, size, n_dents)
    dr = rng.uniform(8, 40, n_dents) * u

    def draw_dents(canvas: np.ndarray, off: int) -> None:
        for i in range(n_dents):
            cv2.circle(canvas, (int(dx_[i]) + off, int(dy_[i]) + off), max(1, int(dr[i])), 255, -1)

    dents = ndimage.gaussian_filter(_wrap_mask(size, draw_dents), 6 * u + 1, mode="wrap")
    sy = _dist_to_lines(yy, pyp)
    sx = _dist_to_lines(xx, pxp)
    gw = 1.8 * u + 0.5
    groove = np.maximum(np.exp(-((sy / gw) ** 2)), np.exp(-((sx / gw) ** 2)))
    height = 0.25 * peel - 5.0 * dents - 2.0 * groove
    lum = 1.0 + _shade(height, 0.5)
    lum *= 1.0 - 0.35 * groove
    coarse = _periodic_noise(size, rng, size / 2, size / 12, beta=1.3)
    medium = _periodic_noise(size, rng, 40 * u, 6 * u, beta=1.0)
    grime = _smoothstep(0.3, 1.5, _periodic_noise(size, rng, 50 * u, 5 * u, beta=0.8))
    dark_paint = float(base.mean()) < 0.45
    lum *= 1.0 + 0.04 * coarse + 0.04 * medium + 0.03 * _grain(size, rng)
    lum *= 1.0 + (0.25 if dark_paint else -0.12) * grime
    # dirt gradient towards the bottom of each panel
    lum *= 1.0 - 0.06 * ((yy % pyp) / pyp) ** 2
    img = base * lum[..., None]
    if dark_paint:  # dust shows as a light haze on dark paint
        img += (0.05 * grime + 0.012 * _white(size, rng, 0.6))[..., None]

    # screws at panel corners
    def draw_screws(canvas: np.ndarray, off: int) -> None:
        for r in range(nrow):
            for c in range(ncol):
                for ox, oy in ((0.06, 0.06), (0.94, 0.06), (0.06, 0.94), (0.94, 0.94)):
                    pt = (int((c + ox) * pxp) + off, int((r + oy) * pyp) + off)
                    cv2.circle(canvas, pt, max(1, int(5 * u)), 255, -1, cv2.LINE_AA)

    screws = _wrap_mask(size, draw_screws)
    img = _lerp(img, img * 0.55, screws)

    # per panel: ventilation slots, a handle, an asset label
    panels = []
    for r in range(nrow):
        for c in range(ncol):
            x0, y0 = c * pxp, r * pyp
            panels.append(
                (
                    x0,
                    y0,
                    rng.random() < 0.5,
                    rng.random() < 0.6,
                    rng.random() < 0.7,
                    rng.uniform(0.15, 0.6),
                    rng.uniform(0.1, 0.7),
                    str(int(rng.integers(1000, 99999))),
                    _random_text(rng, 1, upper=True),
                )
            )
    slot_w, slot_h = int(max(4, 36 * u)), max(2, int(4 * u))

    def draw_slots(lit: bool) -> Callable[[np.ndarray, int], None]:
        def draw(canvas: np.ndarray, off: int) -> None:
            for x0, y0, vent, _, _, vx, vy, _, _ in panels:
                if not vent:
                    continue
                bx, by = int(x0 + vx * pxp) + off, int(y0 + vy * pyp) + off
                for j in range(6):
                    for i in range(3):
                        sx_ = bx + i * int(slot_w * 1.3)
                        sy_ = by + j * slot_h * 3 + (slot_h if lit else 0)
                        cv2.rectangle(
                            canvas,
                            (sx_, sy_),
                            (sx_ + slot_w, sy_ + slot_h - 1),
                            255,
                            -1,
                            cv2.LINE_AA,
                        )

        return draw

    slot = _wrap_mask(size, draw_slots(False))
    slot_lit = np.clip(_wrap_mask(size, draw_slots(True)) - slot, 0, 1)
    img = _lerp(img, img * 0.15, slot)
    img = _lerp(img, np.minimum(img * 1.4 + 0.05, 1.0), slot_lit * 0.7)

    def draw_handles(canvas: np.ndarray, off: int) -> None:
        for x0, y0, _, handle, _, _, _, _, _ in panels:
            if handle:
                hx = int(x0 + 0.88 * pxp) + off
                hy = int(y0 + 0.4 * pyp) + off
                cv2.rectangle(
                    canvas,
                    (hx, hy),
                    (hx + max(3, int(12 * u)), hy + int(0.2 * pyp)),
                    255,
                    -1,
                    cv2.LINE_AA,
                )

    handle_m = _wrap_mask(size, draw_handles)
    h_shadow = np.clip(np.roll(handle_m, (int(4 * u) + 1, int(4 * u) + 1), (0, 1)) - handle_m, 0, 1)
    metal = (
        np.float32([0.72, 0.72, 0.74])
        * (
            1.0
            + 0.1 * _periodic_noise(size, rng, 20 * u, 1.5, beta=0.4, aniso=8.0, angle=np.pi / 2)
        )[..., None]
    )
    img = _lerp(img, img * 0.4, h_shadow)
    img = _lerp(img, metal, handle_m)

    def draw_labels(text_only: bool) -> Callable[[np.ndarray, int], None]:
        def draw(canvas: np.ndarray, off: int) -> None:
            for x0, y0, _, _, label, vx, vy, num, word in panels:
                if not label:
                    continue
                lx = int(x0 + 0.1 * pxp + 0.2 * vx * pxp) + off
                ly = int(y0 + 0.08 * pyp + 0.1 * vy * pyp) + off
                lw, lh = int(110 * u) + 6, int(44 * u) + 4
                if text_only:
                    sc = 0.55 * u
                    cv2.putText(
                        canvas,
                        word[:8],
                        (lx + 4, ly + lh // 2 - 2),
                        cv2.FONT_HERSHEY_DUPLEX,
                        sc,
                        255,
                        1,
                        cv2.LINE_AA,
                    )
                    cv2.putText(
                        canvas,
                        num,
                        (lx + 4, ly + lh - 4),
                        cv2.FONT_HERSHEY_SIMPLEX,
                        sc,
                        255,
                        1,
                        cv2.LINE_AA,
                    )
                else:
                    cv2.rectangle(canvas, (lx, ly), (lx + lw, ly + lh), 255, -1, cv2.LINE_AA)

        return draw

    lab = _wrap_mask(size, draw_labels(False))
    lab_txt = _wrap_mask(size, draw_labels(True)) * lab
    paper = _pick(rng, ((0.92, 0.92, 0.88), (0.95, 0.85, 0.30), (0.80, 0.85, 0.90)), 0.02)
    img = _lerp(img, paper * (1.0 + 0.05 * _grain(size, rng))[..., None], lab)
    img = _lerp(img, np.broadcast_to(np.float32([0.08, 0.08, 0.1]), img.shape), lab_txt)

    # scratches: short thin lines, light (bare metal) or dark
    n_scr = int(rng.integers(300, 600))
    main = rng.uniform(0, np.pi)
    ang = np.where(
        rng.random(n_scr) < 0.6, rng.normal(main, 0.25, n_scr), rng.uniform(0, np.pi, n_scr)
    )
    length = rng.lognormal(np.log(25 * u + 1), 0.7, n_scr)
    sx0, sy0 = rng.uniform(0, size, n_scr), rng.uniform(0, size, n_scr)
    light = rng.random(n_scr) < 0.6
    inten = rng.integers(90, 256, n_scr)

    def draw_scratches(which: bool) -> Callable[[np.ndarray, int], None]:
        def draw(canvas: np.ndarray, off: int) -> None:
            for i in np.nonzero(light == which)[0]:
                x1, y1 = sx0[i] + off, sy0[i] + off
                x2 = x1 + length[i] * math.cos(ang[i])
                y2 = y1 + length[i] * math.sin(ang[i])
                cv2.line(
                    canvas, (int(x1), int(y1)), (int(x2), int(y2)), int(inten[i]), 1, cv2.LINE_AA
                )

        return draw

    bright = _wrap_mask(size, draw_scratches(True))
    dark = _wrap_mask(size, draw_scratches(False))
    img = _lerp(img, np.broadcast_to(np.float32([0.80, 0.80, 0.82]), img.shape), bright * 0.8)
    img = _lerp(img, img * 0.45, dark * 0.8)

    # paint chips showing primer, with a dark rim
    c_field = _periodic_noise(size, rng, 14 * u, 2 * u, beta=0.4)
    c_field += 0.7 * _periodic_noise(size, rng, size / 6, size / 30, beta=1.0)
    c_thr = float(rng.uniform(2.2, 2.6))
    chip = _smoothstep(c_thr, c_thr + 0.15, c_field)
    rim = _smoothstep(c_thr - 0.25, c_thr, c_field) * (1.0 - chip)
    primer = _pick(rng, ((0.70, 0.70, 0.68), (0.55, 0.28, 0.20), (0.50, 0.52, 0.55)), 0.04)
    img = _lerp(img, img * 0.6, rim * 0.7)
    img = _lerp(img, primer * (1.0 + 0.1 * _white(size, rng, 0.7))[..., None], chip)

    # rust spots with streaks running down
    r_field = _periodic_noise(size, rng, 30 * u, 3 * u, beta=0.7)
    r_loc = _periodic_noise(size, rng, size / 4, size / 20, beta=1.2)
    thr = float(rng.uniform(2.1, 2.8))
    rust = _smoothstep(thr, thr + 0.5, r_field + 0.8 * r_loc)
    streak = rust.copy()
    step = max(1, int(3 * u))
    for k in range(1, 12):
        streak = np.maximum(streak, np.roll(rust, k * step, axis=0) * (0.85**k))
    streak *= _smoothstep(-0.5, 0.8, _periodic_noise(size, rng, 6 * u, 1.5, aniso=0.2))
    rust_col = np.float32([0.45, 0.24, 0.12]) * (1.0 + 0.25 * _white(size, rng, 1.0))[..., None]
    img = _lerp(img, img * np.float32([0.85, 0.7, 0.55]), np.clip(streak, 0, 1) * 0.5)
    halo = _smoothstep(thr - 0.4, thr, r_field + 0.8 * r_loc) * (1 - rust)
    img = _lerp(img, img * 0.85, halo * 0.6)
    img = _lerp(img, rust_col, rust)
    return np.roll(img, (round(pyp / 2), round(pxp / 2)), axis=(0, 1))


def _bookshelf(size: int, rng: np.random.Generator) -> np.ndarray:
    """Shelves of book spines of varied colour, width and height, with titles and bands.

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / _REF_SIZE
    yy, _ = _coords(size)
    grain = _grain(size, rng)
    cloth = _periodic_noise(size, rng, 8 * u, 1.0, beta=0.3)
    back = (
        np.float32([0.22, 0.17, 0.12])
        * (1.0 + 0.15 * _periodic_noise(size, rng, 80 * u, 2.0, beta=0.8, aniso=6.0) + 0.1 * grain)[
            ..., None
        ]
    )
    img = back.astype(np.float32)

    n_shelves = min(int(rng.integers(3, 6)), max(1, size // 40))
    row_h = size / n_shelves
    board = max(2, int(0.07 * row_h))
    wood = _pick(rng, _WOOD_COLOURS, 0.04)
    book_palette = (
        (0.55, 0.10, 0.10),
        (0.10, 0.16, 0.35),
        (0.12, 0.30, 0.16),
        (0.85, 0.80, 0.66),
        (0.08, 0.08, 0.09),
        (0.60, 0.45, 0.18),
        (0.35, 0.12, 0.30),
        (0.80, 0.36, 0.12),
        (0.20, 0.42, 0.55),
        (0.90, 0.88, 0.82),
        (0.45, 0.30, 0.20),
        (0.65, 0.62, 0.20),
    )
    for s in range(n_shelves):
        y_top = int(round(s * row_h))
        y_bot = int(round((s + 1) * row_h)) - board  # shelf board top
        x = int(rng.integers(0, 6))
        while x < size:
            w = int(rng.integers(int(14 * u) + 3, int(48 * u) + 5))
            w = min(w, size - x)
            if rng.random() < 0.06 and w > 6:  # gap showing the back panel
                x += int(w * 0.7)
                continue
            h_frac = rng.uniform(0.6, 0.95)
            top = max(y_top + 2, int(y_bot - h_frac * (y_bot - y_top)))
            col = _pick(rng, book_palette, 0.07)
            if y_bot - top < 2:
                x += w
                continue
            sl = (slice(top, y_bot), slice(x, x + w))
            uu = (np.arange(w, dtype=np.float32) + 0.5) / w
            curve = 1.0 - 0.45 * (2 * uu - 1) ** 2
            vv = np.arange(y_bot - top, dtype=np.float32)[:, None]
            vgrad = 1.0 - 0.15 * vv / max(1.0, float(y_bot - top))
            tex = 1.0 + 0.12 * cloth[sl] + 0.06 * grain[sl]
            spine = col * (curve[None, :] * vgrad * tex)[..., None]
            accent = np.float32([0.85, 0.70, 0.30]) if rng.random() < 0.6 else 1.0 - col
            hgt = y_bot - top
            for _ in range(int(rng.integers(1, 4))):  # decorative bands
                b0 = int(rng.uniform(0.02, 0.95) * hgt)
                bh = max(1, int(rng.uniform(0.008, 0.03) * hgt))
                spine[b0 : b0 + bh] = accent * curve[None, :, None] * 0.95
            # title: text written along the spine
            if w >= 8 and hgt > 30:
                mask = np.zeros((w, hgt), np.uint8)
                scale = max(0.25, w / 40.0 * rng.uniform(0.6, 1.0))
                text = _random_text(rng, int(rng.integers(1, 4)), upper=bool(rng.random() < 0.5))
                font = _FONTS[int(rng.integers(len(_FONTS)))]
                org = (int(rng.uniform(0.05, 0.3) * hgt), int(w * 0.5 + 9 * scale))
                cv2.putText(
                    mask, text, org, font, scale, 255, max(1, int(scale * 1.5)), cv2.LINE_AA
                )
                cv2.rectangle(
                    mask,
                    (int(0.8 * hgt), int(0.25 * w)),
                    (int(0.8 * hgt) + int(0.08 * hgt), int(0.75 * w)),
                    255,
                    -1,
                )
                m = np.rot90(mask, 1).astype(np.float32) / 255.0
                spine = _lerp(spine, np.broadcast_to(accent, spine.shape), m * 0.9)
            img[sl] = spine
            img[top:y_bot, x : x + 1] *= 0.35  # gap shadow
            x += w + int(rng.integers(0, 3))
        # shadow above books under the board above, and the board itself
        shadow = np.exp(-(yy[y_top : y_top + int(0.3 * row_h), 0] - y_top) / (0.08 * row_h))
        img[y_top : y_top + len(shadow)] *= (1.0 - 0.5 * shadow)[:, None, None]
        b0 = int(round((s + 1) * row_h)) - board
        b1 = int(round((s + 1) * row_h))
        bsl = (slice(b0, b1), slice(0, size))
        bv = (np.arange(b1 - b0, dtype=np.float32) + 0.5) / max(1, b1 - b0)
        streak = _periodic_noise(size, rng, 60 * u, 2.0, beta=0.8, aniso=12.0)[bsl]
        blum = (1.05 - 0.25 * bv[:, None]) * (1.0 + 0.15 * streak + 0.08 * grain[bsl])
        blum *= 1.0 - 0.25 * _ring_profile(bv[:, None] * 3 + 1.5 * streak)
        img[bsl] = wood * blum[..., None]
        img[b0 : b0 + 1] *= 1.25
    # dust and paper/cloth texture that also shows on dark spines and in shadow
    dust = _periodic_noise(size, rng, 10 * u, 1.0, beta=0.5)
    return img + (0.045 * dust + 0.015 * grain)[..., None]


def _cardboard(size: int, rng: np.random.Generator) -> np.ndarray:
    """Corrugated cardboard: fibres, flutes, creases, printed marks and tape (tileable).

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / _REF_SIZE
    yy, xx = _coords(size)
    base = _pick(rng, ((0.64, 0.48, 0.31), (0.70, 0.55, 0.37), (0.58, 0.43, 0.28)), 0.03)
    vertical = rng.random() < 0.5
    along = xx if vertical else yy
    flutes = max(8, round(size / (9 * u)))
    corr = np.cos(2 * np.pi * along * flutes / size)
    fibres = _periodic_noise(size, rng, 12 * u, 1.0, beta=0.4, aniso=3.0, angle=rng.uniform(0, 3))
    coarse = _periodic_noise(size, rng, size / 2, size / 12, beta=1.3)
    medium = _periodic_noise(size, rng, 40 * u, 5 * u, beta=1.0)
    flecks = _smoothstep(2.0, 3.0, _white(size, rng, 0.8))
    scuff = _smoothstep(
        1.0,
        2.0,
        _periodic_noise(
            size, rng, 30 * u, 3 * u, beta=0.6, aniso=3.0, angle=float(rng.uniform(0, np.pi))
        ),
    )
    dirt = _smoothstep(1.3, 2.2, _periodic_noise(size, rng, 20 * u, 3 * u, beta=0.6))
    lum = 1.0 + 0.05 * corr + 0.08 * fibres + 0.05 * coarse + 0.05 * medium
    lum += 0.12 * scuff - 0.18 * dirt - 0.3 * flecks
    img = base * lum[..., None]
    img += (0.02 * _grain(size, rng))[..., None]

    # creases / flap lines across the whole tile (wrap naturally)
    for _ in range(int(rng.integers(1, 3))):
        pos = rng.uniform(12 * u + 4, size - 12 * u - 4)
        dd = _dist_to_lines(yy if vertical else xx, size, pos)
        crease = np.exp(-((dd / (2.0 * u + 0.5)) ** 2))
        img *= (1.0 - 0.25 * crease + 0.1 * np.exp(-(((dd - 4 * u) / (2 * u + 0.5)) ** 2)))[
            ..., None
        ]

    # printed marks: words, arrows, boxes, barcodes (ink is patchy)
    words = (
        "FRAGILE",
        "THIS SIDE UP",
        "HANDLE WITH CARE",
        "KEEP DRY",
        "No.",
        "MADE IN",
        "RECYCLABLE",
        "MAX 25 kg",
        "BOX",
        "TOP",
        "OFFICE",
        "FILES",
    )
    n_marks = int(rng.integers(8, 16))
    ink = _pick(rng, ((0.08, 0.08, 0.10), (0.55, 0.10, 0.10), (0.10, 0.18, 0.45)), 0.03)
    spec = []
    for _ in range(n_marks):
        kind = int(rng.integers(4))
        spec.append(
            (
                kind,
                rng.uniform(0, size),
                rng.uniform(0, size),
                rng.uniform(0.6, 2.2) * u,
                words[int(rng.integers(len(words)))]
                + (f" {int(rng.integers(10, 9999))}" if rng.random() < 0.4 else ""),
                rng.integers(0, 2, 40),
                rng.uniform(0, 2 * np.pi),
            )
        )

    def draw_marks(canvas: np.ndarray, off: int) -> None:
        for kind, mx, my, scale, text, bits, rot in spec:
            x0, y0 = int(mx) + off, int(my) + off
            th = max(1, int(2.5 * scale))
            if kind == 0:
                cv2.putText(
                    canvas, text, (x0, y0), cv2.FONT_HERSHEY_DUPLEX, scale, 255, th, cv2.LINE_AA
                )
            elif kind == 1:
                ln = int(60 * scale)
                tip = (int(x0 + ln * math.cos(rot)), int(y0 + ln * math.sin(rot)))
                cv2.arrowedLine(canvas, (x0, y0), tip, 255, th + 2, cv2.LINE_AA, 0, 0.35)
            elif kind == 2:
                wbar = max(1, int(2 * scale))
                for j, b in enumerate(bits):
                    if b:
                        cv2.rectangle(
                            canvas,
                            (x0 + j * wbar, y0),
                            (x0 + j * wbar + wbar - 1, y0 + int(40 * scale)),
                            255,
                            -1,
                        )
            else:
                r = int(30 * scale)
                cv2.circle(canvas, (x0, y0), r, 255, th, cv2.LINE_AA)
                cv2.rectangle(
                    canvas, (x0 + r + 5, y0 - r), (x0 + 4 * r, y0 + r), 255, th, cv2.LINE_AA
                )

    marks = _wrap_mask(size, draw_marks)
    patchy = 0.75 + 0.25 * _smoothstep(-1.5, 0.5, _periodic_noise(size, rng, 6 * u, 1.0, beta=0.3))
    img = _lerp(img, img * 0.3 + ink * 0.7, marks * patchy)

    # packing tape strips across the tile
    for _ in range(int(rng.integers(1, 3))):
        half = rng.uniform(20, 30) * u
        pos = rng.uniform(half + 8 * u + 3, size - half - 8 * u - 3)
        dd = np.abs(_dist_to_lines(xx if vertical else yy, size, pos))
        tape = 1.0 - _smoothstep(half - 0.7, half + 0.7, dd)
        tape = np.broadcast_to(tape, (size, size))
        wrinkle = _periodic_noise(
            size, rng, 30 * u, 3 * u, beta=0.8, aniso=0.25 if vertical else 4.0
        )
        tape_tint = (
            np.float32([0.80, 0.66, 0.42]) if rng.random() < 0.6 else np.float32([0.92, 0.92, 0.90])
        )
        glint = _smoothstep(0.8, 1.8, wrinkle)
        taped = img * 0.6 + tape_tint * 0.4 + (0.06 * wrinkle + 0.15 * glint)[..., None]
        edge = np.exp(-(((dd - half) / (1.0 * u + 0.4)) ** 2))
        img = _lerp(img, taped, tape * 0.9)
        img *= (1.0 - 0.3 * edge + 0.15 * np.exp(-(((dd - half + 2.5 * u) / 1.0) ** 2)))[..., None]
    return img


def _fill_pattern(
    h: int, w: int, col: np.ndarray, rng: np.random.Generator, u: float
) -> np.ndarray:
    """A (h, w, 3) fill for a poster shape: gradient, stripes, dots, checker or hatching."""
    yy = np.arange(h, dtype=np.float32)[:, None]
    xx = np.arange(w, dtype=np.float32)[None, :]
    col2 = np.clip(col * rng.uniform(0.4, 0.8) + rng.uniform(0.0, 0.25, 3), 0, 1).astype(np.float32)
    style = int(rng.integers(5))
    per = rng.uniform(6, 20) * u + 2
    a = rng.uniform(0, np.pi)
    t = xx * math.cos(a) + yy * math.sin(a)
    if style == 0:
        span = max(1.0, float(np.abs(t).max()))
        m = np.broadcast_to(t / span, (h, w))
        m = m + 0.15 * np.sin(2 * np.pi * t / per)
    elif style == 1:
        m = _smoothstep(-0.2, 0.2, np.sin(2 * np.pi * t / per))
    elif style == 2:
        m = _smoothstep(0.45, 0.25, np.hypot((xx % per) - per / 2, (yy % per) - per / 2) / per)
    elif style == 3:
        m = (((xx // per) + (yy // per)) % 2).astype(np.float32) * 0.8 + 0.1 * np.sin(t / per)
    else:
        m = 0.5 + 0.5 * np.sin(2 * np.pi * t / per) * np.sin(2 * np.pi * (xx - yy) / (1.7 * per))
    m = np.clip(np.broadcast_to(m, (h, w)), 0, 1).astype(np.float32)
    return _lerp(np.broadcast_to(col, (h, w, 3)), np.broadcast_to(col2, (h, w, 3)), m)


def _poster(size: int, rng: np.random.Generator) -> np.ndarray:
    """Poster: patterned shapes and lines plus text blocks on a light or dark paper.

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / _REF_SIZE
    yy, xx = _coords(size)
    dark = rng.random() < 0.4
    if dark:
        bg = _pick(
            rng,
            ((0.08, 0.08, 0.10), (0.10, 0.12, 0.25), (0.25, 0.08, 0.10), (0.08, 0.20, 0.15)),
            0.05,
        )
    else:
        bg = _pick(
            rng,
            ((0.94, 0.93, 0.88), (0.95, 0.90, 0.80), (0.85, 0.90, 0.94), (0.92, 0.86, 0.86)),
            0.02,
        )
    bg2 = np.clip(bg * 0.8 + (0.12 if dark else -0.05), 0, 1)
    a = rng.uniform(0, 2 * np.pi)
    grad = ((xx * math.cos(a) + yy * math.sin(a)) / size + 1.0) / 2.0
    img = _lerp(
        np.broadcast_to(bg, (size, size, 3)),
        np.broadcast_to(bg2, (size, size, 3)),
        np.broadcast_to(grad, (size, size)).astype(np.float32),
    )
    img = img + (0.04 * _periodic_noise(size, rng, 50 * u, 4 * u, beta=0.8))[..., None]
    # faint background pattern (large dots or stripes)
    per = rng.uniform(18, 40) * u
    bgpat = np.sin(2 * np.pi * xx / per) * np.sin(2 * np.pi * yy / per)
    img = img + (0.05 * bgpat * (1 if dark else -1))[..., None]

    def vivid() -> np.ndarray:
        h = rng.uniform(0, 180)
        hsv = np.uint8([[[h, rng.uniform(120, 255), rng.uniform(120, 255)]]])
        return cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)[0, 0].astype(np.float32) / 255.0

    n_shapes = int(rng.integers(18, 40))
    for _ in range(n_shapes):
        col = vivid()
        kind = int(rng.integers(4))
        mask = np.zeros((size, size), np.uint8)
        if kind == 0:
            c = (int(rng.uniform(0, size)), int(rng.uniform(0, size)))
            r = int(rng.uniform(20, 220) * u) + 2
            th = -1 if rng.random() < 0.6 else max(2, int(rng.uniform(4, 20) * u))
            cv2.circle(mask, c, r, 255, th, cv2.LINE_AA)
        elif kind == 1:
            p1 = rng.uniform(0, size, 2)
            p2 = p1 + rng.uniform(30, 400, 2) * u
            th = -1 if rng.random() < 0.7 else max(2, int(rng.uniform(4, 16) * u))
            cv2.rectangle(mask, tuple(int(v) for v in p1), tuple(int(v) for v in p2), 255, th)
        elif kind == 2:
            c = rng.uniform(0, size, 2)
            k = int(rng.integers(3, 8))
            angs = np.sort(rng.uniform(0, 2 * np.pi, k))
            rad = rng.uniform(30, 250, k) * u
            pts = np.stack([c[0] + rad * np.cos(angs), c[1] + rad * np.sin(angs)], 1)
            cv2.fillPoly(mask, [pts.astype(np.int32)], 255, cv2.LINE_AA)
        else:
            p1 = rng.uniform(0, size, 2)
            p2 = rng.uniform(0, size, 2)
            cv2.line(
                mask,
                tuple(int(v) for v in p1),
                tuple(int(v) for v in p2),
                255,
                max(2, int(rng.uniform(3, 24) * u)),
                cv2.LINE_AA,
            )
        ys, xs = np.nonzero(mask)
        if len(ys) == 0:
            continue
        y0, y1, x0, x1 = ys.min(), ys.max() + 1, xs.min(), xs.max() + 1
        m = mask[y0:y1, x0:x1].astype(np.float32) / 255.0
        alpha = 1.0 if rng.random() < 0.7 else rng.uniform(0.5, 0.85)
        fill = _fill_pattern(y1 - y0, x1 - x0, col, rng, u)
        img[y0:y1, x0:x1] = _lerp(img[y0:y1, x0:x1], fill, m * alpha)

    # text lines in several sizes
    text_col = np.float32([0.95, 0.95, 0.92]) if dark else np.float32([0.08, 0.08, 0.1])
    tmask = np.zeros((size, size), np.uint8)
    cmask = np.zeros((size, size), np.uint8)
    for block in range(int(rng.integers(2, 5))):
        x = int(rng.uniform(0.03, 0.45) * size)
        y = int(rng.uniform(0.02, 0.8) * size)
        head = rng.uniform(2.5, 5.0) if block == 0 else rng.uniform(1.2, 2.5)
        for i in range(int(rng.integers(2, 8))):
            scale = (head if i == 0 else rng.uniform(0.45, 1.2)) * u
            font = _FONTS[int(rng.integers(len(_FONTS)))]
            th = max(1, int(scale * rng.uniform(1.2, 2.5)))
            n_words = int(rng.integers(1, 4)) if i == 0 else int(rng.integers(2, 8))
            text = _random_text(rng, n_words, upper=bool(i == 0 or rng.random() < 0.3))
            (_, tht), _ = cv2.getTextSize(text, font, scale, th)
            y += tht + int(rng.uniform(0.3, 0.9) * tht) + 2
            if y > size:
                break
            target = cmask if rng.random() < 0.25 else tmask
            cv2.putText(target, text, (x, y), font, scale, 255, th, cv2.LINE_AA)
    accent = vivid()
    img = _lerp(img, np.broadcast_to(text_col, img.shape), tmask.astype(np.float32) / 255.0)
    img = _lerp(img, np.broadcast_to(accent, img.shape), cmask.astype(np.float32) / 255.0)
    # paper grain and print noise
    img = (
        img + (0.04 * _grain(size, rng) + 0.03 * _periodic_noise(size, rng, 12 * u, 2.0))[..., None]
    )
    img = img * (1.0 + 0.03 * _periodic_noise(size, rng, size / 2, size / 10, beta=1.2))[..., None]
    return img


def _picture(size: int, rng: np.random.Generator) -> np.ndarray:
    """Framed painting: sky, clouds, hills and blobs with brush strokes, wooden frame.

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / _REF_SIZE
    yy, xx = _coords(size)
    sky_top = _pick(
        rng, ((0.25, 0.45, 0.80), (0.55, 0.70, 0.90), (0.85, 0.55, 0.35), (0.35, 0.30, 0.55)), 0.05
    )
    sky_bot = _pick(rng, ((0.90, 0.85, 0.70), (0.95, 0.75, 0.55), (0.75, 0.85, 0.95)), 0.04)
    horizon = rng.uniform(0.4, 0.62) * size
    t = np.clip(yy / horizon, 0, 1)
    img = _lerp(
        np.broadcast_to(sky_top, (size, size, 3)),
        np.broadcast_to(sky_bot, (size, size, 3)),
        np.broadcast_to(t, (size, size)).astype(np.float32),
    )
    clouds = _periodic_noise(size, rng, size / 3, 6 * u, beta=1.1, aniso=2.5)
    cl = _smoothstep(0.3, 1.4, clouds) * (yy < horizon)
    img = _lerp(img, np.broadcast_to(np.float32([0.97, 0.96, 0.94]), img.shape), cl * 0.8)

    # layered hills / mountains, far to near
    ridge_noise = _periodic_noise(size, rng, size / 2, 8 * u, beta=1.3)
    greens = (
        (0.35, 0.45, 0.55),
        (0.30, 0.45, 0.30),
        (0.35, 0.50, 0.22),
        (0.45, 0.40, 0.20),
        (0.20, 0.33, 0.16),
    )
    n_layers = int(rng.integers(3, 6))
    for k in range(n_layers):
        row = ridge_noise[int(rng.integers(size))]
        y_line = horizon + (k - 1) * size * 0.08 - row * size * rng.uniform(0.03, 0.09)
        col = _pick(rng, greens[:2] if k == 0 else greens[1:], 0.05)
        haze = 1.0 - k / n_layers
        col = col * (1 - 0.4 * haze) + sky_bot * 0.4 * haze
        mask = _smoothstep(-1.0, 1.0, yy - y_line[None, :])
        shade = 1.0 + 0.12 * _periodic_noise(size, rng, 60 * u, 4 * u, beta=0.9)
        layer = (
            col
            * shade[..., None]
            * (1.0 - 0.25 * np.clip((yy - y_line) / size * 3, 0, 1))[..., None]
        )
        img = _lerp(img, layer, mask.astype(np.float32))

    # blobs: trees, bushes, flowers, lit from the upper left
    for _ in range(int(rng.integers(20, 60))):
        c = (int(rng.uniform(0, size)), int(rng.uniform(horizon * 0.9, size)))
        ax = (int(rng.uniform(6, 60) * u) + 1, int(rng.uniform(6, 80) * u) + 1)
        col = _pick(rng, greens + ((0.8, 0.2, 0.2), (0.9, 0.8, 0.3), (0.6, 0.3, 0.6)), 0.08)
        r = max(ax) + 3
        y0, y1 = max(0, c[1] - r), min(size, c[1] + r)
        x0, x1 = max(0, c[0] - r), min(size, c[0] + r)
        if y1 <= y0 or x1 <= x0:
            continue
        m = np.zeros((y1 - y0, x1 - x0), np.uint8)
        cv2.ellipse(
            m, (c[0] - x0, c[1] - y0), ax, float(rng.uniform(0, 180)), 0, 360, 255, -1, cv2.LINE_AA
        )
        mm = cv2.GaussianBlur(m, (0, 0), 1.5 * u + 0.5).astype(np.float32) / 255
        ly = (np.arange(y0, y1, dtype=np.float32)[:, None] - c[1]) / r
        lx = (np.arange(x0, x1, dtype=np.float32)[None, :] - c[0]) / r
        lit = (1.0 - 0.35 * (lx + ly)).clip(0.5, 1.5)
        blob = col * lit[..., None]
        img[y0:y1, x0:x1] = _lerp(img[y0:y1, x0:x1], blob, mm * rng.uniform(0.6, 1.0))

    # brush strokes in a few directions, canvas weave
    sel = np.clip(_periodic_noise(size, rng, size / 4, size / 20, beta=1.2), -1.2, 1.2)
    strokes = np.zeros((size, size), np.float32)
    w_sq = np.full((size, size), 1e-6, np.float32)
    for k, a in enumerate(rng.uniform(0, np.pi, 3)):
        s = _periodic_noise(size, rng, 20 * u, 2.0, beta=0.6, aniso=5.0, angle=float(a))
        w = np.exp(-(((sel - (k - 1) * 0.8) / 0.6) ** 2))
        strokes += w * s
        w_sq += w * w
    strokes /= np.sqrt(w_sq)  # unit variance wherever the directions blend
    weave = np.sin(np.pi * xx / (2 * u + 0.5)) * np.sin(np.pi * yy / (2 * u + 0.5))
    img = img * (1.0 + 0.16 * strokes + 0.04 * weave)[..., None]
    img = img + (0.03 * _grain(size, rng))[..., None]

    # frame
    fw = rng.uniform(0.05, 0.09) * size
    d = np.minimum(np.minimum(yy, size - yy), np.minimum(xx, size - xx))
    d = np.broadcast_to(d, (size, size))
    frame_col = _pick(rng, _WOOD_COLOURS + ((0.72, 0.58, 0.28), (0.16, 0.14, 0.12)), 0.04)
    horiz = np.broadcast_to(np.minimum(yy, size - yy) < np.minimum(xx, size - xx), (size, size))
    gh = _periodic_noise(size, rng, 40 * u, 1.5, beta=0.7, aniso=10.0, angle=0.0)
    gv = _periodic_noise(size, rng, 40 * u, 1.5, beta=0.7, aniso=10.0, angle=np.pi / 2)
    fgrain = np.where(horiz, gh, gv)
    prof = 0.85 + 0.25 * np.cos(np.pi * d / fw) + 0.1 * (np.sin(2 * np.pi * d / (fw / 3)) > 0.8)
    side = np.where(horiz, np.where(yy < size / 2, 1.1, 0.8), np.where(xx < size / 2, 1.0, 0.9))
    rings = _ring_profile(d / (7 * u + 1) + 1.5 * fgrain)
    flum = prof * side * (1.0 + 0.12 * fgrain - 0.3 * rings + 0.08 * _grain(size, rng))
    frame = frame_col * flum[..., None] + (0.03 * fgrain)[..., None]
    inner = np.exp(-np.clip(d - fw, 0, None) / (4 * u + 0.5)) * (d >= fw)
    img = img * (1.0 - 0.45 * inner)[..., None]
    return _lerp(img, frame, (d < fw).astype(np.float32))


_GENERATORS: dict[str, Callable[[int, np.random.Generator], np.ndarray]] = {
    "plaster": _plaster,
    "wallpaper": _wallpaper,
    "brick": _brick,
    "concrete": _concrete,
    "wood_floor": _wood_floor,
    "tiles": _tiles,
    "carpet": _carpet,
    "ceiling": _ceiling,
    "wood": _wood,
    "painted_metal": _painted_metal,
    "bookshelf": _bookshelf,
    "cardboard": _cardboard,
    "poster": _poster,
    "picture": _picture,
}


def make_texture(kind: str, size: int, rng: np.random.Generator) -> np.ndarray:
    """Generate one procedural texture.

    Args:
        kind: one of :data:`KINDS`.
        size: side of the square texture, px (at least 16). Pixel scales are tuned
            for 1024 px covering about 2.5 m.
        rng: the only source of randomness; the same generator state gives
            byte-identical output.

    Returns:
        (size, size, 3) uint8 RGB image (RGB order, not BGR). Kinds in
        :data:`TILEABLE_KINDS` wrap around seamlessly.

    Raises:
        ValueError: if ``kind`` is unknown or ``size`` is below 16.
    """
    gen = _GENERATORS.get(kind)
    if gen is None:
        raise ValueError(f"unknown texture kind {kind!r}; valid kinds: {', '.join(KINDS)}")
    if int(size) != size or size < _MIN_SIZE:
        raise ValueError(f"texture size must be an integer >= {_MIN_SIZE}, got {size!r}")
    return _to_uint8(gen(int(size), rng))
