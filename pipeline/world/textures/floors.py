"""Floor finishes: wooden planks, stone and terrazzo tiles, carpet (all tileable)."""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from pipeline.world.textures.noise import fine_grain, periodic_noise, spots
from pipeline.world.textures.pixels import (
    REF_SIZE,
    coords,
    dist_to_lines,
    lerp,
    pick_colour,
    smoothstep,
)
from pipeline.world.textures.raster import scatter
from pipeline.world.textures.woodgrain import WOOD_COLOURS, ring_field, ring_profile, wood_pores


def wood_floor(size: int, rng: np.random.Generator) -> np.ndarray:
    """Plank floor: staggered planks with rings, pores, knots, per-plank tone, seams (tileable).

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / REF_SIZE
    yy, xx = coords(size)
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
        js = np.where(np.abs(dist_to_lines(js, size)) < margin, js + 2 * margin, js)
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
        d = np.min(np.abs(dist_to_lines(xx[0][None, :], size, js[:, None])), axis=0)
        dx_joint[rows] = d[None, :]
    n_planks = n_rows * max_seg

    tone = rng.normal(1.0, 0.12, n_planks).astype(np.float32)
    warmth = rng.normal(0.0, 0.02, n_planks).astype(np.float32)
    hue = warmth[:, None] * np.float32([1.0, 0.2, -0.8])
    shift = rng.integers(0, size, n_planks)
    field_pick = rng.integers(0, 2, n_planks)

    base = pick_colour(rng, WOOD_COLOURS[:2] + WOOD_COLOURS[3:6], 0.04)
    ring_px = float(rng.uniform(9, 16)) * u
    fields = [ring_field(size, rng, ring_px * f, float(rng.uniform(2.0, 5.0))) for f in (1.0, 1.3)]
    pores = wood_pores(size, rng, u)
    ys = (np.broadcast_to(yy.astype(np.int32), (size, size)) + shift[seg]) % size
    xs = np.broadcast_to(xx.astype(np.int32), (size, size))
    t = np.where(field_pick[seg] == 0, fields[0][ys, xs], fields[1][ys, xs])
    p = pores[ys, xs]
    fleck_field = periodic_noise(size, rng, 24 * u, 3 * u, beta=0.4, aniso=3.0)
    fleck = smoothstep(2.0, 2.6, fleck_field[ys, xs])

    # knots: rings swirl around a dark core
    knot_core = np.zeros((size, size), np.float32)
    for _ in range(int(rng.integers(6, 14))):
        r = int(rng.integers(n_rows))
        ky = (r + 0.5 + rng.uniform(-0.2, 0.2)) * pitch
        kx = rng.uniform(0, size)
        sy = pitch * rng.uniform(0.06, 0.14)
        sx = sy * rng.uniform(1.3, 2.5)
        dy = dist_to_lines(yy, size, ky) / sy
        dxk = dist_to_lines(xx, size, kx) / sx
        r2 = dy * dy + dxk * dxk
        t = t + rng.uniform(1.5, 3.5) * np.exp(-0.35 * r2)
        knot_core = np.maximum(knot_core, np.exp(-1.2 * r2 * r2))

    late = ring_profile(t)
    figure = periodic_noise(size, rng, pitch, 6 * u, beta=1.0, aniso=4.0)
    lum = (1.12 - 0.42 * late) * (1.0 + 0.15 * p + 0.09 * figure)
    lum *= (1.0 - 0.55 * knot_core) * (1.0 - 0.4 * fleck)
    coarse = periodic_noise(size, rng, size / 2, size / 10, beta=1.2)
    lum *= 1.0 + 0.04 * coarse
    img = (base * tone[seg][..., None] + hue[seg]) * lum[..., None]

    # wear: dark scuffs, dents and dark flecks of dirt in the grain
    scuff = scatter(
        size,
        rng,
        int(rng.integers(80, 160)),
        6 * u + 0.5,
        30 * u + 1,
        aspect=(0.1, 0.35),
        values=(50, 160),
    )
    img = lerp(img, img * 0.6, ndimage.gaussian_filter(scuff, 1.5 * u + 0.3, mode="wrap"))
    dents = spots(size, rng, 16 * u, 3 * u, 2.1, 0.3, beta=0.4)
    img = lerp(img, img * 0.65, dents * 0.8)

    # seams between planks and at the end joints, with a small bevel highlight
    dy_row = dist_to_lines(yy, pitch)
    w = max(0.8, 1.4 * u)
    seam = np.maximum(np.exp(-((dy_row / w) ** 2)), np.exp(-((dx_joint / w) ** 2)))
    bevel = np.exp(-(((dy_row - 2.2 * w) / w) ** 2)) * 0.08
    img *= (1.0 - 0.6 * seam + bevel)[..., None]
    img += 0.02 * fine_grain(size, rng)[..., None]
    return np.roll(img, round(pitch / 2), axis=0)  # plank seams away from the tile edge


def tiles(size: int, rng: np.random.Generator) -> np.ndarray:
    """Floor tiles: terrazzo/granite/stone faces, per-tile tone, bevels, grout (tileable).

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / REF_SIZE
    yy, xx = coords(size)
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
    base = pick_colour(rng, palette, 0.03)
    tone = rng.normal(1.0, 0.12, n * n).astype(np.float32)
    hue = (rng.normal(0.0, 0.012, n * n)[:, None] * np.float32([1.0, 0.3, -0.7])).astype(np.float32)
    img = np.broadcast_to(base * tone[tid][..., None] + hue[tid], (size, size, 3)).copy()

    mottle = periodic_noise(size, rng, pitch / 2, 8 * u, beta=1.0)
    fine = fine_grain(size, rng)
    speck = periodic_noise(size, rng, 5 * u, 1.0, beta=0.2)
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
            v_field = periodic_noise(size, rng, lo, 6 * u, beta=1.2)
            v_field += 0.3 * periodic_noise(size, rng, 40 * u, 3 * u, beta=0.8)
            vein = np.maximum(vein, amp * np.exp(-((v_field / width) ** 2)))
        vein_col = base * (0.45 if float(base.mean()) > 0.5 else 1.8)
        img = lerp(img, np.broadcast_to(vein_col, img.shape), vein * 0.7)
        img *= (1.0 + 0.08 * periodic_noise(size, rng, 60 * u, 6 * u, beta=1.0))[..., None]
    for lo, thr in layers:
        n_k = periodic_noise(size, rng, lo, max(1.0, lo / 5), beta=0.3)
        chip = smoothstep(thr, thr + 0.2, n_k)
        col = pick_colour(rng, chip_palette, 0.04)
        chip_img = col * (1.0 + 0.15 * fine)[..., None]
        img = lerp(img, chip_img, chip * 0.85)

    # grout and tile bevel
    dy = np.abs(dist_to_lines(yy, pitch))
    dx = np.abs(dist_to_lines(xx, pitch))
    d = np.minimum(dy, dx)
    gw = max(1.0, 2.2 * u)
    grout = 1.0 - smoothstep(gw, gw + 1.0, d)
    bevel = 1.0 - 0.15 * np.exp(-(((d - gw) / (2.5 * u + 0.5)) ** 2))
    img *= bevel[..., None]
    grout_col = pick_colour(rng, ((0.55, 0.54, 0.52), (0.70, 0.68, 0.64), (0.30, 0.30, 0.31)), 0.03)
    grout_img = grout_col * (1.0 + 0.12 * fine)[..., None]
    out = lerp(img, grout_img, grout)
    return np.roll(out, (round(pitch / 2), round(pitch / 2)), axis=(0, 1))


