"""Furniture materials: wood veneer, painted metal cabinets, bookshelves, cardboard."""

from __future__ import annotations

import math
from collections.abc import Callable

import cv2
import numpy as np
from scipy import ndimage

from pipeline.world.textures.noise import fine_grain, periodic_noise, white_noise
from pipeline.world.textures.pixels import (
    REF_SIZE,
    coords,
    dist_to_lines,
    lerp,
    pick_colour,
    shade_relief,
    smoothstep,
)
from pipeline.world.textures.raster import FONTS, random_text, wrap_mask
from pipeline.world.textures.woodgrain import WOOD_COLOURS, ring_field, ring_profile, wood_pores


def wood(size: int, rng: np.random.Generator) -> np.ndarray:
    """Furniture veneer: leaves of figured grain with rings, pores and flecks (tileable).

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / REF_SIZE
    yy, _ = coords(size)
    base = pick_colour(rng, WOOD_COLOURS, 0.04)
    n_leaves = int(rng.choice([2, 3, 4]))
    leaf_h = size / n_leaves
    leaf = np.minimum((yy / leaf_h).astype(np.int32), n_leaves - 1)
    ring_px = float(rng.uniform(7, 14)) * u
    t = ring_field(size, rng, ring_px, float(rng.uniform(3.0, 7.0)))
    late = ring_profile(t)
    pores = wood_pores(size, rng, u)
    figure = periodic_noise(size, rng, size / 8, 8 * u, beta=1.0, aniso=6.0)
    flake = smoothstep(1.2, 1.8, periodic_noise(size, rng, 12 * u, 2 * u, beta=0.5, aniso=4.0))
    coarse = periodic_noise(size, rng, size / 2, size / 10, beta=1.2)
    leaf_tone = rng.normal(1.0, 0.04, n_leaves).astype(np.float32)[leaf]
    lum = (1.1 - 0.38 * late) * (1.0 + 0.11 * pores + 0.06 * figure + 0.05 * coarse)
    lum = lum * leaf_tone + 0.06 * flake
    joint = np.exp(-((dist_to_lines(yy, leaf_h) / (0.8 * u + 0.4)) ** 2))
    fleck_field = periodic_noise(size, rng, 24 * u, 3 * u, beta=0.4, aniso=3.0)
    lum = lum * (1.0 - 0.25 * joint) * (1.0 - 0.35 * smoothstep(2.1, 2.7, fleck_field))
    img = base * lum[..., None]
    img += (0.018 * fine_grain(size, rng) + 0.02 * pores)[..., None]  # shows on dark woods too
    img = np.roll(img, round(leaf_h / 2), axis=0)
    if rng.random() < 0.4:
        img = np.ascontiguousarray(img.transpose(1, 0, 2))
    return img


def painted_metal(size: int, rng: np.random.Generator) -> np.ndarray:
    """Cabinet: painted panels with vents, handles, labels, scratches, chips, rust (tileable).

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / REF_SIZE
    yy, xx = coords(size)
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
    base = pick_colour(rng, palette, 0.03)
    ncol = int(rng.choice([1, 2, 3, 4]))
    nrow = int(rng.choice([1, 2, 3]))
    pxp, pyp = size / ncol, size / nrow

    # relief: orange peel, dents, panel grooves
    peel = periodic_noise(size, rng, 10 * u, 2 * u, beta=0.6)
    n_dents = int(rng.integers(6, 18))
    dx_, dy_ = rng.uniform(0, size, n_dents), rng.uniform(0, size, n_dents)
    dr = rng.uniform(8, 40, n_dents) * u

    def draw_dents(canvas: np.ndarray, off: int) -> None:
        for i in range(n_dents):
            cv2.circle(canvas, (int(dx_[i]) + off, int(dy_[i]) + off), max(1, int(dr[i])), 255, -1)

    dents = ndimage.gaussian_filter(wrap_mask(size, draw_dents), 6 * u + 1, mode="wrap")
    sy = dist_to_lines(yy, pyp)
    sx = dist_to_lines(xx, pxp)
    gw = 1.8 * u + 0.5
    groove = np.maximum(np.exp(-((sy / gw) ** 2)), np.exp(-((sx / gw) ** 2)))
    height = 0.25 * peel - 5.0 * dents - 2.0 * groove
    lum = 1.0 + shade_relief(height, 0.5)
    lum *= 1.0 - 0.35 * groove
    coarse = periodic_noise(size, rng, size / 2, size / 12, beta=1.3)
    medium = periodic_noise(size, rng, 40 * u, 6 * u, beta=1.0)
    grime = smoothstep(0.3, 1.5, periodic_noise(size, rng, 50 * u, 5 * u, beta=0.8))
    dark_paint = float(base.mean()) < 0.45
    lum *= 1.0 + 0.04 * coarse + 0.04 * medium + 0.03 * fine_grain(size, rng)
    lum *= 1.0 + (0.25 if dark_paint else -0.12) * grime
    # dirt gradient towards the bottom of each panel
    lum *= 1.0 - 0.06 * ((yy % pyp) / pyp) ** 2
    img = base * lum[..., None]
    if dark_paint:  # dust shows as a light haze on dark paint
        img += (0.05 * grime + 0.012 * white_noise(size, rng, 0.6))[..., None]

    # screws at panel corners
    def draw_screws(canvas: np.ndarray, off: int) -> None:
        for r in range(nrow):
            for c in range(ncol):
                for ox, oy in ((0.06, 0.06), (0.94, 0.06), (0.06, 0.94), (0.94, 0.94)):
                    pt = (int((c + ox) * pxp) + off, int((r + oy) * pyp) + off)
                    cv2.circle(canvas, pt, max(1, int(5 * u)), 255, -1, cv2.LINE_AA)

    screws = wrap_mask(size, draw_screws)
    img = lerp(img, img * 0.55, screws)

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
                    random_text(rng, 1, upper=True),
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

    slot = wrap_mask(size, draw_slots(False))
    slot_lit = np.clip(wrap_mask(size, draw_slots(True)) - slot, 0, 1)
    img = lerp(img, img * 0.15, slot)
    img = lerp(img, np.minimum(img * 1.4 + 0.05, 1.0), slot_lit * 0.7)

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

    handle_m = wrap_mask(size, draw_handles)
    h_shadow = np.clip(np.roll(handle_m, (int(4 * u) + 1, int(4 * u) + 1), (0, 1)) - handle_m, 0, 1)
    metal = (
        np.float32([0.72, 0.72, 0.74])
        * (
            1.0 + 0.1 * periodic_noise(size, rng, 20 * u, 1.5, beta=0.4, aniso=8.0, angle=np.pi / 2)
        )[..., None]
    )
    img = lerp(img, img * 0.4, h_shadow)
    img = lerp(img, metal, handle_m)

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

    lab = wrap_mask(size, draw_labels(False))
    lab_txt = wrap_mask(size, draw_labels(True)) * lab
    paper = pick_colour(rng, ((0.92, 0.92, 0.88), (0.95, 0.85, 0.30), (0.80, 0.85, 0.90)), 0.02)
    img = lerp(img, paper * (1.0 + 0.05 * fine_grain(size, rng))[..., None], lab)
    img = lerp(img, np.broadcast_to(np.float32([0.08, 0.08, 0.1]), img.shape), lab_txt)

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

    bright = wrap_mask(size, draw_scratches(True))
    dark = wrap_mask(size, draw_scratches(False))
    img = lerp(img, np.broadcast_to(np.float32([0.80, 0.80, 0.82]), img.shape), bright * 0.8)
    img = lerp(img, img * 0.45, dark * 0.8)

    # paint chips showing primer, with a dark rim
    c_field = periodic_noise(size, rng, 14 * u, 2 * u, beta=0.4)
    c_field += 0.7 * periodic_noise(size, rng, size / 6, size / 30, beta=1.0)
    c_thr = float(rng.uniform(2.2, 2.6))
    chip = smoothstep(c_thr, c_thr + 0.15, c_field)
    rim = smoothstep(c_thr - 0.25, c_thr, c_field) * (1.0 - chip)
    primer = pick_colour(rng, ((0.70, 0.70, 0.68), (0.55, 0.28, 0.20), (0.50, 0.52, 0.55)), 0.04)
    img = lerp(img, img * 0.6, rim * 0.7)
    img = lerp(img, primer * (1.0 + 0.1 * white_noise(size, rng, 0.7))[..., None], chip)

    # rust spots with streaks running down
    r_field = periodic_noise(size, rng, 30 * u, 3 * u, beta=0.7)
    r_loc = periodic_noise(size, rng, size / 4, size / 20, beta=1.2)
    thr = float(rng.uniform(2.1, 2.8))
    rust = smoothstep(thr, thr + 0.5, r_field + 0.8 * r_loc)
    streak = rust.copy()
    step = max(1, int(3 * u))
    for k in range(1, 12):
        streak = np.maximum(streak, np.roll(rust, k * step, axis=0) * (0.85**k))
    streak *= smoothstep(-0.5, 0.8, periodic_noise(size, rng, 6 * u, 1.5, aniso=0.2))
    rust_col = (
        np.float32([0.45, 0.24, 0.12]) * (1.0 + 0.25 * white_noise(size, rng, 1.0))[..., None]
    )
    img = lerp(img, img * np.float32([0.85, 0.7, 0.55]), np.clip(streak, 0, 1) * 0.5)
    halo = smoothstep(thr - 0.4, thr, r_field + 0.8 * r_loc) * (1 - rust)
    img = lerp(img, img * 0.85, halo * 0.6)
    img = lerp(img, rust_col, rust)
    return np.roll(img, (round(pyp / 2), round(pxp / 2)), axis=(0, 1))


