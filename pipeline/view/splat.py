"""Rendering the map from a new viewpoint: the stations' dense points, splatted.

Every calibrated station's dense cloud (one point per matched pixel of its left view,
coloured by it) is put in the world at the optimised pose and the map's pair scale,
then drawn into the new camera as a square splat about the size of the pixel it came
from, seen from there (half that size, rounded, either side of its centre): a point
``Z_s`` from its own camera (focal ``f_s``) covers ``Z_s / f_s`` metres, ``f Z_s /
(f_s Z)`` pixels at depth ``Z`` in the new view. A depth buffer keeps the nearest
surface, less what shows through a nearer one's gaps (`seen_through`); the colour is
the mean of the splats within `DEPTH_TOLERANCE` of it, each weighted down with its
offset from its centre, and the depth their mean; one-pixel cracks are closed
(`close_cracks`), and `resample` then takes the colours from the captured images. This
is forward warping of the captured views (image-based rendering with their depth
maps), not a mesh: what no station saw stays empty, and that is the uncovered share.
"""

from __future__ import annotations

import numpy as np

#: splats within this share of the nearest depth (plus 1 cm) blend into a pixel
DEPTH_TOLERANCE = 0.02
NEAR_M = 0.05
#: an empty pixel with this many of its eight neighbours drawn is a crack, filled
CRACK_NEIGHBOURS = 5
#: a pixel this much farther than the nearest surface around it shows through its gaps
THROUGH_FACTOR = 1.25


def splat(
    points: np.ndarray,
    colours: np.ndarray,
    spacing: np.ndarray,
    K: np.ndarray,
    T_world_cam: np.ndarray,
    width: int,
    height: int,
    max_radius: int = 3,
) -> tuple[np.ndarray, np.ndarray]:
    """Render points (N, 3) with colours (N, 3) uint8 and footprints (N,) m into a camera.

    Returns:
        (rgb (H, W, 3) uint8, z-depth (H, W) float32, 0 where nothing was drawn).
    """
    R, t = T_world_cam[:3, :3], T_world_cam[:3, 3]
    cam = (points - t) @ R
    z = cam[:, 2]
    front = z > NEAR_M
    cam, z, colours, spacing = cam[front], z[front], colours[front], spacing[front]
    u = K[0, 0] * cam[:, 0] / z + K[0, 2]
    v = K[1, 1] * cam[:, 1] / z + K[1, 2]
    m = max_radius + 1
    inside = (u > -m) & (u < width + m) & (v > -m) & (v < height + m)
    u, v, z, colours, spacing = u[inside], v[inside], z[inside], colours[inside], spacing[inside]
    iu, iv = np.rint(u).astype(np.int64), np.rint(v).astype(np.int64)
    # half the footprint, rounded: a 1-px footprint is a 3 x 3 square (the overlap blends
    # neighbours; half as wide left cracks and scored worse, docs/results.md)
    radius = np.clip(np.floor(0.5 * K[0, 0] * spacing / z + 0.5), 0, max_radius).astype(int)
    offsets = [
        (dx, dy)
        for dy in range(-max_radius, max_radius + 1)
        for dx in range(-max_radius, max_radius + 1)
    ]

    def footprint(dx, dy):
        sel = radius >= max(abs(dx), abs(dy))
        pu, pv = iu[sel] + dx, iv[sel] + dy
        ok = (pu >= 0) & (pu < width) & (pv >= 0) & (pv < height)
        return np.flatnonzero(sel)[ok], pv[ok] * width + pu[ok]

    zbuf = np.full(width * height, np.inf)
    for dx, dy in offsets:
        idx, pix = footprint(dx, dy)
        np.minimum.at(zbuf, pix, z[idx])
    zbuf = seen_through(zbuf.reshape(height, width), max_radius + 2).ravel()
    acc = np.zeros((width * height, 3))
    depth_acc = np.zeros(width * height)
    weight = np.zeros(width * height)
    for dx, dy in offsets:
        idx, pix = footprint(dx, dy)
        near = np.isfinite(zbuf[pix]) & (z[idx] <= zbuf[pix] * (1 + DEPTH_TOLERANCE) + 0.01)
        idx, pix = idx[near], pix[near]
        w = 1.0 / (1.0 + dx * dx + dy * dy)
        np.add.at(acc, pix, w * colours[idx])
        np.add.at(depth_acc, pix, w * z[idx])
        np.add.at(weight, pix, w)
    drawn = weight > 0
    rgb = np.zeros((width * height, 3))
    rgb[drawn] = acc[drawn] / weight[drawn, None]
    depth = np.zeros(width * height)
    depth[drawn] = depth_acc[drawn] / weight[drawn]
    rgb, depth = close_cracks(rgb.reshape(height, width, 3), depth.reshape(height, width))
    return np.clip(np.rint(rgb), 0, 255).astype(np.uint8), depth.astype(np.float32)


