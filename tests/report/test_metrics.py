"""gen.metrics: the image-error wrappers on cases whose answer is known."""

import math

import numpy as np
import pytest

from gen.report import metrics
from golden.colour import pack


def _rgb(h, w, value):
    return np.full((h, w, 3), value, dtype=np.uint8)


def _scene_like(h=48, w=64, seed=0):
    """A frame with smooth areas and edges, channels kept inside 20..190."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:h, 0:w]
    r = 20 + (xx * 170) // (w - 1)
    g = np.where((xx // 8 + yy // 8) % 2 == 0, 40, 190)
    b = 20 + rng.integers(0, 171, size=(h, w))
    return np.stack([r, g, b], axis=-1).astype(np.uint8)


def test_identical_images_give_the_ideal_values_for_packed_and_rgb_input():
    rgb = _scene_like()
    for ref in (rgb, pack(rgb)):
        out = metrics.image_errors(ref, ref.copy())
        assert out["psnr_db"] == math.inf
        assert out["ssim"] == 1.0
        assert out["flip_mean"] == 0.0
        assert out["max_channel_error"] == 0
        assert out["mean_abs_error"] == 0.0
        assert out["share_over_1pct"] == 0.0
        assert out["share_over_25pct"] == 0.0
        assert list(out) == list(metrics.ERROR_KEYS)


def test_the_identical_shortcut_agrees_with_the_libraries():
    rgb = _scene_like(seed=3)
    assert metrics.ssim(rgb, rgb.copy()) == pytest.approx(1.0, abs=1e-6)
    assert metrics.flip_mean(rgb, rgb.copy()) == 0.0


@pytest.mark.parametrize("d", [1, 2, 3, 10, 63, 64])
def test_a_uniform_offset_gives_exact_psnr_and_shares(d):
    ref = _scene_like()
    img = (ref.astype(np.int16) + d).astype(np.uint8)  # channels <= 190 + 64, no wrap
    assert metrics.psnr(ref, img) == pytest.approx(20 * math.log10(255 / d), abs=1e-9)
    stats = metrics.channel_error_stats(ref, img)
    assert stats["max_channel_error"] == d
    assert stats["mean_abs_error"] == pytest.approx(d)
    assert stats["share_over_1pct"] == (1.0 if d >= 3 else 0.0)      # 3 > 2.55 >= 2
    assert stats["share_over_25pct"] == (1.0 if d >= 64 else 0.0)    # 64 > 63.75 >= 63


def test_shares_count_pixels_by_their_largest_channel_error():
    ref = _rgb(10, 10, 100)
    img = ref.copy()
    img[0, 0, 2] = 103   # 3 levels in one channel: over 1%
    img[0, 1, 1] = 102   # 2 levels: not over 1%
    img[0, 2, 0] = 164   # 64 levels: over 25% (and over 1%)
    img[0, 3, 0] = 163   # 63 levels: over 1% only
    stats = metrics.channel_error_stats(ref, img)
    assert stats["share_over_1pct"] == pytest.approx(3 / 100)
    assert stats["share_over_25pct"] == pytest.approx(1 / 100)
    assert stats["max_channel_error"] == 64


def test_gaussian_noise_gives_the_psnr_of_its_level():
    rng = np.random.default_rng(7)
    ref = _rgb(256, 256, 128)
    sigma = 5.0
    noise = np.rint(rng.normal(0.0, sigma, ref.shape))
    img = (128 + noise).astype(np.uint8)  # |noise| < 40 here: no clipping
    assert np.abs(noise).max() < 60
    # Rounding to whole levels adds 1/12 of a level squared to the variance.
    expected = 10 * math.log10(255 ** 2 / (sigma ** 2 + 1 / 12))
    assert metrics.psnr(ref, img) == pytest.approx(expected, abs=0.1)


def test_ssim_of_an_offset_flat_image_matches_the_formula():
    # Flat images: variances and covariance are 0, so SSIM reduces to the
    # luminance term (2 mx my + C1) / (mx^2 + my^2 + C1), C1 = (0.01 * 255)^2.
    ref, img = _rgb(32, 32, 100), _rgb(32, 32, 110)
    c1 = (0.01 * 255) ** 2
    expected = (2 * 100 * 110 + c1) / (100 ** 2 + 110 ** 2 + c1)
    assert metrics.ssim(ref, img) == pytest.approx(expected, rel=1e-5)


def test_flip_grows_with_the_noise_level_and_black_against_white_is_near_one():
    rng = np.random.default_rng(1)
    ref = _rgb(64, 64, 128)
    flips = []
    for sigma in (1, 4, 16):
        img = np.clip(np.rint(128 + rng.normal(0, sigma, ref.shape)), 0, 255).astype(np.uint8)
        flips.append(metrics.flip_mean(ref, img))
    assert 0.0 < flips[0] < flips[1] < flips[2] < 1.0
    assert metrics.flip_mean(_rgb(32, 32, 0), _rgb(32, 32, 255)) > 0.9


def test_perceptual_false_skips_ssim_and_flip():
    ref = _scene_like()
    img = ref.copy()
    img[5, 5, 0] ^= 1
    out = metrics.image_errors(ref, img, perceptual=False)
    assert out["ssim"] is None and out["flip_mean"] is None
    assert out["max_channel_error"] == 1


def test_bad_inputs_are_clear_errors():
    ref = _scene_like()
    with pytest.raises(ValueError, match="shape"):
        metrics.psnr(ref, ref[:10])
    with pytest.raises(TypeError, match="integer dtype"):
        metrics.psnr(np.zeros((4, 4)), np.zeros((4, 4)))
    with pytest.raises(TypeError, match="uint8"):
        metrics.psnr(ref.astype(np.float32), ref)
    with pytest.raises(ValueError, match="0x"):
        metrics.psnr(np.full((4, 4), 0x1000000, dtype=np.int64), np.zeros((4, 4), dtype=np.int64))
    with pytest.raises(ValueError, match="7x7"):
        metrics.ssim(_rgb(5, 20, 1), _rgb(5, 20, 2))
    with pytest.raises(ValueError, match="empty"):
        metrics.as_rgb8(np.zeros((0, 3), dtype=np.uint32))


def test_cheap_errors_known_cases():
    """PSNR and the channel statistics without the perceptual metrics (what tracer render prints)."""
    a = np.full((4, 4), 0x808080, dtype=np.uint32)
    m = metrics.image_errors(a, a, perceptual=False)
    assert m["psnr_db"] == float("inf") and m["max_channel_error"] == 0
    b = a.copy()
    b[0, 0] = 0x808080 + 0x10  # blue off by 16 in one of 16 pixels
    m = metrics.image_errors(a, b, perceptual=False)
    mse = 16 ** 2 / (16 * 3)
    assert m["psnr_db"] == pytest.approx(10 * np.log10(255 ** 2 / mse))
    assert m["max_channel_error"] == 16
    assert m["share_over_1pct"] == pytest.approx(1 / 16)
    assert m["share_over_25pct"] == 0.0
    assert m["ssim"] is None and m["flip_mean"] is None


def test_error_map_is_black_exactly_where_the_frames_agree():
    a = np.full((3, 5), 0x102030, dtype=np.uint32)
    b = a.copy()
    b[1, 2] = 0x102030 + 0x04           # 4 levels off in blue
    b[2, 4] = 0x102030 + (40 << 16)     # 40 levels off in red: beyond full scale
    rgb = metrics.error_map_rgb(a, b)
    assert rgb.shape == (3, 5, 3) and rgb.dtype == np.uint8
    black = rgb[0, 0]
    assert np.all(rgb[a == b] == black)
    assert not np.array_equal(rgb[1, 2], black)
    assert rgb[2, 4].sum() > rgb[1, 2].sum()       # farther off is brighter
    c = b.copy()
    c[2, 4] = 0x102030 + (16 << 16)     # exactly full scale: the same colour as beyond it
    assert np.array_equal(metrics.error_map_rgb(a, c)[2, 4], rgb[2, 4])
