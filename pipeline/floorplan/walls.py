"""Walls, doors and rooms from a horizontal slice of the global map (paper §7).

The walls come from a height band above the doors and below the ceiling
(``floorplan.band_m``, by default read from the map: ``pipeline.floorplan.heights``):
nothing but walls reaches there in a building (the tallest furniture stands below
the door tops), and the lintels carry each wall across its doors. The steps:

1. the band's points and their normals (pointing at the free space the cameras
   looked from), the dominant orientation from the normals' angles modulo 90°
   (a circular mean of 4θ), every wall snapped to it;
2. per normal direction (four), a histogram of the points' offsets along it; each
   peak is a wall face. Its points, projected along the face, split where the
   face is unseen for longer than ``floorplan.max_gap_m``, give segments, and
   collinear pieces closer than that are one segment;
3. doors: along each face, a run of 0.5–1.6 m where, below the door tops
   (``floorplan.door_band_m``), the map has points *behind* the face (the camera
   saw through it) and none on it. The face is cut there and the run is a door;
4. rooms: the faces, doors closed, drawn into a raster, with what no camera looked at
   closed too (`unseen_gaps`, `end_caps`, `corners`: an unseen stretch of wall is not
   an opening); the free cells' connected components that do not reach the raster's
   border and are at least ``floorplan.min_room_area_m2`` are rooms, traced into
   polygons (shapely).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import cv2
import numpy as np
from shapely.geometry import Polygon

#: histogram bin of the wall offsets, m
OFFSET_BIN = 0.02
#: points within this of a face's offset belong to it, m
FACE_HALF_WIDTH = 0.05
#: a normal within this angle of a direction counts for it, rad
NORMAL_TOLERANCE = math.radians(25)
#: door widths looked for, m
DOOR_WIDTH = (0.5, 1.6)
#: sampling step along a face, m
STEP = 0.05
#: a room is at least twice this wide everywhere it is widest, m
MIN_ROOM_HALF_WIDTH = 0.4
#: gaps between wall faces narrower than this are wall, m: the inside of a wall between
#: its two faces, a corner where one face stops short of the next
WALL_GAP = 0.3
#: furniture stands at most this far in front of the wall behind it, m
FURNITURE_DEPTH = 1.2
#: a wall's two faces stand at most this far apart, m
MAX_WALL_THICKNESS = 0.7
#: an open face end this near a perpendicular wall's line is carried on to it, m
MAX_EXTEND = 2.5
#: two facing walls' open ends this far apart along them can share an end cap, m
CAP_SHIFT = 1.5
#: facing walls overlap at least this much along their length to share an end cap, m
CAP_OVERLAP = 1.0
#: map points that show a stretch was seen through
SEEN_LEAST = 5
#: a wall runs across a line when it goes on this far past it on both sides, m
CROSS_MARGIN = 0.25
#: sight lines through a 5 cm bin of a gap that show it was seen through
SIGHT_LEAST = 2


@dataclass
class Face:
    """One wall face: points ``offset * n + s * t`` for s in [s0, s1]."""

    normal: np.ndarray  #: unit 2-D normal, towards the free space
    offset: float
    s0: float
    s1: float
    support: int  #: band points on it

    @property
    def tangent(self) -> np.ndarray:
        """Unit direction along the face (the normal turned by +90 degrees)."""
        return np.array([-self.normal[1], self.normal[0]])

    def point(self, s: float) -> np.ndarray:
        """The face's point at ``s`` along it."""
        return self.offset * self.normal + s * self.tangent

    def segment(self, s0=None, s1=None) -> list[float]:
        """``[x1, y1, x2, y2]`` of the face (or of its part from ``s0`` to ``s1``)."""
        a, b = self.point(self.s0 if s0 is None else s0), self.point(self.s1 if s1 is None else s1)
        return [float(a[0]), float(a[1]), float(b[0]), float(b[1])]


def dominant_angle(normals_xy: np.ndarray) -> float:
    """Dominant wall orientation (rad, in [-pi/4, pi/4)) from 2-D normals."""
    ang = np.arctan2(normals_xy[:, 1], normals_xy[:, 0])
    w = np.linalg.norm(normals_xy, axis=1)
    theta = math.atan2(float(np.sum(w * np.sin(4 * ang))), float(np.sum(w * np.cos(4 * ang)))) / 4
    return _quarter(theta)


