import cv2
import numpy as np
import pytest
from scipy import ndimage

from pipeline.world.textures import FLOOR_KINDS, KINDS, TILEABLE_KINDS, WALL_KINDS, make_texture

SIZE = 256


def _tex(kind: str, seed: int, size: int = SIZE) -> np.ndarray:
    return make_texture(kind, size, np.random.default_rng(seed))


def _grey(img: np.ndarray) -> np.ndarray:
    return cv2.cvtColor(img, cv2.COLOR_RGB2GRAY).astype(np.float64)


def test_kinds_are_the_documented_set():
    assert set(KINDS) == {
        "plaster",
        "wallpaper",
        "brick",
        "concrete",
        "wood_floor",
        "tiles",
        "carpet",
        "ceiling",
        "wood",
        "painted_metal",
        "bookshelf",
        "cardboard",
        "poster",
        "picture",
    }
    assert set(TILEABLE_KINDS) <= set(KINDS)
    assert set(KINDS) - set(TILEABLE_KINDS) == {"poster", "picture", "bookshelf"}


def test_wall_and_floor_kinds():
    assert set(WALL_KINDS) == {"plaster", "wallpaper", "brick", "concrete"}
    assert set(FLOOR_KINDS) == {"wood_floor", "tiles", "carpet"}
    for kinds in (KINDS, TILEABLE_KINDS, WALL_KINDS, FLOOR_KINDS):
        assert len(set(kinds)) == len(kinds), kinds
    assert set(WALL_KINDS) <= set(TILEABLE_KINDS)
    assert set(FLOOR_KINDS) <= set(TILEABLE_KINDS)


@pytest.mark.parametrize("kind", KINDS)
def test_shape_dtype_and_determinism(kind):
    a = _tex(kind, 7)
    assert a.shape == (SIZE, SIZE, 3)
    assert a.dtype == np.uint8
    assert a.flags.c_contiguous
    b = _tex(kind, 7)
    assert a.tobytes() == b.tobytes()
    c = _tex(kind, 8)
    assert a.tobytes() != c.tobytes()


@pytest.mark.parametrize("kind", KINDS)
def test_odd_and_small_sizes(kind):
    for size in (16, 37):
        img = _tex(kind, 1, size)
        assert img.shape == (size, size, 3)
        assert img.dtype == np.uint8


def test_generator_is_the_only_randomness():
    np.random.seed(0)
    a = _tex("plaster", 3)
    np.random.seed(1)
    b = _tex("plaster", 3)
    assert a.tobytes() == b.tobytes()


@pytest.mark.parametrize("kind", TILEABLE_KINDS)
def test_tileable(kind):
    for seed in (0, 1):
        f = _tex(kind, seed).astype(np.float64)
        inner_cols = np.abs(np.diff(f, axis=1)).mean()
        wrap_cols = np.abs(f[:, -1] - f[:, 0]).mean()
        inner_rows = np.abs(np.diff(f, axis=0)).mean()
        wrap_rows = np.abs(f[-1] - f[0]).mean()
        assert wrap_cols / inner_cols < 2.0, (kind, seed, wrap_cols, inner_cols)
        assert wrap_rows / inner_rows < 2.0, (kind, seed, wrap_rows, inner_rows)


@pytest.mark.parametrize("kind", KINDS)
def test_no_flat_areas(kind):
    g = _grey(_tex(kind, 5))
    mean = cv2.blur(g, (32, 32))
    mean_sq = cv2.blur(g * g, (32, 32))
    std = np.sqrt(np.maximum(mean_sq - mean * mean, 0.0))[16:-16, 16:-16]
    assert std.min() > 6.0, (kind, std.min())


def test_two_calls_differ_in_base_colour():
    a = _tex("plaster", 10).reshape(-1, 3).mean(axis=0)
    b = _tex("plaster", 11).reshape(-1, 3).mean(axis=0)
    assert np.abs(a - b).max() > 1.0


def test_unknown_kind_raises():
    with pytest.raises(ValueError, match="marble") as exc:
        make_texture("marble", SIZE, np.random.default_rng(0))
    assert "plaster" in str(exc.value)


@pytest.mark.parametrize("size", [0, 8, 15])
def test_too_small_raises(size):
    with pytest.raises(ValueError):
        make_texture("plaster", size, np.random.default_rng(0))


def _seen_from_afar(img: np.ndarray) -> np.ndarray:
    """Grey 2 x 2 tiling of a 512 px texture as a camera about 4.5 m away sees it.

    Each camera pixel averages about 2 x 2 texels (about 1 cm); the wall is dimly lit
    (linear radiance x 0.3) and the render adds a little noise.
    """
    g = cv2.cvtColor(img, cv2.COLOR_RGB2GRAY).astype(np.float32) / 255.0
    g = cv2.resize(g, (img.shape[1] // 2, img.shape[0] // 2), interpolation=cv2.INTER_AREA)
    noise = np.random.default_rng(0).normal(0.0, 3.0, g.shape)
    g = (g**2.2 * 0.3) ** (1 / 2.2) * 255.0 + noise
    return np.clip(np.tile(g, (2, 2)) + 0.5, 0, 255).astype(np.uint8)


@pytest.mark.parametrize("kind", WALL_KINDS)
def test_walls_give_sift_keypoints_from_afar(kind):
    # the old low-contrast plaster gave about 700 here; a 640 x 480 image needs >= 1200
    counts = [
        len(cv2.SIFT_create().detect(_seen_from_afar(_tex(kind, seed, 512)), None))
        for seed in range(3)
    ]
    assert np.median(counts) >= 1000, (kind, counts)


def _band(g: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Difference of periodic Gaussians: the detail between ``lo`` and ``hi`` px."""
    return ndimage.gaussian_filter(g, lo, mode="wrap") - ndimage.gaussian_filter(g, hi, mode="wrap")


@pytest.mark.parametrize("kind", FLOOR_KINDS)
def test_floors_have_mid_scale_contrast(kind):
    # 256 px: a texel is about 1 cm, so this is the 1.5-6 cm band
    stds = [_band(_grey(_tex(kind, seed)), 1.5, 6.0).std() for seed in range(4)]
    assert np.median(stds) >= 9.0, (kind, stds)


# How similar the mid-scale detail is to itself shifted by 8-50 texels (8-50 cm at
# 256 px). Brick keeps its mortar lattice, so it is only held to a looser bound.
_MAX_SELF_SIMILARITY = {"plaster": 0.3, "wallpaper": 0.3, "concrete": 0.3, "brick": 0.8}


@pytest.mark.parametrize("kind", WALL_KINDS)
def test_walls_do_not_repeat_at_short_periods(kind):
    n = SIZE
    fy = np.fft.fftfreq(n) * n
    shift = np.hypot(fy[:, None], fy[None, :])
    ring = (shift >= 8) & (shift <= 0.2 * n)
    for seed in range(3):
        b = _band(_grey(_tex(kind, seed)), 1.0, 4.0)
        b -= b.mean()
        spec = np.fft.rfft2(b)
        ac = np.fft.irfft2(spec * np.conj(spec), s=b.shape)
        peak = ac[ring].max() / ac[0, 0]
        assert peak < _MAX_SELF_SIMILARITY[kind], (kind, seed, peak)


@pytest.mark.parametrize("kind", WALL_KINDS)
def test_wall_kinds_vary_between_seeds(kind):
    a = _grey(_tex(kind, 20))
    b = _grey(_tex(kind, 21))
    assert np.corrcoef(a.ravel(), b.ravel())[0, 1] < 0.5
