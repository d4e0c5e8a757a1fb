"""Attention memory: habituation and inhibition of return in world-fixed directions, frame by frame."""

from __future__ import annotations

import math

import numpy as np
import pytest

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.perception.geometry import CameraModel, angles_from_direction, direction_from_angles
from overt_attention.attention.memory import (
    AttentionMemory,
    MemoryConfig,
    map_pixel_centres_px,
    map_rays_camera,
    map_rays_world,
)
from overt_attention.types import HeadPose

YAW, PITCH = math.radians(10.0), math.radians(-5.0)
MODEL = CameraModel.from_fov(320, 240, 56.3, 43.7)


def test_defaults_habituate_like_the_design_and_inhibit_for_a_whole_pass():
    config = MemoryConfig.from_settings(load_config(DEFAULT_CONFIG_PATH).scanning)
    assert (config.habituation_rate, config.habituation_frames, config.ior_frames) == (0.1, 50, 50)
    # In seconds: the design's 50 frames of habituation at about 25 Hz; inhibition for 12 s, one
    # pass over eight objects at a shift every 1-1.5 s (issue 14). 0 s would count frames.
    assert config.habituation_time_s == 2.0 and config.ior_time_s == 12.0


def test_habituation_in_frames_then_ior_then_forgotten():
    memory = AttentionMemory(MemoryConfig(habituation_rate=0.1, habituation_frames=50, ior_frames=50,
                                          habituation_time_s=None, ior_time_s=None, patch_radius_deg=5.0))
    memory.observe_frame(0.0)
    memory.attend(YAW, PITCH)
    # Expect per frame after the focus was chosen: penalty 0.1 * age for ages 1..50,
    # blocked for ages 51..100, nothing from age 101 on.
    for age in range(1, 106):
        memory.observe_frame(age / 30.0)
        penalty, blocked = memory.state_of(YAW, PITCH)
        if age <= 50:
            assert not blocked and penalty == pytest.approx(0.1 * age, abs=1e-6), age
        elif age <= 100:
            assert blocked, age
        else:
            assert not blocked and penalty == 0.0 and len(memory) == 0, age


def test_habituation_in_seconds_does_not_depend_on_the_frame_rate():
    config = MemoryConfig(habituation_rate=0.1, habituation_frames=50, ior_frames=50,
                          habituation_time_s=2.0, ior_time_s=1.5, patch_radius_deg=5.0)
    for rate_hz in (10.0, 15.0, 30.0, 60.0):
        memory = AttentionMemory(config)
        memory.observe_frame(0.0)
        memory.attend(YAW, PITCH)
        seen = {}
        for k in range(1, int(4.0 * rate_hz) + 1):
            t = k / rate_hz
            memory.observe_frame(t)
            seen[round(t, 6)] = memory.state_of(YAW, PITCH)
        # 1 s in: half the total fall (0.1 * 50 = 5); 2.4 s: blocked; 3.6 s: forgotten.
        assert seen[1.0] == (pytest.approx(2.5, abs=1e-5), False), rate_hz
        assert seen[2.4][1] is True and seen[1.8][1] is False, rate_hz
        assert seen[3.6] == (0.0, False), rate_hz


def test_overlapping_places_take_the_largest_penalty_not_the_sum():
    memory = AttentionMemory(MemoryConfig(patch_radius_deg=5.0, habituation_time_s=None, ior_time_s=None))
    memory.observe_frame(0.0)
    memory.attend(YAW, PITCH)
    for k in range(1, 11):
        memory.observe_frame(k * 0.1)
    memory.attend(YAW + math.radians(1.0), PITCH)
    memory.observe_frame(1.1)
    penalty, _ = memory.state_of(YAW + math.radians(0.5), PITCH)
    assert penalty == pytest.approx(1.1, abs=1e-6)  # the older focus (age 11), not 1.1 + 0.1


def test_the_patch_is_sized_in_degrees():
    memory = AttentionMemory(MemoryConfig(patch_radius_deg=5.0, habituation_time_s=None, ior_time_s=None))
    memory.observe_frame(0.0)
    memory.attend(YAW, PITCH)
    memory.observe_frame(0.1)
    assert memory.state_of(YAW + math.radians(4.9), PITCH)[0] > 0.0
    assert memory.state_of(YAW + math.radians(5.1), PITCH)[0] == 0.0
    assert memory.state_of(YAW, PITCH + math.radians(4.9))[0] > 0.0
    assert memory.state_of(YAW, PITCH - math.radians(5.1))[0] == 0.0


def _render_at(memory: AttentionMemory, head: HeadPose, heading_rad: float):
    rays = map_rays_world(map_rays_camera(MODEL, (48, 64)), head, heading_rad)
    return memory.render(rays)


