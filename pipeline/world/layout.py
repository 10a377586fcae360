"""Procedural building layout: rooms, corridors or a hall, doors, furniture, posters, lights.

Pure: a `WorldConfig` and a seeded generator in, a `Layout` of plain geometry out.
Three layouts (``world.layout``), all entered from the west end of a space along +x
from x = 0, every wall of the drawn thickness:

- ``corridor``: rooms alternate north and south of one corridor, one door each;
- ``branched``: side corridors run north off the main corridor at right angles, rooms
  west and east of them and south of the main corridor; a room next to both corridors
  may have a second door into the main one;
- ``hall``: a wide open hall with free-standing furniture, its long sides divided by
  partition walls into areas (the rooms), each opening onto the hall, neighbours
  sometimes through a door in the partition between them.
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
class Door:
    """An opening through a wall, from a room into the space beyond it."""

    rect: Rect  # the opening's floor footprint, the wall's thickness deep
    room: str  # the room whose door it is
    into: str  # the space on the other side: a corridor, the hall or another room
    normal: tuple[int, int]  # unit, along x or y: from the room into ``into``

    @property
    def across_y(self) -> bool:
        """Whether the opening is crossed along y (its wall runs along x)."""
        return self.normal[0] == 0

    def zone(self, toward: tuple[int, int], depth: float, pad: float) -> Polygon:
        """The floor before the opening on the side ``toward`` points to.

        It is ``depth`` deep and ``pad`` wider than the opening either side.
        """
        r = self.rect
        if self.across_y:
            edge = r.y1 if toward[1] > 0 else r.y0
            return box(
                r.x0 - pad,
                min(edge, edge + toward[1] * depth),
                r.x1 + pad,
                max(edge, edge + toward[1] * depth),
            )
        edge = r.x1 if toward[0] > 0 else r.x0
        return box(
            min(edge, edge + toward[0] * depth),
            r.y0 - pad,
            max(edge, edge + toward[0] * depth),
            r.y1 + pad,
        )


@dataclass(frozen=True)
class Room:
    """A room, a corridor or the hall: its floor rectangle and its doors.

    A room's doors open out of it; corridors and the hall have none of their own
    (rooms open onto them).
    """

    id: str
    rect: Rect
    side: (
        str  # where the room lies off the space its first door opens onto (a corridor: "corridor")
    )
    doors: tuple[Door, ...] = ()
    kind: str = "room"  # "room" | "corridor" | "hall"

    @property
    def door(self) -> Rect | None:
        """The first door's opening, if any."""
        return self.doors[0].rect if self.doors else None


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
    spacing: float  # between neighbouring places: a robot's width and a margin, m


