"""Stereo stations chosen to cover the building's walls.

A station is two viewpoints a baseline apart, side by side, both turned toward
the wall point straight ahead of their midpoint so their fields of view
overlap. Candidates stand on a lattice of free cells with a set of headings;
stations are then picked greedily, each time the one that sees the most
still-uncovered wall length from *both* viewpoints, until the configured
fraction of the wall length is covered (paper §3: the planner places robots so
that their fields of view overlap and cover the environment).

Visibility is 2-D: a wall sample is seen by a camera when it lies inside the
horizontal field of view and the range band, faces the camera at no more than
`MAX_INCIDENCE_DEG`, and the sight line crosses no wall face.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

MAX_INCIDENCE_DEG = 70.0  # a wall seen more obliquely than this is not counted as covered
FOV_MARGIN = 0.9  # use this share of the half field of view
BLOCK_PAIRS = 4_000_000  # sight line-face pairs tested at once


@dataclass(frozen=True)
class StationCandidate:
    """Two viewpoints ``(x, y, yaw)`` and the wall samples both see."""

    left: tuple[float, float, float]
    right: tuple[float, float, float]
    target: tuple[float, float]
    seen: np.ndarray  # indices of wall samples


def wall_samples(walls: np.ndarray, spacing: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points along wall faces, their inward normals and the wall length each stands for.

    Args:
        walls: (W, 4) wall faces ``[x1, y1, x2, y2]`` with the free side on the left.
        spacing: distance between samples, metres.

    Returns:
        (points (S, 2), normals (S, 2), lengths (S,)).
    """
    pts, nrm, lens = [np.empty((0, 2))], [np.empty((0, 2))], [np.empty(0)]
    for x1, y1, x2, y2 in np.asarray(walls, dtype=np.float64).reshape(-1, 4):
        d = np.array([x2 - x1, y2 - y1])
        length = float(np.hypot(*d))
        if length < 1e-9:
            continue
        n = max(1, int(round(length / spacing)))
        t = (np.arange(n) + 0.5) / n
        pts.append(np.array([x1, y1]) + t[:, None] * d)
        nrm.append(np.tile(np.array([-d[1], d[0]]) / length, (n, 1)))
        lens.append(np.full(n, length / n))
    return np.concatenate(pts), np.concatenate(nrm), np.concatenate(lens)


def _blocked(a: np.ndarray, b: np.ndarray, walls: np.ndarray) -> np.ndarray:
    """Whether each segment ``a[i] -> b[i]`` properly crosses any wall segment. (N,) bool."""
    p, r = a[:, None, :], (b - a)[:, None, :]
    q, s = walls[None, :, :2], (walls[:, 2:] - walls[:, :2])[None]
    denom = r[..., 0] * s[..., 1] - r[..., 1] * s[..., 0]
    qp = q - p
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (qp[..., 0] * s[..., 1] - qp[..., 1] * s[..., 0]) / denom
        u = (qp[..., 0] * r[..., 1] - qp[..., 1] * r[..., 0]) / denom
    hit = (np.abs(denom) > 1e-12) & (t > 1e-6) & (t < 1 - 1e-6) & (u >= 0) & (u <= 1)
    return hit.any(axis=1)


