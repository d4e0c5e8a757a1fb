"""The controller and the disabled and location modes, tick by tick with a fake clock."""

import math

import numpy as np
import pytest

from overt_attention.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.controller import MODE_TABLE, AttentionController, min_jerk_move, validate_mode_table
from overt_attention.geometry import CAMERAS, axis_miss_angle_rad, world_to_base
from overt_attention.modes.base import CENTRE_POSE
from overt_attention.modes.location import base_turn_duration_s, base_turn_velocity_rad_s
from overt_attention.types import (
    HeadPose,
    JointStateSample,
    ModeName,
    ModeStatus,
    Percepts,
    RobotPose,
)

CONFIG = load_config(DEFAULT_CONFIG_PATH)
JOINTS = JointStateSample(0.0, 0.1, 0.3)
ORIGIN = RobotPose(0.0, 0.0, 0.0, 0.0)


def make(**overrides):
    config = load_config(DEFAULT_CONFIG_PATH, {k: str(v) for k, v in overrides.items()}) if overrides else CONFIG
    return AttentionController(config)


def test_starts_disabled_and_centres_once():
    controller = make()
    percepts = Percepts(joints=JOINTS)
    first = controller.step(percepts, 0.0)            # expect: centring goal + base stop
    assert first.status is ModeStatus.IDLE
    assert first.head.final.pitch_rad == pytest.approx(CENTRE_POSE.pitch_rad)
    assert first.head.final.yaw_rad == pytest.approx(CENTRE_POSE.yaw_rad)
    assert first.base.stop
    for tick in range(1, 50):                         # expect: nothing more, ever
        later = controller.step(percepts, tick * 0.02)
        assert later.head is None and later.base is None and not later.cancel_head
    assert controller.idle


def test_disabled_again_recentres():
    controller = make()
    controller.step(Percepts(joints=JOINTS), 0.0)
    assert controller.set_mode("disabled").success
    assert controller.status is ModeStatus.IDLE
    assert controller.step(Percepts(joints=JOINTS), 1.0).head is not None


def test_min_jerk_move_from_rest_to_rest():
    trajectory = min_jerk_move(HeadPose(-0.2, 0.8), 5.0, JOINTS, duration_s=1.0)
    first, last = trajectory.points[0], trajectory.points[-1]
    assert trajectory.start_s == 5.0 and trajectory.duration_s == pytest.approx(1.0)
    assert (first.pitch_rad, first.yaw_rad) == pytest.approx((0.1, 0.3))
    assert (last.pitch_rad, last.yaw_rad) == pytest.approx((-0.2, 0.8), abs=1e-12)
    for p in (first, last):
        assert p.yaw_vel_rad_s == pytest.approx(0.0) and p.yaw_acc_rad_s2 == pytest.approx(0.0)
    peak = max(abs(p.yaw_vel_rad_s) for p in trajectory.points)
    assert peak == pytest.approx(1.875 * 0.5, rel=1e-3)  # 1.875 * delta / T
    assert len(trajectory.points) >= 20  # at least 20 points per second


def test_unknown_state_is_refused_and_mode_unchanged():
    controller = make()
    controller.step(Percepts(joints=JOINTS), 0.0)
    result = controller.set_mode("scan")
    assert not result.success
    assert result.message == "unknown mode 'scan'; expected one of: disabled, location"
    assert controller.mode is ModeName.DISABLED


@pytest.mark.parametrize("bad", [(math.nan, 0, 0), (0, math.inf, 0), (0, 0, -math.inf)])
def test_non_finite_location_is_refused(bad):
    controller = make()
    assert not controller.set_mode("location", bad).success
    assert controller.mode is ModeName.DISABLED


def test_mode_table_is_validated():
    validate_mode_table(MODE_TABLE)
    with pytest.raises(ValueError, match="maps to DisabledMode"):
        validate_mode_table({ModeName.LOCATION: MODE_TABLE[ModeName.DISABLED], ModeName.DISABLED: MODE_TABLE[ModeName.DISABLED]})
    with pytest.raises(ValueError, match="needs 'disabled'"):
        validate_mode_table({ModeName.LOCATION: MODE_TABLE[ModeName.LOCATION]})


def run_location(controller, target, pose=ORIGIN, joints=JOINTS):
    assert controller.set_mode("location", target).success
    decision = controller.step(Percepts(joints=joints, pose=pose), 1.0)
    return decision


