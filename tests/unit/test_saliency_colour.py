"""Spectral residual on opponent colour channels: grey as before, colour of the wall's luminance seen."""

from __future__ import annotations

import numpy as np
import pytest

from overt_attention.saliency import ColourSpectralResidual, SpectralResidual, make_saliency_model
from overt_attention.saliency.popout import make_popout_trial, singleton_found

BT601 = np.array([0.299, 0.587, 0.114])


def _isoluminant_room(rng: np.random.Generator, *, jitter: int = 4) -> tuple:
    """A beige wall with a dark box on the left and a yellow box of the wall's luma on the right."""
    wall = np.array([200.0, 185.0, 160.0])
    yellow = np.array([235.0, 200.0, 0.0])
    yellow *= (BT601 @ wall) / (BT601 @ yellow)  # the same BT.601 grey as the wall
    img = np.tile(wall, (240, 320, 1))
    img[90:150, 40:100] = (60.0, 60.0, 70.0)
    img[100:160, 210:270] = yellow
    img += rng.integers(-jitter, jitter + 1, img.shape)
    return np.clip(np.round(img), 0, 255).astype(np.uint8), (130, 240)


def _value_at(saliency: np.ndarray, image_rc, image_shape=(240, 320)) -> float:
    r = int(image_rc[0] * saliency.shape[0] / image_shape[0])
    c = int(image_rc[1] * saliency.shape[1] / image_shape[1])
    return float(saliency[r - 2:r + 3, c - 2:c + 3].max())


def test_a_grey_image_gives_the_grey_models_map():
    rng = np.random.default_rng(0)
    grey = rng.integers(0, 256, (240, 320)).astype(np.uint8)
    rgb = np.repeat(grey[:, :, None], 3, axis=2)
    colour, plain = ColourSpectralResidual(), SpectralResidual()
    np.testing.assert_allclose(colour.compute(rgb), plain.compute(rgb), atol=1e-5)
    np.testing.assert_allclose(colour.compute(grey), plain.compute(grey), atol=1e-5)


def test_an_object_of_the_walls_luminance_is_salient_to_it_and_not_to_the_grey_model():
    for seed in range(5):
        image, yellow_rc = _isoluminant_room(np.random.default_rng(seed))
        colour = ColourSpectralResidual().compute(image)
        grey = SpectralResidual().compute(image)
        # Measured: 0.40-0.43 against the grey model's 0.004-0.006 (its map peaks on the dark box).
        assert _value_at(colour, yellow_rc) >= 0.3, seed
        assert _value_at(grey, yellow_rc) <= 0.05, seed


def test_sensor_noise_in_a_grey_scene_adds_no_colour_peaks():
    # Colour noise of +-4 grey levels on a grey scene: the opponent channels' range at 64 px (about
    # 0.02) is a fifth of `min_range`, so their noise reaches at most a fifth of the map, below the
    # scan's "something new" level (a quarter of the strongest salience).
    rng = np.random.default_rng(1)
    img = np.full((240, 320, 3), 110.0)
    img[60:120, 80:140] = 190.0
    img += rng.integers(-4, 5, img.shape)
    img = np.clip(img, 0, 255).astype(np.uint8)
    colour, grey = ColourSpectralResidual().compute(img), SpectralResidual().compute(img)
    away = np.ones(colour.shape, bool)
    away[6:34, 10:38] = False  # the bright patch (map rows 12-24, cols 16-28) and its blur
    assert float(colour[away].max()) <= 0.25
    assert np.unravel_index(np.argmax(colour), colour.shape) == np.unravel_index(np.argmax(grey), grey.shape)


@pytest.mark.parametrize("kind", ["luminance", "size", "orientation"])
def test_it_keeps_spectral_residuals_pop_out(kind):
    rng = np.random.default_rng(100)
    model = make_saliency_model("colourSpectralResidual")
    hits = [singleton_found(model.compute(t.image), t) for t in (make_popout_trial(kind, rng) for _ in range(40))]
    assert np.mean(hits) >= 0.95


@pytest.mark.parametrize(
    "params, match",
    [
        ({"colour_space": "hsv"}, "`colour_space` must be one of"),
        ({"combine": "sum"}, "`combine` must be one of"),
        ({"channel_weights": (0, 0, 0)}, "`channel_weights` must be three numbers"),
        ({"mean_filter_px": 4}, "`mean_filter_px` must be odd"),
        ({"min_range": -1}, "`min_range` must be a finite number >= 0"),
    ],
)
def test_bad_parameters_name_themselves(params, match):
    with pytest.raises(ValueError, match=match):
        ColourSpectralResidual(**params)
