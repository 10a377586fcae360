"""View metrics: the map rendered from new viewpoints against the GT scene rendered there.

Per viewpoint, on the pixels the map covers (drawn, where GT has a surface):

- ``covered_share``: those pixels over every pixel GT has a surface at;
- ``psnr_db``: PSNR of the 8-bit RGB over them;
- ``ssim``: SSIM (Wang et al. 2004: 11 × 11 Gaussian window, σ 1.5, on luma) averaged
  over the covered pixels whose whole window is covered, so an empty neighbour never
  enters a window;
- ``depth_error_median_m``: the median of ``|z - z_GT|`` over them.

The GT image is the simulator's render at the viewpoint with the mission's renderer
settings (``colony render --views``), so it carries the same rendering noise a capture
there would.
"""

from __future__ import annotations

import cv2
import numpy as np

from pipeline.config import Config
from pipeline.io import read_depth, read_image, read_json

SSIM_SIGMA = 1.5
SSIM_RADIUS = 5


def luma(rgb: np.ndarray) -> np.ndarray:
    """Rec. 601 luma of an (H, W, 3) RGB image, float64."""
    return rgb.astype(np.float64) @ np.array([0.299, 0.587, 0.114])


def ssim_map(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per-pixel SSIM of two grey images (0-255)."""
    c1, c2 = (0.01 * 255) ** 2, (0.03 * 255) ** 2
    size = (2 * SSIM_RADIUS + 1,) * 2

    def blur(x):
        return cv2.GaussianBlur(x, size, SSIM_SIGMA, borderType=cv2.BORDER_REFLECT)

    mu_a, mu_b = blur(a), blur(b)
    var_a = blur(a * a) - mu_a**2
    var_b = blur(b * b) - mu_b**2
    cov = blur(a * b) - mu_a * mu_b
    return ((2 * mu_a * mu_b + c1) * (2 * cov + c2)) / (
        (mu_a**2 + mu_b**2 + c1) * (var_a + var_b + c2)
    )


def view_scores(render: np.ndarray, depth: np.ndarray, gt: np.ndarray, gt_depth: np.ndarray):
    """One viewpoint's scores (see the module's docstring)."""
    surface = gt_depth > 0
    covered = (depth > 0) & surface
    out = {"covered_share": float(covered.sum() / max(surface.sum(), 1))}
    if not covered.any():
        return out | {"psnr_db": None, "ssim": None, "depth_error_median_m": None}
    diff = render[covered].astype(np.float64) - gt[covered].astype(np.float64)
    mse = float(np.mean(diff**2))
    window = np.ones((2 * SSIM_RADIUS + 1,) * 2, np.uint8)
    whole = cv2.erode(covered.astype(np.uint8), window, borderType=cv2.BORDER_CONSTANT) > 0
    ssim = ssim_map(luma(render), luma(gt))
    return out | {
        "psnr_db": float(10 * np.log10(255.0**2 / max(mse, 1e-10))),
        "ssim": float(ssim[whole].mean()) if whole.any() else None,
        "depth_error_median_m": float(np.median(np.abs(depth[covered] - gt_depth[covered]))),
    }


def _in_room(world: dict, x: float, y: float) -> str | None:
    for room in world["rooms"]:
        x0, y0, x1, y1 = room["rect"]
        if x0 <= x <= x1 and y0 <= y <= y1:
            return room["id"]
    return None


def view_metrics(cfg: Config) -> dict:
    """Every viewpoint's scores and their medians."""
    record = read_json(cfg.folder("viewpoints") / "viewpoints.json")
    made = read_json(cfg.folder("views") / "views.json")
    world = read_json(cfg.world_dir / "world.json")
    rows = []
    for v in record["views"] if made["status"] == "ok" else []:
        vid = v["id"]
        render = read_image(cfg.folder("views") / vid / "render.png")
        depth = read_depth(cfg.folder("views") / vid / "depth.npy")
        gt = read_image(cfg.renders_dir / "views" / vid / "gt.png")
        gt_depth = read_depth(cfg.renders_dir / "views" / vid / "depth_gt.npy")
        scores = view_scores(render, depth, gt, gt_depth)
        room = _in_room(world, v["x"], v["y"])
        paths = {
            "render": str(cfg.folder("views") / vid / "render.png"),
            "gt": str(cfg.renders_dir / "views" / vid / "gt.png"),
        }
        rows.append(
            {"id": vid, "gt_room": room, **{k: v[k] for k in ("x", "y", "z")}, **scores, **paths}
        )

    def median(key, rows=rows):
        values = [r[key] for r in rows if r[key] is not None]
        return float(np.median(values)) if values else None

    in_spaces = [r for r in rows if r["gt_room"] is not None]
    return {
        "status": made["status"],
        "reason": made["reason"],
        "num_views": len(rows),
        "psnr_median": median("psnr_db"),
        "ssim_median": median("ssim"),
        "covered_share_median": median("covered_share"),
        "covered_share_in_spaces_median": median("covered_share", in_spaces),
        "depth_error_median_m": median("depth_error_median_m"),
        "views": rows,
    }
