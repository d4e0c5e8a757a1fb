"""The face-detector and sound-localiser stand-ins: visibility, mutual gaze, noise, range and sign."""

import math

import numpy as np
import pytest

from overt_attention.perception.geometry import CameraModel
from overt_attention.sim.people import FACE_FORWARD_M, PersonState
from overt_attention.sim.perception import (
    CameraPose, FaceDetectorStandIn, SoundLocaliserStandIn, head_azimuth_rad, view_faces,
)
from overt_attention.sim.scenario import parse_scenario
from overt_attention.sim.world import SimWorld
from overt_attention.types import SoundDirection

MODEL = CameraModel.from_fov(320, 240, 56.3, 43.7)
CAMERA = CameraPose(0.0, np.array([0.0, 0.0, 1.2]), np.eye(3))
BASE = parse_scenario("duration_s: 5\nroom: {x_range_m: [-3, 5], y_range_m: [-3, 3]}\n", source="base")


def _settings(**changes):
    from dataclasses import replace

    return replace(BASE.face_detector, **changes)


def _person(name, head_xyz, gaze_angle_from_camera_deg, *, about="z"):
    """A person whose gaze is turned ``gaze_angle_from_camera_deg`` away from the camera."""
    head = np.asarray(head_xyz, dtype=float)
    to_camera = CAMERA.position_m - head
    to_camera /= np.linalg.norm(to_camera)
    a = math.radians(gaze_angle_from_camera_deg)
    if about == "z":
        c, s = math.cos(a), math.sin(a)
        gaze = np.array([c * to_camera[0] - s * to_camera[1], s * to_camera[0] + c * to_camera[1], to_camera[2]])
    else:  # tilt up
        gaze = math.cos(a) * to_camera + math.sin(a) * np.array([0.0, 0.0, 1.0])
    gaze /= np.linalg.norm(gaze)
    up = np.array([0.0, 0.0, 1.0]) - gaze[2] * gaze
    up /= np.linalg.norm(up)
    return PersonState(name, name, (float(head[0]), float(head[1])), 0.0, head, head + FACE_FORWARD_M * gaze, gaze, up,
                       False, False, False)


def _clear_rays(ids):
    return lambda starts, ends: [ids] * len(starts)


@pytest.mark.parametrize("about", ["z", "up"])
def test_mutual_gaze_only_within_the_angle(about):
    settings = _settings(mutual_gaze_angle_rad=math.radians(10.0))
    angles = [0.0, 5.0, 8.5, 11.5, 15.0, 30.0]  # 1.5° margin: the angle is measured from the face, not the head centre
    people = [_person(f"p{i}", (2.0, 0.0, 1.55), a, about=about) for i, a in enumerate(angles)]
    views = [view_faces([p], CAMERA, MODEL, settings, _clear_rays(7), {p.name: 7})[0] for p in people]
    assert [v.mutual_gaze for v in views] == [True, True, True, False, False, False]
    assert all(v.detectable for v in views)


def test_occluded_faces_are_not_reported_and_no_empty_frame():
    settings = _settings()
    person = _person("p", (2.0, 0.0, 1.55), 0.0)
    detector = FaceDetectorStandIn(settings, MODEL, np.random.default_rng(0))
    # Every ray hits another body (id 3), half of them, or none.
    hidden = view_faces([person], CAMERA, MODEL, settings, _clear_rays(3), {"p": 7})
    assert hidden[0].visible_fraction == 0.0 and not hidden[0].detectable
    assert detector.detect(0.0, hidden) is None  # never an empty FaceFrame
    half = view_faces([person], CAMERA, MODEL, settings,
                      lambda s, e: [7 if i < 4 else 3 for i in range(len(s))], {"p": 7})
    assert half[0].visible_fraction == pytest.approx(4 / 9)
    assert not half[0].detectable  # below min_visible_fraction 0.5
    clear = view_faces([person], CAMERA, MODEL, settings, _clear_rays(7), {"p": 7})
    frame = detector.detect(0.25, clear)
    assert frame is not None and frame.stamp_s == 0.25 and len(frame.faces) == 1


def test_faces_outside_the_image_or_behind_are_not_reported():
    settings = _settings()
    behind = _person("b", (-2.0, 0.0, 1.55), 0.0)
    aside = _person("s", (1.0, 1.5, 1.55), 0.0)  # 56° to the left: outside the 28° half field of view
    views = view_faces([behind, aside], CAMERA, MODEL, settings, _clear_rays(9), {"b": 9, "s": 9})
    assert [v.in_image for v in views] == [False, False]
    assert not any(v.detectable for v in views)


