"""The debug images: the focus, faces, voice, maps, habituation and inhibition drawn where the data says."""

import math

import numpy as np
import pytest

from overt_attention.explanation.debug_images import (
    CHOSEN_FACE_RGB, FOCUS_RADIUS_PX, FOCUS_RGB, VOICE_RGB,
    CameraOverlay, FaceMark, focus_in_image, render_attention, render_camera, render_saliency,
)
from overt_attention.perception.geometry import CameraModel


def _scene(seed: int, height: int = 240, width: int = 320) -> np.ndarray:
    rng = np.random.default_rng(seed)
    # dull colours only (no channel above 150), so drawn marks can be told from the scene
    return rng.integers(0, 150, size=(height, width, 3), dtype=np.uint8)


def _ring_pixels(image, x, y, radius, colour):
    """How many pixels at distance ~radius from (x, y) have exactly ``colour``."""
    rows, cols = np.mgrid[0:image.shape[0], 0:image.shape[1]]
    distance = np.hypot(cols - math.floor(x), rows - math.floor(y))
    ring = np.abs(distance - radius) <= 1.0
    return int(np.all(image[ring] == colour, axis=1).sum()), int(ring.sum())


@pytest.mark.parametrize("seed", range(5))
def test_the_focus_is_drawn_where_the_core_says(seed):
    rng = np.random.default_rng(100 + seed)
    pixels = _scene(seed)
    x, y = float(rng.uniform(40, 280)), float(rng.uniform(40, 200))
    image = render_camera(pixels, CameraOverlay(mode="scanning", status="working", focus_px=(x, y)))
    hits, total = _ring_pixels(image, x, y, FOCUS_RADIUS_PX, FOCUS_RGB)
    assert hits >= 0.8 * total
    # the focus colour appears nowhere far from the focus (nothing else is drawn green)
    green = np.all(image == FOCUS_RGB, axis=2)
    rows, cols = np.nonzero(green)
    assert np.hypot(cols - x, rows - y).max() <= 2 * FOCUS_RADIUS_PX
    assert pixels.max() < 150 and image.shape == pixels.shape  # the input is not drawn on
    assert not np.any(np.all(pixels == FOCUS_RGB, axis=2))


def test_no_focus_outside_or_without_a_target():
    pixels = _scene(7)
    for focus in (None, (math.nan, 10.0)):
        image = render_camera(pixels, CameraOverlay(mode="social", status="default", focus_px=focus))
        assert not np.any(np.all(image == FOCUS_RGB, axis=2))


def test_faces_voice_and_text_are_drawn():
    pixels = _scene(3)
    faces = (FaceMark(80, 100, 40, 50, "alice", 0.91, chosen=True), FaceMark(230, 110, 36, 44, "bob", 0.42))
    overlay = CameraOverlay(mode="social", status="success", faces=faces, voice_x_px=160.0, voice_azimuth_deg=-3.0)
    image = render_camera(pixels, overlay)
    chosen = np.all(image == CHOSEN_FACE_RGB, axis=2)
    rows, cols = np.nonzero(chosen)
    assert cols.min() >= 80 - 22 and cols.max() <= 80 + 22 and rows.min() >= 100 - 27 and rows.max() <= 100 + 27
    voice = np.all(image == VOICE_RGB, axis=2)
    assert voice[:, 159:162].sum() > 0.4 * image.shape[0]
    assert voice[:, :150].sum() == 0 and voice[:, 175:].sum() == 0
    assert np.any(np.all(image[:20, :200] == (255, 255, 255), axis=2))  # the mode line


def test_a_mono_image_becomes_rgb():
    mono = np.full((60, 80), 90, dtype=np.uint8)
    image = render_camera(mono, CameraOverlay(mode="disabled", status="idle"))
    assert image.shape == (60, 80, 3) and image.dtype == np.uint8


def test_focus_in_image_inverts_the_camera_model():
    camera = CameraModel.from_fov(320, 240, 55.2, 44.3)
    for x, y in ((10.5, 20.5), (160.0, 120.0), (300.25, 200.75)):
        dyaw, dpitch = camera.pixel_to_angles(x, y)
        focus = focus_in_image(dyaw, dpitch, camera)
        assert focus == pytest.approx((x, y), abs=1e-6)
    assert focus_in_image(math.radians(40.0), 0.0, camera) is None  # beyond the field of view
    assert focus_in_image(math.radians(120.0), 0.0, camera) is None  # behind


def test_saliency_map_is_scaled_up_with_its_peak_brightest():
    rng = np.random.default_rng(5)
    saliency = rng.random((48, 64)) * 0.3
    saliency[10, 50] = 1.0
    image = render_saliency(saliency)
    assert image.shape[1] >= 320 and image.shape[0] * 64 == image.shape[1] * 48
    factor = image.shape[1] // 64
    peak = image[10 * factor + factor // 2, 50 * factor + factor // 2].astype(int)
    assert peak.sum() == image.astype(int).sum(axis=2).max()


def test_a_flat_map_is_dark_not_an_error():
    image = render_saliency(np.zeros((10, 10)))
    assert image.max() < 20


def test_attention_shows_habituation_blue_and_inhibition_red():
    attention = np.full((40, 60), 0.5)
    habituation = np.zeros_like(attention)
    habituation[5:15, 5:15] = 0.2
    inhibited = np.zeros(attention.shape, dtype=bool)
    inhibited[25:35, 40:50] = True
    image = render_attention(attention, habituation=habituation, inhibited=inhibited, winner_px=(20.5, 30.5))
    factor = image.shape[1] // 60
    hab = image[10 * factor, 10 * factor].astype(int)
    ior = image[30 * factor, 45 * factor].astype(int)
    plain = image[30 * factor, 10 * factor].astype(int)
    assert hab[2] > hab[0] + 60 and hab[2] > plain[2]
    assert ior[0] > ior[1] + 100 and ior[0] > ior[2] + 100
    assert abs(plain[0] - plain[2]) < 3  # grey where neither applies
    hits, total = _ring_pixels(image, 20.5 * factor, 30.5 * factor, FOCUS_RADIUS_PX, FOCUS_RGB)
    assert hits >= 0.8 * total


def test_maps_of_the_wrong_shape_are_refused():
    with pytest.raises(ValueError):
        render_saliency(np.zeros((3, 4, 2)))
    with pytest.raises(ValueError):
        render_attention(np.zeros((0, 4)))
