"""Procedural building layout: rooms along a corridor, doors, furniture, posters, lights.

Pure: a `WorldConfig` and a seeded generator in, a `Layout` of plain geometry out.
Rooms alternate north and south of a corridor that runs along +x from x = 0;
each room has one door into the corridor; every wall has the configured thickness.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import Polygon, box
from shapely.geometry.polygon import orient

from pipeline.config import WorldConfig
from pipeline.vision.topview import footprint_corners

# Furniture catalogue: kind -> (width range, depth range, height range), metres.
FURNITURE = {
    "desk": ((1.0, 1.6), (0.6, 0.8), (0.72, 0.78)),
    "shelf": ((0.8, 1.2), (0.3, 0.4), (1.5, 2.0)),
    "cabinet": ((0.5, 1.0), (0.45, 0.6), (0.8, 1.3)),
    "box": ((0.3, 0.6), (0.3, 0.6), (0.25, 0.5)),
}
#: Clutter catalogue (free-standing, any yaw): kind -> (width, depth, height ranges), m.
CLUTTER = {
    "crate": ((0.3, 0.8), (0.3, 0.8), (0.2, 0.6)),  # cardboard, as the furniture's boxes
    "debris": ((0.4, 1.2), (0.2, 0.6), (0.04, 0.15)),  # planks and slabs lying flat
}
CLUTTER_STREAM = 2  # the clutter's own stream of the seed (none: the building as before)
CLUTTER_CLEARANCE = 0.3  # clutter's least gap to walls and other pieces, m (clutter_clearance)
WALL_GAP = 0.02  # furniture stands this far off the wall
DOOR_CLEARANCE = 1.3  # no furniture within this depth in front of a door, m
POSTER_OFFSET = 0.004  # posters hang this far off the wall, m
ENTRANCE_DEPTH = 3.0  # the entrance: the corridor's first this many metres, m
START_CLEARANCE = 0.1  # robots start this far apart (beyond their radii) and off the walls, m


@dataclass(frozen=True)
class Rect:
    """Axis-aligned rectangle ``[x0, x1] x [y0, y1]``."""

    x0: float
    y0: float
    x1: float
    y1: float

    @property
    def polygon(self) -> Polygon:
        """The rectangle as a shapely polygon."""
        return box(self.x0, self.y0, self.x1, self.y1)

    def as_list(self) -> list[float]:
        """``[x0, y0, x1, y1]``."""
        return [self.x0, self.y0, self.x1, self.y1]


@dataclass(frozen=True)
class Room:
    """A room (or the corridor): its floor rectangle and the door to the corridor."""

    id: str
    rect: Rect
    side: str  # "north" | "south" | "corridor"
    door: Rect | None  # the opening through the wall, floor footprint


@dataclass(frozen=True)
class Furniture:
    """A box-shaped piece of furniture standing on the floor."""

    id: str
    kind: str
    room: str
    center: tuple[float, float]
    size: tuple[float, float, float]  # width (along yaw), depth, height
    yaw: float  # radians; the front faces (-sin yaw, cos yaw)

    def footprint(self) -> Polygon:
        """Floor footprint as a shapely polygon."""
        return Polygon(footprint_corners(self.center, self.size, self.yaw))


@dataclass(frozen=True)
class WallFace:
    """A wall face: where a wall surface meets the floor, seen from the free side.

    ``p0 -> p1`` runs with the free space on its left; the face is extruded from
    z = 0 to ``height``.
    """

    p0: tuple[float, float]
    p1: tuple[float, float]
    height: float
    room: str
    jamb: bool  # a door jamb (the short face inside a door opening)

    @property
    def length(self) -> float:
        """Length along the floor, m."""
        return math.dist(self.p0, self.p1)

    @property
    def inward_normal(self) -> np.ndarray:
        """Unit floor-plane normal pointing into the free space."""
        d = (np.array(self.p1) - np.array(self.p0)) / self.length
        return np.array([-d[1], d[0]])


@dataclass(frozen=True)
class Poster:
    """A flat picture on a wall face."""

    id: str
    kind: str  # "poster" | "picture"
    room: str
    p0: tuple[float, float]  # bottom-left corner on the floor plan, seen from the front
    p1: tuple[float, float]  # bottom-right corner
    z0: float
    z1: float


@dataclass(frozen=True)
class Light:
    """A rectangular area light under the ceiling, facing down."""

    id: str
    room: str
    center: tuple[float, float, float]
    size: tuple[float, float]  # extent along x and y, m


@dataclass(frozen=True)
class Entrance:
    """Where the team comes in: a free area and its start places, side by side."""

    rect: Rect
    heading_deg: float  # into the building
    starts: list[tuple[float, float]]  # row by row, the first row nearest the way in


@dataclass
class Layout:
    """The generated building."""

    rooms: list[Room]
    corridor: Room
    free: Polygon  # the floor area open to walk on (rooms, corridor, door openings)
    walls: list[WallFace]
    furniture: list[Furniture] = field(default_factory=list)
    posters: list[Poster] = field(default_factory=list)
    lights: list[Light] = field(default_factory=list)
    ceiling_height: float = 2.8
    door_height: float = 2.1
    wall_thickness: float = 0.15
    entrance: Entrance | None = None

    @property
    def all_rooms(self) -> list[Room]:
        """Rooms and the corridor."""
        return [*self.rooms, self.corridor]

    def room_of(self, xy) -> str | None:
        """Id of the room (or corridor) containing a floor point, if any."""
        for room in self.all_rooms:
            r = room.rect
            if r.x0 <= xy[0] <= r.x1 and r.y0 <= xy[1] <= r.y1:
                return room.id
        return None


@dataclass(frozen=True)
class Dimensions:
    """The building's heights and wall thickness, drawn from the config's ranges, m."""

    ceiling_height: float
    door_height: float
    wall_thickness: float


#: the dimensions come from their own stream of the seed, so ranges of one value leave
#: every other draw of the building as it was
DIMENSIONS_STREAM = 1


def draw_dimensions(cfg: WorldConfig) -> Dimensions:
    """The building's dimensions: one uniform draw from each range (mm-rounded)."""
    rng = np.random.default_rng([cfg.seed, DIMENSIONS_STREAM])
    return Dimensions(
        ceiling_height=_uniform(rng, cfg.ceiling_height),
        door_height=_uniform(rng, cfg.door_height),
        wall_thickness=_uniform(rng, cfg.wall_thickness),
    )


