"""Gated ratio-test matching."""

import numpy as np

from pipeline.vision.matching import match


def test_ratio_and_mutual_checks():
    d = np.array([[1.0, 5.0, 6.0], [4.0, 4.1, 9.0], [7.0, 8.0, 0.5]])
    m = match(d, ratio=0.8)
    assert m.tolist() == [[0, 0], [2, 2]]  # row 1 is ambiguous (4.0 vs 4.1)


def test_gating_removes_wrong_nearest_neighbours():
    rng = np.random.default_rng(0)
    n = 200
    right = rng.normal(size=(n, 8))
    left = right + rng.normal(scale=0.05, size=(n, 8))
    # repetitive texture: every left feature also has a closer impostor
    impostor = left + rng.normal(scale=0.01, size=(n, 8))
    cand = np.vstack([right, impostor])
    d = ((left[:, None] - cand[None]) ** 2).sum(-1)
    ungated = match(d, ratio=0.9, mutual=False)
    assert (ungated[:, 1] >= n).mean() > 0.5  # most "matches" are impostors
    allowed = np.zeros_like(d, dtype=bool)
    allowed[np.arange(n), np.arange(n)] = True  # the region contains the true one
    allowed[:, rng.choice(2 * n, 20)] = True  # and a few others
    gated = match(d, allowed, ratio=0.9)
    assert len(gated) > 0.8 * n
    assert (gated[:, 0] == gated[:, 1]).mean() > 0.9  # wrong only where the impostor is let in


def test_no_candidates_gives_no_matches():
    d = np.ones((3, 4))
    assert match(d, np.zeros((3, 4), bool)).shape == (0, 2)
