"""golden.target_rays: the eps search at the visible-error target on small frames."""

from __future__ import annotations

import numpy as np

from golden.target_rays import METHODS, PAPER, target_rays


def test_a_flat_frame_meets_the_target_at_the_largest_eps_with_the_fewest_rays():
    frame = np.full((40, 70), 0x405060, dtype=np.uint32)
    rays, setting, eps = target_rays(frame, None, PAPER)
    assert eps == 64 and setting["step"] == 16
    assert rays == np.unique(list(range(0, 70, 16)) + [69]).size / 70


def test_noise_meets_the_target_only_by_tracing_every_pixel():
    rng = np.random.default_rng(1)
    frame = rng.integers(0, 1 << 24, size=(24, 40), dtype=np.uint32)
    for settings in (PAPER, METHODS["refine2d+recheck"]):
        rays, _, _ = target_rays(frame, None, settings)
        assert rays == 1.0


def test_the_found_eps_is_the_largest_that_meets_the_target():
    yy, xx = np.mgrid[0:48, 0:64]
    frame = ((xx * 3) << 16 | (yy * 5) << 8 | 0x20).astype(np.uint32)
    frame[:, 37] = 0xFFFFFF                                    # a thin line
    settings = [{"mode": "refine2d", "step": 16, "step_y": 8, "recheck": 1}]
    rays, _, eps = target_rays(frame, None, settings)
    from golden import Params, interpolate
    from golden.compare_methods import error_shares

    def meets(e):
        res = interpolate(frame, Params(64, 48, 16, e, "linear", "refine2d", step_y=8, recheck=1))
        over1, over25 = error_shares(frame, res.frame)
        return over1 <= 0.001 and over25 <= 0.0001, res.accounting.ray_fraction

    ok, found_rays = meets(eps)
    assert ok and found_rays == rays
    assert eps == 64 or not meets(eps + 1)[0]