def _quarter(theta: float) -> float:
    """An orientation modulo 90 degrees, in [-45, 45) degrees."""
    return (theta + math.pi / 4) % (math.pi / 2) - math.pi / 4


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """[start, end) index ranges of the True runs of a 1-D bool array."""
    d = np.diff(np.r_[0, mask.astype(np.int8), 0])
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1), strict=True))


def refine_angle(xy: np.ndarray, faces: list[Face]) -> float:
    """The dominant orientation re-estimated from the faces' own points (PCA per face).

    Normals from stereo clouds are noisy and slightly biased; the directions of
    long runs of points are not.
    """
    num, den = 0.0, 0.0
    for f in faces:
        t = f.tangent
        s, d = xy @ t, xy @ f.normal - f.offset
        on = (np.abs(d) < FACE_HALF_WIDTH) & (s >= f.s0) & (s <= f.s1)
        if on.sum() < 10:
            continue
        p = xy[on] - xy[on].mean(axis=0)
        _, _, vt = np.linalg.svd(p, full_matrices=False)
        a = math.atan2(vt[0, 1], vt[0, 0])  # the face's direction
        w = float(on.sum()) * (f.s1 - f.s0)
        num += w * math.sin(4 * a)
        den += w * math.cos(4 * a)
    if den == 0 and num == 0:
        return float("nan")
    return _quarter(math.atan2(num, den) / 4)


def find_faces(
    xy: np.ndarray, normals: np.ndarray, theta: float, min_points: int, max_gap: float, min_length
) -> list[Face]:
    """Wall faces of the band points ``xy`` (N, 2) with 2-D ``normals`` (N, 2)."""
    unit = normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-9)
    has_normal = np.linalg.norm(normals, axis=1) > 0.3  # not a horizontal surface
    faces = []
    for k in range(4):
        a = theta + k * math.pi / 2
        n = np.array([math.cos(a), math.sin(a)])
        sel = has_normal & (unit @ n > math.cos(NORMAL_TOLERANCE))
        if sel.sum() < min_points:
            continue
        p = xy[sel]
        d = p @ n
        lo, hi = d.min() - OFFSET_BIN, d.max() + OFFSET_BIN
        hist, edges = np.histogram(
            d, bins=max(1, int(np.ceil((hi - lo) / OFFSET_BIN))), range=(lo, hi)
        )
        # peaks: local maxima over +-FACE_HALF_WIDTH with enough points in the face's width
        width = int(round(FACE_HALF_WIDTH / OFFSET_BIN))
        smooth = np.convolve(hist, np.ones(2 * width + 1), mode="same")
        order = np.argsort(-smooth)
        taken = np.zeros(len(hist), bool)
        for i in order:
            if smooth[i] < min_points:
                break
            if taken[max(0, i - 2 * width) : i + 2 * width + 1].any():
                continue
            taken[i] = True
            centre = 0.5 * (edges[i] + edges[i + 1])
            on = np.abs(d - centre) < FACE_HALF_WIDTH
            offset = float(np.median(d[on]))
            on = np.abs(d - offset) < FACE_HALF_WIDTH
            t = np.array([-n[1], n[0]])
            s = np.sort(p[on] @ t)
            breaks = np.flatnonzero(np.diff(s) > max_gap)
            for lo_i, hi_i in zip(np.r_[0, breaks + 1], np.r_[breaks, len(s) - 1], strict=True):
                count = hi_i - lo_i + 1
                if s[hi_i] - s[lo_i] >= min_length and count >= min_points:
                    faces.append(Face(n, offset, float(s[lo_i]), float(s[hi_i]), int(count)))
    return faces


def _same_line(a: Face, b: Face, tol: float = 0.1) -> bool:
    return bool(a.normal @ b.normal > 0.99 and abs(a.offset - b.offset) < tol)