def bookshelf(size: int, rng: np.random.Generator) -> np.ndarray:
    """Shelves of book spines of varied colour, width and height, with titles and bands.

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / REF_SIZE
    yy, _ = coords(size)
    grain = fine_grain(size, rng)
    cloth = periodic_noise(size, rng, 8 * u, 1.0, beta=0.3)
    back = (
        np.float32([0.22, 0.17, 0.12])
        * (1.0 + 0.15 * periodic_noise(size, rng, 80 * u, 2.0, beta=0.8, aniso=6.0) + 0.1 * grain)[
            ..., None
        ]
    )
    img = back.astype(np.float32)

    n_shelves = min(int(rng.integers(3, 6)), max(1, size // 40))
    row_h = size / n_shelves
    board = max(2, int(0.07 * row_h))
    wood = pick_colour(rng, WOOD_COLOURS, 0.04)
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
            col = pick_colour(rng, book_palette, 0.07)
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
                text = random_text(rng, int(rng.integers(1, 4)), upper=bool(rng.random() < 0.5))
                font = FONTS[int(rng.integers(len(FONTS)))]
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
                spine = lerp(spine, np.broadcast_to(accent, spine.shape), m * 0.9)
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
        streak = periodic_noise(size, rng, 60 * u, 2.0, beta=0.8, aniso=12.0)[bsl]
        blum = (1.05 - 0.25 * bv[:, None]) * (1.0 + 0.15 * streak + 0.08 * grain[bsl])
        blum *= 1.0 - 0.25 * ring_profile(bv[:, None] * 3 + 1.5 * streak)
        img[bsl] = wood * blum[..., None]
        img[b0 : b0 + 1] *= 1.25
    # dust and paper/cloth texture that also shows on dark spines and in shadow
    dust = periodic_noise(size, rng, 10 * u, 1.0, beta=0.5)
    return img + (0.045 * dust + 0.015 * grain)[..., None]


def cardboard(size: int, rng: np.random.Generator) -> np.ndarray:
    """Corrugated cardboard: fibres, flutes, creases, printed marks and tape (tileable).

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / REF_SIZE
    yy, xx = coords(size)
    base = pick_colour(rng, ((0.64, 0.48, 0.31), (0.70, 0.55, 0.37), (0.58, 0.43, 0.28)), 0.03)
    vertical = rng.random() < 0.5
    along = xx if vertical else yy
    flutes = max(8, round(size / (9 * u)))
    corr = np.cos(2 * np.pi * along * flutes / size)
    fibres = periodic_noise(size, rng, 12 * u, 1.0, beta=0.4, aniso=3.0, angle=rng.uniform(0, 3))
    coarse = periodic_noise(size, rng, size / 2, size / 12, beta=1.3)
    medium = periodic_noise(size, rng, 40 * u, 5 * u, beta=1.0)
    flecks = smoothstep(2.0, 3.0, white_noise(size, rng, 0.8))
    scuff = smoothstep(
        1.0,
        2.0,
        periodic_noise(
            size, rng, 30 * u, 3 * u, beta=0.6, aniso=3.0, angle=float(rng.uniform(0, np.pi))
        ),
    )
    dirt = smoothstep(1.3, 2.2, periodic_noise(size, rng, 20 * u, 3 * u, beta=0.6))
    lum = 1.0 + 0.05 * corr + 0.08 * fibres + 0.05 * coarse + 0.05 * medium
    lum += 0.12 * scuff - 0.18 * dirt - 0.3 * flecks
    img = base * lum[..., None]
    img += (0.02 * fine_grain(size, rng))[..., None]

    # creases / flap lines across the whole tile (wrap naturally)
    for _ in range(int(rng.integers(1, 3))):
        pos = rng.uniform(12 * u + 4, size - 12 * u - 4)
        dd = dist_to_lines(yy if vertical else xx, size, pos)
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
    ink = pick_colour(rng, ((0.08, 0.08, 0.10), (0.55, 0.10, 0.10), (0.10, 0.18, 0.45)), 0.03)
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

    marks = wrap_mask(size, draw_marks)
    patchy = 0.75 + 0.25 * smoothstep(-1.5, 0.5, periodic_noise(size, rng, 6 * u, 1.0, beta=0.3))
    img = lerp(img, img * 0.3 + ink * 0.7, marks * patchy)

    # packing tape strips across the tile
    for _ in range(int(rng.integers(1, 3))):
        half = rng.uniform(20, 30) * u
        pos = rng.uniform(half + 8 * u + 3, size - half - 8 * u - 3)
        dd = np.abs(dist_to_lines(xx if vertical else yy, size, pos))
        tape = 1.0 - smoothstep(half - 0.7, half + 0.7, dd)
        tape = np.broadcast_to(tape, (size, size))
        wrinkle = periodic_noise(
            size, rng, 30 * u, 3 * u, beta=0.8, aniso=0.25 if vertical else 4.0
        )
        tape_tint = (
            np.float32([0.80, 0.66, 0.42]) if rng.random() < 0.6 else np.float32([0.92, 0.92, 0.90])
        )
        glint = smoothstep(0.8, 1.8, wrinkle)
        taped = img * 0.6 + tape_tint * 0.4 + (0.06 * wrinkle + 0.15 * glint)[..., None]
        edge = np.exp(-(((dd - half) / (1.0 * u + 0.4)) ** 2))
        img = lerp(img, taped, tape * 0.9)
        img *= (1.0 - 0.3 * edge + 0.15 * np.exp(-(((dd - half + 2.5 * u) / 1.0) ** 2)))[..., None]
    return img
