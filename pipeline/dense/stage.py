"""The dense stage's driver (what it does: `pipeline.dense`)."""

from __future__ import annotations

import dataclasses
import logging
import time
from pathlib import Path

import cv2
import numpy as np

from pipeline import conventions as cv
from pipeline.config import Config, DenseConfig
from pipeline.dense.floor import floor_depth
from pipeline.dense.planes import sweep_planes
from pipeline.dense.stereo import dense_disparity, fill_background
from pipeline.io import (
    FLOOR_MASK_VALUE,
    STEREO_MASK_VALUE,
    InputError,
    read_arrays,
    read_image,
    read_json,
    read_view_image,
    staged_outputs,
    write_depth,
    write_disparity,
    write_image,
    write_json,
    write_ply,
)
from pipeline.vision.colour import colour_range, depth_colours
from pipeline.vision.floor import floor_region, floor_z
from pipeline.vision.rectify import depth_in_left, rectify, rectify_images
from pipeline.vision.stereo import search_range

log = logging.getLogger(__name__)

#: The stand-alone mode's defaults where they differ from the mission's (``dense:`` in
#: ``pipeline/config.schema.yaml``): a user's own rectified pair is judged the way stereo benchmarks
#: judge it, a missing pixel counting as a wrong one, so rejected pixels are filled.
#: Chosen on two real Middlebury scenes, checked on a third (``python -m bench.real_stereo``).
STANDALONE = {
    "fill": "background",
    "mode": "sgbm_3way",
    "block_size": 3,
    "uniqueness_ratio": 0,
    "speckle_window": 200,
    "hole_rim_px": [0, 0],
    "edge_jump_px": 0.0,
    "stretch": [],  # a benchmark's rig is parallel: nothing foreshortened to undo
}

#: stereo nearer than the floor plane by more than this disparity (px) sees an object on it
FLOOR_AGREEMENT_PX = 1.0

#: farthest z-depth the plane sweep claims, m
PLANE_MAX_RANGE = 15.0


def depth_preview(depth: np.ndarray, mask: np.ndarray, z_range) -> np.ndarray:
    """Colour-coded depth (turbo, invalid black) beside the validity mask (Figure 7)."""
    colour = np.zeros((*depth.shape, 3), np.uint8)
    colour[mask] = depth_colours(depth[mask], *z_range)
    m = np.repeat((mask * 255).astype(np.uint8)[..., None], 3, axis=2)
    return np.concatenate([colour, m], axis=1)


def dense_cloud(depth: np.ndarray, rgb: np.ndarray, K: np.ndarray):
    """Points (N, 3), colours (N, 3) and normals (N, 3) of the valid depth pixels (left frame)."""
    import open3d as o3d

    pts, pix = cv.backproject_depth(depth, K)
    colours = rgb[pix[:, 1], pix[:, 0]]
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts))
    if len(pts) >= 3:
        pcd.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=0.1, max_nn=30))
        pcd.orient_normals_towards_camera_location(np.zeros(3))
        normals = np.asarray(pcd.normals)
    else:
        normals = np.zeros_like(pts)
    return pts, colours, normals


def floor_disparities(rect, K, width, height, T_left_right, up_left, cam_height) -> np.ndarray:
    """Rectified disparities of the floor the two cameras both see (known height and pose).

    The floor near the robots is the closest surface in view and is rarely among
    the sparse points, so the search range must reach it explicitly.
    """
    region = floor_region(K, (height, width), up_left, cam_height, max_range=15.0)
    sample = np.zeros((height, width), np.float32)  # every 4th pixel of the floor
    z_floor = floor_z(K, (height, width), up_left, cam_height)
    sample[::4, ::4] = np.where(region, z_floor, 0.0)[::4, ::4]
    pts, _ = cv.backproject_depth(sample, K)
    uv, z = cv.project_points(pts, K, T_left_right)
    seen = (z > 0) & (uv[:, 0] >= 0) & (uv[:, 0] < width) & (uv[:, 1] >= 0) & (uv[:, 1] < height)
    return cv.rectified_disparity(pts[seen], rect.R1, rect.P1, rect.P2)


def below_floor(depth: np.ndarray, K: np.ndarray, up_left, cam_height, tol: float = 0.03):
    """(H, W) bool: depth pixels whose point lies more than ``tol`` metres below the floor."""
    h, w = depth.shape
    rays = cv.pixel_rays(K, w, h)
    height_above = cam_height + (rays @ up_left) * depth  # up . X + camera height
    return (depth > 0) & (height_above < -tol)


