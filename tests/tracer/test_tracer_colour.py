"""Radiance -> RGB888: sRGB curve, rounding, clamping, packing, NaN/inf mapping."""

import numpy as np
import pytest

from tracer import NAN_COLOUR, Material, PointLight, Tracer, encode_radiance, unpack_rgb
from tracer.colour import pack_rgb, srgb_decode, srgb_encode
from tracer.scenes.assembly import SceneBuilder
from tracer import Camera


def _codes(values, encoding="srgb"):
    """8-bit code of each grey value (all three channels equal)."""
    rad = np.repeat(np.asarray(values, dtype=np.float64)[:, None], 3, axis=1)
    codes, bad = encode_radiance(rad, encoding)
    rgb = unpack_rgb(codes)
    assert np.all(rgb[:, 0] == rgb[:, 1]) and np.all(rgb[:, 1] == rgb[:, 2])
    return rgb[:, 0].astype(int), bad


def test_srgb_curve_known_values():
    # IEC 61966-2-1: linear segment below 0.0031308, 1.055 x^(1/2.4) - 0.055 above.
    assert srgb_encode(0.0) == 0.0
    assert srgb_encode(1.0) == pytest.approx(1.0, abs=1e-12)
    assert srgb_encode(0.0031308) == pytest.approx(0.0404500, abs=1e-6)
    assert srgb_encode(0.5) == pytest.approx(0.7353569830524494, abs=1e-12)
    assert srgb_encode(0.18) == pytest.approx(0.4613561295004, abs=1e-9)
    assert srgb_decode(0.5) == pytest.approx(0.21404114048223255, abs=1e-12)
    x = np.linspace(0.0, 1.0, 1001)
    np.testing.assert_allclose(srgb_decode(srgb_encode(x)), x, atol=1e-12)


def test_srgb_codes_known_values():
    # 0.5 -> 0.73536 * 255 = 187.52 -> 188; 0.18 -> 117.65 -> 118;
    # 0.001 -> 12.92e-3 * 255 = 3.29 -> 3; 0.0031308 -> 10.31 -> 10.
    codes, bad = _codes([0.0, 1.0, 0.5, 0.18, 0.001, 0.0031308])
    assert codes.tolist() == [0, 255, 188, 118, 3, 10]
    assert not bad.any()


def test_srgb_rounding_matches_direct_formula():
    rng = np.random.default_rng(1)
    lin = rng.random(200_000)
    scaled = srgb_encode(lin) * 255.0
    direct = np.floor(scaled + 0.5).astype(int)
    codes, _ = _codes(lin)
    # Only values within float rounding of a half step may disagree.
    near_half = np.abs(scaled - np.floor(scaled) - 0.5) < 1e-9
    assert np.array_equal(codes[~near_half], direct[~near_half])


def test_linear_encoding_rounds_half_up():
    codes, _ = _codes([0.0, 0.2, 0.4, 0.5, 1.0, 1.5 / 255.0], encoding="linear")
    # 0.2*255 = 51, 0.4*255 = 102, 0.5*255 = 127.5 -> 128, 1.5 -> 2.
    assert codes.tolist() == [0, 51, 102, 128, 255, 2]


def test_clamping_to_unit_range():
    codes, bad = _codes([-1.0, -1e-300, 1.0000001, 2.0, 1e300])
    assert codes.tolist() == [0, 0, 255, 255, 255]
    assert not bad.any()


def test_packing_order_is_rrggbb():
    codes, _ = encode_radiance(np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
                               "linear")
    assert [hex(c) for c in codes] == ["0xff0000", "0xff00", "0xff"]
    assert pack_rgb(0x12, 0x34, 0x56) == 0x123456
    assert unpack_rgb(np.uint32(0xABCDEF)).tolist() == [0xAB, 0xCD, 0xEF]


def test_nan_and_infinity_map_to_magenta_and_are_flagged():
    rad = np.array([
        [np.nan, 0.2, 0.2],
        [0.2, np.inf, 0.2],
        [0.2, 0.2, -np.inf],
        [0.2, 0.2, 0.2],
    ])
    for enc in ("srgb", "linear"):
        codes, bad = encode_radiance(rad, enc)
        assert bad.tolist() == [True, True, True, False]
        assert codes[:3].tolist() == [NAN_COLOUR] * 3
        assert codes[3] != NAN_COLOUR
    assert NAN_COLOUR == 0xFF00FF


def test_bad_encoding_name_raises():
    with pytest.raises(ValueError, match="encoding"):
        encode_radiance(np.zeros((1, 3)), "gamma22")


def _wall_scene(light_intensity, texture=None):
    b = SceneBuilder()
    m = b.material(Material(diffuse=0.5, texture=texture))
    b.quad([(-3, -3, 0), (3, -3, 0), (3, 3, 0), (-3, 3, 0)], m)
    light = PointLight(position=(0, 0, -1), intensity=light_intensity, reference_distance=5.0)
    cam = Camera(position=(0, 0, -2), look_at=(0, 0, 0), fov_deg=60.0)
    return b.build([light], cam)


def test_tracer_counts_overflowing_radiance_as_nan_pixels():
    # 1e308 * (5 / 1)^2 overflows to infinity on the wall.
    tr = Tracer(_wall_scene(1e308), 16, 16)
    img = tr.render()
    magenta = int(np.count_nonzero(img == NAN_COLOUR))
    assert magenta > 0
    assert tr.counters.nan_pixels == magenta
    finite = Tracer(_wall_scene(0.5), 16, 16)
    assert np.count_nonzero(finite.render() == NAN_COLOUR) == 0
    assert finite.counters.nan_pixels == 0


def test_tracer_counts_nan_texture_pixels():
    def half_nan(points):
        out = np.full((len(points), 3), 0.5)
        out[points[:, 0] > 0.0] = np.nan
        return out

    tr = Tracer(_wall_scene(0.5, texture=half_nan), 20, 20, encoding="linear")
    img = tr.render()
    bad = img == NAN_COLOUR
    # The camera looks along +z, so world +x is the left half of the image.
    assert bad[:, :10].all() and not bad[:, 10:].any()
    assert tr.counters.nan_pixels == 200
    tr.counters.reset()
    assert tr.counters.nan_pixels == 0 and tr.counters.primary == 0
