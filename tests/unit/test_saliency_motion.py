"""Motion channel: frame differencing, silent while the head moves, combinable with static models."""

from __future__ import annotations

import numpy as np
import pytest

from overt_attention.saliency import CombinedSaliency, MotionSaliency, make_saliency_model


def _frame(x_px: int, *, shape=(120, 160)) -> np.ndarray:
    img = np.full(shape + (3,), 100, np.uint8)
    img[50:70, x_px : x_px + 12] = 220
    return img


def test_tick_by_tick():
    m = MotionSaliency()
    # Tick 0: first frame only primes the channel -> zeros.
    assert m.compute(_frame(20), stamp_s=0.0).max() == 0.0
    # Tick 1: the box moved 8 px -> motion at its old and new place, nowhere else.
    out = m.compute(_frame(28), stamp_s=0.033)
    assert out.max() == pytest.approx(1.0)
    cols = np.nonzero(out.max(axis=0) > 0.5)[0]
    assert cols.min() >= 20 * 64 // 160 - 2 and cols.max() <= (28 + 12) * 64 // 160 + 2
    # Tick 2: head moving -> silent although the box moved again.
    assert m.compute(_frame(40), stamp_s=0.066, head_moving=True).max() == 0.0
    # Tick 3: head stopped -> first still frame re-primes, still silent.
    assert m.compute(_frame(48), stamp_s=0.100).max() == 0.0
    # Tick 4: motion reported again.
    assert m.compute(_frame(56), stamp_s=0.133).max() == pytest.approx(1.0)
    # Tick 5: the scene is still -> zeros, not stretched noise.
    assert m.compute(_frame(56), stamp_s=0.166).max() == 0.0


def test_sensor_noise_below_floor_is_silent():
    rng = np.random.default_rng(0)
    m = MotionSaliency()
    base = _frame(30).astype(np.int16)
    for t in range(5):
        noisy = np.clip(base + rng.normal(0, 3, base.shape), 0, 255).astype(np.uint8)
        out = m.compute(noisy, stamp_s=t / 30)
    assert out.max() == 0.0


def test_settle_time_after_head_stops():
    m = MotionSaliency(settle_s=0.2)
    m.compute(_frame(20), stamp_s=0.0, head_moving=True)
    m.compute(_frame(20), stamp_s=0.05)
    assert m.compute(_frame(30), stamp_s=0.10).max() == 0.0  # within 0.2 s of stopping
    assert m.compute(_frame(40), stamp_s=0.30).max() == pytest.approx(1.0)


def test_time_going_backwards_resets():
    m = MotionSaliency()
    m.compute(_frame(20), stamp_s=5.0)
    assert m.compute(_frame(30), stamp_s=1.0).max() == 0.0  # restart: only primes
    assert m.compute(_frame(40), stamp_s=1.033).max() == pytest.approx(1.0)


def test_moving_object_beats_static_saliency_when_combined():
    scene = np.full((120, 160, 3), 90, np.uint8)
    scene[20:40, 20:40] = 250  # a bright, statically salient patch, top left
    combined = CombinedSaliency(make_saliency_model("spectralResidual"), MotionSaliency(), motion_weight=1.0)
    first = scene.copy()
    first[80:95, 110:118] = 170
    second = scene.copy()
    second[80:95, 118:126] = 170  # a dimmer object moves, bottom right
    still = combined.compute(first, stamp_s=0.0)
    row, col = np.unravel_index(np.argmax(still), still.shape)
    assert col < 32  # without motion the bright patch wins
    moving = combined.compute(second, stamp_s=0.033)
    row, col = np.unravel_index(np.argmax(moving), moving.shape)
    assert row > 24 and col > 40  # with motion the moving object wins
    assert moving.max() <= 1.0 and moving.dtype == np.float32


def test_combined_rejects_non_models():
    with pytest.raises(TypeError, match="`motion` must be a SaliencyModel; got str"):
        CombinedSaliency(make_saliency_model(), "motion")


def test_combined_map_is_the_same_with_the_channels_sharing_one_resize():
    """The channels of one frame share one shrunk image (saliency._base.shared_resizes): the same map
    as each channel shrinking the image itself."""
    import numpy as np

    from overt_attention.saliency import CombinedSaliency, MotionSaliency, make_saliency_model
    from overt_attention.saliency._base import _SHARED_RESIZES

    rng = np.random.default_rng(5)
    frames = [rng.integers(0, 256, (480, 640, 3), dtype=np.uint8) for _ in range(4)]
    combined = CombinedSaliency(make_saliency_model("spectralResidual"), MotionSaliency())
    static, motion = make_saliency_model("spectralResidual"), MotionSaliency()
    for k, frame in enumerate(frames * 2):
        together = combined.compute(frame, stamp_s=k / 30.0)
        s = static.compute(frame, stamp_s=k / 30.0)
        m = motion.compute(frame, stamp_s=k / 30.0)
        from overt_attention.saliency._base import resize_map

        alone = np.clip((s + resize_map(m, s.shape)) / 2.0, 0.0, 1.0).astype(np.float32)
        assert np.array_equal(together, alone)
    assert _SHARED_RESIZES.get() is None  # nothing shared outside a frame
