"""Pose history: capture-time interpolation of head joints and base headings."""

import math

import numpy as np
import pytest
from hypothesis import given, seed, settings
from hypothesis import strategies as st

from overt_attention.perception.pose_history import PoseHistory, PoseHistoryConfig
from overt_attention.types import JointStateSample, RobotPose

DEG = math.pi / 180.0


def _head_history(stamps, yaws, pitch=-0.2):
    history = PoseHistory()
    for t, yaw in zip(stamps, yaws):
        history.add_joints(JointStateSample(float(t), pitch, float(yaw)))
    return history


def test_head_is_interpolated_linearly_between_samples():
    history = _head_history([0.0, 0.02, 0.04], [0.0, 0.1, 0.3])
    found = history.head_at(0.03)
    assert not found.clamped
    assert found.pose.yaw_rad == pytest.approx(0.2)
    assert found.pose.pitch_rad == pytest.approx(-0.2)
    assert history.head_at(0.02).pose.yaw_rad == pytest.approx(0.1)


@seed(21)
@settings(max_examples=60, deadline=None, derandomize=True)
@given(amplitude=st.floats(0.1, 1.5), frequency_hz=st.floats(0.1, 2.0), query=st.floats(0.5, 2.5))
def test_interpolating_a_smooth_motion_at_50_hz_is_accurate(amplitude, frequency_hz, query):
    # A synthetic head motion sampled like /joint_states (50 Hz, with jitter).
    rng = np.random.default_rng(5)
    stamps = np.cumsum(rng.uniform(0.015, 0.025, 160))
    truth = lambda t: amplitude * np.sin(2 * math.pi * frequency_hz * t)  # noqa: E731
    history = _head_history(stamps, truth(stamps))
    found = history.head_at(query)
    assert found is not None and not found.clamped
    # linear interpolation error ≤ h²/8 · max|q''| with h ≤ 25 ms
    bound = 0.025**2 / 8 * amplitude * (2 * math.pi * frequency_hz) ** 2
    assert abs(found.pose.yaw_rad - truth(query)) <= bound + 1e-12


def test_outside_the_window_clamped_with_a_flag_or_none():
    history = PoseHistory(PoseHistoryConfig(clamp_s=0.1))
    for k in range(11):
        history.add_joints(JointStateSample(1.0 + 0.1 * k, 0.0, 0.1 * k))
    newer = history.head_at(2.05)
    assert newer.clamped and newer.pose.yaw_rad == pytest.approx(1.0)
    older = history.head_at(0.95)
    assert older.clamped and older.pose.yaw_rad == pytest.approx(0.0)
    assert history.head_at(2.2) is None
    assert history.head_at(0.8) is None
    assert PoseHistory().head_at(0.0) is None  # empty


def test_history_is_bounded_but_keeps_the_window():
    history = PoseHistory(PoseHistoryConfig(window_s=2.0, max_samples=500))
    for k in range(2000):  # 40 s at 50 Hz
        history.add_joints(JointStateSample(0.02 * k, 0.0, 0.0))
    oldest, newest = history.head_span_s
    assert newest == pytest.approx(0.02 * 1999)
    assert newest - oldest >= 2.0  # at least the window
    assert newest - oldest <= 2.0 + 0.02 + 1e-9  # and not much more
    assert len(history) <= 500
    tight = PoseHistory(PoseHistoryConfig(window_s=2.0, max_samples=50))
    for k in range(200):
        tight.add_joints(JointStateSample(0.02 * k, 0.0, 0.0))
    assert len(tight) == 50


def test_time_going_backwards_resets_both_histories():
    history = PoseHistory()
    for k in range(10):
        history.add_joints(JointStateSample(5.0 + 0.1 * k, 0.0, 0.5))
        history.add_pose(RobotPose(5.0 + 0.1 * k, 0.0, 0.0, 1.0))
    history.add_joints(JointStateSample(0.5, 0.0, -0.3))  # a simulator restart
    assert history.head_span_s == (0.5, 0.5)
    assert history.base_span_s is None
    assert history.head_at(5.5) is None
    assert history.head_at(0.5).pose.yaw_rad == pytest.approx(-0.3)


def test_repeated_stamp_keeps_the_newer_reading():
    history = _head_history([0.0, 0.1, 0.1], [0.0, 0.2, 0.4])
    assert history.head_at(0.1).pose.yaw_rad == pytest.approx(0.4)
    assert history.head_at(0.05).pose.yaw_rad == pytest.approx(0.2)


@pytest.mark.parametrize(
    "theta0_deg, theta1_deg, expected_deg",
    [
        (170.0, -170.0, 180.0),  # across ±180: the short way round, not through 0
        (-170.0, 170.0, 180.0),
        (10.0, 30.0, 20.0),
        (350.0, 10.0, 0.0),  # the wire's [0, 360) convention
        (-90.0, 90.0, 0.0),  # exactly opposite: the difference wraps to +180, so counter-clockwise
    ],
)
def test_heading_is_interpolated_along_the_short_arc(theta0_deg, theta1_deg, expected_deg):
    history = PoseHistory()
    history.add_pose(RobotPose(0.0, 0.0, 0.0, theta0_deg * DEG))
    history.add_pose(RobotPose(1.0, 0.0, 0.0, theta1_deg * DEG))
    found = history.heading_at(0.5)
    error = math.remainder(found.theta_rad - expected_deg * DEG, 2 * math.pi)
    assert abs(error) < 1e-9
    assert -math.pi < found.theta_rad <= math.pi


def test_gaze_yaw_combines_heading_and_head():
    history = PoseHistory()
    for k in range(5):
        history.add_joints(JointStateSample(0.1 * k, 0.0, -0.1 * k))
        history.add_pose(RobotPose(0.1 * k, 0.0, 0.0, 0.1 * k))  # counter-rotation: gaze still
    gaze, clamped = history.gaze_yaw_at(0.25)
    assert gaze == pytest.approx(0.0, abs=1e-12) and not clamped


def test_capture_time_lookup_removes_the_delay_error():
    # The head turns at 100 deg/s; a percept captured at t = 1.0 arrives at 1.2 s.
    stamps = np.arange(0.0, 1.21, 0.02)
    history = _head_history(stamps, 100 * DEG * stamps)
    at_capture = history.head_at(1.0).pose.yaw_rad
    at_arrival = history.head_at(1.2).pose.yaw_rad
    assert at_capture == pytest.approx(100 * DEG, abs=1e-9)
    assert math.degrees(at_arrival - at_capture) == pytest.approx(20.0, abs=1e-6)  # the error avoided


def test_config_validation_names_the_field():
    with pytest.raises(ValueError, match=r"`window_s` must be in \[2, 600\] seconds; got 1.0"):
        PoseHistoryConfig(window_s=1.0)
    with pytest.raises(ValueError, match="`max_samples`"):
        PoseHistoryConfig(max_samples=1)