@pytest.mark.parametrize(
    "target, pose",
    [((3, 0, 1.2), ORIGIN), ((3, 3, 1), ORIGIN), ((1, 1, 0.9), RobotPose(0, 0, 0, math.pi / 2)),
     ((2.0, 7.8, 0.82), RobotPose(0, 2.0, 6.6, math.pi / 2)), ((4, -1, 1.8), RobotPose(0, 1.0, -2.0, math.radians(20)))],
)
def test_location_in_reach_aims_the_camera_axis_at_the_point(target, pose):
    controller = make()
    decision = run_location(controller, target, pose)
    assert decision.base is None and decision.status is ModeStatus.DEFAULT
    final = decision.head.final
    point = world_to_base(np.array(target, dtype=float), pose)
    assert math.degrees(axis_miss_angle_rad(final, CAMERAS["FrontCamera"], point)) < 0.5
    # executed once per request: the next ticks send nothing
    for tick in range(10):
        later = controller.step(Percepts(joints=JOINTS, pose=pose), 1.1 + tick * 0.02)
        assert later.head is None and later.base is None
    assert controller.idle


def test_location_waits_for_the_pose_and_says_so():
    controller = make()
    assert controller.set_mode("location", (3, 3, 1)).success
    decision = controller.step(Percepts(joints=JOINTS), 1.0)
    assert decision.head is None and decision.cancel_head  # entering pre-empts the old goal
    assert controller.active_mode.waiting_for == ("RobotPose",)
    assert controller.step(Percepts(joints=JOINTS, pose=ORIGIN), 1.1).head is not None
    assert controller.active_mode.waiting_for == ()


def test_pitch_beyond_range_saturates_instead_of_zeroing():
    controller = make()
    decision = run_location(controller, (0.6, 0.0, 0.0))  # the floor right in front: too low
    low, high = controller.envelope.head.pitch_range_at_yaw(0.0)
    assert decision.head.final.pitch_rad == pytest.approx(high)
    assert decision.head.final.yaw_rad == pytest.approx(0.0)


@pytest.mark.parametrize("interface", ["moveto", "velocity"])
@pytest.mark.parametrize("target", [(-2, 1, 1), (-2, -1, 1), (0.5, 3, 1.0)])
def test_location_behind_or_beyond_threshold_turns_the_base_then_aims(target, interface):
    controller = make(baseInterface=interface)
    first = run_location(controller, target)
    expected_turn = math.atan2(target[1], target[0] + 0.038)
    assert first.head is None
    if interface == "moveto":
        assert first.base.angle_rad == pytest.approx(expected_turn, abs=1e-3)
    # simulate the base turning at the commanded velocities (or instantly for moveto)
    heading, now, dt = 0.0, 1.0, 0.02
    decision = first
    while decision.head is None:
        now += dt
        if interface == "velocity":
            if decision.base is not None and not decision.base.stop:
                assert abs(decision.base.angular_vel_rad_s) <= 1.0 + 1e-9
                heading += decision.base.angular_vel_rad_s * dt
        else:
            heading = expected_turn
        decision = controller.step(Percepts(joints=JOINTS, pose=RobotPose(now, 0.0, 0.0, heading)), now)
        assert now < 10.0, "the turn never finished"
    if interface == "velocity":
        assert decision.base.stop
    assert abs(math.degrees(heading - expected_turn)) < 3.0
    pose = RobotPose(now, 0.0, 0.0, heading)
    point = world_to_base(np.array(target, dtype=float), pose)
    final = decision.head.final
    assert abs(final.yaw_rad) < math.radians(50)
    assert math.degrees(axis_miss_angle_rad(final, CAMERAS["FrontCamera"], point)) < 0.5


@pytest.mark.parametrize("angle", [0.3, 1.0, 1.57, 3.0, -2.0])
def test_base_turn_profile_integrates_to_the_angle_within_limits(angle):
    duration = base_turn_duration_s(angle, 1.0, 0.75)
    times = np.arange(0.0, duration + 0.001, 0.001)
    speeds = np.array([base_turn_velocity_rad_s(angle, t, 1.0, 0.75) for t in times])
    assert np.trapezoid(speeds, times) == pytest.approx(angle, abs=2e-3)
    assert np.abs(speeds).max() <= 1.0 + 1e-12
    assert np.abs(np.diff(speeds) / 0.001).max() <= 0.75 + 1e-6


def test_time_going_backwards_restarts_the_mode():
    controller = make()
    run_location(controller, (3, 3, 1))
    assert controller.step(Percepts(joints=JOINTS, pose=ORIGIN), 2.0).head is None
    again = controller.step(Percepts(joints=JOINTS, pose=ORIGIN), 0.5)
    assert again.head is not None  # the location is executed again after the clock jumped back