def combine_bands(high: list[Face], low: list[Face], max_gap: float, min_low_length: float):
    """Wall faces from the high band, completed by the low band's.

    A low-band face on a high-band face's line extends it where the two overlap
    or nearly touch (the cameras see a wall's lower part from closer). One with
    a high-band face *behind* it over most of its extent is furniture standing
    against that wall, and dropped. The rest (walls the cameras were too close
    to see above the doors, as in a corridor) are kept when at least
    ``min_low_length`` long.
    """
    faces = [Face(f.normal, f.offset, f.s0, f.s1, f.support) for f in high]
    for lo in low:
        merged = False
        for f in faces:
            if _same_line(f, lo) and lo.s0 <= f.s1 + max_gap and lo.s1 >= f.s0 - max_gap:
                f.s0, f.s1 = min(f.s0, lo.s0), max(f.s1, lo.s1)
                merged = True
                break
        if merged:
            continue
        furniture = False
        for f in high:
            if f.normal @ lo.normal > 0.99 and 0.1 < lo.offset - f.offset < FURNITURE_DEPTH:
                overlap = min(f.s1, lo.s1) - max(f.s0, lo.s0)
                if overlap > 0.5 * (lo.s1 - lo.s0):
                    furniture = True
                    break
        if not furniture and lo.s1 - lo.s0 >= min_low_length:
            faces.append(Face(lo.normal, lo.offset, lo.s0, lo.s1, lo.support))
    return _merge_collinear(faces, max_gap)


def _merge_collinear(faces: list[Face], max_gap: float) -> list[Face]:
    """Faces on one line whose extents overlap or nearly touch become one."""
    out: list[Face] = []
    for f in sorted(faces, key=lambda f: (round(math.atan2(*f.normal), 3), f.offset, f.s0)):
        for g in out:
            if _same_line(g, f, 0.05) and f.s0 <= g.s1 + max_gap and f.s1 >= g.s0 - max_gap:
                w = g.support + f.support
                g.offset = (g.offset * g.support + f.offset * f.support) / w
                g.s0, g.s1, g.support = min(g.s0, f.s0), max(g.s1, f.s1), w
                break
        else:
            out.append(Face(f.normal, f.offset, f.s0, f.s1, f.support))
    return out


def merge_door_faces(doors: list[list[float]], max_apart: float = 0.4) -> list[list[float]]:
    """One door per opening: the two faces of a wall each see it; keep their mid-line."""
    out, used = [], set()
    D = np.asarray(doors, float).reshape(-1, 4)
    for i in range(len(D)):
        if i in used:
            continue
        a = D[i]
        ca, da = 0.5 * (a[:2] + a[2:]), a[2:] - a[:2]
        for j in range(i + 1, len(D)):
            b = D[j]
            cb, db = 0.5 * (b[:2] + b[2:]), b[2:] - b[:2]
            parallel = abs(da @ db) > 0.95 * np.linalg.norm(da) * np.linalg.norm(db)
            if j not in used and parallel and np.linalg.norm(ca - cb) < max_apart + 0.5:
                # orient b like a, then average the end points
                b2 = b if da @ db > 0 else np.r_[b[2:], b[:2]]
                if np.linalg.norm(ca - cb) < max_apart + 0.5 * np.linalg.norm(da):
                    a = 0.5 * (a + b2)
                    used.add(j)
                    break
        out.append([float(v) for v in a])
    return out


def doors_between(faces: list[Face], low_xy: np.ndarray, behind_m: float) -> list[list[float]]:
    """Openings of door width between collinear faces that the cameras saw through."""
    doors = []
    for i, a in enumerate(faces):
        for b in faces[i + 1 :]:
            if not _same_line(a, b):
                continue
            first, second = (a, b) if a.s0 < b.s0 else (b, a)
            gap = second.s0 - first.s1
            if not DOOR_WIDTH[0] <= gap <= DOOR_WIDTH[1]:
                continue
            span = Face(first.normal, 0.5 * (a.offset + b.offset), first.s1, second.s0, 0)
            if _seen_through(span, low_xy, behind_m):
                doors.append(span.segment())
    return doors


def _seen_through(span: Face, low_xy: np.ndarray, behind_m: float, least: int = SEEN_LEAST) -> bool:
    """Whether the map has ``least`` points more than ``behind_m`` behind the span of a face."""
    d = low_xy @ span.normal - span.offset
    s = low_xy @ span.tangent
    inside = (s > span.s0 + STEP) & (s < span.s1 - STEP)
    return bool(np.sum(inside & (d < -behind_m)) >= least)


