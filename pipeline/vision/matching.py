"""Descriptor matching restricted to a gating region (where a prior pose allows a match).

For every left feature the candidates are the right features inside its gating
region (or all of them without gating); the match is the nearest candidate by
descriptor distance, kept when it passes Lowe's ratio test against the second
nearest candidate and is also the left feature's nearest in the other direction
(mutual nearest neighbours).
"""

from __future__ import annotations

import numpy as np


def match(
    dist: np.ndarray, allowed: np.ndarray | None = None, ratio: float = 0.8, mutual: bool = True
) -> np.ndarray:
    """Matches from a distance matrix.

    Args:
        dist: (N, M) descriptor distances (squared distances work too with ``ratio``
            squared).
        allowed: optional (N, M) bool, the gating region; others cannot match.
        ratio: Lowe's ratio, nearest / second nearest.
        mutual: also require the right feature's nearest allowed left feature to be this one.

    Returns:
        (K, 2) int index pairs ``(left, right)``.
    """
    d = np.asarray(dist, dtype=np.float64).copy()
    if allowed is not None:
        if allowed.shape != d.shape:
            raise ValueError(f"allowed: expected shape {d.shape}, got {allowed.shape}")
        d[~allowed] = np.inf
    if d.shape[1] == 0 or d.shape[0] == 0:
        return np.zeros((0, 2), dtype=np.int64)
    order = np.argsort(d, axis=1)
    best = order[:, 0]
    rows = np.arange(len(d))
    d1 = d[rows, best]
    d2 = d[rows, order[:, 1]] if d.shape[1] > 1 else np.full(len(d), np.inf)
    ok = np.isfinite(d1) & (d1 < ratio * d2)
    if mutual:
        back = np.argmin(d, axis=0)
        ok &= back[best] == rows
    return np.stack([rows[ok], best[ok]], axis=1).astype(np.int64)
