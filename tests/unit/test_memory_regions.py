"""Attention memory over regions: a remembered proto-object is inhibited as a whole, in world directions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from overt_attention.perception.geometry import CameraModel
from overt_attention.attention.memory import (
    AttentionMemory,
    MemoryConfig,
    direction_from_angles,
    map_rays_camera,
    map_rays_world,
)
from overt_attention.types import HeadPose

MODEL = CameraModel.from_fov(320, 240, 56.3, 43.7)
MAP = (48, 64)


def region_rays(yaw_deg, pitch_deg, half_width_deg, half_height_deg, step_deg=0.5):
    return np.array([direction_from_angles(math.radians(y), math.radians(p))
                     for y in np.arange(yaw_deg - half_width_deg, yaw_deg + half_width_deg + 1e-9, step_deg)
                     for p in np.arange(pitch_deg - half_height_deg, pitch_deg + half_height_deg + 1e-9, step_deg)])


def test_a_region_is_inhibited_over_its_extent_not_a_disc():
    memory = AttentionMemory(MemoryConfig(patch_radius_deg=5.0, habituation_time_s=None, ior_time_s=None))
    memory.observe_frame(0.0)
    centre = direction_from_angles(math.radians(10.0), math.radians(-5.0))
    memory.attend_region(region_rays(10.0, -5.0, 9.0, 2.0), centre, tolerance_deg=1.0, label="bar")
    memory.observe_frame(0.1)
    # 8 deg along the bar (beyond a 5 deg disc) is penalised; 4 deg across it is not.
    assert memory.state_of(math.radians(18.0), math.radians(-5.0))[0] > 0.0
    assert memory.state_of(math.radians(10.0), math.radians(-9.5))[0] == 0.0
    assert memory.contains(math.radians(1.5), math.radians(-5.0))
    assert not memory.contains(math.radians(-1.0), math.radians(-5.0))


def test_region_stays_in_the_world_through_a_base_turn():
    memory = AttentionMemory(MemoryConfig(habituation_time_s=None, ior_time_s=None, patch_radius_deg=5.0))
    memory.observe_frame(0.0)
    centre = direction_from_angles(0.0, math.radians(-5.0))
    memory.attend_region(region_rays(0.0, -5.0, 6.0, 2.0), centre, tolerance_deg=1.0)
    memory.observe_frame(0.1)
    cam = map_rays_camera(MODEL, MAP)
    before, _ = memory.render(map_rays_world(cam, HeadPose(pitch_rad=math.radians(-5.0), yaw_rad=0.0), 0.0))
    turned, _ = memory.render(map_rays_world(cam, HeadPose(pitch_rad=math.radians(-5.0), yaw_rad=-math.pi / 2),
                                             math.pi / 2))
    assert before.max() > 0 and np.array_equal(before > 0, turned > 0)


def test_extend_region_adds_directions_and_forget_oldest_drops_the_first():
    memory = AttentionMemory(MemoryConfig(habituation_time_s=None, ior_time_s=None, patch_radius_deg=5.0))
    memory.observe_frame(0.0)
    k = memory.attend_region(region_rays(0.0, 0.0, 2.0, 2.0), direction_from_angles(0.0, 0.0), tolerance_deg=1.0)
    assert not memory.contains(math.radians(6.0), 0.0)
    assert memory.extend_region(k, region_rays(5.0, 0.0, 2.0, 2.0))
    assert memory.contains(math.radians(6.0), 0.0)
    memory.attend(math.radians(20.0), 0.0)
    assert memory.forget_oldest() and len(memory) == 1
    assert not memory.contains(0.0, 0.0) and memory.contains(math.radians(20.0), 0.0)
    assert not memory.extend_region(k, region_rays(0.0, 0.0, 1.0, 1.0))  # forgotten
    assert memory.forget_oldest() and not memory.forget_oldest()


def test_region_inputs_are_checked():
    memory = AttentionMemory(MemoryConfig(habituation_time_s=None, ior_time_s=None, patch_radius_deg=5.0))
    with pytest.raises(RuntimeError):
        memory.attend_region(region_rays(0, 0, 1, 1), direction_from_angles(0, 0), tolerance_deg=1.0)
    memory.observe_frame(0.0)
    with pytest.raises(ValueError, match="members_world"):
        memory.attend_region(np.zeros((3, 2)), direction_from_angles(0, 0), tolerance_deg=1.0)
    with pytest.raises(ValueError, match="tolerance_deg"):
        memory.attend_region(region_rays(0, 0, 1, 1), direction_from_angles(0, 0), tolerance_deg=0.0)
    with pytest.raises(ValueError, match="zero"):
        memory.attend_region(np.zeros((2, 3)), direction_from_angles(0, 0), tolerance_deg=1.0)


def test_masks_kept_for_read_only_rays_equal_fresh_ones_and_follow_a_region_that_grows():
    # A scanning frame's rays are read-only and reused while the head is still; the memory keeps
    # each entry's mask of them. The maps must be those of writable copies at every step.
    rng = np.random.default_rng(7)
    memory = AttentionMemory(MemoryConfig(patch_radius_deg=5.0, habituation_time_s=2.0, ior_time_s=12.0))
    shared = map_rays_world(map_rays_camera(MODEL, MAP), HeadPose(pitch_rad=-0.1, yaw_rad=0.2), 0.3)
    shared.flags.writeable = False
    saliency = rng.random(MAP).astype(np.float32)
    memory.observe_frame(0.0)
    first = memory.attend_region(region_rays(15.0, 3.0, 4.0, 2.0), direction_from_angles(math.radians(15.0),
                                 math.radians(3.0)), tolerance_deg=1.0, label="a")
    memory.attend(math.radians(5.0), math.radians(8.0), label="disc")
    for step in range(1, 40):
        memory.observe_frame(step * 0.1)
        if step == 10:  # the region grows: its cached masks must not be used again
            assert memory.extend_region(first, region_rays(22.0, 3.0, 3.0, 2.0))
        for shrink in (0.0, 2.5):
            assert np.array_equal(memory.covered(shared, shrink_deg=shrink),
                                  memory.covered(np.array(shared), shrink_deg=shrink))
        assert np.array_equal(memory.suppress(saliency, shared), memory.suppress(saliency, np.array(shared)))
    assert memory.covered(shared).sum() > memory.covered(shared, shrink_deg=2.5).sum() > 0
    penalty, blocked = memory.render(shared)
    assert blocked.any()
    assert penalty.flags.writeable and blocked.flags.writeable  # the caller's maps are its own