def unseen_gaps(
    faces: list[Face], low_xy: np.ndarray, behind_m: float, origins: np.ndarray | None = None
) -> list[list[float]]:
    """Stretches of the gaps between consecutive collinear faces that are wall or unseen.

    Along a gap, a stretch no camera saw through (`_seen_through_bins`: below the door
    tops, as `doors_between` looks) is wall no camera looked at, not an opening; so is
    one with the wall's other face behind it (`_backed`: the room beyond was mapped from
    its own side). The room raster closes both, and the openings between them narrower
    than the widest door (a door closes its room anyway), so an unseen corner of a
    corridor does not join it to the outside. Only a stretch seen through, with no face
    behind, wider than a door (a side corridor's mouth) stays open. ``origins``: each
    low-band point's camera (N, 2), for sight lines.
    """
    out = []
    lines: list[list[Face]] = []
    for f in faces:
        for line in lines:
            if _same_line(line[0], f):
                line.append(f)
                break
        else:
            lines.append([f])
    for line in lines:
        line.sort(key=lambda f: f.s0)
        for first, second in itertools.pairwise(line):
            if second.s0 <= first.s1:
                continue
            span = Face(first.normal, 0.5 * (first.offset + second.offset), first.s1, second.s0, 0)
            bins = np.linspace(
                span.s0, span.s1, max(4, int(np.ceil((span.s1 - span.s0) / STEP)) + 1)
            )
            seen = _seen_through_bins(span, low_xy, behind_m, bins, origins)
            centres = 0.5 * (bins[:-1] + bins[1:])
            closed = _backed(span, faces, centres) | ~seen
            for a, b in _runs(~closed):
                if bins[b] - bins[a] <= DOOR_WIDTH[1]:
                    closed[a:b] = True  # a door or a slit: closed for the rooms
            for s0, s1 in _passages(span, faces):
                closed &= (centres < s0) | (centres > s1)
            out += [span.segment(bins[a], bins[b]) for a, b in _runs(closed)]
    return out


def _passages(span: Face, faces: list[Face]) -> list[tuple[float, float]]:
    """Stretches of ``span`` between two walls that run across its line facing each other.

    A corridor crossing the line of two rooms' collinear walls: its walls go on past
    the line on both sides (by `CROSS_MARGIN`), so the gap between them is the corridor,
    however little of it the cameras saw through.
    """
    crossing = []
    for f in faces:
        c = float(f.normal @ span.tangent)
        if abs(c) < 0.99:
            continue
        s_f = f.offset / c  # f's line along span's tangent
        q = span.point(s_f) @ f.tangent  # span's line along f's
        within = span.s0 - WALL_GAP <= s_f <= span.s1 + WALL_GAP
        if within and f.s0 + CROSS_MARGIN < q < f.s1 - CROSS_MARGIN:
            crossing.append((s_f, c))
    crossing.sort()
    return [
        (a, b)
        for (a, ca), (b, cb) in itertools.pairwise(crossing)
        if ca > 0 > cb and b - a > DOOR_WIDTH[1]  # the left one faces right, the right left
    ]


def _seen_through_bins(
    span: Face, low_xy: np.ndarray, behind_m: float, bins: np.ndarray, origins=None
) -> np.ndarray:
    """Per bin along ``span``, whether a camera saw through it (one-bin holes filled).

    With ``origins`` (each point's camera, (N, 2)), where `SIGHT_LEAST` sight lines
    cross the bin, from a camera on one side of the span to a point more than
    ``behind_m`` beyond it on the other: points beyond that cameras on their own side saw
    (the room beyond, mapped from its own stations) do not count. Without, where the
    map has any point behind the bin.
    """
    d = low_xy @ span.normal - span.offset
    behind = d < -behind_m
    if origins is None:
        seen = np.histogram(low_xy[behind] @ span.tangent, bins)[0] > 0
    else:
        c = origins @ span.normal - span.offset
        sel = (behind & (c > 0)) | ((d > behind_m) & (c < 0))
        t = c[sel] / (c[sel] - d[sel])  # where the sight line crosses the span's line
        s_c = origins[sel] @ span.tangent
        cross = s_c + t * (low_xy[sel] @ span.tangent - s_c)
        seen = np.histogram(cross, bins)[0] >= SIGHT_LEAST
    return np.convolve(seen, np.ones(3), mode="same") >= 2


