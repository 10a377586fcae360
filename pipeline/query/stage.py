"""The query stage's driver (what it does: `pipeline.query`)."""

from __future__ import annotations

import logging
import time
from pathlib import Path

import numpy as np

from pipeline import conventions as cv
from pipeline.config import Config
from pipeline.io import (
    InputError,
    mapped_clouds,
    read_json,
    staged_outputs,
    write_json,
    write_ply,
)

log = logging.getLogger(__name__)


def run(cfg: Config, polygon: np.ndarray, name: str, voxel: float, score=None) -> Path:
    """Reconstruct a region at full detail from every station that sees it.

    ``score``, if given, is called with the scratch folder holding ``cloud. py`` and
    ``query.json`` before they are published, to write its own files beside them: all
    appear together, or none.

    Returns:
        the query's folder (``results/<run>/query/<name>``).

    Raises:
        InputError: the run has no map, or no station sees the region.
    """
    import open3d as o3d

    t0 = time.perf_counter()
    if voxel <= 0:
        raise InputError(f"--voxel: expected a positive size, got {voxel}")
    info = read_json(cfg.map_dir / "integrate.json")
    if info["status"] != "ok":
        raise InputError(f"{cfg.map_dir}: integrate {info['status']}: {info['reason']}")
    pieces, used = [], {}
    for sid, _, world, colours in mapped_clouds(cfg.map_dir, cfg.pairs_dir):
        inside = cv.in_floor_polygon(world, polygon)
        if inside.any():
            pieces.append((world[inside], colours[inside]))
            used[sid] = int(inside.sum())
    if not pieces:
        raise InputError(f"--region: no station of the map sees {polygon.tolist()}")
    cloud = o3d.geometry.PointCloud(
        o3d.utility.Vector3dVector(np.concatenate([p for p, _ in pieces]))
    )
    cloud.colors = o3d.utility.Vector3dVector(np.concatenate([c for _, c in pieces]) / 255.0)
    cloud = cloud.voxel_down_sample(voxel)
    points = np.asarray(cloud.points)
    colours = np.clip(np.rint(np.asarray(cloud.colors) * 255), 0, 255).astype(np.uint8)
    out_dir = cfg.folder("query") / name
    rec = {
        "region": polygon,
        "voxel_m": voxel,
        "stations": used,
        "num_points": int(len(points)),
        "seconds": time.perf_counter() - t0,
    }
    with staged_outputs(out_dir, replace_dir=True) as tmp:
        write_ply(tmp / "cloud.ply", points, colors=colours)
        write_json(tmp / "query.json", rec)
        if score is not None:
            score(tmp)
    log.info("query %s: %d stations, %d points at %g m", name, len(used), len(points), voxel)
    return out_dir