def generate(cfg: WorldConfig, rng: np.random.Generator) -> Layout:
    """Generate a building.

    Steps: 0. its dimensions, 1. rooms and doors along the corridor, 2. free space and
    wall faces, 3. furniture against the walls, clear of doors, 4. posters, 5. lights.
    """
    dims = draw_dimensions(cfg)
    rooms, corridor = _rooms_and_corridor(cfg, dims, rng)
    free = _free_space(rooms, corridor)
    walls = _wall_faces(free, [*rooms, corridor], dims)
    layout = Layout(
        rooms=rooms,
        corridor=corridor,
        free=free,
        walls=walls,
        ceiling_height=dims.ceiling_height,
        door_height=dims.door_height,
        wall_thickness=dims.wall_thickness,
    )
    layout.furniture = _place_furniture(layout, cfg, rng)
    layout.furniture += _scatter_clutter(layout, cfg)
    layout.posters = _hang_posters(layout, cfg, rng)
    layout.lights = _place_lights(layout, cfg)
    layout.entrance = _entrance(corridor, cfg.robot_radius, cfg.occupancy_resolution)
    return layout


def _entrance(corridor: Room, radius: float, resolution: float) -> Entrance:
    """The corridor's west end, with start places a robot's width and a margin apart.

    Rows run across the corridor; each place keeps ``radius``, ``START_CLEARANCE`` and a
    grid cell off the walls, so its cell is free floor in the occupancy grid (inflated
    by ``radius``, a cell free by its centre). A corridor too narrow has no places.
    """
    r = corridor.rect
    depth = min(ENTRANCE_DEPTH, r.x1 - r.x0)
    step = 2 * radius + START_CLEARANCE
    edge = radius + START_CLEARANCE + resolution
    across = np.arange(r.y0 + edge, r.y1 - edge + 1e-9, step)
    across += (r.y1 - edge - across[-1]) / 2 if len(across) else 0.0  # centred
    along = np.arange(r.x0 + edge, r.x0 + depth - edge + 1e-9, step)
    starts = [(round(float(x), 3), round(float(y), 3)) for x in along for y in across]
    return Entrance(Rect(r.x0, r.y0, round(r.x0 + depth, 3), r.y1), 0.0, starts)


