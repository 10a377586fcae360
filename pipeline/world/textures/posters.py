"""Pictures hung on the walls: printed posters and framed paintings (not tileable)."""

from __future__ import annotations

import math

import cv2
import numpy as np

from pipeline.world.textures.noise import fine_grain, periodic_noise
from pipeline.world.textures.pixels import REF_SIZE, coords, lerp, pick_colour, smoothstep
from pipeline.world.textures.raster import FONTS, random_text
from pipeline.world.textures.woodgrain import WOOD_COLOURS, ring_profile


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
        m = smoothstep(-0.2, 0.2, np.sin(2 * np.pi * t / per))
    elif style == 2:
        m = smoothstep(0.45, 0.25, np.hypot((xx % per) - per / 2, (yy % per) - per / 2) / per)
    elif style == 3:
        m = (((xx // per) + (yy // per)) % 2).astype(np.float32) * 0.8 + 0.1 * np.sin(t / per)
    else:
        m = 0.5 + 0.5 * np.sin(2 * np.pi * t / per) * np.sin(2 * np.pi * (xx - yy) / (1.7 * per))
    m = np.clip(np.broadcast_to(m, (h, w)), 0, 1).astype(np.float32)
    return lerp(np.broadcast_to(col, (h, w, 3)), np.broadcast_to(col2, (h, w, 3)), m)


def poster(size: int, rng: np.random.Generator) -> np.ndarray:
    """Poster: patterned shapes and lines plus text blocks on a light or dark paper.

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / REF_SIZE
    yy, xx = coords(size)
    dark = rng.random() < 0.4
    if dark:
        bg = pick_colour(
            rng,
            ((0.08, 0.08, 0.10), (0.10, 0.12, 0.25), (0.25, 0.08, 0.10), (0.08, 0.20, 0.15)),
            0.05,
        )
    else:
        bg = pick_colour(
            rng,
            ((0.94, 0.93, 0.88), (0.95, 0.90, 0.80), (0.85, 0.90, 0.94), (0.92, 0.86, 0.86)),
            0.02,
        )
    bg2 = np.clip(bg * 0.8 + (0.12 if dark else -0.05), 0, 1)
    a = rng.uniform(0, 2 * np.pi)
    grad = ((xx * math.cos(a) + yy * math.sin(a)) / size + 1.0) / 2.0
    img = lerp(
        np.broadcast_to(bg, (size, size, 3)),
        np.broadcast_to(bg2, (size, size, 3)),
        np.broadcast_to(grad, (size, size)).astype(np.float32),
    )
    img = img + (0.04 * periodic_noise(size, rng, 50 * u, 4 * u, beta=0.8))[..., None]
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
        img[y0:y1, x0:x1] = lerp(img[y0:y1, x0:x1], fill, m * alpha)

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
            font = FONTS[int(rng.integers(len(FONTS)))]
            th = max(1, int(scale * rng.uniform(1.2, 2.5)))
            n_words = int(rng.integers(1, 4)) if i == 0 else int(rng.integers(2, 8))
            text = random_text(rng, n_words, upper=bool(i == 0 or rng.random() < 0.3))
            (_, tht), _ = cv2.getTextSize(text, font, scale, th)
            y += tht + int(rng.uniform(0.3, 0.9) * tht) + 2
            if y > size:
                break
            target = cmask if rng.random() < 0.25 else tmask
            cv2.putText(target, text, (x, y), font, scale, 255, th, cv2.LINE_AA)
    accent = vivid()
    img = lerp(img, np.broadcast_to(text_col, img.shape), tmask.astype(np.float32) / 255.0)
    img = lerp(img, np.broadcast_to(accent, img.shape), cmask.astype(np.float32) / 255.0)
    # paper grain and print noise
    img = (
        img
        + (0.04 * fine_grain(size, rng) + 0.03 * periodic_noise(size, rng, 12 * u, 2.0))[..., None]
    )
    img = img * (1.0 + 0.03 * periodic_noise(size, rng, size / 2, size / 10, beta=1.2))[..., None]
    return img


def picture(size: int, rng: np.random.Generator) -> np.ndarray:
    """Framed painting: sky, clouds, hills and blobs with brush strokes, wooden frame.

    Returns a (size, size, 3) float32 RGB image, roughly in [0, 1].
    """
    u = size / REF_SIZE
    yy, xx = coords(size)
    sky_top = pick_colour(
        rng, ((0.25, 0.45, 0.80), (0.55, 0.70, 0.90), (0.85, 0.55, 0.35), (0.35, 0.30, 0.55)), 0.05
    )
    sky_bot = pick_colour(rng, ((0.90, 0.85, 0.70), (0.95, 0.75, 0.55), (0.75, 0.85, 0.95)), 0.04)
    horizon = rng.uniform(0.4, 0.62) * size
    t = np.clip(yy / horizon, 0, 1)
    img = lerp(
        np.broadcast_to(sky_top, (size, size, 3)),
        np.broadcast_to(sky_bot, (size, size, 3)),
        np.broadcast_to(t, (size, size)).astype(np.float32),
    )
    clouds = periodic_noise(size, rng, size / 3, 6 * u, beta=1.1, aniso=2.5)
    cl = smoothstep(0.3, 1.4, clouds) * (yy < horizon)
    img = lerp(img, np.broadcast_to(np.float32([0.97, 0.96, 0.94]), img.shape), cl * 0.8)

    # layered hills / mountains, far to near
    ridge_noise = periodic_noise(size, rng, size / 2, 8 * u, beta=1.3)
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
        col = pick_colour(rng, greens[:2] if k == 0 else greens[1:], 0.05)
        haze = 1.0 - k / n_layers
        col = col * (1 - 0.4 * haze) + sky_bot * 0.4 * haze
        mask = smoothstep(-1.0, 1.0, yy - y_line[None, :])
        shade = 1.0 + 0.12 * periodic_noise(size, rng, 60 * u, 4 * u, beta=0.9)
        layer = (
            col
            * shade[..., None]
            * (1.0 - 0.25 * np.clip((yy - y_line) / size * 3, 0, 1))[..., None]
        )
        img = lerp(img, layer, mask.astype(np.float32))

    # blobs: trees, bushes, flowers, lit from the upper left
    for _ in range(int(rng.integers(20, 60))):
        c = (int(rng.uniform(0, size)), int(rng.uniform(horizon * 0.9, size)))
        ax = (int(rng.uniform(6, 60) * u) + 1, int(rng.uniform(6, 80) * u) + 1)
        col = pick_colour(rng, greens + ((0.8, 0.2, 0.2), (0.9, 0.8, 0.3), (0.6, 0.3, 0.6)), 0.08)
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
        img[y0:y1, x0:x1] = lerp(img[y0:y1, x0:x1], blob, mm * rng.uniform(0.6, 1.0))

    # brush strokes in a few directions, canvas weave
    sel = np.clip(periodic_noise(size, rng, size / 4, size / 20, beta=1.2), -1.2, 1.2)
    strokes = np.zeros((size, size), np.float32)
    w_sq = np.full((size, size), 1e-6, np.float32)
    for k, a in enumerate(rng.uniform(0, np.pi, 3)):
        s = periodic_noise(size, rng, 20 * u, 2.0, beta=0.6, aniso=5.0, angle=float(a))
        w = np.exp(-(((sel - (k - 1) * 0.8) / 0.6) ** 2))
        strokes += w * s
        w_sq += w * w
    strokes /= np.sqrt(w_sq)  # unit variance wherever the directions blend
    weave = np.sin(np.pi * xx / (2 * u + 0.5)) * np.sin(np.pi * yy / (2 * u + 0.5))
    img = img * (1.0 + 0.16 * strokes + 0.04 * weave)[..., None]
    img = img + (0.03 * fine_grain(size, rng))[..., None]

    # frame
    fw = rng.uniform(0.05, 0.09) * size
    d = np.minimum(np.minimum(yy, size - yy), np.minimum(xx, size - xx))
    d = np.broadcast_to(d, (size, size))
    frame_col = pick_colour(rng, WOOD_COLOURS + ((0.72, 0.58, 0.28), (0.16, 0.14, 0.12)), 0.04)
    horiz = np.broadcast_to(np.minimum(yy, size - yy) < np.minimum(xx, size - xx), (size, size))
    gh = periodic_noise(size, rng, 40 * u, 1.5, beta=0.7, aniso=10.0, angle=0.0)
    gv = periodic_noise(size, rng, 40 * u, 1.5, beta=0.7, aniso=10.0, angle=np.pi / 2)
    fgrain = np.where(horiz, gh, gv)
    prof = 0.85 + 0.25 * np.cos(np.pi * d / fw) + 0.1 * (np.sin(2 * np.pi * d / (fw / 3)) > 0.8)
    side = np.where(horiz, np.where(yy < size / 2, 1.1, 0.8), np.where(xx < size / 2, 1.0, 0.9))
    rings = ring_profile(d / (7 * u + 1) + 1.5 * fgrain)
    flum = prof * side * (1.0 + 0.12 * fgrain - 0.3 * rings + 0.08 * fine_grain(size, rng))
    frame = frame_col * flum[..., None] + (0.03 * fgrain)[..., None]
    inner = np.exp(-np.clip(d - fw, 0, None) / (4 * u + 0.5)) * (d >= fw)
    img = img * (1.0 - 0.45 * inner)[..., None]
    return lerp(img, frame, (d < fw).astype(np.float32))
