"""The social saliency map: float values, owners, the voice band, ties, validation."""

import numpy as np
import pytest

from overt_attention.attention.social_saliency import (
    NO_OWNER, VOICE_OWNER, VOICE_WEIGHT, MapFace, proximity_weight, social_saliency_map, winner_take_all,
)


@pytest.mark.parametrize("depth_m, weight", [(0.5, 1.0), (1.0, 1.0), (2.0, 0.5), (4.0, 0.25)])
def test_proximity_weight(depth_m, weight):
    assert proximity_weight(depth_m) == weight


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_proximity_weight_rejects_non_distances(bad):
    with pytest.raises(ValueError, match="`depth_m` must be a positive distance"):
        proximity_weight(bad)


def test_no_faces_no_voice_is_an_empty_map():
    salience, owner, voice = social_saliency_map((240, 320), [])
    assert salience.shape == (240, 320) and salience.dtype == np.float32
    assert not salience.any() and (owner == NO_OWNER).all() and not voice.any()
    assert winner_take_all(salience, owner, voice) is None


def test_faces_are_boxes_with_their_float_weight_at_the_right_pixel():
    faces = [MapFace(100.0, 50.0, 20.0, 20.0, 1 / 3), MapFace(250.0, 200.0, 10.0, 10.0, 0.2)]
    salience, owner, voice = social_saliency_map((240, 320), faces)
    assert salience[50, 100] == np.float32(1 / 3) and owner[50, 100] == 0
    assert salience[200, 250] == np.float32(0.2) and owner[200, 250] == 1
    assert salience[0, 0] == 0.0
    win = winner_take_all(salience, owner, voice)
    assert win.owner == 0 and win.salience == pytest.approx(1 / 3)
    assert 90 <= win.x_px <= 110 and 40 <= win.y_px <= 60  # inside the box, not a byte-shifted pixel (D2)


def test_overlapping_boxes_keep_the_larger_value():
    faces = [MapFace(100.0, 100.0, 40.0, 40.0, 0.3), MapFace(110.0, 100.0, 40.0, 40.0, 0.6)]
    salience, owner, _ = social_saliency_map((240, 320), faces)
    assert salience[100, 105] == np.float32(0.6) and owner[100, 105] == 1
    assert salience[100, 82] == np.float32(0.3) and owner[100, 82] == 0


def test_voice_band_adds_to_the_face_under_it():
    faces = [MapFace(100.0, 100.0, 20.0, 20.0, 0.25), MapFace(250.0, 100.0, 20.0, 20.0, 1.0)]
    salience, owner, voice = social_saliency_map((240, 320), faces, voice_columns_px=(90.0, 120.0))
    win = winner_take_all(salience, owner, voice)
    assert win.owner == 0 and win.voice_under and win.salience == pytest.approx(0.25 + VOICE_WEIGHT)
    assert owner[5, 95] == VOICE_OWNER and salience[5, 95] == np.float32(VOICE_WEIGHT)


def test_voice_alone_beats_any_face():
    faces = [MapFace(250.0, 100.0, 20.0, 20.0, 1.0)]
    salience, owner, voice = social_saliency_map((240, 320), faces, voice_columns_px=(10.0, 30.0))
    win = winner_take_all(salience, owner, voice)
    assert win.owner == VOICE_OWNER and win.salience == VOICE_WEIGHT


def test_ties_go_to_the_first_maximum_in_row_major_order():
    faces = [MapFace(200.0, 150.0, 10.0, 10.0, 1.0), MapFace(50.0, 151.0, 10.0, 10.0, 1.0)]
    salience, owner, voice = social_saliency_map((240, 320), faces)
    assert winner_take_all(salience, owner, voice).owner == 0  # its box starts one row higher


def test_boxes_at_the_border_are_clipped():
    faces = [MapFace(0.0, 239.9, 50.0, 50.0, 0.5), MapFace(319.9, 0.0, 0.0, 0.0, 0.4)]
    salience, owner, _ = social_saliency_map((240, 320), faces)
    assert salience[239, 0] == np.float32(0.5) and salience[0, 319] == np.float32(0.4)


def test_bad_shape_is_refused():
    with pytest.raises(ValueError, match=r"`shape` must be \(H, W\)"):
        social_saliency_map((0, 320), [])