def _backed(span: Face, faces: list[Face], s: np.ndarray) -> np.ndarray:
    """Where along ``span`` (at ``s``) a face behind it looks the other way.

    That is the wall's other face, at most `MAX_WALL_THICKNESS` behind.
    """
    out = np.zeros(len(s), bool)
    for g in faces:
        thickness = span.offset + g.offset  # g's line behind span's, looking away
        if g.normal @ span.normal < -0.99 and 0.0 < thickness <= MAX_WALL_THICKNESS:
            out |= (s >= -g.s1) & (s <= -g.s0)
    return out


def end_caps(
    faces: list[Face], low_xy: np.ndarray, behind_m: float, cameras: np.ndarray
) -> list[list[float]]:
    """Closing lines across the open ends of two parallel walls that no camera saw beyond.

    A face and the nearest parallel wall in front of it (the face looking back, or,
    where the cameras saw only its far side, that one: `_across`), with a camera
    between them (``cameras``: (N, 2) camera centres, x-y), whose lines end within
    `CAP_SHIFT` of each other with nothing on either line beyond, are the sides of one
    space the cameras stood in, whose end wall they did not see. Where the map shows
    nothing beyond their ends between them (below the door tops; a blob narrower than
    half the space, such as a stray cluster of stereo points, does not count), the room raster
    closes that end at the farther of the two, each side carried on to it (where that
    is a door's width or more, only if nothing was seen through it); an end seen beyond
    (a corridor opening into a hall, a mouth) stays open.
    """
    out = []
    for a in faces:
        for sign in (1.0, -1.0):
            if not _last_on_line(a, faces, sign):
                continue
            width, lo_b, hi_b = _opposite(a, faces, sign)
            if not np.isfinite(width):
                continue
            ends = (a.s1 if sign > 0 else a.s0, hi_b if sign > 0 else lo_b)
            if abs(ends[0] - ends[1]) > CAP_SHIFT:
                continue
            cap = sign * max(sign * ends[0], sign * ends[1])
            c_d, c_s = cameras @ a.normal - a.offset, cameras @ a.tangent
            along = (c_s > min(a.s0, lo_b)) & (c_s < max(a.s1, hi_b))
            if not np.any((c_d > 0) & (c_d < width) & along):
                continue  # no camera stood between them: not a space that was mapped
            d = low_xy @ a.normal - a.offset
            s = low_xy @ a.tangent
            strip = (d > -FACE_HALF_WIDTH) & (d < width + FACE_HALF_WIDTH)
            beyond = d[strip & (sign * (s - cap) > behind_m)]
            if len(beyond) >= SEEN_LEAST and np.ptp(beyond) >= 0.5 * width:
                continue  # the space goes on: seen across half its width or more
            sides = []
            for end, far in ((ends[0], False), (ends[1], True)):
                lo, hi = sorted((end, cap))
                if hi - lo <= STEP:
                    continue
                span = Face(a.normal, a.offset, lo, hi, 0)
                if far:  # seen through the far line: beyond it, from this side
                    span = Face(-a.normal, -(a.offset + width), -hi, -lo, 0)
                if hi - lo >= DOOR_WIDTH[0] and _seen_through(span, low_xy, behind_m):
                    break
                sides.append(span.segment())
            else:
                p, q = a.point(cap), a.point(cap) + width * a.normal
                out += [*sides, [float(p[0]), float(p[1]), float(q[0]), float(q[1])]]
    return out


