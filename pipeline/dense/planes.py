"""Depth of walls and ceilings SGBM misses, by sweeping planes of the room's own directions.

Block matching compares windows that are parallel to the image. A wall seen
at a grazing angle (looking down a corridor) or a ceiling above the camera is
so foreshortened differently in the two views of a metre's baseline that no
such window matches, however well textured the surface is. A window laid on
the plane itself does match: the plane ``n · X = c`` warps the right image onto
the left by a homography (`pipeline.vision.planes`), and where the pixel shows
that plane the warped windows agree. This is multi-direction plane sweeping
(Gallup et al., CVPR 2007), with the sweep directions taken from the scene:

1. **Directions.** Up, from the robot's pose prior, for ceilings; for walls,
   the horizontal directions of the normals of what SGBM did match (the
   strongest azimuth, the one at right angles to it, and any other with half
   the strongest's votes).
2. **Coarse sweep** at about 160 px wide (a quarter of 640), every direction, offsets
   ``c`` stepped in ``1/c`` by one low-resolution pixel of disparity: each
   pixel's best plane offset, its score, and its best score three steps or more
   away (the uniqueness test).
3. **Planes.** The offsets many unique pixels agree on, per direction: the
   room's walls and ceiling as this pair sees them. Offsets at the ends of the
   range are not planes, nor are those beyond a third of its farthest offset
   (3 to 5 m at 640x480), where the far pixels of every plane vote alike.
4. **Fine test** at full resolution of each plane, over every free pixel whose
   ray meets it in range and whose point of it the right camera sees, its
   offset swept three coarse steps either side in steps of one full-resolution
   pixel of disparity. A pixel SGBM and the floor test left empty takes the
   plane that scores best, when the 11x11 ZNCC is at least
   ``dense.plane_min_zncc`` and the peak lies inside the swept offsets. The
   depth is the plane's at the parabola-refined offset. The directions of step 1
   are a degree or two off (SGBM's normals of a grazing wall are few and noisy),
   which down a corridor moves the wall by more than a step: so each plane is
   refitted to the points that passed (a wall's normal turned about up by at most
   5 degrees to where most points lie, then fitted to those; a ceiling's normal
   stays up) and tested again over one step, twice.
5. **What is dropped:** pixels another plane at another depth explains about
   as well (far along a wall every plane warps alike); pixels 2 px from a
   failed patch of 6x6 px or more and 5 px from one a window wide (a doorway);
   pixels with a matched pixel within 5 px that lies 5 % nearer or farther and
   off their plane (the window straddles a depth edge: a table's rim, a door
   jamb); pixels whose row or column has matched pixels on both sides of them within
   25 px, the claim more than 20 % beyond both (it would be seen through a gap in a
   nearer surface narrower than 50 px: a table leg SGBM left empty, which the far wall's
   plane warps onto another leg of the same table); claims under 50 px.

The pixels are matched (their offset comes from the images, not from a known
height), so they count as stereo in the evaluation; ``dense.json`` says how many.
"""

from __future__ import annotations

import cv2
import numpy as np

from pipeline import conventions as cv
from pipeline.vision.planes import plane_homography, warp_to_left

