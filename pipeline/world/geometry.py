"""Triangle meshes of a `Layout`, one part per material, with texture coordinates.

Every face is a quad of its own four vertices whose winding makes its normal
point toward the side a camera sees (Mitsuba's diffuse BSDF is one-sided).
Texture coordinates are metric (``metres / texture_extent``) except on posters,
which map their picture once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from pipeline.world.layout import Furniture, Layout, Rect

UP = np.array([0.0, 0.0, 1.0])


@dataclass
class Part:
    """Accumulated triangles of one material."""

    vertices: list[np.ndarray] = field(default_factory=list)
    uv: list[np.ndarray] = field(default_factory=list)

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(vertices (4Q, 3), uv (4Q, 2), faces (2Q, 3)) of the Q quads added."""
        v = np.array(self.vertices, dtype=np.float64).reshape(-1, 3)
        uv = np.array(self.uv, dtype=np.float64).reshape(-1, 2)
        base = np.arange(0, len(v), 4)[:, None]
        faces = np.concatenate([base + [0, 1, 2], base + [0, 2, 3]], axis=1).reshape(-1, 3)
        return v, uv, faces


class MeshBuilder:
    """Collects quads per material."""

    def __init__(self, extent: float):
        self.extent = extent
        self.parts: dict[str, Part] = {}

    def quad(self, material: str, center, half_a, half_b, uv=None, uv_offset=(0.0, 0.0)) -> None:
        """Add the quad ``center ± half_a ± half_b``; its normal is ``half_a × half_b``.

        Args:
            material: part name.
            center: (3,) centre.
            half_a: (3,) half edge along the texture's u direction.
            half_b: (3,) half edge along the texture's v direction.
            uv: optional (4, 2) explicit texture coordinates of the corners
                ``-a-b, +a-b, +a+b, -a+b``; metric coordinates otherwise.
            uv_offset: (2,) offset added to metric texture coordinates, texture units.
        """
        c, a, b = (np.asarray(x, dtype=np.float64) for x in (center, half_a, half_b))
        corners = np.array([c - a - b, c + a - b, c + a + b, c - a + b])
        if uv is None:
            la, lb = np.linalg.norm(a), np.linalg.norm(b)
            uv = np.array([[0, 0], [2 * la, 0], [2 * la, 2 * lb], [0, 2 * lb]]) / self.extent
            uv = uv + np.asarray(uv_offset)
        part = self.parts.setdefault(material, Part())
        part.vertices.append(corners)
        part.uv.append(np.asarray(uv, dtype=np.float64))

    def horizontal(self, material: str, rect: Rect, z: float, facing_up: bool) -> None:
        """A horizontal rectangle; texture coordinates follow world x-y so neighbours join."""
        c = np.array([(rect.x0 + rect.x1) / 2, (rect.y0 + rect.y1) / 2, z])
        hx = np.array([(rect.x1 - rect.x0) / 2, 0.0, 0.0])
        hy = np.array([0.0, (rect.y1 - rect.y0) / 2, 0.0])
        if facing_up:
            uv = np.array(
                [[rect.x0, rect.y0], [rect.x1, rect.y0], [rect.x1, rect.y1], [rect.x0, rect.y1]]
            )
            self.quad(material, c, hx, hy, uv=uv / self.extent)
        else:
            uv = np.array(
                [[rect.x0, rect.y0], [rect.x0, rect.y1], [rect.x1, rect.y1], [rect.x1, rect.y0]]
            )
            self.quad(material, c, hy, hx, uv=uv / self.extent)

    def vertical(
        self, material: str, p_left, p_right, z0: float, z1: float, uv=None, uv_offset=(0, 0)
    ):
        """A vertical quad seen from the side where ``p_left`` is on the viewer's left."""
        pl, pr = np.append(p_left, 0.0), np.append(p_right, 0.0)
        c = (pl + pr) / 2 + UP * (z0 + z1) / 2
        self.quad(material, c, (pr - pl) / 2, UP * (z1 - z0) / 2, uv=uv, uv_offset=uv_offset)

    def box(
        self, materials: dict[str, str], center, size, yaw: float, z0: float = 0.0, bottom=True
    ):
        """An oriented box standing at height ``z0``; its front faces ``(-sin yaw, cos yaw)``.

        ``materials`` maps face names (front, back, left, right, top, bottom, or
        default) to parts.
        """
        w, d, h = size
        u = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        n = np.array([-math.sin(yaw), math.cos(yaw), 0.0])
        c = np.array([center[0], center[1], z0 + h / 2])
        hu, hn, hz = u * w / 2, n * d / 2, UP * h / 2
        off = (center[0] * 0.37 % 1.0, center[1] * 0.53 % 1.0)
        faces = {
            "front": (c + hn, -hu, hz),
            "back": (c - hn, hu, hz),
            "right": (c + hu, hn, hz),
            "left": (c - hu, -hn, hz),
            "top": (c + hz, hu, hn),
            "bottom": (c - hz, hn, hu),
        }
        for name, (fc, a, b) in faces.items():
            if name == "bottom" and not bottom:
                continue
            self.quad(materials.get(name, materials["default"]), fc, a, b, uv_offset=off)

    def arrays(self) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """Per material: (vertices, uv, faces), sorted by material name."""
        return {name: self.parts[name].arrays() for name in sorted(self.parts)}