def test_depth_is_along_the_optical_axis_and_zero_outside_the_range():
    near = _person("n", (1.0, 0.3, 1.3), 0.0)
    far = _person("f", (4.5, -0.5, 1.5), 0.0)
    settings = _settings(depth_range_m=(0.5, 4.0), integer_pixels=False)
    views = view_faces([near, far], CAMERA, MODEL, settings, _clear_rays(1), {"n": 1, "f": 1})
    frame = FaceDetectorStandIn(settings, MODEL, np.random.default_rng(0)).detect(0.0, views)
    by_label = {f.label: f for f in frame.faces}
    assert by_label["n"].depth_m == pytest.approx(near.face_centre_m[0], abs=1e-9)
    assert by_label["f"].depth_m == 0.0  # 4.4 m is beyond 4.0 m


def test_miss_rate_and_noise_statistics():
    person = _person("p", (2.0, 0.0, 1.55), 0.0)
    exact = view_faces([person], CAMERA, MODEL, _settings(integer_pixels=False), _clear_rays(1), {"p": 1})
    noisy = FaceDetectorStandIn(_settings(miss_rate=0.3, centroid_noise_px=2.0, integer_pixels=False), MODEL,
                                np.random.default_rng(5))
    frames = [noisy.detect(k * 0.1, exact) for k in range(2000)]
    reported = [f.faces[0] for f in frames if f is not None]
    assert len(reported) / 2000 == pytest.approx(0.7, abs=0.04)
    dx = np.array([f.x_px for f in reported]) - exact[0].x_px
    assert abs(dx.mean()) < 0.2
    assert dx.std() == pytest.approx(2.0, rel=0.1)


def _head():
    return np.array([0.0, 0.0, 1.0]), np.eye(3)


@pytest.mark.parametrize("ambiguity", [True, False])
def test_sound_never_beyond_67_degrees(ambiguity):
    from dataclasses import replace

    settings = replace(BASE.sound, front_back_ambiguity=ambiguity, noise_rad=math.radians(5.0))
    localiser = SoundLocaliserStandIn(settings, np.random.default_rng(2))
    position, rotation = _head()
    values = []
    for bearing in np.linspace(-math.pi, math.pi, 361):
        source = position + np.array([2.0 * math.cos(bearing), 2.0 * math.sin(bearing), 0.5])
        heard = localiser.hear(1.0, [(source, 1.0)], position, rotation)
        if heard is not None:
            values.append(heard.azimuth_rad)
    assert values, "nothing heard"
    assert max(abs(v) for v in values) <= math.radians(67.0)
    assert max(abs(v) for v in values) > math.radians(60.0)


def test_sound_sign_left_is_positive_and_wire_sign_is_configurable():
    position, rotation = _head()
    left = position + np.array([1.0, 1.0, 0.0])  # 45° to the left
    assert head_azimuth_rad(left, position, rotation, front_back_ambiguity=False) == pytest.approx(math.radians(45.0))
    behind_left = position + np.array([-1.0, 1.0, 0.0])  # 135°: heard mirrored at 45°
    assert head_azimuth_rad(behind_left, position, rotation, front_back_ambiguity=True) == pytest.approx(math.radians(45.0))
    assert head_azimuth_rad(behind_left, position, rotation, front_back_ambiguity=False) == pytest.approx(math.radians(135.0))


def test_sound_rate_and_direction_in_the_world():
    # one_person: amara at (2.0, 0.3) speaks during [2, 5) s; the head looks straight ahead.
    world = SimWorld.from_scenario("one_person", seed=4)
    try:
        heard = []
        for k in range(1, 351):
            world.step(k * 0.02)
            heard += world.poll_sound(k * 0.02)
        stamps = np.array([h.stamp_s for h in heard])
        assert 8 <= len(heard) <= 9  # 3 s of speech / 0.341 s per value
        assert np.all((stamps >= 2.0) & (stamps <= 5.0 + 0.35))
        np.testing.assert_allclose(np.diff(stamps), 16384 / 48000, atol=1e-9)
        expected = math.atan2(0.3 + 0.0, 2.0 + 0.038)
        mean = float(np.mean([h.azimuth_rad for h in heard]))
        assert mean == pytest.approx(expected, abs=math.radians(3.0))
    finally:
        world.close()


def test_world_occlusion_by_an_object():
    text = """
duration_s: 5
room: {x_range_m: [-3, 5], y_range_m: [-3, 3]}
objects:
  - {name: screen, shape: box, size_m: [0.05, 0.6, 2.0], position_m: [1.0, 0.0, 1.0], colour: [0.2, 0.2, 0.8]}
people:
  - {name: hidden, face: astronaut, position_m: [2.5, 0.0]}
  - {name: seen, face: grace_hopper, position_m: [2.5, 1.0]}
face_detector: {latency_s: 0.0}
"""
    world = SimWorld(parse_scenario(text, source="occlusion"), seed=0)
    try:
        world.step(1.0)
        labels = {f.label for frame in world.poll_faces(1.0) for f in frame.faces}
        assert labels == {world.scenario.person("seen").label}
        truth = world.ground_truth(1.0)
        assert not truth.person("hidden").face_visible and truth.person("seen").face_visible
        assert truth.person("hidden").face_px is not None  # in the image, but behind the screen
        assert truth.centre_person is None  # the optical axis meets the screen
    finally:
        world.close()