def seen_through(zbuf: np.ndarray, radius: int) -> np.ndarray:
    """The depth buffer without what shows through the gaps of a nearer surface.

    The reference is the depth buffer's grey-level opening over ``radius`` pixels (the
    largest of the minima of the windows that hold a pixel): a near surface's gaps,
    narrower than the window, take its depth, while beside a real silhouette some
    window lies wholly behind it and keeps the far depth. A pixel farther than
    `THROUGH_FACTOR` times the reference (plus 5 cm) is a farther surface seen between a
    near one's splats: it is emptied (depth inf), for `close_cracks` to fill.
    """
    import cv2

    finite = np.where(np.isfinite(zbuf), zbuf, 1e6).astype(np.float32)
    kernel = np.ones((2 * radius + 1, 2 * radius + 1), np.uint8)
    reference = cv2.dilate(
        cv2.erode(finite, kernel, borderType=cv2.BORDER_REPLICATE),
        kernel,
        borderType=cv2.BORDER_REPLICATE,
    )
    return np.where(zbuf > reference * THROUGH_FACTOR + 0.05, np.inf, zbuf)


def close_cracks(rgb: np.ndarray, depth: np.ndarray, passes: int = 2):
    """Fill the one-pixel cracks between splats.

    An empty pixel with `CRACK_NEIGHBOURS` or more of its eight neighbours drawn takes
    their mean colour and depth: a surface seen more obliquely than from where it was
    captured spreads its points apart.
    """
    import cv2

    def box(a):
        return cv2.boxFilter(a, -1, (3, 3), normalize=False, borderType=cv2.BORDER_CONSTANT)

    for _ in range(passes):
        count = box((depth > 0).astype(np.float64))
        fill = (depth == 0) & (count >= CRACK_NEIGHBOURS)
        if not fill.any():
            break
        depth = np.where(fill, box(depth) / np.maximum(count, 1), depth)
        total = np.stack([box(np.ascontiguousarray(rgb[..., c])) for c in range(3)], axis=-1)
        rgb = np.where(fill[..., None], total / np.maximum(count, 1)[..., None], rgb)
    return rgb, depth


def resample(
    depth: np.ndarray,
    K: np.ndarray,
    T_world_cam: np.ndarray,
    sources: list[dict],
    fallback: np.ndarray,
) -> np.ndarray:
    """The colours of a rendered view's surface, sampled from the captured images.

    Each drawn pixel's point (its depth along its ray) is looked up in every source view
    (``K``, ``T_world_cam``, ``image`` (H, W, 3) uint8 and its ``depth`` map) that sees it
    unoccluded: in front, inside, and its own depth there within `DEPTH_TOLERANCE` (+1 cm).
    The image is sampled bilinearly, and the sources blend with weights falling as the
    fourth power of the angle between their ray and the new one: the captured view that
    looked from nearest the new direction decides, as in unstructured lumigraph
    rendering (Buehler et al. 2001). A pixel no source sees keeps its splatted colour
    (``fallback``).
    """
    v, u = np.nonzero(depth > 0)
    rays = np.linalg.solve(K, np.stack([u, v, np.ones_like(u)]).astype(np.float64))
    X = (rays * depth[v, u]).T @ T_world_cam[:3, :3].T + T_world_cam[:3, 3]
    to_new = T_world_cam[:3, 3] - X
    to_new /= np.linalg.norm(to_new, axis=1, keepdims=True)
    acc = np.zeros((len(u), 3))
    weight = np.zeros(len(u))
    for src in sources:
        Ks, Ts = src["K"], src["T_world_cam"]
        local = (X - Ts[:3, 3]) @ Ts[:3, :3]
        zs = local[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            us = Ks[0, 0] * local[:, 0] / zs + Ks[0, 2]
            vs = Ks[1, 1] * local[:, 1] / zs + Ks[1, 2]
        hs, ws = src["depth"].shape
        ok = (zs > NEAR_M) & (us >= 0) & (us <= ws - 1) & (vs >= 0) & (vs <= hs - 1)
        iu, iv = np.rint(us[ok]).astype(int), np.rint(vs[ok]).astype(int)
        d = src["depth"][iv, iu]
        seen = np.flatnonzero(ok)[(d > 0) & (np.abs(d - zs[ok]) <= DEPTH_TOLERANCE * d + 0.01)]
        if not len(seen):
            continue
        to_src = Ts[:3, 3] - X[seen]
        to_src /= np.linalg.norm(to_src, axis=1, keepdims=True)
        angle = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", to_src, to_new[seen]), -1, 1)))
        wt = 1.0 / (angle + 0.5) ** 4
        colour = bilinear(src["image"], us[seen], vs[seen])
        acc[seen] += wt[:, None] * colour
        weight[seen] += wt
    out = fallback.astype(np.float64).copy()
    hit = weight > 0
    out[v[hit], u[hit]] = acc[hit] / weight[hit, None]
    return np.clip(np.rint(out), 0, 255).astype(np.uint8)


def bilinear(image: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(N, 3) colours of an (H, W, 3) image at points (N,) inside it, bilinearly."""
    h, w = image.shape[:2]
    u0 = np.clip(np.floor(u).astype(int), 0, w - 2)
    v0 = np.clip(np.floor(v).astype(int), 0, h - 2)
    a, b = (u - u0)[:, None], (v - v0)[:, None]
    img = image.astype(np.float64)
    top = img[v0, u0] * (1 - a) + img[v0, u0 + 1] * a
    bottom = img[v0 + 1, u0] * (1 - a) + img[v0 + 1, u0 + 1] * a
    return top * (1 - b) + bottom * b
