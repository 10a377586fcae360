"""The world stage's driver (what it does: `pipeline.world`)."""

from __future__ import annotations

import logging
import zlib
from pathlib import Path

import numpy as np

from pipeline.config import Config, WorldConfig
from pipeline.io import staged_outputs, write_image, write_json, write_occupancy, write_ply
from pipeline.world import groundtruth
from pipeline.world.geometry import build_parts
from pipeline.world.layout import Layout, generate
from pipeline.world.textures import FLOOR_KINDS, WALL_KINDS, make_texture

log = logging.getLogger(__name__)

FURNITURE_MATERIALS = ("wood", "painted_metal", "bookshelf", "cardboard")  # material = kind
#: textures generated at once (the world job runs alone at the start of a workflow)
TEXTURE_THREADS = 2


def _textures(wcfg: WorldConfig, kinds: dict[str, str], names: list[str]) -> dict:
    """Every material's texture, generated two at a time.

    The generators are numpy-bound and release the GIL, and each texture has its own
    generator seeded from its name, so threads change nothing in the result.
    """
    from concurrent.futures import ThreadPoolExecutor

    def one(name: str) -> np.ndarray:
        kind = kinds[name]
        size = wcfg.texture_size // 2 if kind in ("poster", "picture") else wcfg.texture_size
        return make_texture(kind, size, _texture_rng(wcfg.seed, name))

    with ThreadPoolExecutor(max_workers=TEXTURE_THREADS) as pool:
        return dict(zip(names, pool.map(one, names), strict=True))


def _material_kinds(layout: Layout, rng: np.random.Generator) -> dict[str, str]:
    """Texture kind of every material used by the mesh parts."""
    main = layout.corridor.id
    kinds = {"ceiling": "ceiling", f"floor_{main}": "tiles"}
    kinds[f"wall_{main}"] = WALL_KINDS[int(rng.integers(len(WALL_KINDS)))]
    for room in layout.rooms:
        kinds[f"wall_{room.id}"] = WALL_KINDS[int(rng.integers(len(WALL_KINDS)))]
        kinds[f"floor_{room.id}"] = FLOOR_KINDS[int(rng.integers(len(FLOOR_KINDS)))]
    for corridor in layout.corridors[1:]:  # side corridors: tiled, walls of their own
        kinds[f"floor_{corridor.id}"] = "tiles"
        kinds[f"wall_{corridor.id}"] = WALL_KINDS[int(rng.integers(len(WALL_KINDS)))]
    kinds.update({m: m for m in FURNITURE_MATERIALS})
    for poster in layout.posters:
        kinds[f"poster_{poster.id}"] = poster.kind
    return kinds


def _texture_rng(seed: int, material: str) -> np.random.Generator:
    """One independent stream per material, so textures do not depend on each other."""
    return np.random.default_rng([seed, zlib.crc32(material.encode())])


def run(cfg: Config) -> dict[str, Path]:
    """Generate the building of ``cfg.world`` and write its ground truth.

    Returns:
        Paths of the main outputs by name.
    """
    wcfg: WorldConfig = cfg.world
    layout_rng, uv_rng, material_rng = (
        np.random.default_rng(s) for s in np.random.SeedSequence(wcfg.seed).spawn(3)
    )
    # 1. Layout, 2. meshes, 3. materials and textures, 4. ground truth files.
    layout = generate(wcfg, layout_rng)
    builder = build_parts(layout, wcfg.texture_extent, uv_rng)
    kinds = _material_kinds(layout, material_rng)
    out_dir = cfg.world_dir
    parts = builder.arrays()
    textures = _textures(wcfg, kinds, [n for n in parts if n != "light"])
    with staged_outputs(out_dir, replace_dir=True) as tmp:
        materials = {}
        all_v, all_f = [], []
        offset = 0
        for name, (v, uv, f) in parts.items():
            all_v.append(v)
            all_f.append(f + offset)
            offset += len(v)
            if name == "light":
                continue  # light panels are GT surface; the renderer makes them emitters
            write_ply(tmp / "parts" / f"{name}.ply", v, f, uv=uv)
            kind = kinds[name]
            texture = textures[name]
            size = texture.shape[0]
            write_image(tmp / "textures" / f"{name}.png", texture)
            materials[name] = {
                "kind": kind,
                "texture": f"textures/{name}.png",
                "part": f"parts/{name}.ply",
                "repeat": kind not in ("poster", "picture"),
            }
            log.info("material %s: %s texture %dx%d, %d triangles", name, kind, size, size, len(f))
        vertices, faces = np.concatenate(all_v), np.concatenate(all_f)
        write_ply(tmp / "mesh.ply", vertices, faces)
        write_json(tmp / "world.json", groundtruth.world_record(layout, cfg, materials, len(faces)))
        write_json(tmp / "floorplan_gt.json", groundtruth.floorplan(layout))
        grid, origin = groundtruth.occupancy(layout, wcfg.occupancy_resolution, wcfg.robot_radius)
        write_occupancy(tmp / "occupancy.npz", grid, origin, wcfg.occupancy_resolution)
        groundtruth.draw_preview(layout, tmp / "preview.png")
    log.info(
        "world: %d rooms, %d furniture, %d posters, %d lights, %d triangles",
        len(layout.rooms),
        len(layout.furniture),
        len(layout.posters),
        len(layout.lights),
        len(faces),
    )
    return {
        name: out_dir / name
        for name in ("world.json", "mesh.ply", "floorplan_gt.json", "occupancy.npz")
    }