def corners(faces: list[Face], high: list[Face], cameras: np.ndarray) -> list[list[float]]:
    """Room corners the map left open: each open wall end carried on to the wall it meets.

    Walls are the faces the high band shows (``high``: above the door tops, where no
    furniture stands; a free-standing desk's face carried on to a wall would cut its
    room in two). A wall whose line ends (nothing beyond on it) within `MAX_EXTEND` of
    a perpendicular wall's line, where the two make a room's inside corner (each looks
    at the other's side of the corner) with a camera in front of both, and no wall
    crosses the stretch between, is the same wall up to the corner: its cameras did not
    see that stretch, or it holds a door whose jambs the map left out (a door there is
    not looked for: both sides of such a stretch are often mapped, so points behind it
    need not have been seen through it). Returns the stretches, for the room raster.
    """
    walls = [f for f in faces if any(_same_line(f, h) and _overlap(f, h) > 0 for h in high)]
    closed = []
    for a in walls:
        for sign in (1.0, -1.0):
            if not _last_on_line(a, faces, sign):
                continue
            end = a.s1 if sign > 0 else a.s0
            u = sign * a.tangent
            p = a.point(end)
            best = None
            for f in walls:
                c = float(u @ f.normal)
                if abs(c) < 0.99:
                    continue  # not perpendicular
                delta = (f.offset - p @ f.normal) / c
                q = p + delta * u
                s_q = float(q @ f.tangent)
                if not -WALL_GAP <= delta <= MAX_EXTEND:
                    continue
                if not f.s0 - MAX_EXTEND <= s_q <= f.s1 + MAX_EXTEND:
                    continue
                body = (np.clip(s_q, f.s0, f.s1) - s_q) * f.tangent  # q to f's nearest point
                corner = f.normal @ -u > 0 and a.normal @ body >= 0 and delta > STEP
                crosses = f.s0 - WALL_GAP <= s_q <= f.s1 + WALL_GAP
                if (corner or crosses) and (best is None or delta < best[0]):
                    best = (delta, f, corner)
            if best is None or not best[2]:
                continue  # no corner, or a wall across the way (or at the end) before it
            delta, f = best[0], best[1]
            cams = (cameras @ a.normal - a.offset > 0) & (cameras @ f.normal - f.offset > 0)
            if not cams.any():
                continue
            lo, hi = sorted((end, end + sign * delta))
            stretch = Face(a.normal, a.offset, lo, hi, 0)
            closed.append(stretch.segment())
    return closed


def _overlap(a: Face, b: Face) -> float:
    """How far two faces on one line overlap along it (negative: the gap between)."""
    return min(a.s1, b.s1) - max(a.s0, b.s0)


def _last_on_line(face: Face, faces: list[Face], sign: float) -> bool:
    """Whether no other face on ``face``'s line lies beyond its end in direction ``sign``."""
    end = face.s1 if sign > 0 else face.s0
    return not any(
        g is not face and _same_line(face, g) and sign * (0.5 * (g.s0 + g.s1) - end) > 0
        for g in faces
    )


def _across(face: Face, g: Face) -> tuple[float, float, float, float] | None:
    """``g`` in ``face``'s frame, None unless parallel.

    Returns its line's distance in front of ``face``, its extent along ``face``, and
    its direction along ``face`` (-1: reversed).
    """
    c = float(g.normal @ face.normal)
    if c < -0.99:  # looking back at face
        return -g.offset - face.offset, -g.s1, -g.s0, -1.0
    if c > 0.99:  # looking the same way: the far side of a wall in front
        return g.offset - face.offset, g.s0, g.s1, 1.0
    return None


def _opposite(face: Face, faces: list[Face], sign: float) -> tuple[float, float, float]:
    """The nearest wall line in front of ``face``'s end toward ``sign``: (distance, extent).

    Of the faces on the nearest line that reaches over the last `CAP_OVERLAP` of
    ``face`` toward ``sign``, the one that ends farthest that way; it must be the last
    on its line that way and overlap ``face`` by `CAP_OVERLAP`. Distance inf where there
    is none.
    """
    end = (face.s1 - CAP_OVERLAP, face.s1) if sign > 0 else (face.s0, face.s0 + CAP_OVERLAP)
    near = []
    for g in faces:
        frame = _across(face, g)
        if frame is None:
            continue
        w, lo, hi, along = frame
        if w >= 2 * MIN_ROOM_HALF_WIDTH and min(end[1], hi) - max(end[0], lo) > 0:
            near.append((w, lo, hi, along, g))
    if not near:
        return math.inf, 0.0, 0.0
    nearest = min(r[0] for r in near)
    line = [r for r in near if r[0] - nearest < 2 * FACE_HALF_WIDTH]
    w, lo, hi, along, g = max(line, key=lambda r: sign * (r[2] if sign > 0 else r[1]))
    if min(face.s1, hi) - max(face.s0, lo) < CAP_OVERLAP or not _last_on_line(
        g, faces, along * sign
    ):
        return math.inf, 0.0, 0.0
    return w, lo, hi