def _uniform(rng: np.random.Generator, lo_hi) -> float:
    lo, hi = lo_hi
    return float(round(rng.uniform(lo, hi), 3))


def _rooms_and_corridor(
    cfg: WorldConfig, dims: Dimensions, rng: np.random.Generator
) -> tuple[list[Room], Room]:
    t, cw = dims.wall_thickness, cfg.corridor_width
    cursor = {"north": 0.0, "south": 0.0}
    rooms = []
    for i in range(cfg.num_rooms):
        side = "north" if i % 2 == 0 else "south"
        w, d = _uniform(rng, cfg.room_width), _uniform(rng, cfg.room_depth)
        x0 = cursor[side]
        x1 = round(x0 + w, 3)
        cursor[side] = round(x1 + t, 3)
        if side == "north":
            rect = Rect(x0, cw + t, x1, round(cw + t + d, 3))
        else:
            rect = Rect(x0, round(-t - d, 3), x1, -t)
        margin = 0.2 + cfg.door_width / 2
        dc = round(rng.uniform(x0 + margin, x1 - margin), 3)
        half = cfg.door_width / 2
        door = (
            Rect(dc - half, cw, dc + half, cw + t)
            if side == "north"
            else Rect(dc - half, -t, dc + half, 0.0)
        )
        rooms.append(Room(f"room{i}", rect, side, door))
    length = max(c - t for c in cursor.values() if c > 0)
    corridor = Room("corridor", Rect(0.0, 0.0, length, cw), "corridor", None)
    return rooms, corridor


def _free_space(rooms: list[Room], corridor: Room) -> Polygon:
    parts = (
        [corridor.rect.polygon] + [r.rect.polygon for r in rooms] + [r.door.polygon for r in rooms]
    )
    free = shapely.union_all(parts).simplify(0.0)
    if free.geom_type != "Polygon":
        raise RuntimeError("building layout is not connected")
    return orient(free, sign=1.0)


def _wall_faces(free: Polygon, rooms: list[Room], dims: Dimensions) -> list[WallFace]:
    coords = list(free.exterior.coords)
    doors = [r.door for r in rooms if r.door is not None]
    faces = []
    for p0, p1 in zip(coords[:-1], coords[1:], strict=True):
        d = np.subtract(p1, p0)
        length = float(np.hypot(*d))
        if length < 1e-9:
            continue
        inward = np.array([-d[1], d[0]]) / length
        probe = (np.add(p0, p1) / 2) + 0.01 * inward
        in_door = any(dr.x0 < probe[0] < dr.x1 and dr.y0 < probe[1] < dr.y1 for dr in doors)
        room = next(
            r.id
            for r in rooms
            if (
                r.door and r.door.x0 <= probe[0] <= r.door.x1 and r.door.y0 <= probe[1] <= r.door.y1
            )
            or (r.rect.x0 <= probe[0] <= r.rect.x1 and r.rect.y0 <= probe[1] <= r.rect.y1)
        )
        height = dims.door_height if in_door else dims.ceiling_height
        faces.append(
            WallFace(
                (round(p0[0], 6), round(p0[1], 6)),
                (round(p1[0], 6), round(p1[1], 6)),
                height,
                room,
                in_door,
            )
        )
    return faces


