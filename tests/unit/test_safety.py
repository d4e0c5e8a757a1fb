"""The safety envelope: property-based over random commands, plus the documented breakpoints."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from overt_attention.control.safety import PEPPER_HEAD_LIMITS, SafetyEnvelope
from overt_attention.types import BaseRotation, HeadPose, HeadTrajectory, TrajectoryPoint

angles = st.floats(-20.0, 20.0, allow_nan=False)
wild = st.one_of(angles, st.sampled_from([math.nan, math.inf, -math.inf]))


@pytest.mark.parametrize(
    "yaw_deg, low_deg, high_deg",
    [(0, -40.5, 25.5), (33.33, -40.5, 25.5), (61.6, -35.2, 20.9), (91.4, -35.1, 13.5), (119.5, -35.0, 13.5),
     (-61.6, -35.2, 20.9)],
)
def test_documented_breakpoints(yaw_deg, low_deg, high_deg):
    low, high = PEPPER_HEAD_LIMITS.pitch_range_at_yaw(math.radians(yaw_deg))
    # the joint range (-0.7068 rad = -40.497 deg) trims the documented -40.5 deg by 0.003 deg
    assert math.degrees(low) == pytest.approx(low_deg, abs=0.005)
    assert math.degrees(high) == pytest.approx(high_deg, abs=0.005)


def test_pitch_range_is_interpolated_between_breakpoints():
    low, high = PEPPER_HEAD_LIMITS.pitch_range_at_yaw(math.radians((61.6 + 91.4) / 2))
    assert math.degrees(high) == pytest.approx((20.9 + 13.5) / 2)
    assert math.degrees(low) == pytest.approx((-35.2 - 35.1) / 2)


@settings(max_examples=500, deadline=None)
@given(pitch=angles, yaw=angles)
def test_clamp_always_lands_inside_and_keeps_inside_points(pitch, yaw):
    clamped = PEPPER_HEAD_LIMITS.clamp(HeadPose(pitch, yaw))
    assert PEPPER_HEAD_LIMITS.contains(clamped)
    if PEPPER_HEAD_LIMITS.contains(HeadPose(pitch, yaw)):
        assert clamped == HeadPose(pitch, yaw)


point = st.builds(
    TrajectoryPoint,
    time_from_start_s=st.floats(0.0, 3.0),
    pitch_rad=angles, yaw_rad=angles,
    pitch_vel_rad_s=st.floats(-50, 50), yaw_vel_rad_s=st.floats(-50, 50),
    pitch_acc_rad_s2=st.floats(-500, 500), yaw_acc_rad_s2=st.floats(-500, 500),
)


@settings(max_examples=400, deadline=None)
@given(points=st.lists(point, min_size=1, max_size=30), fraction=st.floats(0.05, 1.0))
def test_every_enforced_trajectory_is_inside_the_envelope(points, fraction):
    envelope = SafetyEnvelope(velocity_fraction=fraction)
    points = sorted(points, key=lambda p: p.time_from_start_s)
    safe = envelope.enforce_head(HeadTrajectory(0.0, tuple(points)))
    assert safe is not None
    assert envelope.violations(safe) == []
    assert len(safe.points) == len(points)


@settings(max_examples=200, deadline=None)
@given(pitch=wild, yaw=wild)
def test_non_finite_goals_are_rejected_whole(pitch, yaw):
    trajectory = HeadTrajectory(0.0, (TrajectoryPoint(0.0, 0.0, 0.0), TrajectoryPoint(1.0, pitch, yaw)))
    safe = SafetyEnvelope().enforce_head(trajectory)
    if math.isfinite(pitch) and math.isfinite(yaw):
        assert safe is not None and SafetyEnvelope().violations(safe) == []
    else:
        assert safe is None


def test_too_fast_trajectory_is_stretched_in_time():
    envelope = SafetyEnvelope()
    fast = HeadTrajectory(0.0, (TrajectoryPoint(0.0, 0.0, -1.5), TrajectoryPoint(0.1, 0.0, 1.5)))
    safe = envelope.enforce_head(fast)
    assert safe.points[1].time_from_start_s == pytest.approx(3.0 / PEPPER_HEAD_LIMITS.yaw_vel_max_rad_s)
    assert envelope.violations(fast) != []
    assert envelope.violations(safe) == []


def test_empty_trajectory_is_not_sent():
    assert SafetyEnvelope().enforce_head(HeadTrajectory(0.0, ())) is None


@settings(max_examples=300, deadline=None)
@given(angle=wild, velocity=wild)
def test_base_commands_are_bounded(angle, velocity):
    envelope = SafetyEnvelope()
    by_angle = envelope.enforce_base(BaseRotation(angle_rad=angle))
    by_velocity = envelope.enforce_base(BaseRotation(angular_vel_rad_s=velocity))
    for command in (by_angle, by_velocity):
        if command.stop:
            continue
        if command.angle_rad is not None:
            assert abs(command.angle_rad) <= math.pi
        else:
            assert abs(command.angular_vel_rad_s) <= 1.0
    assert by_angle.stop == (not math.isfinite(angle))
    assert by_velocity.stop == (not math.isfinite(velocity))


def test_malformed_base_command_becomes_a_stop():
    assert SafetyEnvelope().enforce_base(BaseRotation(angle_rad=1.0, angular_vel_rad_s=1.0)).stop
    assert SafetyEnvelope().enforce_base(BaseRotation()).stop


def test_velocity_fraction_is_validated():
    with pytest.raises(ValueError, match="velocity_fraction"):
        SafetyEnvelope(velocity_fraction=0.0)


def test_clamp_arrays_gives_the_same_floats_as_clamp_pose_by_pose():
    import numpy as np

    from overt_attention.control.safety import PEPPER_HEAD_LIMITS

    rng = np.random.default_rng(7)
    pitch = np.concatenate([rng.uniform(-1.5, 1.5, 5000), [0.0, -0.7068, 0.4451]])
    yaw = np.concatenate([rng.uniform(-3.0, 3.0, 5000), [0.0, 2.0857, -0.5817]])
    clamped_pitch, clamped_yaw = PEPPER_HEAD_LIMITS.clamp_arrays(pitch, yaw)
    for p, y, cp, cy in zip(pitch, yaw, clamped_pitch, clamped_yaw):
        one = PEPPER_HEAD_LIMITS.clamp(HeadPose(float(p), float(y)))
        assert (one.pitch_rad, one.yaw_rad) == (float(cp), float(cy))