def _sparse_in_rectified(pdir: Path, rect) -> tuple[np.ndarray, np.ndarray]:
    """Rectified left x (N,) and disparity (N,) of the pair's sparse points."""
    pts = read_arrays(pdir / "sparse.npz", ("points",), "sparse points (run sparse first)")[
        "points"
    ]
    if not len(pts):
        return np.zeros(0), np.zeros(0)
    return cv.rectified_x(pts, rect.R1, rect.P1), cv.rectified_disparity(
        pts, rect.R1, rect.P1, rect.P2
    )


def _floor_of(calib: dict, pdir: Path) -> tuple[np.ndarray, float]:
    """The floor plane the calibration found: up in the left camera, and its depth below it.

    Raises:
        InputError: a calib.json written before the calibration recorded the floor.
    """
    plane = calib.get("floor_plane")
    if plane is None:
        raise InputError(
            f"{pdir / 'calib.json'}: no floor_plane (written by an older calibrate stage; rerun it)"
        )
    return np.array(plane["up_left"], float), float(plane["height_m"])


def run(cfg: Config, station_id: str) -> Path:
    """Dense stereo of one station; returns its pair directory."""
    t0 = time.perf_counter()
    pdir = cfg.pairs_dir / station_id
    sdir = cfg.renders_dir / station_id
    calib = read_json(pdir / "calib.json")
    sparse = read_json(pdir / "sparse.json")
    cams = read_json(sdir / "cameras.json")
    rgb = {s: read_view_image(sdir, s, cams) for s in ("left", "right")}
    K = np.array(cams["left"]["K"])
    w, h = cams["left"]["width"], cams["left"]["height"]
    params = cfg.dense
    rec: dict = {"station": station_id, "status": "ok", "reason": None}
    depth = np.zeros((h, w), np.float32)
    on_floor = None
    if calib["status"] != "ok":
        rec.update(status="failed", reason=f"calibration failed: {calib['reason']}")
    elif sparse["status"] != "ok":
        rec.update(status="failed", reason=f"sparse stage failed: {sparse['reason']}")
    else:
        T = np.array(calib["T_left_right"])
        rect, why = rectify(
            K,
            w,
            h,
            T,
            params.max_epipole_margin,
            params.max_rectify_rotation_deg,
            params.rectify_alpha,
        )
        if rect is None:
            rec.update(status="failed", reason=f"rectification refused: {why}")
        else:
            x_sparse, d_sparse = _sparse_in_rectified(pdir, rect)
            up, height = _floor_of(calib, pdir)
            # With the floor test the floor needs no search; without it, the search must reach it.
            d_floor = (
                np.zeros(0)
                if params.floor_plane
                else floor_disparities(rect, K, w, h, T, up, height)
            )
            lo, n = search_range(d_sparse, d_floor, params, rect.dcx)
            rec["rectification"] = {
                "alpha": rect.alpha,
                "focal_px": rect.focal,
                "baseline_m": rect.baseline,
                "dcx_px": rect.dcx,
                "left_pixels_kept": rect.coverage,
            }
            rec["disparity_range_px"] = {
                "min": lo,
                "num": n,
                "source": f"{len(d_sparse)} sparse points and {len(d_floor)} floor samples",
            }
            if n == 0:
                rec.update(
                    status="failed",
                    reason="the sparse points lie at or beyond infinity for this pose: "
                    "nothing to search",
                )
            elif n > params.max_num_disparities:
                rec.update(
                    status="failed",
                    reason=f"disparity range {n} px exceeds dense.max_num_disparities "
                    f"({params.max_num_disparities})",
                )
            else:
                gl, gr = (cv2.cvtColor(rgb[s], cv2.COLOR_RGB2GRAY) for s in ("left", "right"))
                rl, rr = rectify_images(rect, gl, gr, params.interpolation)
                t1 = time.perf_counter()
                disp = dense_disparity(rl, rr, lo, n, params, (x_sparse, d_sparse))
                rec["seconds_matching"] = time.perf_counter() - t1
                depth = depth_in_left(rect, disp, K, w, h)
                # nothing lies below the floor: a wrong, too small disparity on a downward ray
                below = below_floor(depth, K, up, height)
                depth[below] = 0.0
                rec["pixels_below_floor_dropped"] = int(below.sum())
                if params.floor_plane:
                    z_floor = floor_depth(gl, gr, K, T, up, height, params.floor_min_zncc)
                    # The plane claims the pixels stereo left empty, and those where stereo
                    # agrees with it (within FLOOR_AGREEMENT_PX of disparity); stereo that
                    # sees something in front of the floor keeps its depth (a wall's base,
                    # a cabinet's foot: a few rows above the junction the two depths differ
                    # by under 3 %, which is still 10 px of disparity at 1.7 m). Stereo
                    # behind the floor is impossible and was dropped above.
                    fb = rect.focal * rect.baseline
                    with np.errstate(divide="ignore"):
                        gap = fb / np.where(depth > 0, depth, np.inf) - fb / z_floor
                    on_floor = (z_floor > 0) & ((depth == 0) | (gap < FLOOR_AGREEMENT_PX))
                    depth[on_floor] = z_floor[on_floor]
                    rec["pixels_floor_plane"] = int(on_floor.sum())
                if params.plane_sweep:
                    # Walls and ceilings SGBM's windows could not match, matched with windows
                    # laid on planes of the scene's own directions (pipeline.dense.planes).
                    matched = depth if on_floor is None else np.where(on_floor, 0.0, depth)
                    t2 = time.perf_counter()
                    z_plane, rec["plane_sweep"] = sweep_planes(
                        gl,
                        gr,
                        K,
                        T,
                        up,
                        matched,
                        depth == 0,
                        params.plane_min_zncc,
                        PLANE_MAX_RANGE,
                    )
                    claimed = z_plane > 0
                    claimed &= ~below_floor(z_plane, K, up, height)
                    depth[claimed] = z_plane[claimed]
                    rec["pixels_plane_sweep"] = int(claimed.sum())
                    rec["seconds_plane_sweep"] = time.perf_counter() - t2
                # matched pixels, SGBM's and the plane sweep's (the floor test's are not)
                rec["pixels_stereo"] = int((depth > 0).sum()) - rec.get("pixels_floor_plane", 0)
    mask = depth > 0
    rec["valid_fraction"] = float(mask.mean())
    mask_img = np.where(mask, STEREO_MASK_VALUE, 0).astype(np.uint8)
    if on_floor is not None:
        mask_img[on_floor & mask] = FLOOR_MASK_VALUE
    z = depth[mask]
    z_range = colour_range(z)
    rec["depth_range_m"] = list(z_range)
    with staged_outputs(pdir) as tmp:
        write_depth(tmp / "depth.npy", depth)
        write_image(tmp / "mask.png", mask_img)
        write_image(tmp / "dense_preview.png", depth_preview(depth, mask, z_range))
        pts, colours, normals = dense_cloud(depth, rgb["left"], K)
        write_ply(tmp / "dense.ply", pts, normals=normals, colors=colours)
        rec["num_points"] = int(len(pts))
        rec["seconds"] = time.perf_counter() - t0
        write_json(tmp / "dense.json", rec)
    if rec["status"] == "ok":
        log.info(
            "dense %s: %d valid pixels (%.0f%%), disparity %d..%d px, alpha %.2f",
            station_id,
            rec["num_points"],
            100 * rec["valid_fraction"],
            rec["disparity_range_px"]["min"],
            rec["disparity_range_px"]["min"] + rec["disparity_range_px"]["num"],
            rec["rectification"]["alpha"],
        )
    else:
        log.warning("dense %s: failed: %s", station_id, rec["reason"])
    return pdir