def _door_zone(room: Room) -> Polygon:
    """Floor area in front of a room's door that furniture must leave clear."""
    dr, r = room.door, room.rect
    pad = 0.3
    if room.side == "north":
        return box(dr.x0 - pad, r.y0, dr.x1 + pad, r.y0 + DOOR_CLEARANCE)
    return box(dr.x0 - pad, r.y1 - DOOR_CLEARANCE, dr.x1 + pad, r.y1)


WALL_SIDES = ("south", "north", "west", "east")


def _against_wall(r: Rect, side: str, w: float, d: float, s: float) -> tuple[float, float, float]:
    """Centre and yaw of a ``w`` x ``d`` piece with its back to one wall of ``r``.

    ``s`` in [0, 1] slides it along the wall; the yaw turns its front into the room.
    """
    along_x = (r.x0 + w / 2) + s * (r.x1 - r.x0 - w)
    along_y = (r.y0 + w / 2) + s * (r.y1 - r.y0 - w)
    if side == "south":
        return along_x, r.y0 + WALL_GAP + d / 2, 0.0
    if side == "north":
        return along_x, r.y1 - WALL_GAP - d / 2, math.pi
    if side == "west":
        return r.x0 + WALL_GAP + d / 2, along_y, -math.pi / 2
    return r.x1 - WALL_GAP - d / 2, along_y, math.pi / 2


def _place_furniture(layout: Layout, cfg: WorldConfig, rng: np.random.Generator) -> list[Furniture]:
    placed: list[Furniture] = []
    kinds = list(FURNITURE)
    for room in layout.rooms:
        r = room.rect
        keep_clear = [_door_zone(room)]
        count = int(rng.integers(cfg.furniture_per_room[0], cfg.furniture_per_room[1] + 1))
        n_room = 0
        for _attempt in range(40 * max(count, 1)):
            if n_room >= count:
                break
            kind = kinds[int(rng.integers(len(kinds)))]
            wr, dr_, hr = FURNITURE[kind]
            w, d, h = _uniform(rng, wr), _uniform(rng, dr_), _uniform(rng, hr)
            side = WALL_SIDES[int(rng.integers(len(WALL_SIDES)))]
            span = (r.x1 - r.x0) if side in ("south", "north") else (r.y1 - r.y0)
            if w + 2 * WALL_GAP > span:
                continue
            cx, cy, yaw = _against_wall(r, side, w, d, float(rng.uniform()))
            piece = Furniture(
                f"f{len(placed)}", kind, room.id, (round(cx, 4), round(cy, 4)), (w, d, h), yaw
            )
            fp = piece.footprint()
            if not r.polygon.buffer(1e-6).contains(fp):
                continue
            if any(fp.intersects(z) for z in keep_clear):
                continue
            if any(fp.buffer(0.15).intersects(o.footprint()) for o in placed if o.room == room.id):
                continue
            placed.append(piece)
            n_room += 1
    return placed


def clutter_clearance(cfg: WorldConfig) -> float:
    """How far clutter keeps from walls, furniture and other clutter, m: a robot passes."""
    return max(CLUTTER_CLEARANCE, 2 * cfg.robot_radius + cfg.occupancy_resolution)


