"""Local grey-value invariants (Schmid & Mohr), the descriptor of paper §4.1.1.

Gaussian derivatives up to order 3 at a point form the local jet; contracting
its tensors gives quantities unchanged by image rotation. The standard set of 9
(Einstein summation over image axes i, j, k, l; ε the 2-D antisymmetric tensor):

    v1 = L                          v2 = Li Li
    v3 = Li Lij Lj                  v4 = Lii
    v5 = Lij Lji                    v6 = ε_ij (Ljkl Li Lk Ll − Ljkk Li Ll Ll)
    v7 = Liij Lj Lk Lk − Lijk Li Lj Lk
    v8 = −ε_ij Ljkl Li Lk Ll        v9 = Lijk Li Lj Lk

They are computed here as literal tensor contractions (``einsum``), so their
invariance follows from the algebra rather than from hand-expanded formulas
(where public implementations slip). Derivatives are scale-normalised
(order-n derivatives times σ^n) and computed with separable filters (OpenCV) at
several σ. For matching, each invariant is mapped through a signed root of its
degree (so all have the units of an intensity) — a monotone map that keeps the
invariance — and descriptors are compared with a Mahalanobis distance whose
covariance is estimated from the descriptors themselves.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

EPS2 = np.array([[0.0, 1.0], [-1.0, 0.0]])
#: degree of each invariant in the derivatives (v1 .. v9)
DEGREES = (1, 2, 3, 1, 2, 4, 4, 4, 4)


def _gaussian_derivative_kernels(sigma: float) -> list[np.ndarray]:
    """1-D kernels of the Gaussian and its first three derivatives, as *convolution* kernels."""
    r = int(math.ceil(4.0 * sigma))
    x = np.arange(-r, r + 1, dtype=np.float64)
    g = np.exp(-0.5 * (x / sigma) ** 2)
    g /= g.sum()
    s2 = sigma**2
    g1 = -x / s2 * g
    g2 = (x**2 / s2**2 - 1 / s2) * g
    g2 -= g2.mean()  # no response to a constant
    g3 = (-(x**3) / s2**3 + 3 * x / s2**2) * g
    # Normalise the moments so the kernels differentiate polynomials exactly despite
    # the truncation: convolving x^n / n! with the n-th kernel gives 1.
    g1 /= -(x * g1).sum()
    g2 /= (x**2 / 2 * g2).sum()
    g3 -= (x * g3).sum() / (x * g1).sum() * g1  # no response to a ramp
    g3 /= -(x**3 / 6 * g3).sum()
    return [g, g1, g2, g3]


def local_jet(image: np.ndarray, sigma: float) -> dict[tuple[int, int], np.ndarray]:
    """Scale-normalised Gaussian derivatives ``L_{x^a y^b}`` for a + b <= 3.

    Args:
        image: (H, W) float grey image; x runs along columns, y along rows.
        sigma: Gaussian scale, pixels.

    Returns:
        {(a, b): (H, W) float64 map of d^(a+b) L / dx^a dy^b, times sigma^(a+b)}.
    """
    img = np.array(image, dtype=np.float64)
    if img.ndim != 2:
        raise ValueError(f"image: expected (H, W), got {img.shape}")
    kernels = _gaussian_derivative_kernels(sigma)
    out = {}
    for a in range(4):
        for b in range(4 - a):
            # OpenCV correlates: flip the kernels to convolve
            d = cv2.sepFilter2D(
                img,
                cv2.CV_64F,
                kernels[a][::-1],
                kernels[b][::-1],
                borderType=cv2.BORDER_REFLECT_101,
            )
            out[a, b] = d * sigma ** (a + b)
    return out


def jet_tensors(jet: dict, rows: np.ndarray, cols: np.ndarray):
    """Derivative tensors at given pixels: L (N,), L1 (N, 2), L2 (N, 2, 2), L3 (N, 2, 2, 2)."""
    n = len(rows)

    def at(a, b):
        return jet[a, b][rows, cols]

    L = at(0, 0)
    L1 = np.stack([at(1, 0), at(0, 1)], axis=1)
    L2 = np.empty((n, 2, 2))
    L3 = np.empty((n, 2, 2, 2))
    for i in range(2):
        for j in range(2):
            L2[:, i, j] = at((i == 0) + (j == 0), (i == 1) + (j == 1))
            for k in range(2):
                a = (i == 0) + (j == 0) + (k == 0)
                L3[:, i, j, k] = at(a, 3 - a)
    return L, L1, L2, L3


def invariants_from_tensors(L, L1, L2, L3) -> np.ndarray:
    """The 9 invariants from derivative tensors. Returns (N, 9)."""
    e = EPS2
    v1 = L
    v2 = np.einsum("ni,ni->n", L1, L1)
    v3 = np.einsum("ni,nij,nj->n", L1, L2, L1)
    v4 = np.einsum("nii->n", L2)
    v5 = np.einsum("nij,nji->n", L2, L2)
    a = np.einsum("ij,njkl,ni,nk,nl->n", e, L3, L1, L1, L1)
    b = np.einsum("ij,njkk,ni,nl,nl->n", e, L3, L1, L1, L1)
    v6 = a - b
    v7 = np.einsum("niij,nj,nk,nk->n", L3, L1, L1, L1) - np.einsum(
        "nijk,ni,nj,nk->n", L3, L1, L1, L1
    )
    v8 = -a
    v9 = np.einsum("nijk,ni,nj,nk->n", L3, L1, L1, L1)
    return np.stack([v1, v2, v3, v4, v5, v6, v7, v8, v9], axis=1)


def invariants(image: np.ndarray, points: np.ndarray, sigmas=(1.5, 2.1, 3.0, 4.2)) -> np.ndarray:
    """Raw invariants at (N, 2) ``(x, y)`` pixels, per scale: (N, len(sigmas), 9)."""
    pts = np.round(np.asarray(points, dtype=np.float64)).astype(np.int64).reshape(-1, 2)
    h, w = np.asarray(image).shape
    cols = np.clip(pts[:, 0], 0, w - 1)
    rows = np.clip(pts[:, 1], 0, h - 1)
    out = [invariants_from_tensors(*jet_tensors(local_jet(image, s), rows, cols)) for s in sigmas]
    return np.stack(out, axis=1)


def descriptors(
    image: np.ndarray, points: np.ndarray, sigmas=(1.5, 2.1, 3.0, 4.2), photometric=True
):
    """Matching descriptors: signed roots of the invariants, all scales concatenated.

    With ``photometric`` the intensity itself (v1) is left out, as in the paper's
    8-vector, so a brightness offset between the two robots' cameras does not
    count, and the rest are divided by the gradient magnitude at the coarsest
    scale, so a contrast gain cancels too.

    Returns:
        (N, len(sigmas) * (8 or 9)) float64.
    """
    raw = invariants(image, points, sigmas)
    deg = np.array(DEGREES, dtype=np.float64)
    v = np.sign(raw) * np.abs(raw) ** (1.0 / deg)
    if photometric:
        gain = np.sqrt(np.maximum(raw[:, -1:, 1:2], 1e-12))  # |grad L| at the coarsest scale
        v = v[..., 1:] / gain
    return v.reshape(len(v), v.shape[1] * v.shape[2])


def mahalanobis_sq(a: np.ndarray, b: np.ndarray, cov: np.ndarray) -> np.ndarray:
    """(N, M) squared Mahalanobis distances between rows of a (N, D) and b (M, D)."""
    w = np.linalg.inv(cov + 1e-9 * np.trace(cov) / len(cov) * np.eye(len(cov)))
    wa, wb = a @ w, b @ w
    return (wa * a).sum(1)[:, None] + (wb * b).sum(1)[None] - 2 * wa @ b.T


def descriptor_covariance(*sets: np.ndarray) -> np.ndarray:
    """Covariance of the descriptors (the data the paper's weights come from)."""
    x = np.vstack(sets)
    return np.cov(x, rowvar=False)