@dataclass
class Layout:
    """The generated building."""

    rooms: list[Room]
    corridors: list[
        Room
    ]  # the spaces rooms open onto (corridors or the hall); the first is entered
    free: Polygon  # the floor area open to walk on (rooms, corridors, door openings)
    walls: list[WallFace]
    furniture: list[Furniture] = field(default_factory=list)
    posters: list[Poster] = field(default_factory=list)
    lights: list[Light] = field(default_factory=list)
    ceiling_height: float = 2.8
    door_height: float = 2.1
    wall_thickness: float = 0.15
    entrance: Entrance | None = None

    @property
    def corridor(self) -> Room:
        """The space the team enters: the (main) corridor, or the hall."""
        return self.corridors[0]

    @property
    def all_rooms(self) -> list[Room]:
        """Rooms, then the corridors (or the hall)."""
        return [*self.rooms, *self.corridors]

    @property
    def doors(self) -> list[Door]:
        """Every door, room by room."""
        return [d for room in self.rooms for d in room.doors]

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

    Steps: 0. its dimensions, 1. rooms, doors and the spaces they open onto (the
    layout's own plan), 2. free space and wall faces, 3. furniture against the walls,
    clear of doors (in the hall, free-standing too), 4. posters, 5. lights.
    """
    dims = draw_dimensions(cfg)
    rooms, corridors = LAYOUTS[cfg.layout](cfg, dims, rng)
    free = _free_space([*rooms, *corridors])
    walls = _wall_faces(free, [*rooms, *corridors], dims)
    layout = Layout(
        rooms=rooms,
        corridors=corridors,
        free=free,
        walls=walls,
        ceiling_height=dims.ceiling_height,
        door_height=dims.door_height,
        wall_thickness=dims.wall_thickness,
    )
    layout.entrance = _entrance(layout.corridor, cfg.robot_radius, cfg.occupancy_resolution)
    layout.furniture = _place_furniture(layout, cfg, rng)
    if cfg.layout == "hall":
        layout.furniture += _hall_furniture(layout, cfg, rng)
    layout.furniture += _scatter_clutter(layout, cfg)
    layout.posters = _hang_posters(layout, cfg, rng)
    layout.lights = _place_lights(layout, cfg)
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
    return Entrance(Rect(r.x0, r.y0, round(r.x0 + depth, 3), r.y1), 0.0, starts, round(step, 6))


def _uniform(rng: np.random.Generator, lo_hi) -> float:
    lo, hi = lo_hi
    return float(round(rng.uniform(lo, hi), 3))


def _door(
    rng,
    lo: float,
    hi: float,
    half: float,
    fixed: tuple[float, float],
    room: str,
    into: str,
    normal: tuple[int, int],
) -> Door:
    """A door centred at a uniform draw in ``[lo, hi]`` along its wall.

    ``fixed`` is the wall's extent across (``y0, y1`` for a wall along x, else ``x0, x1``).
    """
    c = round(rng.uniform(lo, max(lo, hi)), 3)  # a wall just wide enough: lo may round above hi
    a, b = fixed
    rect = Rect(c - half, a, c + half, b) if normal[0] == 0 else Rect(a, c - half, b, c + half)
    return Door(rect, room, into, normal)


def _corridor_plan(
    cfg: WorldConfig, dims: Dimensions, rng: np.random.Generator
) -> tuple[list[Room], list[Room]]:
    """Rooms alternating north and south of one corridor along +x, one door each."""
    t, cw = dims.wall_thickness, cfg.corridor_width
    cursor = {"north": 0.0, "south": 0.0}
    rooms = []
    for i in range(cfg.num_rooms):
        side, rect = _next_along(cfg, rng, cursor, i, t, cw)
        rooms.append(
            Room(f"room{i}", rect, side, (_corridor_door(cfg, rng, f"room{i}", rect, side, t, cw),))
        )
    length = max(c - t for c in cursor.values() if c > 0)
    return rooms, [Room("corridor", Rect(0.0, 0.0, length, cw), "corridor", kind="corridor")]


def _next_along(cfg, rng, cursor: dict, i: int, t: float, width: float) -> tuple[str, Rect]:
    """Room ``i`` of a row alternating north and south of a space ``width`` wide along +x.

    ``cursor`` holds where each side's next room starts and moves past this one.
    """
    side = "north" if i % 2 == 0 else "south"
    w, d = _uniform(rng, cfg.room_width), _uniform(rng, cfg.room_depth)
    x0 = cursor[side]
    x1 = round(x0 + w, 3)
    cursor[side] = round(x1 + t, 3)
    if side == "north":
        return side, Rect(x0, width + t, x1, round(width + t + d, 3))
    return side, Rect(x0, round(-t - d, 3), x1, -t)


def _corridor_door(
    cfg, rng, room: str, rect: Rect, side: str, t: float, cw: float, into: str = "corridor"
) -> Door:
    """A room's door through the wall between it and a space along x (y from 0 to cw)."""
    margin = 0.2 + cfg.door_width / 2
    if side == "north":
        fixed, normal = (cw, rect.y0), (0, -1)
    else:
        fixed, normal = (rect.y1, 0.0), (0, 1)
    return _door(
        rng, rect.x0 + margin, rect.x1 - margin, cfg.door_width / 2, fixed, room, into, normal
    )


#: branched: the slots a side corridor's block fills, in order (rooms go round the blocks)
BLOCK_SLOTS = ("west", "east", "south", "west", "east")
SECOND_DOOR_P = 0.5  # chance that a room beside two spaces gets a door into the second


def _branched_plan(
    cfg: WorldConfig, dims: Dimensions, rng: np.random.Generator
) -> tuple[list[Room], list[Room]]:
    """Side corridors north off a main corridor, rooms west and east of them and south.

    Rooms go round the blocks (one side corridor each) into the slots `BLOCK_SLOTS`:
    a row of a west and an east room, the room south of the main corridor opposite
    the block, a second row. A room's width runs along the corridor it opens onto, its
    depth away from it; a first-row room may get a second door into the main corridor.
    """
    t, cw, n = dims.wall_thickness, cfg.corridor_width, cfg.num_rooms
    margin = 0.2 + cfg.door_width / 2
    half = cfg.door_width / 2
    k = max(1, math.ceil(n / len(BLOCK_SLOTS)))
    slots = [(i, BLOCK_SLOTS[i // k], i % k) for i in range(n)]
    size = {i: (_uniform(rng, cfg.room_width), _uniform(rng, cfg.room_depth)) for i in range(n)}
    rooms: dict[int, Room] = {}
    corridors = [None]
    x_north, x_south = 0.0, 0.0
    for b in range(k):
        mine = [(i, slot) for i, slot, blk in slots if blk == b]
        depth = {
            c: max([size[i][1] for i, s in mine if s == c], default=0.0) for c in ("west", "east")
        }
        xs0 = round(x_north + depth["west"] + (t if depth["west"] else 0.0), 3)
        xs1 = round(xs0 + cw, 3)
        cid = f"corridor{b + 1}"
        top = {"west": cw + t, "east": cw + t}
        for i, slot in mine:
            w, d = size[i]
            rid = f"room{i}"
            if slot == "south":
                x0 = max(x_south, x_north)
                rect = Rect(x0, round(-t - d, 3), round(x0 + w, 3), -t)
                x_south = round(rect.x1 + t, 3)
                rooms[i] = Room(
                    rid, rect, "south", (_corridor_door(cfg, rng, rid, rect, "south", t, cw),)
                )
                continue
            y0 = round(top[slot], 3)
            y1 = round(y0 + w, 3)
            top[slot] = y1 + t
            if slot == "west":
                rect = Rect(round(xs0 - t - d, 3), y0, round(xs0 - t, 3), y1)
                fixed, normal = (rect.x1, xs0), (1, 0)
            else:
                rect = Rect(round(xs1 + t, 3), y0, round(xs1 + t + d, 3), y1)
                fixed, normal = (xs1, rect.x0), (-1, 0)
            doors = [_door(rng, y0 + margin, y1 - margin, half, fixed, rid, cid, normal)]
            if y0 == round(cw + t, 3) and rng.uniform() < SECOND_DOOR_P:
                doors.append(_corridor_door(cfg, rng, rid, rect, "north", t, cw))
            rooms[i] = Room(rid, rect, slot, tuple(doors))
        corridors.append(
            Room(cid, Rect(xs0, cw, xs1, round(max(top.values()) - t, 3)), "north", kind="corridor")
        )
        x_north = round(xs1 + (t + depth["east"] if depth["east"] else 0.0) + t, 3)
    length = round(max(x_north, x_south) - t, 3)
    corridors[0] = Room("corridor", Rect(0.0, 0.0, length, cw), "corridor", kind="corridor")
    return [rooms[i] for i in range(n)], corridors


HALL_WIDTH_CORRIDORS = 2.5  # the hall is at least this many corridor widths wide


def _hall_plan(
    cfg: WorldConfig, dims: Dimensions, rng: np.random.Generator
) -> tuple[list[Room], list[Room]]:
    """A hall along +x, its long sides partitioned into areas (the rooms) opening onto it.

    The hall's width is a room depth's draw (at least `HALL_WIDTH_CORRIDORS` corridor
    widths); areas alternate north and south as along a corridor, and an area may have
    a second door through the partition into its western neighbour.
    """
    t = dims.wall_thickness
    hw = max(HALL_WIDTH_CORRIDORS * cfg.corridor_width, _uniform(rng, cfg.room_depth))
    hw = round(hw, 3)
    margin = 0.2 + cfg.door_width / 2
    cursor = {"north": 0.0, "south": 0.0}
    last: dict[str, Room] = {}
    rooms = []
    for i in range(cfg.num_rooms):
        side, rect = _next_along(cfg, rng, cursor, i, t, hw)
        rid = f"room{i}"
        doors = [_corridor_door(cfg, rng, rid, rect, side, t, hw, into="hall")]
        west = last.get(side)
        if west is not None and rng.uniform() < SECOND_DOOR_P:
            lo = max(rect.y0, west.rect.y0) + margin
            hi = min(rect.y1, west.rect.y1) - margin
            if hi > lo:
                doors.append(
                    _door(
                        rng,
                        lo,
                        hi,
                        cfg.door_width / 2,
                        (west.rect.x1, rect.x0),
                        rid,
                        west.id,
                        (-1, 0),
                    )
                )
        room = Room(rid, rect, side, tuple(doors))
        rooms.append(room)
        last[side] = room
    length = round(max(c - t for c in cursor.values() if c > 0), 3)
    return rooms, [Room("hall", Rect(0.0, 0.0, length, hw), "hall", kind="hall")]


LAYOUTS = {"corridor": _corridor_plan, "branched": _branched_plan, "hall": _hall_plan}


def _free_space(spaces: list[Room]) -> Polygon:
    parts = [r.rect.polygon for r in spaces] + [d.rect.polygon for r in spaces for d in r.doors]
    free = shapely.union_all(parts).simplify(0.0)
    if free.geom_type != "Polygon":
        raise RuntimeError("building layout is not connected")
    return orient(free, sign=1.0)


def _wall_faces(free: Polygon, spaces: list[Room], dims: Dimensions) -> list[WallFace]:
    """Faces along the free space's outline and around its holes (walls standing free).

    Both run with the free space on their left (``orient`` sign 1).
    """
    doors = [d for r in spaces for d in r.doors]
    faces = []
    for ring in [free.exterior, *free.interiors]:
        coords = list(ring.coords)
        for p0, p1 in zip(coords[:-1], coords[1:], strict=True):
            d = np.subtract(p1, p0)
            length = float(np.hypot(*d))
            if length < 1e-9:
                continue
            inward = np.array([-d[1], d[0]]) / length
            probe = (np.add(p0, p1) / 2) + 0.01 * inward
            door = next((dr for dr in doors if _inside(dr.rect, probe, strict=True)), None)
            room = (
                door.room
                if door is not None
                else next(
                    r.id
                    for r in spaces
                    if any(_inside(dr.rect, probe) for dr in r.doors) or _inside(r.rect, probe)
                )
            )
            height = dims.door_height if door is not None else dims.ceiling_height
            faces.append(
                WallFace(
                    (round(p0[0], 6), round(p0[1], 6)),
                    (round(p1[0], 6), round(p1[1], 6)),
                    height,
                    room,
                    door is not None,
                )
            )
    return faces


def _inside(r: Rect, p, strict: bool = False) -> bool:
    if strict:
        return r.x0 < p[0] < r.x1 and r.y0 < p[1] < r.y1
    return r.x0 <= p[0] <= r.x1 and r.y0 <= p[1] <= r.y1


DOOR_ZONE_PAD = 0.3  # the clear area is this much wider than the opening either side, m


def _door_zones(layout: Layout, space: str) -> list[Polygon]:
    """Floor areas before every door of a space (its own and those into it) kept clear."""
    zones = []
    for d in layout.doors:
        if space in (d.room, d.into):
            toward = d.normal if d.into == space else (-d.normal[0], -d.normal[1])
            zones.append(d.zone(toward, DOOR_CLEARANCE, DOOR_ZONE_PAD))
    return zones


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
        keep_clear = _door_zones(layout, room.id)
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


HALL_AREA_PER_DRAW = 40.0  # the hall draws a room's furniture count per this much floor, m²


def _hall_furniture(layout: Layout, cfg: WorldConfig, rng: np.random.Generator) -> list[Furniture]:
    """Desks, shelves and cabinets standing free in the hall, any way round.

    They keep `clutter_clearance` from the walls and each other (a robot passes
    between), and stay out of the doors' zones and the entrance.
    """
    hall = layout.corridor
    gap = clutter_clearance(cfg)
    keep_clear = [*_door_zones(layout, hall.id), layout.entrance.rect.polygon]
    draws = max(1, round(hall.rect.polygon.area / HALL_AREA_PER_DRAW))
    lo, hi = cfg.furniture_per_room
    count = sum(int(rng.integers(lo, hi + 1)) for _ in range(draws))
    kinds = {k: v for k, v in FURNITURE.items() if k != "box"}
    return _scatter(
        rng, kinds, count, hall, gap, keep_clear, others=[], first=len(layout.furniture)
    )


def _scatter(
    rng: np.random.Generator,
    catalogue: dict,
    count: int,
    space: Room,
    gap: float,
    keep_clear: list[Polygon],
    others: list[Polygon],
    first: int,
) -> list[Furniture]:
    """Up to ``count`` pieces anywhere in ``space``, any way round (40 tries a piece).

    Each keeps ``gap`` from the walls and from ``others`` (to which it is added) and
    stays out of ``keep_clear``; ids count on from ``f{first}``.
    """
    r = space.rect
    inside = r.polygon.buffer(-gap)
    kinds = list(catalogue)
    placed: list[Furniture] = []
    for _attempt in range(40 * max(count, 1)):
        if len(placed) >= count:
            break
        kind = kinds[int(rng.integers(len(kinds)))]
        w, d, h = (_uniform(rng, span) for span in catalogue[kind])
        centre = (
            round(float(rng.uniform(r.x0, r.x1)), 4),
            round(float(rng.uniform(r.y0, r.y1)), 4),
        )
        yaw = round(float(rng.uniform(-math.pi, math.pi)), 4)
        piece = Furniture(f"f{first + len(placed)}", kind, space.id, centre, (w, d, h), yaw)
        fp = piece.footprint()
        if not inside.contains(fp) or any(fp.intersects(z) for z in keep_clear):
            continue
        if any(fp.distance(o) < gap for o in others):
            continue
        placed.append(piece)
        others.append(fp)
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
    placed: list[Furniture] = []
    gap = clutter_clearance(cfg)
    for room in layout.rooms:
        others = [f.footprint() for f in layout.furniture if f.room == room.id]
        count = int(rng.integers(lo, hi + 1))
        keep_clear = _door_zones(layout, room.id)
        first = len(layout.furniture) + len(placed)
        placed += _scatter(rng, CLUTTER, count, room, gap, keep_clear, others, first)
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
            s0 = float(rng.uniform(0.2, max(0.2, face.length - 0.2 - width)))  # width mm-rounded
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


LIGHT_SPACING = 4.0  # corridors and the hall get a light per this many metres, m


def _place_lights(layout: Layout, cfg: WorldConfig) -> list[Light]:
    """Ceiling lights: per room and corridor along its long axis, a grid in the hall.

    A room gets ``lights_per_room``, a corridor one per `LIGHT_SPACING` metres, the hall
    a grid at that spacing.
    """
    lights = []
    z = layout.ceiling_height - 0.005
    for room in layout.all_rooms:
        r = room.rect
        lx, ly = r.x1 - r.x0, r.y1 - r.y0
        along_x = lx >= ly
        size = (1.2, 0.6) if along_x else (0.6, 1.2)
        if room.kind == "room":
            grid = (cfg.lights_per_room, 1) if along_x else (1, cfg.lights_per_room)
        elif room.kind == "corridor":
            n = max(1, round(max(lx, ly) / LIGHT_SPACING))
            grid = (n, 1) if along_x else (1, n)
            size = (1.2, min(0.6, ly / 2)) if along_x else (min(0.6, lx / 2), 1.2)
        else:
            grid = (max(1, round(lx / LIGHT_SPACING)), max(1, round(ly / LIGHT_SPACING)))
        for i in range(grid[0]):
            for j in range(grid[1]):
                cx = _spread(r.x0, r.x1, i, grid[0], along_x)
                cy = _spread(r.y0, r.y1, j, grid[1], not along_x)
                lights.append(
                    Light(f"light{len(lights)}", room.id, (round(cx, 4), round(cy, 4), z), size)
                )
    return lights


def _spread(a0: float, a1: float, k: int, n: int, along: bool) -> float:
    """The k-th of n evenly spread positions on ``[a0, a1]`` (one across: the middle)."""
    if n == 1 and not along:
        return (a0 + a1) / 2
    return a0 + (k + 0.5) / n * (a1 - a0)
