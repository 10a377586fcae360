"""World metrics: what was built, and how much texture the surfaces carry."""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Polygon

from pipeline.config import Config
from pipeline.io import read_image, read_json, read_occupancy, read_ply_mesh, space_kind


def texture_contrast(rgb: np.ndarray, window: int = 32) -> dict[str, float]:
    """Grey-level contrast of a texture: mean and minimum std over ``window``-px tiles."""
    grey = rgb.astype(np.float64).mean(axis=2)
    h, w = (grey.shape[0] // window) * window, (grey.shape[1] // window) * window
    tiles = grey[:h, :w].reshape(h // window, window, w // window, window)
    std = tiles.std(axis=(1, 3))
    return {"mean_window_std": float(std.mean()), "min_window_std": float(std.min())}


def world_metrics(cfg: Config) -> dict:
    """Metrics of ``results/<run>/world``."""
    wdir = cfg.world_dir
    world = read_json(wdir / "world.json")
    plan = read_json(wdir / "floorplan_gt.json")
    vertices, faces = read_ply_mesh(wdir / "mesh.ply")
    tri = vertices[faces]
    area = (
        0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1).sum()
    )
    occ = read_occupancy(wdir / "occupancy.npz")
    grid, res = occ["grid"], occ["resolution"]
    rooms = [Polygon(r["polygon"]) for r in plan["rooms"]]
    walls = np.array(plan["walls"], dtype=np.float64)
    wall_length = float(np.hypot(walls[:, 2] - walls[:, 0], walls[:, 3] - walls[:, 1]).sum())
    textures = {}
    for name, mat in sorted(world["materials"].items()):
        if "texture" in mat:
            textures[name] = {
                "kind": mat["kind"],
                **texture_contrast(read_image(wdir / mat["texture"])),
            }
    return {
        "num_rooms": sum(1 for r in world["rooms"] if space_kind(r) == "room"),
        "num_furniture": len(world["furniture"]),
        "num_posters": len(world["posters"]),
        "num_lights": len(world["lights"]),
        "num_triangles": int(len(faces)),
        "mesh_area_m2": float(area),
        "floor_area_m2": float(shapely.union_all(rooms).area),
        "wall_length_m": wall_length,
        "num_wall_faces": len(walls),
        "robot_free_area_m2": float((grid == 0).sum() * res * res),
        "min_texture_window_std": min(t["min_window_std"] for t in textures.values()),
        "textures": textures,
        # For the report's top view.
        "bounds": world["bounds"],
        "floorplan": plan,
        "furniture": [
            {"kind": f["kind"], "center": f["center"], "size": f["size"], "yaw": f["yaw"]}
            for f in world["furniture"]
        ],
        "preview": str(wdir / "preview.png"),
    }