def find_doors(face: Face, low_xy: np.ndarray, behind_m: float) -> list[tuple[float, float]]:
    """(s0, s1) runs along ``face`` that look through it below the door tops."""
    n, t = face.normal, face.tangent
    d = low_xy @ n - face.offset  # > 0: in front (the cameras' side), < 0: behind
    s = low_xy @ t
    near = (s >= face.s0) & (s <= face.s1)
    bins = np.arange(face.s0, face.s1 + STEP, STEP)
    if face.s1 - face.s0 < DOOR_WIDTH[0]:
        return []
    on = np.histogram(s[near & (np.abs(d) < FACE_HALF_WIDTH)], bins)[0] > 0
    through = np.histogram(s[near & (d < -behind_m)], bins)[0] > 0
    open_ = through & ~on
    # close one-bin holes in the evidence: a door's far side is not seen at every step
    open_ = np.convolve(open_, np.ones(3), mode="same") >= 2
    open_ &= ~on
    doors = []
    for a, b in _runs(open_):
        w = (b - a) * STEP
        if DOOR_WIDTH[0] <= w <= DOOR_WIDTH[1]:
            doors.append((float(bins[a]), float(bins[b])))
    return doors


def rooms_from_walls(
    segments: list[list[float]], resolution: float, min_area: float, margin: float = 1.0
) -> tuple[list[np.ndarray], dict]:
    """Room polygons (world x-y) enclosed by the wall segments (doors included as closed)."""
    if not segments:
        return [], {}
    seg = np.asarray(segments, float)
    xs, ys = seg[:, [0, 2]].ravel(), seg[:, [1, 3]].ravel()
    origin = np.array([xs.min() - margin, ys.min() - margin])
    w = int(np.ceil((xs.max() - xs.min() + 2 * margin) / resolution)) + 1
    h = int(np.ceil((ys.max() - ys.min() + 2 * margin) / resolution)) + 1
    walls = np.zeros((h, w), np.uint8)
    for x1, y1, x2, y2 in seg:
        a = np.round((np.array([x1, y1]) - origin) / resolution).astype(int)
        b = np.round((np.array([x2, y2]) - origin) / resolution).astype(int)
        cv2.line(walls, (int(a[0]), int(a[1])), (int(b[0]), int(b[1])), 1, thickness=2)
    k = 2 * int(np.ceil(WALL_GAP / resolution / 2)) + 1
    walls = cv2.morphologyEx(walls, cv2.MORPH_CLOSE, np.ones((k, k), np.uint8))
    free = (walls == 0).astype(np.uint8)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(free, connectivity=4)
    polygons = []
    for i in range(1, n):
        x, y, bw, bh, area = stats[i]
        if x == 0 or y == 0 or x + bw >= w or y + bh >= h:
            continue  # reaches the border: outside the building
        if area * resolution**2 < min_area:
            continue  # a sliver
        mask = (labels == i).astype(np.uint8)
        if cv2.distanceTransform(mask, cv2.DIST_L2, 3).max() * resolution < MIN_ROOM_HALF_WIDTH:
            continue  # the inside of a wall between its two faces
        mask = cv2.dilate(mask, np.ones((3, 3), np.uint8))  # give back the wall line's half
        contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        c = max(contours, key=cv2.contourArea)
        c = cv2.approxPolyDP(c, 1.5, True).reshape(-1, 2)
        if len(c) < 3:
            continue
        poly = Polygon(c * resolution + origin).buffer(0)  # a valid polygon (shapely)
        if poly.geom_type == "MultiPolygon":
            poly = max(poly.geoms, key=lambda g: g.area)
        if not poly.is_empty:
            polygons.append(np.asarray(poly.exterior.coords)[:-1])
    return polygons, {"origin": origin.tolist(), "resolution": resolution, "shape": [h, w]}
