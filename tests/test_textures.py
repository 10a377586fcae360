import cv2
import numpy as np
import pytest

from pipeline.world.textures import KINDS, TILEABLE_KINDS, make_texture

SIZE = 256


def _tex(kind: str, seed: int, size: int = SIZE) -> np.ndarray:
    return make_texture(kind, size, np.random.default_rng(seed))


def _grey(img: np.ndarray) -> np.ndarray:
    return cv2.cvtColor(img, cv2.COLOR_RGB2GRAY).astype(np.float64)


def test_kinds_are_the_documented_set():
    assert set(KINDS) == {
        "plaster",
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