def run_standalone(
    left: str, right: str, min_disparity: int, num_disparities: int, out: str, params: DenseConfig
) -> Path:
    """Stereo on an already rectified pair: ``out/disparity.npy`` (float32 px, NaN = invalid).

    Raises:
        InputError: unreadable images, different sizes, or a bad search range.
    """
    if num_disparities <= 0 or num_disparities % 16:
        raise InputError(
            f"--num-disparities: expected a positive multiple of 16, got {num_disparities}"
        )
    grey = []
    for path in (left, right):
        grey.append(cv2.cvtColor(read_image(path), cv2.COLOR_RGB2GRAY))
    if grey[0].shape != grey[1].shape:
        raise InputError(
            f"{left} and {right} differ in size: {grey[0].shape[::-1]} vs {grey[1].shape[::-1]}"
        )
    matched = dense_disparity(
        grey[0], grey[1], min_disparity, num_disparities, dataclasses.replace(params, fill="none")
    )
    disp = fill_background(matched) if params.fill == "background" else matched
    out_dir = Path(out)
    with staged_outputs(out_dir) as tmp:
        write_disparity(tmp / "disparity.npy", disp)
        write_image(tmp / "matched.png", np.where(np.isfinite(matched), 255, 0).astype(np.uint8))
    log.info(
        "dense: %s + %s: %.0f%% of pixels matched, %.0f%% with a disparity -> %s",
        left,
        right,
        100 * np.isfinite(matched).mean(),
        100 * np.isfinite(disp).mean(),
        out_dir / "disparity.npy",
    )
    return out_dir / "disparity.npy"
