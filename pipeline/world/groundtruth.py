"""Ground-truth records of a `Layout`.

``world.json``, the floor plan, the occupancy grid, and a top-view preview.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import shapely  # noqa: E402
from shapely.geometry.polygon import orient  # noqa: E402

from pipeline.config import Config  # noqa: E402
from pipeline.vision.topview import draw_floorplan  # noqa: E402
from pipeline.world.layout import Layout  # noqa: E402

OCCUPANCY_MARGIN = 0.5  # grid border around the building, m


def world_record(layout: Layout, cfg: Config, materials: dict, num_triangles: int) -> dict:
    """Content of ``world.json``."""
    xmin, ymin, xmax, ymax = layout.free.bounds
    uneven = (
        {"floor_tilt_std_deg": cfg.world.floor_tilt_std_deg} if cfg.world.floor_tilt_std_deg else {}
    )
    return {
        "seed": cfg.world.seed,
        "layout": cfg.world.layout,
        "bounds": [xmin, ymin, xmax, ymax],
        "ceiling_height": layout.ceiling_height,
        "door_height": layout.door_height,
        "wall_thickness": layout.wall_thickness,
        "robot_radius": cfg.world.robot_radius,  # the occupancy grid's obstacles grown by it
        "texture_extent": cfg.world.texture_extent,
        **uneven,
        "entrance": {
            "rect": layout.entrance.rect.as_list(),
            "heading_deg": layout.entrance.heading_deg,
            "starts": [list(p) for p in layout.entrance.starts],
            "spacing": layout.entrance.spacing,
        },
        "rooms": [
            {
                "id": r.id,
                "kind": r.kind,
                "side": r.side,
                "rect": r.rect.as_list(),
                "door": r.door.as_list() if r.door else None,
                "doors": [
                    {"rect": d.rect.as_list(), "into": d.into, "normal": list(d.normal)}
                    for d in r.doors
                ],
            }
            for r in layout.all_rooms
        ],
        "walls": [dataclasses.asdict(w) for w in layout.walls],
        "furniture": [dataclasses.asdict(f) for f in layout.furniture],
        "posters": [dataclasses.asdict(p) for p in layout.posters],
        "lights": [
            {**dataclasses.asdict(li), "radiance": cfg.world.light_radiance} for li in layout.lights
        ],
        "materials": materials,
        "mesh": {"file": "mesh.ply", "triangles": num_triangles},
    }


def door_segments(layout: Layout) -> list[list[float]]:
    """Door openings as segments across the middle of the wall, ``[x1, y1, x2, y2]``."""
    out = []
    for d in layout.doors:
        r = d.rect
        if d.across_y:
            ym = (r.y0 + r.y1) / 2
            out.append([r.x0, ym, r.x1, ym])
        else:
            xm = (r.x0 + r.x1) / 2
            out.append([xm, r.y0, xm, r.y1])
    return out


def floorplan(layout: Layout) -> dict:
    """Content of ``floorplan_gt.json`` (the form docs/DESIGN.md gives for floor plans).

    The rooms are the spaces walls enclose: each room, and the corridors as one (a side
    corridor opens onto the main one with no wall between), named by the main one.
    """
    open_space = shapely.union_all([c.rect.polygon for c in layout.corridors]).simplify(0.0)
    return {
        "walls": [[*w.p0, *w.p1] for w in layout.walls],
        "doors": door_segments(layout),
        "rooms": [
            {"id": r.id, "polygon": [list(c) for c in r.rect.polygon.exterior.coords[:-1]]}
            for r in layout.rooms
        ]
        + [
            {
                "id": layout.corridor.id,
                "polygon": [list(c) for c in orient(open_space, sign=1.0).exterior.coords[:-1]],
            }
        ],
    }


def occupancy(
    layout: Layout, resolution: float, robot_radius: float
) -> tuple[np.ndarray, np.ndarray]:
    """Occupancy grid of the floor, obstacles inflated by the robot radius.

    Returns:
        (grid, origin): (H, W) uint8 grid, 1 = occupied, indexed ``grid[iy, ix]``,
        and the (2,) world x-y of the grid's lower-left corner.
    """
    xmin, ymin, xmax, ymax = layout.free.bounds
    origin = np.array([xmin - OCCUPANCY_MARGIN, ymin - OCCUPANCY_MARGIN])
    nx = int(np.ceil((xmax - xmin + 2 * OCCUPANCY_MARGIN) / resolution))
    ny = int(np.ceil((ymax - ymin + 2 * OCCUPANCY_MARGIN) / resolution))
    obstacles = (
        shapely.union_all([f.footprint() for f in layout.furniture]) if layout.furniture else None
    )
    reachable = layout.free.buffer(-robot_radius, join_style="mitre")
    if obstacles is not None:
        reachable = reachable.difference(obstacles.buffer(robot_radius))
    xs = origin[0] + (np.arange(nx) + 0.5) * resolution
    ys = origin[1] + (np.arange(ny) + 0.5) * resolution
    gx, gy = np.meshgrid(xs, ys)
    free = shapely.contains_xy(reachable, gx, gy)
    return (~free).astype(np.uint8), origin


def draw_preview(layout: Layout, path: Path) -> None:
    """Top view: floor, walls, doors, furniture, posters and lights."""
    xmin, ymin, xmax, ymax = layout.free.bounds
    fig, ax = plt.subplots(figsize=(max(4.0, (xmax - xmin) / 1.5), max(3.0, (ymax - ymin) / 1.5)))
    ax.fill(*layout.free.exterior.xy, color="#f1ede4", zorder=0)
    for f in layout.furniture:
        ax.fill(*f.footprint().exterior.xy, color="#8d6e63", alpha=0.8, zorder=1)
        ax.text(
            *f.center, f.kind[0].upper(), ha="center", va="center", fontsize=6, color="w", zorder=3
        )
    for li in layout.lights:
        cx, cy, _ = li.center
        ax.add_patch(
            plt.Rectangle(
                (cx - li.size[0] / 2, cy - li.size[1] / 2), *li.size, color="#ffe082", zorder=1
            )
        )
    for p in layout.posters:
        ax.plot([p.p0[0], p.p1[0]], [p.p0[1], p.p1[1]], color="tab:purple", lw=3, zorder=2)
    draw_floorplan(ax, floorplan(layout))
    for r in layout.all_rooms:
        ax.text(
            (r.rect.x0 + r.rect.x1) / 2, (r.rect.y0 + r.rect.y1) / 2, r.id, ha="center", fontsize=8
        )
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("building (top view)")
    fig.tight_layout()
    fig.savefig(path, dpi=100, metadata={"Software": None})
    plt.close(fig)