def test_memory_is_world_fixed_through_head_and_base_motion():
    memory = AttentionMemory(MemoryConfig(ior_frames=50, habituation_frames=1, habituation_time_s=None,
                                          ior_time_s=None, patch_radius_deg=5.0))
    memory.observe_frame(0.0)
    memory.attend(YAW, PITCH)
    memory.observe_frame(0.1)
    memory.observe_frame(0.2)  # now blocked
    head = HeadPose(-0.2, 0.0)
    _, blocked = _render_at(memory, head, 0.0)
    assert blocked.any()
    # The base turns 90 deg left: the place leaves the view...
    _, turned = _render_at(memory, head, math.radians(90.0))
    assert not turned.any()
    # ... and the head turning 90 deg right brings it back, at the same map pixels.
    _, compensated = _render_at(memory, HeadPose(-0.2, math.radians(-90.0)), math.radians(90.0))
    assert np.array_equal(compensated, blocked)
    # Head yaw of 10 deg: the blocked patch is at the image centre column.
    _, centred = _render_at(memory, HeadPose(0.0, YAW), 0.0)
    rows, cols = np.nonzero(centred)
    assert cols.mean() == pytest.approx(31.5, abs=0.6)
    x_px, y_px = MODEL.angles_to_pixel(0.0, PITCH)
    assert (rows.mean() + 0.5) * 240 / 48 == pytest.approx(y_px, abs=5.0)


def test_suppress_subtracts_and_zeroes():
    memory = AttentionMemory(MemoryConfig(habituation_rate=0.25, habituation_frames=2, ior_frames=5,
                                          habituation_time_s=None, ior_time_s=None, patch_radius_deg=5.0))
    rays = map_rays_world(map_rays_camera(MODEL, (48, 64)), HeadPose(0.0, 0.0), 0.0)
    saliency = np.full((48, 64), 0.6, np.float32)
    memory.observe_frame(0.0)
    memory.attend(0.0, 0.0)
    memory.observe_frame(0.1)
    out = memory.suppress(saliency, rays)
    assert out[24, 32] == pytest.approx(0.35) and out[0, 0] == pytest.approx(0.6)
    memory.observe_frame(0.2)
    memory.observe_frame(0.3)  # age 3 > 2 frames: blocked
    out = memory.suppress(saliency, rays)
    assert out[24, 32] == 0.0 and out[0, 0] == pytest.approx(0.6)
    assert saliency[24, 32] == pytest.approx(0.6)  # the input is not modified


def test_time_going_backwards_clears_the_memory(caplog):
    memory = AttentionMemory()
    memory.observe_frame(5.0)
    memory.attend(YAW, PITCH)
    memory.observe_frame(5.1)
    assert len(memory) == 1
    memory.observe_frame(1.0)
    assert len(memory) == 0 and memory.frame == 1
    assert "backwards" in caplog.text


def test_attend_before_any_frame_is_an_error():
    with pytest.raises(RuntimeError, match="observe_frame"):
        AttentionMemory().attend(0.0, 0.0)


@pytest.mark.parametrize("kwargs, match", [
    ({"habituation_rate": -0.1}, "habituation_rate"),
    ({"habituation_frames": 0}, "habituation_frames"),
    ({"ior_frames": 2.5}, "ior_frames"),
    ({"habituation_time_s": 0.0}, "habituation_time_s"),
    ({"patch_radius_deg": 120.0}, "patch_radius_deg"),
])
def test_bad_config_names_the_parameter(kwargs, match):
    with pytest.raises(ValueError, match=match):
        MemoryConfig(**kwargs)


def test_direction_angles_round_trip():
    for yaw_deg, pitch_deg in ((0, 0), (170, -30), (-95, 45), (10, -5)):
        yaw, pitch = angles_from_direction(direction_from_angles(math.radians(yaw_deg), math.radians(pitch_deg)))
        assert (math.degrees(yaw), math.degrees(pitch)) == pytest.approx((yaw_deg, pitch_deg), abs=1e-9)


def test_map_pixel_centres_follow_the_pixel_convention():
    x_px, y_px = map_pixel_centres_px(MODEL, (48, 64))
    assert x_px.shape == (48, 64)
    assert x_px[0, 0] == pytest.approx(2.5) and y_px[0, 0] == pytest.approx(2.5)  # 5-px cells
    assert x_px[0, 31:33].mean() == pytest.approx(160.0)  # the optical centre between the middle cells
    rays = map_rays_camera(MODEL, (48, 64))
    assert np.allclose(np.linalg.norm(rays, axis=-1), 1.0)
    assert rays[0, 0, 1] > 0 and rays[0, 0, 2] > 0  # top-left: to the left (+y) and up (+z)