def furniture_into(builder: MeshBuilder, piece: Furniture) -> None:
    """Add one piece of furniture: a desk's top on four legs, debris's slab, a box."""
    w, d, h = piece.size
    if piece.kind == "desk":
        top = 0.04
        builder.box({"default": "wood"}, piece.center, (w, d, top), piece.yaw, z0=h - top)
        leg = 0.05
        u = np.array([math.cos(piece.yaw), math.sin(piece.yaw)])
        n = np.array([-math.sin(piece.yaw), math.cos(piece.yaw)])
        for a in (-1, 1):
            for b in (-1, 1):
                xy = np.array(piece.center) + a * u * (w / 2 - leg) + b * n * (d / 2 - leg)
                builder.box(
                    {"default": "painted_metal"}, xy, (leg, leg, h - top), piece.yaw, bottom=False
                )
    elif piece.kind == "shelf":
        builder.box(
            {"default": "wood", "front": "bookshelf"},
            piece.center,
            piece.size,
            piece.yaw,
            bottom=False,
        )
    elif piece.kind == "debris":
        builder.box({"default": "wood"}, piece.center, piece.size, piece.yaw, bottom=False)
    elif piece.kind == "cabinet":
        builder.box({"default": "painted_metal"}, piece.center, piece.size, piece.yaw, bottom=False)
    else:
        builder.box({"default": "cardboard"}, piece.center, piece.size, piece.yaw, bottom=False)


def _lintel_face(r: Rect, toward) -> tuple[tuple[float, float], tuple[float, float]]:
    """The (left, right) floor points of an opening's face, seen from ``toward``'s side."""
    tx, ty = int(toward[0]), int(toward[1])
    if ty:  # a wall along x: seen from +y the viewer looks -y, x1 is on the left
        y = r.y1 if ty > 0 else r.y0
        return ((r.x1, y), (r.x0, y)) if ty > 0 else ((r.x0, y), (r.x1, y))
    return ((r.x1, r.y0), (r.x1, r.y1)) if tx > 0 else ((r.x0, r.y1), (r.x0, r.y0))


def build_parts(layout: Layout, extent: float, rng: np.random.Generator) -> MeshBuilder:
    """Mesh every surface of the building.

    Steps: 1. floors and ceilings, 2. wall faces, 3. door lintels, 4. furniture,
    5. posters, 6. light panels.
    """
    b = MeshBuilder(extent)
    h, hd = layout.ceiling_height, layout.door_height
    # 1. Floors and ceilings (door openings have the floor of the space they open onto
    # and the lintel's underside).
    for room in layout.all_rooms:
        b.horizontal(f"floor_{room.id}", room.rect, 0.0, facing_up=True)
        b.horizontal("ceiling", room.rect, h, facing_up=False)
        for door in room.doors:
            b.horizontal(f"floor_{door.into}", door.rect, 0.0, facing_up=True)
            b.horizontal(f"wall_{room.id}", door.rect, hd, facing_up=False)
    # 2. Wall faces; p1 is on the viewer's left (free space lies left of p0 -> p1).
    for face in layout.walls:
        off = tuple(rng.uniform(0.0, 1.0, size=2))
        b.vertical(f"wall_{face.room}", face.p1, face.p0, 0.0, face.height, uv_offset=off)
    # 3. Lintels above doors, on the far side and the room's side.
    for door in layout.doors:
        for space, toward in ((door.into, door.normal), (door.room, tuple(-np.array(door.normal)))):
            left, right = _lintel_face(door.rect, toward)
            b.vertical(f"wall_{space}", left, right, hd, h)
    # 4. Furniture.
    for piece in layout.furniture:
        furniture_into(b, piece)
    # 5. Posters: each maps its own picture once.
    uv_once = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    for poster in layout.posters:
        b.vertical(f"poster_{poster.id}", poster.p0, poster.p1, poster.z0, poster.z1, uv=uv_once)
    # 6. Light panels (their quads join the GT mesh; the renderer makes them emitters).
    for light in layout.lights:
        cx, cy, z = light.center
        sx, sy = light.size
        b.horizontal(
            "light", Rect(cx - sx / 2, cy - sy / 2, cx + sx / 2, cy + sy / 2), z, facing_up=False
        )
    return b