def _scatter_clutter(layout: Layout, cfg: WorldConfig) -> list[Furniture]:
    """Boxes and debris anywhere on the rooms' floors, any way round, clear of the doors.

    Drawn from their own stream of the seed, after the furniture, so a mission without
    clutter gets the building it had before clutter existed.
    """
    lo, hi = cfg.clutter_per_room
    if hi == 0:
        return []
    rng = np.random.default_rng([cfg.seed, CLUTTER_STREAM])
    kinds = list(CLUTTER)
    placed: list[Furniture] = []
    first = len(layout.furniture)
    gap = clutter_clearance(cfg)
    for room in layout.rooms:
        r = room.rect
        inside = r.polygon.buffer(-gap)
        keep_clear = _door_zone(room)
        others = [f.footprint() for f in layout.furniture if f.room == room.id]
        count = int(rng.integers(lo, hi + 1))
        n_room = 0
        for _attempt in range(40 * max(count, 1)):
            if n_room >= count:
                break
            kind = kinds[int(rng.integers(len(kinds)))]
            w, d, h = (_uniform(rng, span) for span in CLUTTER[kind])
            centre = (
                round(float(rng.uniform(r.x0, r.x1)), 4),
                round(float(rng.uniform(r.y0, r.y1)), 4),
            )
            yaw = round(float(rng.uniform(-math.pi, math.pi)), 4)
            piece = Furniture(f"f{first + len(placed)}", kind, room.id, centre, (w, d, h), yaw)
            fp = piece.footprint()
            if not inside.contains(fp) or fp.intersects(keep_clear):
                continue
            if any(fp.distance(o) < gap for o in others):
                continue
            placed.append(piece)
            others.append(fp)
            n_room += 1
    return placed


def _hang_posters(layout: Layout, cfg: WorldConfig, rng: np.random.Generator) -> list[Poster]:
    posters: list[Poster] = []
    for room in layout.rooms:
        faces = [f for f in layout.walls if f.room == room.id and not f.jamb and f.length > 1.0]
        count = int(rng.integers(cfg.posters_per_room[0], cfg.posters_per_room[1] + 1))
        taken: dict[int, list[tuple[float, float]]] = {}
        for _attempt in range(30 * max(count, 1)):
            if sum(len(v) for v in taken.values()) >= count or not faces:
                break
            fi = int(rng.integers(len(faces)))
            face = faces[fi]
            width = _uniform(rng, (0.4, min(1.4, face.length - 0.4)))
            height = _uniform(rng, (0.4, 0.9))
            s0 = float(rng.uniform(0.2, face.length - 0.2 - width))
            if any(s0 < b + 0.15 and a < s0 + width + 0.15 for a, b in taken.get(fi, [])):
                continue
            z0 = _uniform(rng, (0.45, 1.1))
            z1 = min(z0 + height, layout.ceiling_height - 0.3)
            taken.setdefault(fi, []).append((s0, s0 + width))
            # Seen from the room, the face runs right-to-left from p0 to p1 (free space on
            # its left), so the poster's left edge is nearer p1.
            d = (np.array(face.p1) - np.array(face.p0)) / face.length
            off = face.inward_normal * POSTER_OFFSET
            right = np.array(face.p0) + d * s0 + off
            left = right + d * width
            kind = "poster" if rng.uniform() < 0.6 else "picture"
            posters.append(
                Poster(
                    f"p{len(posters)}",
                    kind,
                    room.id,
                    (round(float(left[0]), 4), round(float(left[1]), 4)),
                    (round(float(right[0]), 4), round(float(right[1]), 4)),
                    z0,
                    round(z1, 3),
                )
            )
    return posters


def _place_lights(layout: Layout, cfg: WorldConfig) -> list[Light]:
    lights = []
    z = layout.ceiling_height - 0.005
    for room in layout.all_rooms:
        r = room.rect
        along_x = (r.x1 - r.x0) >= (r.y1 - r.y0)
        if room.id == "corridor":
            n = max(1, round((r.x1 - r.x0) / 4.0))
        else:
            n = cfg.lights_per_room
        size = (1.2, 0.6) if along_x else (0.6, 1.2)
        if room.id == "corridor":
            size = (1.2, min(0.6, (r.y1 - r.y0) / 2))
        for k in range(n):
            f = (k + 0.5) / n
            cx = r.x0 + f * (r.x1 - r.x0) if along_x else (r.x0 + r.x1) / 2
            cy = (r.y0 + r.y1) / 2 if along_x else r.y0 + f * (r.y1 - r.y0)
            lights.append(
                Light(f"light{len(lights)}", room.id, (round(cx, 4), round(cy, 4), z), size)
            )
    return lights
