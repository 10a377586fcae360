"""Wall finishes: painted plaster, brick and formwork concrete (all tileable).

Wallpaper, the fourth wall finish, has its own module (:mod:`.wallpaper`).
"""

from __future__ import annotations

import math

import cv2
import numpy as np
from scipy import ndimage

from pipeline.world.textures.noise import fine_grain, periodic_noise, spots, white_noise
from pipeline.world.textures.pixels import (
    REF_SIZE,
    coords,
    dist_to_lines,
    lerp,
    pick_colour,
    shade_relief,
    smoothstep,
    soften,
)
from pipeline.world.textures.raster import (
    blob_polygons,
    draw_polygons,
    hairline_cracks,
    scatter,
    wrap_mask,
)


def plaster(size: int, rng: np.random.Generator) -> np.ndarray:
    """Painted plaster: trowel relief, limewash mottling, filler patches, holes, scuffs (tileable).

    The wall of a building in use: over a skim coat with trowel smears the paint is
    cloudy at the 5-50 cm scale, filled and sanded repairs and touch-up patches of a
    slightly different shade sit on it, old nail and plug holes (some filled) dot it,
    and scuffs, dirt specks, hairline cracks and water stains add marks of 1-20 cm.

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / REF_SIZE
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
    base = pick_colour(rng, palette, 0.025)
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

    trowel = ndimage.gaussian_filter(wrap_mask(size, draw), 2.5 * u, mode="wrap")
    stucco = periodic_noise(size, rng, 40 * u, 2.5 * u + 0.5, beta=0.9)
    pits = periodic_noise(size, rng, 6 * u, 1.0, beta=0.0)
    height = 0.6 * trowel + 0.06 * stucco - 0.02 * np.maximum(pits - 1.5, 0)
    relief = shade_relief(height, 3.0)

    # limewash-like cloudy paint at several scales, with brush-mark patches
    coarse = periodic_noise(size, rng, size / 2, size / 14, beta=1.3)
    cloud = periodic_noise(size, rng, 120 * u, 10 * u, beta=1.0)
    mottle = periodic_noise(size, rng, 40 * u, 8 * u, beta=1.0)
    brush = spots(size, rng, 50 * u, 6 * u, 0.6, 0.5, beta=0.8, aniso=2.5, angle=rng.uniform(0, 3))
    fine = fine_grain(size, rng)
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
        img[..., ch] += 0.006 * periodic_noise(size, rng, size / 3, size / 20, beta=1.5)

    # touch-up paint: patches of a slightly different shade with a soft roller edge
    n_touch = int(rng.integers(25, 45))
    touch = ndimage.gaussian_filter(
        scatter(size, rng, n_touch, 25 * u, 90 * u, aspect=(0.4, 1.0), rough=0.15, k=8),
        2.0 * u + 0.3,
        mode="wrap",
    )
    shade_col = np.clip(base * rng.uniform(0.86, 0.92) + rng.normal(0, 0.012, 3), 0, 1)
    img = lerp(img, shade_col * lum[..., None], touch * 0.8)

    # filled and sanded repairs: white filler with a faint sanding halo
    n_fill = int(rng.integers(20, 45))
    filler = scatter(size, rng, n_fill, 5 * u, 30 * u, aspect=(0.35, 1.0), rough=0.35, k=9)
    filler = ndimage.gaussian_filter(filler, 1.0 * u + 0.3, mode="wrap")
    halo = np.clip(ndimage.gaussian_filter(filler, 7 * u + 0.5, mode="wrap") * 1.6 - filler, 0, 1)
    white = np.float32([0.93, 0.92, 0.89]) * (1.0 + 0.04 * mottle + 0.03 * fine)[..., None]
    img = lerp(img, img * 1.06, halo)
    img = lerp(img, white, filler * rng.uniform(0.55, 0.8))

    # old nail and plug holes (dark cores), some filled and sanded (light rings)
    n_holes = int(rng.integers(60, 140))
    hole_c = rng.uniform(0, size, (n_holes, 2))
    hole_r = rng.uniform(1.2, 4.0, n_holes) * u + 0.4
    filled = rng.random(n_holes) < 0.35
    ring_poly = blob_polygons(
        rng, hole_c[filled], hole_r[filled] * rng.uniform(2.5, 5.0, int(filled.sum())), rough=0.3
    )
    ring = ndimage.gaussian_filter(draw_polygons(size, ring_poly), 1.2 * u + 0.3, mode="wrap")
    core_poly = blob_polygons(rng, hole_c, hole_r, rough=0.2, k=7)
    core = draw_polygons(size, core_poly, rng.integers(120, 256, n_holes))
    core = ndimage.gaussian_filter(core, 0.6 * u + 0.2, mode="wrap")
    img = lerp(img, white, ring * 0.7)
    hole_col = base * np.float32([0.35, 0.33, 0.32])
    img = lerp(img, np.broadcast_to(hole_col, img.shape), core)

    # scuffs and smudges (elongated, grey-brown) and dirt specks
    n_scuff = int(rng.integers(30, 60))
    scuff = scatter(
        size, rng, n_scuff, 8 * u, 40 * u, aspect=(0.12, 0.4), rough=0.3, values=(60, 200)
    )
    scuff = ndimage.gaussian_filter(scuff, 2.0 * u + 0.4, mode="wrap")
    dirt_col = pick_colour(rng, ((0.42, 0.38, 0.33), (0.35, 0.35, 0.36), (0.45, 0.40, 0.30)), 0.04)
    img = lerp(img, img * dirt_col * 1.4, scuff)
    specks = spots(size, rng, 14 * u, 2 * u, 2.2, 0.4, beta=0.3)
    img = lerp(img, img * 0.6, specks * 0.8)

    # hairline cracks
    cracks = hairline_cracks(size, rng, int(rng.integers(2, 6)), 120 * u, 1.0)
    img = lerp(img, img * 0.55, cracks * 0.8)

    # water stains: soft blotches with darker tide-marks
    s_field = periodic_noise(size, rng, size / 3, size / 30, beta=1.4)
    thr = float(rng.uniform(1.3, 1.9))
    stain = smoothstep(thr, thr + 0.6, s_field)
    tide = np.exp(-(((s_field - thr) / 0.06) ** 2)) * 0.5
    stain_col = pick_colour(rng, ((0.75, 0.65, 0.45), (0.6, 0.6, 0.58), (0.7, 0.6, 0.5)), 0.03)
    amount = (0.3 * stain + 0.25 * tide) * (0.7 + 0.3 * mottle.clip(-1, 1))
    img = lerp(img, img * stain_col, amount.astype(np.float32))
    return soften(img, u, fine)


def brick(size: int, rng: np.random.Generator) -> np.ndarray:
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
    u = size / REF_SIZE
    yy, xx = coords(size)
    n_rows = 2 * max(1, round(int(rng.choice([32, 34])) * size / 2048))  # even: running bond
    n_cols = max(1, int(rng.choice([10, 11, 12])) * size // 1024)
    ph, pw = size / n_rows, size / n_cols
    # joint wobble: brick edges are not ruler-straight
    wob_y = 0.03 * ph * periodic_noise(size, rng, 80 * u, 10 * u, beta=1.0)
    wob_x = 0.015 * pw * periodic_noise(size, rng, 80 * u, 10 * u, beta=1.0)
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
    rough = 0.6 * u * periodic_noise(size, rng, 12 * u, 2 * u, beta=0.5)
    face = smoothstep(joint - 0.6, joint + 0.6, d_edge + rough)  # 1 on brick, 0 in mortar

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
    sand = periodic_noise(size, rng, 8 * u, 1.0, beta=0.4)
    pits = spots(size, rng, 10 * u + 1, 2 * u, 2.0, 0.3, beta=0.3)
    flash = periodic_noise(size, rng, 120 * u, 16 * u, beta=1.0)
    flash_amt = rng.uniform(-0.18, 0.18, n_b).astype(np.float32)[bid]
    speck = spots(size, rng, 16 * u, 4 * u, 1.8, 0.4, beta=0.3)
    iron = spots(size, rng, 24 * u, 3 * u, 2.0, 0.3, beta=0.4)
    lime = spots(size, rng, 20 * u, 3 * u, 2.3, 0.3, beta=0.4)
    lum = 1.0 + 0.06 * sand + flash_amt * np.clip(flash, -1.5, 1.5) - 0.35 * pits
    brick = brick * lum[..., None]
    brick = lerp(brick, brick * 0.55, np.maximum(speck * 0.8, iron * 0.7))
    brick = lerp(brick, np.broadcast_to(np.float32([0.85, 0.82, 0.75]), brick.shape), lime * 0.7)

    # chipped corners and arrises: dark notches that eat into the face
    n_chip = int(rng.integers(120, 240))
    cy_ = (rng.integers(0, n_rows, n_chip) + rng.choice([0.0, 1.0], n_chip) - 0.5) * ph
    cx_ = rng.uniform(0, size, n_chip)
    chip = draw_polygons(
        size,
        blob_polygons(
            rng,
            np.stack([cx_, cy_], 1),
            rng.uniform(3, 9, n_chip) * u + 0.5,
            aspect=rng.uniform(0.4, 0.8, n_chip),
            rough=0.35,
            k=7,
        ),
    )
    chip = chip * smoothstep(joint + 2.5, joint - 0.5, dy_edge)  # only along bed joints
    brick = lerp(brick, brick * 0.55, chip)

    mortar_col = pick_colour(
        rng, ((0.70, 0.68, 0.62), (0.60, 0.58, 0.55), (0.78, 0.75, 0.68)), 0.03
    )
    mortar = mortar_col * (1.0 + 0.1 * sand + 0.06 * white_noise(size, rng, 0.8))[..., None]
    # relief: bricks stand proud of the recessed joints
    relief = shade_relief(ndimage.gaussian_filter(face, 1.2 * u + 0.3, mode="wrap") * 3.0, 0.35)
    img = lerp(mortar * (0.8 + 0.2 * face)[..., None], brick, face)
    img = img * (1.0 + relief)[..., None]

    if painted:
        paint = pick_colour(
            rng,
            ((0.88, 0.87, 0.83), (0.82, 0.80, 0.74), (0.66, 0.68, 0.66), (0.74, 0.78, 0.72)),
            0.02,
        )
        under = np.mean(img, axis=2, keepdims=True)  # brick tone shows through thin paint
        painted_img = paint * (0.7 + 0.45 * under / max(float(under.mean()), 1e-3))
        recess = 0.72 + 0.28 * ndimage.gaussian_filter(face, 1.5 * u + 0.3, mode="wrap")
        painted_img = painted_img * (recess * (1.0 + 1.4 * relief + 0.04 * sand))[..., None]
        flake = spots(size, rng, 80 * u, 6 * u, 1.1, 0.12, beta=0.9)
        flake = flake * smoothstep(-0.3, 0.6, periodic_noise(size, rng, size / 3, size / 20))
        img = lerp(painted_img, img, flake)
        edge = smoothstep(0.05, 0.4, flake) * (1 - smoothstep(0.6, 0.95, flake))
        img = img * (1.0 - 0.25 * edge)[..., None]
    else:  # remnants of old plaster and mortar smears on exposed brick
        residue = spots(size, rng, 150 * u, 6 * u, 0.8, 0.2, beta=1.0)
        residue = residue * smoothstep(0.0, 0.8, periodic_noise(size, rng, size / 2, size / 12))
        plaster = pick_colour(
            rng, ((0.82, 0.80, 0.75), (0.74, 0.72, 0.68), (0.86, 0.82, 0.72)), 0.03
        )
        plaster = plaster * (1.0 + 0.08 * sand + 0.05 * flash)[..., None]
        img = lerp(img, plaster, residue * rng.uniform(0.7, 0.95))

    # soot / damp patches and white efflorescence over several bricks
    damp = spots(size, rng, size / 4, size / 25, 1.0, 1.0, beta=1.3)
    img = lerp(img, img * 0.7, damp * 0.5)
    bloom = spots(size, rng, 60 * u, 6 * u, 1.6, 0.6, beta=0.9)
    img = lerp(img, np.broadcast_to(np.float32([0.88, 0.87, 0.84]), img.shape), bloom * 0.45)
    return soften(img, u, fine_grain(size, rng))


def concrete(size: int, rng: np.random.Generator) -> np.ndarray:
    """Fair-faced formwork concrete: panels or boards, tie holes, blowholes, stains (tileable).

    Either plywood formwork panels (seams, a regular pattern of tie holes, some
    plugged) or board-marked concrete (horizontal boards with a wood-grain imprint).
    Both carry per-pour tone differences, release-agent clouding, blowholes of a few
    millimetres to 2 cm, exposed aggregate, grout leaks at the seams and water
    streaks.

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / REF_SIZE
    yy, xx = coords(size)
    base = pick_colour(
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

    coarse = periodic_noise(size, rng, size / 2, size / 12, beta=1.3)
    cloud = periodic_noise(size, rng, 100 * u, 8 * u, beta=1.0)
    cloud2 = spots(size, rng, 50 * u, 8 * u, 0.8, 0.5, beta=0.8)
    sand = periodic_noise(size, rng, 6 * u, 1.0, beta=0.3)
    trowel = periodic_noise(size, rng, 30 * u, 4 * u, beta=0.6)  # fine laitance mottling
    lum = tone * (1.0 + 0.05 * coarse + 0.09 * cloud + 0.05 * sand + 0.06 * trowel)
    lum = lum - 0.11 * cloud2
    if boards:
        grain = periodic_noise(size, rng, 60 * u, 2 * u, beta=0.8, aniso=12.0)
        lum = lum + 0.05 * grain
        # board edges a little proud or sunk, alternately
        dy_b = dist_to_lines(yy, py)
        lip = np.exp(-(((dy_b - 1.5 * u) / (1.5 * u + 0.3)) ** 2)) * rng.choice([-1.0, 1.0])
        lum = lum + 0.06 * lip
    img = base * lum[..., None]

    # seams between panels / boards: a dark line with a fin of leaked grout
    d_seam = np.minimum(
        np.abs(dist_to_lines(yy, py)), np.abs(dist_to_lines(xx, px)) if nx > 1 else 1e6
    )
    d_seam = np.broadcast_to(d_seam, (size, size))
    wig = 1.2 * u * periodic_noise(size, rng, 40 * u, 4 * u, beta=0.8)
    seam = np.exp(-(((d_seam + wig) / (1.0 * u + 0.4)) ** 2))
    leak = smoothstep(0.3, 1.2, periodic_noise(size, rng, 30 * u, 3 * u, beta=0.7))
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
        ring = draw_polygons(size, blob_polygons(rng, cen, rad * 1.5, rough=0.05, k=16))
        hole = draw_polygons(size, blob_polygons(rng, cen, rad, rough=0.05, k=16))
        plug_m = draw_polygons(
            size, blob_polygons(rng, cen[plug], rad[plug] * 0.95, rough=0.05, k=16)
        )
        img = img * (1.0 - 0.2 * np.clip(ring - hole, 0, 1))[..., None]
        img = lerp(img, img * 0.25, hole)
        plug_col = base * rng.uniform(0.75, 0.95)
        img = lerp(img, np.broadcast_to(plug_col, img.shape), plug_m)

    # blowholes (bug holes): many small dark pits with a light lower lip, denser in places
    n_bh = int(rng.integers(700, 1100))
    dens = periodic_noise(size, rng, size / 3, size / 20, beta=1.2)
    cand = rng.uniform(0, size, (4 * n_bh, 2))
    keep = rng.random(4 * n_bh) < 0.06 + 0.94 * smoothstep(
        -0.5, 1.5, dens[cand[:, 1].astype(int) % size, cand[:, 0].astype(int) % size]
    )
    cen = cand[keep][:n_bh]
    rad = np.exp(rng.normal(math.log(3.0 * u + 0.5), 0.35, len(cen)))
    big = rng.random(len(cen)) < 0.2
    rad = np.where(big, rng.uniform(5, 9, len(cen)) * u + 0.8, np.minimum(rad, 6 * u + 1))
    bh = draw_polygons(
        size,
        blob_polygons(rng, cen, rad, aspect=rng.uniform(0.65, 1.0, len(cen)), rough=0.15, k=10),
        rng.integers(150, 256, len(cen)),
    )
    lip = np.clip(np.roll(bh, (max(1, round(1.5 * u)), 0), axis=(0, 1)) - bh, 0, 1)
    img = img * (1.0 + 0.25 * lip)[..., None]
    img = lerp(img, img * 0.4, bh)

    # exposed aggregate and fine pits
    agg = spots(size, rng, 30 * u, 5 * u, 1.9, 0.3, beta=0.5)
    agg_col = pick_colour(rng, ((0.45, 0.44, 0.42), (0.78, 0.76, 0.72), (0.55, 0.50, 0.45)), 0.05)
    img = lerp(img, np.broadcast_to(agg_col, img.shape), agg * 0.6)
    # rust / water streaks running down, and efflorescence
    streak_src = spots(size, rng, 40 * u, 6 * u, 2.0, 0.5, beta=0.8)
    streak = streak_src.copy()
    step = max(1, int(4 * u))
    for k in range(1, 16):
        streak = np.maximum(streak, np.roll(streak_src, k * step, axis=0) * (0.9**k))
    streak = streak * smoothstep(-0.8, 0.6, periodic_noise(size, rng, 8 * u, 2, aniso=0.15))
    img = lerp(img, img * np.float32([0.78, 0.72, 0.64]), streak * 0.45)
    bloom = spots(size, rng, size / 5, size / 40, 1.4, 0.8, beta=1.2)
    img = lerp(img, np.broadcast_to(np.float32([0.85, 0.85, 0.83]), img.shape), bloom * 0.35)
    img = np.roll(img, (round(py / 2), round(px / 2)), axis=(0, 1))  # seams off the tile edge
    return soften(img, u, fine_grain(size, rng))