def carpet(size: int, rng: np.random.Generator) -> np.ndarray:
    """Carpet: fibres, tufts, heathered flecks over a woven pattern (tileable).

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / REF_SIZE
    yy, xx = coords(size)
    palette = (
        (0.30, 0.31, 0.33),
        (0.22, 0.28, 0.42),
        (0.42, 0.18, 0.20),
        (0.62, 0.56, 0.46),
        (0.25, 0.35, 0.28),
        (0.38, 0.42, 0.48),
        (0.45, 0.36, 0.28),
    )
    c1 = pick_colour(rng, palette, 0.04)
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
        sx = periodic_noise(size, rng, 40 * u, 3 * u, beta=0.8, aniso=6.0, angle=0.0)
        sy = periodic_noise(size, rng, 40 * u, 3 * u, beta=0.8, aniso=6.0, angle=np.pi / 2)
        tile_tone = rng.normal(0.0, 0.15, n * n).astype(np.float32)[iy * n + ix]
        pattern = 0.45 + 0.3 * np.where(parity == 0, sx, sy) + tile_tone
        seam = np.minimum(np.abs(dist_to_lines(yy, pitch)), np.abs(dist_to_lines(xx, pitch)))
        pattern = np.maximum(pattern * 0.9, np.exp(-((seam / (1.5 * u + 0.3)) ** 2)))
    elif style == 1:  # contract carpet with a scattered dash ("confetti") pattern
        dashes = scatter(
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
        pattern = 0.25 * smoothstep(-1.0, 1.5, periodic_noise(size, rng, 60 * u, 8 * u)) + dashes
    elif style == 2:  # irregular stripes
        k = int(rng.integers(3, 9))
        phase = periodic_noise(size, rng, size / 2, size / 10, beta=1.5, aniso=3.0, angle=np.pi / 2)
        s = np.sin(2 * np.pi * (xx * k / size + 0.05 * phase))
        s2 = np.sin(2 * np.pi * (xx * 3 * k / size + 0.15 * phase + rng.uniform()))
        pattern = smoothstep(0.2, 0.5, s) + 0.6 * smoothstep(0.6, 0.8, s2) * (s < 0)
        if rng.random() < 0.5:
            pattern = pattern.T
    else:  # mottled blobs
        blob = periodic_noise(size, rng, 40 * u, 8 * u, beta=0.8)
        pattern = smoothstep(0.2, 0.9, blob)
    pattern = np.broadcast_to(pattern, (size, size)).astype(np.float32)
    # two-tone heathered yarn: irregular flecks of 1-4 cm in the second colour
    heather = spots(size, rng, 60 * u, 8 * u, 0.9, 0.4, beta=0.7, aniso=1.5) * 0.7
    pattern = np.clip(pattern, 0, 1)
    pattern = pattern + heather * (1.0 - 2.0 * pattern)

    img = lerp(
        np.broadcast_to(c1, (size, size, 3)),
        np.broadcast_to(c2, (size, size, 3)),
        np.clip(pattern, 0, 1),
    )
    fibres = sum(
        periodic_noise(size, rng, 6 * u, 1.0, beta=0.2, aniso=3.0, angle=a)
        for a in (0.3, 1.35, 2.4)
    )
    tufts_per = size / max(8, round(size / (5 * u)))
    tufts = np.sin(np.pi * xx / tufts_per) ** 2 * np.sin(np.pi * yy / tufts_per) ** 2
    wear = periodic_noise(size, rng, size / 2, size / 12, beta=1.3)
    medium = periodic_noise(size, rng, 30 * u, 5 * u, beta=1.0)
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
        blob = periodic_noise(
            size, rng, lo, max(1.0, lo / 4), beta=0.3, aniso=1.6, angle=float(rng.uniform(0, np.pi))
        )
        m = smoothstep(thr, thr + 0.35, blob)
        if rng.random() < 0.5:
            col = np.broadcast_to(pick_colour(rng, accents, 0.05), img.shape)
        else:
            col = img * np.float32(rng.choice([0.45, 1.6]))
        img = lerp(img, col, m * amt * (1.0 + 0.3 * fibres.clip(-1, 1)))
    img = img + (0.02 * fibres)[..., None]
    return np.roll(img, (size // 10, size // 10), axis=(0, 1))