BLUR_PX = 0.8  #: both images are blurred this much against render noise (as SGBM's checks)
COARSE_WIDTH = 160  #: the coarse sweep works on images about this wide
COARSE_WINDOW = 5  #: ZNCC window of the coarse sweep, low-resolution px
FINE_WINDOW = 11  #: ZNCC window of the fine test, px
MIN_OFFSET_M = 0.3  #: planes nearer the camera than this are not swept
MIN_COARSE_ZNCC = 0.5  #: a coarse winner below this votes for no plane
MIN_UNIQUENESS = 0.1  #: a coarse winner must beat its best rival offset by this
MIN_PLANE_VOTES = 30  #: low-resolution pixels a plane needs
MAX_PLANES = 4  #: planes kept per direction
MIN_DIRECTION_SHARE = 0.5  #: a further wall direction needs this share of the strongest's votes
FAILED_MARGIN_PX = 2  #: claims this near pixels that failed the test are dropped, px
REFITS = 2  #: times a plane is refitted to what passed its test and tested again
FIRST_SPAN_STEPS = 3  #: the first fine test sweeps this many coarse steps either side of a plane
REFIT_TURN_DEG = 5.0  #: a wall's refit turns its normal by at most this
REFIT_INLIER_M = 0.02  #: points this near the best turned plane are its inliers
MIN_CLAIM_AREA = 50  #: smaller connected claims are dropped, px
EDGE_MARGIN = 0.05  #: matched depth beside a claim this much nearer or farther marks a depth edge
AMBIGUITY_MARGIN = 0.05  #: another plane scoring within this of the best makes a pixel ambiguous
AMBIGUITY_DEPTH = 0.05  #: ... when its depth differs by more than this share
GAP_PX = 25  #: matched pixels both sides of a claim within this, px, ...
GAP_MARGIN = 0.2  #: ... with the claim this share beyond both, hide it (a gap under 50 px)
OUTSIDE = -1e4  #: marks warped pixels outside the other view
GREY_CENTRE = 128.0  #: subtracted from grey levels before the windows' sums
HORIZONTAL_MAX_UP = 0.15  #: |n · up| below this is a wall's normal


