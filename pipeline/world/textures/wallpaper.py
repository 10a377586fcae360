"""Printed wallpaper: floral, foliage and geometric motif layers over a busy ground."""

from __future__ import annotations

import math
from collections.abc import Callable

import cv2
import numpy as np
from scipy import ndimage

from pipeline.world.textures.noise import fine_grain, periodic_noise, spots, white_noise
from pipeline.world.textures.pixels import (
    REF_SIZE,
    coords,
    dist_to_lines,
    lerp,
    shade_relief,
    soften,
)
from pipeline.world.textures.raster import scatter, wrap_mask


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
        wrap_mask(size, draw_petals),
        wrap_mask(size, draw_leaves),
        wrap_mask(size, draw_centres),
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

    return tuple(wrap_mask(size, draw_layer(k)) for k in range(3))  # type: ignore[return-value]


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

    return tuple(wrap_mask(size, draw_layer(k)) for k in range(3))  # type: ignore[return-value]


def wallpaper(size: int, rng: np.random.Generator) -> np.ndarray:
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
    u = size / REF_SIZE
    yy, xx = coords(size)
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

    emboss = shade_relief(periodic_noise(size, rng, 12 * u, 1.5 * u + 0.5, beta=0.6), 0.06)
    fade = periodic_noise(size, rng, size / 2, size / 12, beta=1.3)
    if rng.random() < 0.5:  # grasscloth-like ground: streaky fibres
        ground = periodic_noise(size, rng, 80 * u, 3 * u, beta=0.7, aniso=8.0)
    else:  # sponged ground
        ground = periodic_noise(size, rng, 40 * u, 4 * u, beta=0.6)
    img = paper * (1.0 + emboss + 0.04 * fade + 0.07 * ground)[..., None]
    # faint all-over background print ("ditsy" sprigs) behind the main motifs
    ditsy = scatter(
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
    img = lerp(img, np.broadcast_to(inks[int(rng.integers(3))], img.shape), ditsy)
    for k, (mask, ink) in enumerate(zip(layers, inks, strict=True)):
        shift = rng.integers(-2, 3, 2) * u if k > 0 else np.zeros(2)  # misregistration
        m = np.roll(mask, (round(shift[0]), round(shift[1])), axis=(0, 1))
        m = ndimage.gaussian_filter(m, 0.6 * u + 0.2, mode="wrap")
        density = 0.85 + 0.12 * periodic_noise(size, rng, 30 * u, 3 * u, beta=0.8)
        voids = spots(size, rng, 8 * u + 1, 2 * u, 2.4, 0.4, beta=0.3)
        ink_img = ink * (1.0 + 0.03 * white_noise(size, rng, 1.0))[..., None]
        img = lerp(img, ink_img, np.clip(m * density * (1.0 - 0.7 * voids), 0, 1))

    # strip seams (whole number of strips per tile) and slight per-strip tone
    n_strips = int(rng.choice([4, 5]))
    pw = size / n_strips
    strip = np.minimum((xx / pw).astype(np.int32), n_strips - 1)
    tone = rng.normal(1.0, 0.015, n_strips).astype(np.float32)[strip]
    seam = np.exp(-((dist_to_lines(xx, pw, pw / 3) / (0.8 * u + 0.3)) ** 2))
    img = img * np.broadcast_to(tone * (1.0 - 0.12 * seam), (size, size))[..., None]
    # yellowed patches and a few scuffs
    stain = spots(size, rng, size / 4, size / 30, 1.4, 0.8, beta=1.3)
    img = lerp(img, img * np.float32([0.92, 0.86, 0.72]), stain * 0.4)
    scuff = scatter(
        size, rng, int(rng.integers(15, 40)), 6 * u, 30 * u, aspect=(0.1, 0.3), values=(40, 140)
    )
    scuff = ndimage.gaussian_filter(scuff, 2 * u + 0.4, mode="wrap")
    return soften(lerp(img, img * 0.7, scuff), u, fine_grain(size, rng))
