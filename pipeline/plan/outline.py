"""The operator's outline: what ``plan.knowledge: outline`` plans on.

An approximate floor plan, the kind an operator has of a building before the
robots go in: the building's spaces (rooms, corridors, the hall), their doors
and their walls, and no furniture. Each wall line, one side of one space, is off
its true position by a seeded Normal(0, ``plan.outline_error_m``) shift across
it (the two faces of one wall move independently, so its thickness is off too);
a space's side with no wall, open onto the next area, stays where it is.

The planner reads it in place of the GT walls and occupancy: stations are chosen
to see the outline's walls, routes are planned on the outline's free floor grown
by the robot radius. Furniture is found by the robots as they meet it
(`pipeline.plan.mission`).
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import box

from pipeline import conventions as cv

OUTLINE_STREAM = 19  # the outline's random stream, apart from the plan's own draws


def _key(space: str, axis: str, coord: float) -> tuple[str, str, float]:
    return (space, axis, round(float(coord), 6))


def _face_key(face: dict) -> tuple[str, str, float]:
    (x0, y0), (x1, _) = face["p0"], face["p1"]
    return _key(face["room"], "x", x0) if x0 == x1 else _key(face["room"], "y", y0)


def outline(world: dict, error_m: float, seed: int) -> dict:
    """The outline of a world.json: ``rooms`` (with shifted ``rect``s, doors as built), ``walls``.

    Walls are laid out as world.json's (``p0``, ``p1``, ``room``, ``jamb``); ``shifts``
    lists each wall line's error, metres, along +x or +y.
    """
    keys = sorted({_face_key(f) for f in world["walls"]})
    rng = np.random.default_rng([seed, OUTLINE_STREAM])
    shift = dict(zip(keys, rng.normal(0.0, error_m, len(keys)).tolist(), strict=True))
    walls = []
    for f in world["walls"]:
        key = _face_key(f)
        d = np.array([shift[key], 0.0] if key[1] == "x" else [0.0, shift[key]])
        walls.append(
            {**f, "p0": (np.array(f["p0"]) + d).tolist(), "p1": (np.array(f["p1"]) + d).tolist()}
        )
    rooms = []
    for r in world["rooms"]:
        x0, y0, x1, y1 = r["rect"]
        rect = [
            x0 + shift.get(_key(r["id"], "x", x0), 0.0),
            y0 + shift.get(_key(r["id"], "y", y0), 0.0),
            x1 + shift.get(_key(r["id"], "x", x1), 0.0),
            y1 + shift.get(_key(r["id"], "y", y1), 0.0),
        ]
        rooms.append({**r, "rect": rect})
    return {
        "error_m": error_m,
        "rooms": rooms,
        "walls": walls,
        "shifts": [{"space": k[0], "axis": k[1], "at": k[2], "shift_m": shift[k]} for k in keys],
    }


def occupancy(plan: dict, like: dict, robot_radius: float) -> np.ndarray:
    """The outline's occupancy grid, laid over ``like``'s cells (0 free, 1 occupied).

    Free: a cell centre the robot's body fits around, within the outline's spaces and
    their door openings (each opening carried across the wall to the shifted faces).
    """
    reach = 4.0 * plan["error_m"] + like["resolution"]
    parts = [box(*r["rect"]) for r in plan["rooms"]]
    for r in plan["rooms"]:
        for d in r.get("doors", []):
            x0, y0, x1, y1 = d["rect"]
            if d["normal"][0] == 0:  # a door across y: carry it on in y
                parts.append(box(x0, y0 - reach, x1, y1 + reach))
            else:
                parts.append(box(x0 - reach, y0, x1 + reach, y1))
    free = shapely.union_all(parts).buffer(-robot_radius, join_style="mitre")
    h, w = like["grid"].shape
    xy = cv.cell_centres((h, w), like["origin"], like["resolution"]).reshape(-1, 2)
    inside = shapely.contains_xy(free, xy[:, 0], xy[:, 1]).reshape(h, w)
    return np.where(inside, cv.FREE, cv.OCCUPIED).astype(np.uint8)