def visible(
    cams: np.ndarray,
    points: np.ndarray,
    normals: np.ndarray,
    walls: np.ndarray,
    hfov: float,
    min_range: float,
    max_range: float,
) -> np.ndarray:
    """(C, S) bool: which wall samples each camera ``(x, y, yaw)`` sees."""
    cams = np.asarray(cams, dtype=np.float64).reshape(-1, 3)
    rel = points[None] - cams[:, None, :2]
    dist = np.linalg.norm(rel, axis=2)
    bearing = np.arctan2(rel[..., 1], rel[..., 0]) - cams[:, 2:3]
    bearing = (bearing + np.pi) % (2 * np.pi) - np.pi
    facing = -(rel * normals[None]).sum(axis=2) / np.maximum(dist, 1e-9)
    ok = (
        (np.abs(bearing) <= FOV_MARGIN * hfov / 2)
        & (dist >= min_range)
        & (dist <= max_range)
        & (facing >= math.cos(math.radians(MAX_INCIDENCE_DEG)))
    )
    ci, si = np.nonzero(ok)
    if len(ci):
        # stop 1 cm short of the wall the sample lies on, so it does not block itself
        end = points[si] - 0.01 * rel[ci, si] / dist[ci, si, None]
        step = max(1, BLOCK_PAIRS // max(1, len(walls)))  # sight lines x faces at a time
        for i in range(0, len(ci), step):
            c, s = ci[i : i + step], si[i : i + step]
            ok[c, s] = ~_blocked(cams[c, :2], end[i : i + step], walls)
    return ok


def _first_hit(origin: np.ndarray, heading: float, walls: np.ndarray, far: float = 100.0):
    """Nearest wall point straight ahead of ``origin``, or None."""
    d = np.array([math.cos(heading), math.sin(heading)])
    q, s = walls[:, :2], walls[:, 2:] - walls[:, :2]
    denom = d[0] * s[:, 1] - d[1] * s[:, 0]
    qp = q - origin
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (qp[:, 0] * s[:, 1] - qp[:, 1] * s[:, 0]) / denom
        u = (qp[:, 0] * d[1] - qp[:, 1] * d[0]) / denom
    ok = (np.abs(denom) > 1e-12) & (t > 1e-6) & (t < far) & (u >= 0) & (u <= 1)
    return origin + d * t[ok].min() if ok.any() else None


def candidates(
    free_xy: np.ndarray,
    is_free,
    walls: np.ndarray,
    points: np.ndarray,
    normals: np.ndarray,
    baseline: float,
    headings: int,
    hfov: float,
    min_range: float,
    max_range: float,
    aim: float = 0.0,
    occluders: np.ndarray | None = None,
    clear_view=None,
) -> list[StationCandidate]:
    """Stations standing at the lattice points ``free_xy`` with ``headings`` directions each.

    Args:
        free_xy: (N, 2) candidate midpoints.
        is_free: callable (M, 2) -> (M,) bool, whether a robot may stand there.
        walls: (W, 4) wall faces.
        points: (S, 2) wall samples.
        normals: (S, 2) their inward normals.
        baseline: distance between the two viewpoints, metres.
        headings: number of evenly spaced viewing directions tried per midpoint.
        hfov: horizontal field of view, radians.
        min_range: nearest wall distance counted, metres.
        max_range: farthest wall distance counted, metres.
        aim: where the two views meet at the least, metres ahead: a wall point nearer
            than that straight ahead that no occluder stands before (a frontier's) moves
            the target out along the heading.
        occluders: (O, 4) the faces that block sight lines to the samples (``walls``
            if not given).
        clear_view: callable ``(x, y, yaw)`` -> bool, whether a view is clear enough
            to stand at (none if not given: any).
    """
    occluders = walls if occluders is None else occluders
    lefts, rights, targets = [], [], []
    for c in np.asarray(free_xy, dtype=np.float64):
        for k in range(headings):
            theta = 2 * math.pi * k / headings
            target = _first_hit(c, theta, walls)
            if target is None:
                continue
            ahead = float(np.linalg.norm(target - c))
            if ahead < aim and _first_hit(c, theta, occluders, far=ahead + 1e-6) is None:
                # a frontier, no obstacle, straight ahead: look on across it
                target, ahead = c + aim * np.array([math.cos(theta), math.sin(theta)]), aim
            if not (min_range <= ahead <= max_range):
                continue
            right_dir = np.array([math.sin(theta), -math.cos(theta)])
            pl, pr = c - right_dir * baseline / 2, c + right_dir * baseline / 2
            if not is_free(np.stack([pl, pr])).all() or _blocked(pl[None], pr[None], walls)[0]:
                continue
            yl = math.atan2(*(target - pl)[::-1])
            yr = math.atan2(*(target - pr)[::-1])
            if clear_view and not (clear_view((*pl, yl)) and clear_view((*pr, yr))):
                continue
            lefts.append((*pl, yl))
            rights.append((*pr, yr))
            targets.append(tuple(target))
    if not lefts:
        return []
    vis_l = visible(np.array(lefts), points, normals, occluders, hfov, min_range, max_range)
    vis_r = visible(np.array(rights), points, normals, occluders, hfov, min_range, max_range)
    both = vis_l & vis_r
    return [
        StationCandidate(
            tuple(map(float, lefts[i])),
            tuple(map(float, rights[i])),
            targets[i],
            np.nonzero(both[i])[0],
        )
        for i in range(len(lefts))
        if both[i].any()
    ]


def greedy_cover(
    cands: list[StationCandidate],
    lengths: np.ndarray,
    fraction: float,
    max_stations: int,
    covered: np.ndarray | None = None,
    min_gain: float = 0.0,
) -> tuple[list[StationCandidate], float]:
    """Pick stations greedily by newly covered wall length.

    ``covered``: the wall samples stations already chosen see (none if not given).
    ``min_gain``: the least new wall length, metres, a station must see to be picked.

    Returns:
        (chosen stations, covered share of the total wall length, theirs and ``covered``).
    """
    total = float(lengths.sum())
    covered = np.zeros(len(lengths), dtype=bool) if covered is None else covered.copy()
    chosen: list[StationCandidate] = []
    while covered @ lengths < fraction * total and len(chosen) < max_stations:
        gains = [float(lengths[c.seen][~covered[c.seen]].sum()) for c in cands]
        best = int(np.argmax(gains)) if gains else -1
        if best < 0 or gains[best] <= max(min_gain, 1e-9):
            break
        chosen.append(cands[best])
        covered[cands[best].seen] = True
    return chosen, float(covered @ lengths / total) if total else 0.0