def _azimuth_basis(up: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors spanning the plane at right angles to ``up``."""
    seed = np.array([1.0, 0.0, 0.0]) if abs(up[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(up, seed)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(up, e1)


def wall_directions(depth: np.ndarray, K: np.ndarray, up: np.ndarray, step: int = 4) -> list:
    """Unit normals (left camera frame) of the vertical planes the matched depth shows.

    Normals come from cross products of neighbouring points ``step`` px apart; the
    horizontal ones vote for their azimuth (modulo 180 degrees, 1-degree bins,
    smoothed over 5). Returned: the strongest azimuth, the one at right angles to
    it, and every other peak with half the strongest's votes, 15 degrees apart.
    """
    h, w = depth.shape
    P = cv.pixel_rays(K, w, h) * depth[..., None]
    sub = P[::step, ::step]
    ok = sub[..., 2] > 0
    dx, dy = sub[:-1, 1:] - sub[:-1, :-1], sub[1:, :-1] - sub[:-1, :-1]
    good = ok[:-1, 1:] & ok[1:, :-1] & ok[:-1, :-1]
    z = sub[:-1, :-1, 2]
    # neighbours across a depth edge are not on one surface
    spread = 0.1 * np.maximum(z, 1e-6)
    good &= (np.linalg.norm(dx, axis=-1) < spread) & (np.linalg.norm(dy, axis=-1) < spread)
    n = np.cross(dx[good], dy[good])
    norm = np.linalg.norm(n, axis=1)
    n = n[norm > 0] / norm[norm > 0, None]
    n = n[np.abs(n @ up) < HORIZONTAL_MAX_UP]
    if len(n) < MIN_PLANE_VOTES:
        return []
    e1, e2 = _azimuth_basis(up)
    az = np.degrees(np.arctan2(n @ e2, n @ e1)) % 180.0
    votes = np.bincount(np.floor(az).astype(int) % 180, minlength=180).astype(float)
    votes = np.convolve(np.concatenate([votes[-2:], votes, votes[:2]]), np.ones(5), "valid")
    peaks = [int(np.argmax(votes))]
    peaks.append((peaks[0] + 90) % 180)
    left = votes.copy()
    for p in peaks:
        left[[(p + d) % 180 for d in range(-15, 16)]] = 0
    while left.max() >= MIN_DIRECTION_SHARE * votes[peaks[0]] and left.max() > 0:
        p = int(np.argmax(left))
        peaks.append(p)
        left[[(p + d) % 180 for d in range(-15, 16)]] = 0
    out = []
    for p in peaks:
        a = np.radians(p + 0.5)
        out.append(np.cos(a) * e1 + np.sin(a) * e2)
    return out


def _offset_steps(K: np.ndarray, shape, normal, baseline: float, max_range: float, step_px: float):
    """Inverse offsets ``1/c`` to sweep for ``normal``: one ``step_px`` of disparity apart.

    A pixel on ``n · X = c`` moves by about ``f B (n · r) d(1/c)`` between neighbouring
    planes (``r`` its ray, z = 1), so the step in ``1/c`` is ``step_px / (f B max|n · r|)``.
    Planes from `MIN_OFFSET_M` to ``max_range`` times the largest ``|n · r|``, both sides.
    """
    h, w = shape
    along = np.abs(cv.pixel_rays(K, w, h) @ normal).max()
    du = step_px / (K[0, 0] * baseline * along)
    u_max, u_min = 1.0 / MIN_OFFSET_M, 1.0 / (max_range * along)
    pos = np.arange(u_min, u_max + du, du)
    return np.concatenate([-pos[::-1], pos])


def _support(K, T_left_right, normal, offset, rays, max_range) -> np.ndarray:
    """(H, W) bool: where the plane ``normal · X = offset`` may be what a pixel shows.

    The pixel's ray meets the plane in range, and the right camera sees that point.
    """
    h, w = rays.shape[:2]
    with np.errstate(divide="ignore"):
        z = offset / (rays @ normal)
    _, inside = warp_to_left(
        np.ones((h, w), np.float32), plane_homography(K, T_left_right, normal, offset), (w, h)
    )
    return inside & (z > MIN_OFFSET_M) & (z < max_range)


def _low_res(K: np.ndarray, scale: int) -> np.ndarray:
    """Intrinsics of the image ``scale`` times smaller (pixel centres kept)."""
    Ks = K.astype(np.float64).copy()
    Ks[:2] /= scale
    Ks[0, 2] = (K[0, 2] + 0.5) / scale - 0.5
    Ks[1, 2] = (K[1, 2] + 0.5) / scale - 0.5
    return Ks


class _Windows:
    """ZNCC of one fixed image's windows against many others (its statistics computed once).

    The other image marks what lies outside the warped view with `OUTSIDE`: windows
    that touch it score NaN, as do flat ones (`pipeline.vision.zncc.zncc_map`'s
    semantics, in float32 on grey levels centred on zero against cancellation).
    """

    def __init__(self, a: np.ndarray, window: int):
        self.k = (window, window)
        self.a = a.astype(np.float32) - GREY_CENTRE
        self.ma = self._mean(self.a)
        self.sa = np.sqrt(np.maximum(self._mean(self.a * self.a) - self.ma**2, 0))

    def _mean(self, x):
        return cv2.boxFilter(x, cv2.CV_32F, self.k, borderType=cv2.BORDER_REPLICATE)

    def score(self, b: np.ndarray) -> np.ndarray:
        outside = self._mean((b == OUTSIDE).astype(np.float32)) > 0
        b = np.where(b == OUTSIDE, 0, b - GREY_CENTRE)
        mb = self._mean(b)
        cov = self._mean(self.a * b) - self.ma * mb
        sb = np.sqrt(np.maximum(self._mean(b * b) - mb**2, 0))
        with np.errstate(invalid="ignore", divide="ignore"):
            out = cov / (self.sa * sb)
        return np.where((self.sa > 1e-3) & (sb > 1e-3) & ~outside, out, np.nan)


def _warp(b: np.ndarray, M: np.ndarray, size) -> np.ndarray:
    """`warp_to_left` with what lies outside the right view marked `OUTSIDE`."""
    out, inside = warp_to_left(b, M, size)
    out[~inside] = OUTSIDE
    return out


def coarse_sweep(a, b, K, T_left_right, normal, inv_offsets, window=COARSE_WINDOW):
    """(S, h, w) float32 ZNCC of every swept plane (-1: unscored), low resolution."""
    h, w = a.shape
    left = _Windows(a, window)
    b = b.astype(np.float32)
    scores = np.empty((len(inv_offsets), h, w), np.float32)
    for i, u in enumerate(inv_offsets):
        warped = _warp(b, plane_homography(K, T_left_right, normal, 1.0 / u), (w, h))
        scores[i] = np.nan_to_num(left.score(warped), nan=-1.0)
    return scores


def _winners(scores: np.ndarray, guard: int = 2):
    """Per pixel: best index, best score, best score more than ``guard`` steps away.

    Loops over the offsets: one (h, w) slice at a time stays in cache, where
    whole-volume reductions would not.
    """
    best = np.zeros(scores.shape[1:], np.int64)
    top = np.full(scores.shape[1:], -np.inf, np.float32)
    for i, sc in enumerate(scores):
        better = sc > top
        best[better], top[better] = i, sc[better]
    rival = np.full(scores.shape[1:], -1.0, np.float32)
    for i, sc in enumerate(scores):
        np.maximum(rival, np.where(np.abs(best - i) > guard, sc, -1.0), out=rival)
    return best, top, rival


def _refit(points: np.ndarray, normal, up, horizontal: bool):
    """(normal, offset) of the plane through ``points`` (N, 3) of a wall or a ceiling.

    A ceiling keeps ``up`` as its normal and takes the median offset. A wall's normal
    stays at right angles to ``up``: turned from ``normal`` by at most `REFIT_TURN_DEG`
    to the turn whose 3-cm band holds the most points, then fitted by total least
    squares in the horizontal plane to the points within `REFIT_INLIER_M` of it. The
    normal keeps the side of ``normal``.
    """
    if horizontal:
        return normal, float(np.median(points @ normal))
    e1, e2 = _azimuth_basis(up)
    xy = np.stack([points @ e1, points @ e2], axis=1)
    # The normal the points agree on (a Hough vote over turns of it): the most points in
    # a 3-cm band, whose inliers then get the least-squares fit
    a0 = np.arctan2(normal @ e2, normal @ e1)
    best = -1.0
    for turn in np.radians(np.arange(-REFIT_TURN_DEG, REFIT_TURN_DEG + 1e-9, 0.25)):
        n_xy = np.array([np.cos(a0 + turn), np.sin(a0 + turn)])
        d = xy @ n_xy
        cells = np.bincount(np.floor((d - d.min()) / 0.01).astype(int))
        band = np.convolve(cells, np.ones(3), "same")
        if band.max() > best:
            k = int(np.argmax(band))
            best, best_n, best_d = band.max(), n_xy, d.min() + (k + 0.5) * 0.01
    xy = xy[np.abs(xy @ best_n - best_d) < REFIT_INLIER_M]
    centre = np.median(xy, axis=0)
    _, _, vt = np.linalg.svd(xy - centre, full_matrices=False)
    nx, ny = vt[1]
    fitted = nx * e1 + ny * e2
    if fitted @ normal < 0:
        fitted = -fitted
    return fitted, float(np.median(points @ fitted))


def _planes(best, top, rival, free, votes_needed):
    """Offsets (indices) many unique coarse winners in ``free`` agree on, strongest first."""
    unique = (top >= MIN_COARSE_ZNCC) & (top - rival >= MIN_UNIQUENESS)
    counts = np.bincount(best[unique & free], minlength=best.max() + 1).astype(float)
    smooth = np.convolve(counts, np.ones(3), "same")
    out = []
    while len(out) < MAX_PLANES and smooth.size and smooth.max() >= votes_needed:
        i = int(np.argmax(smooth))
        lo, hi = max(i - 1, 0), i + 2
        out.append(lo + int(np.argmax(counts[lo:hi])))
        smooth[max(i - 3, 0) : i + 4] = 0
    return out, unique


def sweep_planes(grey_left, grey_right, K, T_left_right, up, matched, free, min_zncc, max_range):
    """(H, W) float32 z-depth of the ``free`` pixels a swept plane explains, 0 elsewhere.

    Args:
        grey_left: (H, W) uint8 left image (not rectified).
        grey_right: the right image, same shape.
        K: (3, 3) intrinsics of both.
        T_left_right: (4, 4) calibrated pose of the right camera in the left's frame.
        up: world up in the left camera's frame (from the pose prior).
        matched: (H, W) z-depth SGBM found (0 = none), for the wall directions.
        free: (H, W) bool, the pixels the sweep may claim.
        min_zncc: least full-resolution ZNCC of a claim.
        max_range: farthest depth swept, m.

    Returns:
        (depth, info): the depth map and a record of the directions and planes found,
        the pixels tested and passed, and what each rule dropped.
    """
    directions = [("ceiling", np.asarray(up, float))]
    directions += [(f"wall {i}", n) for i, n in enumerate(wall_directions(matched, K, up))]
    rays = cv.pixel_rays(K, *grey_left.shape[::-1])
    candidates, scored, info = _test_planes(
        grey_left, grey_right, K, T_left_right, up, directions, free, min_zncc, max_range, rays
    )
    claim, depth, counts = _claims(candidates, scored, matched, free, min_zncc, rays)
    info.update(counts)
    return np.where(claim, depth, 0.0).astype(np.float32), info


def _test_planes(
    grey_left, grey_right, K, T_left_right, up, directions, free, min_zncc, max_range, rays
):
    """Steps 2 to 4 of the module doc, for every direction.

    Returns:
        (candidates, scored, info): per plane tested, (box slices, ZNCC (-1: no claim),
        depth over its box, its normal); the (H, W) pixels some plane scored; the
        directions and the planes found along each.
    """
    h, w = grey_left.shape
    baseline = float(np.linalg.norm(T_left_right[:3, 3]))
    gl, gr = (im.astype(np.float32) for im in (grey_left, grey_right))
    a, b = (cv2.GaussianBlur(im, (0, 0), BLUR_PX) for im in (gl, gr))
    scale = max(1, round(w / COARSE_WIDTH))
    size = (w // scale, h // scale)
    crop = (slice(0, size[1] * scale), slice(0, size[0] * scale))  # whole low-res pixels
    a_s, b_s = (cv2.resize(im[crop], size, interpolation=cv2.INTER_AREA) for im in (a, b))
    K_s = _low_res(K, scale)
    free_s = cv2.resize(free[crop].astype(np.uint8), size, interpolation=cv2.INTER_NEAREST) > 0
    scored = np.zeros((h, w), bool)
    info = {"directions": [], "planes": 0}
    candidates = []
    for name, n in directions:
        inv = _offset_steps(K_s, size[::-1], n, baseline, max_range, 1.0)
        if name == "ceiling":
            inv = inv[inv > 0]  # above the camera
        win, top, rival = _winners(coarse_sweep(a_s, b_s, K_s, T_left_right, n, inv))
        found, unique = _planes(win, top, rival, free_s, MIN_PLANE_VOTES)
        planes = []
        for k in found:
            if k == 0 or k == len(inv) - 1 or abs(inv[k]) < 3 * np.abs(inv).min():
                continue  # the range's ends, and beyond a third of its farthest offset
            half = 0.5 * abs(inv[min(k + 1, len(inv) - 1)] - inv[max(k - 1, 0)])
            plane, tested = (n, 1.0 / inv[k]), None
            for refit in range(REFITS + 1):
                pn, pc = plane
                mine = free & _support(K, T_left_right, pn, pc, rays, max_range)
                if not mine.any():
                    break
                span = FIRST_SPAN_STEPS if refit == 0 else 1
                fine = np.linspace(
                    1.0 / pc - span * half, 1.0 / pc + span * half, 2 * span * scale + 1
                )
                box = _box(mine, FINE_WINDOW)
                s, u_best, inside = fine_test(gl, gr, K, T_left_right, pn, fine, box, mine)
                sub = (slice(box[1], box[3]), slice(box[0], box[2]))
                with np.errstate(divide="ignore"):
                    z = 1.0 / (u_best * (rays[sub] @ pn))  # on pn . X = 1/u
                z = np.where(z > 0, z, np.inf)
                ok = mine[sub] & inside & np.isfinite(z) & (z < max_range)
                good = ok & (s >= min_zncc)
                tested = (pn, pc, mine, sub, s, ok, z)
                if refit == REFITS or good.sum() < MIN_PLANE_VOTES:
                    break
                # the plane through what passed (a wall's normal stays at right angles to
                # up, a ceiling's is up), then the test again around it
                plane = _refit(rays[sub][good] * z[good][:, None], pn, up, name == "ceiling")
            if tested is None:
                continue
            pn, pc, mine, sub, s, ok, z = tested  # the last plane tested
            scored[sub] |= mine[sub] & (s > -1)
            candidates.append((sub, np.where(ok, s, -1.0), np.where(ok, z, 0.0), pn))
            planes.append({"normal": [round(float(x), 5) for x in pn], "offset_m": float(pc)})
        info["directions"].append(
            {
                "name": name,
                "normal": [float(x) for x in n],
                "swept": int(len(inv)),
                "planes": planes,
            }
        )
        info["planes"] += len(planes)
    return candidates, scored, info


def _claims(candidates, scored, matched, free, min_zncc, rays):
    """Step 5 of the module doc: which pixels take their best plane's depth.

    Returns:
        (claim (H, W) bool, best depth (H, W), counts of what was tested, passed,
        dropped by each rule and claimed).
    """
    h, w = free.shape
    best_score = np.full((h, w), -1.0)
    best_depth = np.zeros((h, w))
    best_plane = np.full((h, w), -1)
    for i, (sub, s, z, _) in enumerate(candidates):
        take = s > best_score[sub]
        best_score[sub] = np.where(take, s, best_score[sub])
        best_depth[sub] = np.where(take, z, best_depth[sub])
        best_plane[sub] = np.where(take, i, best_plane[sub])
    # A pixel that two planes at different depths explain about as well is ambiguous (far
    # along a wall, where every plane warps alike): it takes neither.
    ambiguous = np.zeros((h, w), bool)
    for sub, s, z, _ in candidates:
        close = (s > -1) & (s >= best_score[sub] - AMBIGUITY_MARGIN)
        with np.errstate(divide="ignore", invalid="ignore"):
            differ = np.abs(z / best_depth[sub] - 1) > AMBIGUITY_DEPTH
        ambiguous[sub] |= close & differ
    passed = best_score >= min_zncc
    claim = passed & ~ambiguous & free
    dropped = {"ambiguous": int((passed & ambiguous).sum())}
    # Like the floor test, stop short of what failed the test: a window's half short of
    # a failed surface (a patch a window wide: a doorway, a cabinet), FAILED_MARGIN_PX
    # short of the smaller failed patches a textured wall has between its passes.
    r = FINE_WINDOW // 2
    failed = (scored & ~passed).astype(np.uint8)
    near = np.zeros((h, w), bool)
    for side, margin in ((r + 1, FAILED_MARGIN_PX), (FINE_WINDOW, r)):
        patch = cv2.morphologyEx(failed, cv2.MORPH_OPEN, np.ones((side, side), np.uint8))
        near |= cv2.dilate(patch, np.ones((2 * margin + 1, 2 * margin + 1), np.uint8)) > 0
    dropped["beside_failed"] = int((claim & near).sum())
    claim &= ~near
    # Beside a matched surface at another depth the window straddles a depth edge (a
    # table's rim before the wall, a bookcase's side): a plane wins there on pixels that
    # show the other surface, which is why SGBM's own checks left them empty.
    edge = _beside_depth_edge(claim, candidates, best_plane, best_depth, matched, rays, r)
    dropped["beside_depth_edge"] = int((claim & edge).sum())
    claim &= ~edge
    hidden = _behind_both_sides(np.where(claim, best_depth, 0.0), matched)
    dropped["behind_nearer_sides"] = int((claim & hidden).sum())
    claim &= ~hidden
    _, labels, stats, _ = cv2.connectedComponentsWithStats(claim.astype(np.uint8), connectivity=4)
    small = stats[:, cv2.CC_STAT_AREA] < MIN_CLAIM_AREA
    small[0] = False
    dropped["small"] = int(small[labels].sum())
    claim &= ~small[labels]
    counts = {
        "tested": int((scored & free).sum()),
        "passed": int((passed & free).sum()),
        "dropped": dropped,
        "pixels": int(claim.sum()),
    }
    return claim, best_depth, counts


def _beside_depth_edge(claim, candidates, best_plane, best_depth, matched, rays, r):
    """(H, W) bool: the ``claim`` pixels beside a depth edge.

    A claim is beside one when a matched pixel within ``r`` px lies at another depth
    (`EDGE_MARGIN` nearer or farther) and off the claim's plane: the plane through
    the claim with its plane's normal ``n``, which the matched point ``X`` lies on
    when ``n · X`` is the claim's offset. Down a grazing wall the matched pixels
    beside a claim differ in depth but lie on its plane; at a corner they lie on
    another plane at about the same depth: neither is an edge.
    """
    h, w = matched.shape
    ys, xs = np.nonzero(claim)
    n = np.array([c[3] for c in candidates]).reshape(-1, 3)[best_plane[ys, xs]]
    z = best_depth[ys, xs]
    offset = z * np.einsum("ij,ij->i", rays[ys, xs], n)
    points = rays * matched[..., None]
    hit = np.zeros(len(ys), bool)
    for dy in range(-r, r + 1):
        qy = np.clip(ys + dy, 0, h - 1)
        for dx in range(-r, r + 1):
            qx = np.clip(xs + dx, 0, w - 1)
            zq = matched[qy, qx]
            with np.errstate(invalid="ignore", divide="ignore"):
                deeper = np.abs(zq / z - 1) > EDGE_MARGIN
                off = np.abs(np.einsum("ij,ij->i", points[qy, qx], n) / offset - 1) > EDGE_MARGIN
            hit |= (zq > 0) & deeper & off
    edge = np.zeros((h, w), bool)
    edge[ys[hit], xs[hit]] = True
    return edge


def _behind_both_sides(depth: np.ndarray, matched: np.ndarray) -> np.ndarray:
    """(H, W) bool: ``depth`` pixels with nearer matched surfaces on both sides of them.

    Along the pixel's row or its column, the nearest matched pixel before it and the
    nearest after it both lie within `GAP_PX` of it, and the pixel's depth is more than
    `GAP_MARGIN` beyond both of theirs: the pixel would show a far surface through a
    gap of under ``2 GAP_PX`` px in a nearer one. A doorway or the space between a
    table's legs is wider; a gap that narrow is a thin object SGBM left empty (a table
    leg), whose texture a far plane's warp can match with another one like it.
    """
    h, w = depth.shape
    out = np.zeros((h, w), bool)
    seen = matched > 0
    for axis, n in ((1, w), (0, h)):
        at = np.arange(n).reshape((1, n) if axis == 1 else (n, 1))
        # the nearest matched index before and after each pixel; a side with none lies
        # farther than GAP_PX
        before = np.maximum.accumulate(np.where(seen, at, -GAP_PX - 1), axis=axis)
        after = np.where(seen, at, n + GAP_PX)
        after = np.flip(np.minimum.accumulate(np.flip(after, axis), axis), axis)
        near = (at - before <= GAP_PX) & (after - at <= GAP_PX)
        z_before = np.take_along_axis(matched, np.clip(before, 0, n - 1), axis)
        z_after = np.take_along_axis(matched, np.clip(after, 0, n - 1), axis)
        out |= near & (depth > np.maximum(z_before, z_after) * (1 + GAP_MARGIN))
    return out & (depth > 0)


def _box(mask: np.ndarray, window: int) -> tuple[int, int, int, int]:
    """(x0, y0, x1, y1) bounding box of ``mask`` widened by a window."""
    ys, xs = np.nonzero(mask)
    h, w = mask.shape
    r = window
    return (
        max(xs.min() - r, 0),
        max(ys.min() - r, 0),
        min(xs.max() + r + 1, w),
        min(ys.max() + r + 1, h),
    )


def plane_scale(Hm: np.ndarray, box, mask: np.ndarray) -> float:
    """Median linear scale of the homography ``Hm`` (left px to right px) over ``mask`` in the box.

    ``sqrt|det J|`` with ``det J = det H / w^3`` at each pixel (``w`` the third
    homogeneous coordinate): below 1 the right view sees the plane smaller.
    """
    x0, y0, x1, y1 = box
    xs, ys = np.meshgrid(np.arange(x0, x1), np.arange(y0, y1))
    w = Hm[2, 0] * xs + Hm[2, 1] * ys + Hm[2, 2]
    det = abs(np.linalg.det(Hm)) / np.abs(w[mask[y0:y1, x0:x1]]) ** 3
    return float(np.sqrt(np.median(det))) if det.size else 1.0


def fine_test(grey_left, grey_right, K, T_left_right, normal, inv_offsets, box, mask):
    """Full-resolution sweep of one plane's offsets over the box ``(x0, y0, x1, y1)``.

    The view that sees the plane larger is blurred by its scale over the other
    (`plane_scale`, over the ``mask`` pixels), so that both show the same detail:
    a grazing wall seen from 1.3 m and from 0.3 m differs in scale four times.

    Returns (best ZNCC (-1: unscored), parabola-refined ``1/c``, peak inside the sweep)
    over the box.
    """
    x0, y0, x1, y1 = box
    shift = np.array([[1.0, 0, x0], [0, 1.0, y0], [0, 0, 1.0]])
    mid = plane_homography(K, T_left_right, normal, 1.0 / inv_offsets[len(inv_offsets) // 2])
    scale = plane_scale(mid, box, mask)
    blur = lambda im, k: cv2.GaussianBlur(im, (0, 0), BLUR_PX * max(1.0, k))  # noqa: E731
    left = _Windows(blur(grey_left, 1.0 / scale)[y0:y1, x0:x1], FINE_WINDOW)
    b = blur(grey_right, scale).astype(np.float32)
    stack = np.stack(
        [
            np.nan_to_num(
                left.score(
                    _warp(
                        b,
                        plane_homography(K, T_left_right, normal, 1.0 / u) @ shift,
                        (x1 - x0, y1 - y0),
                    )
                ),
                nan=-1.0,
            )
            for u in inv_offsets
        ]
    )
    j = np.argmax(stack, axis=0)
    s = np.take_along_axis(stack, j[None], 0)[0]
    # parabola through the peak and its neighbours: the sub-step offset
    jc = np.clip(j, 1, len(inv_offsets) - 2)
    s0, s1, s2 = (np.take_along_axis(stack, (jc + d)[None], 0)[0] for d in (-1, 0, 1))
    denom = s0 - 2 * s1 + s2
    frac = np.where(denom < 0, 0.5 * (s0 - s2) / np.where(denom < 0, denom, -1.0), 0.0)
    u = np.interp(jc + np.clip(frac, -0.5, 0.5), np.arange(len(inv_offsets)), inv_offsets)
    inside = (j > 0) & (j < len(inv_offsets) - 1)
    return s, u, inside
