"""Minimum-jerk primitives: the quintic, the duration law, the speed cap, sampling, the base turn."""

import math

import numpy as np
import pytest
from hypothesis import given, seed, settings
from hypothesis import strategies as st

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, ConfigError, load_config
from overt_attention.motion import (
    BaseTurnPlan,
    MinJerkTrajectory,
    MotionConfig,
    evaluate_quintic,
    plan_head_move,
    quintic_coefficients,
    sample_head_trajectory,
    shift_duration_s,
    speed_caps_rad_s,
)
from overt_attention.control.safety import PEPPER_HEAD_LIMITS, SafetyEnvelope
from overt_attention.types import BaseRotation, HeadPose, JointStateSample

DEG = math.pi / 180.0
finite = st.floats(-3.0, 3.0, allow_nan=False)


# -- the quintic -------------------------------------------------------------------------------
@seed(1)
@settings(max_examples=60, deadline=None, derandomize=True)
@given(p0=finite, v0=finite, a0=finite, p1=finite, v1=finite, a1=finite, duration=st.floats(0.05, 5.0))
def test_quintic_meets_both_boundary_states(p0, v0, a0, p1, v1, a1, duration):
    c = quintic_coefficients(p0, v0, a0, p1, v1, a1, duration)
    q, qd, qdd = evaluate_quintic(c, duration, np.array([0.0, 1.0]))
    np.testing.assert_allclose(q[:, 0], [p0, p1], atol=1e-9)
    np.testing.assert_allclose(qd[:, 0], [v0, v1], atol=1e-9)
    np.testing.assert_allclose(qdd[:, 0], [a0, a1], atol=1e-8)


def test_rest_to_rest_is_the_classic_min_jerk_profile():
    trajectory = MinJerkTrajectory.plan(0.0, 0.0, 0.0, 1.0, 1.0)
    tau = np.linspace(0.0, 1.0, 11)
    q, _, _ = trajectory.at(tau)
    np.testing.assert_allclose(q, 10 * tau**3 - 15 * tau**4 + 6 * tau**5, atol=1e-12)
    # The original node's table (original-node.md §3.3): position fractions at t = 0.1 ... 0.5.
    np.testing.assert_allclose(q[1:6], [0.00856, 0.05792, 0.16308, 0.31744, 0.5], atol=1e-5)
    assert trajectory.peak_speed() == pytest.approx(1.875, abs=1e-9)


@seed(2)
@settings(max_examples=80, deadline=None, derandomize=True)
@given(
    start=st.tuples(st.floats(-0.7, 0.44), st.floats(-2.0, 2.0)),
    goal=st.tuples(st.floats(-0.7, 0.44), st.floats(-2.0, 2.0)),
    duration=st.floats(0.1, 3.0),
)
def test_moves_from_rest_end_at_rest_on_the_goal(start, goal, duration):
    trajectory = MinJerkTrajectory.plan(np.array(start), np.zeros(2), np.zeros(2), np.array(goal), duration, start_s=5.0)
    q, qd, qdd = trajectory.at(5.0 + duration)
    np.testing.assert_allclose(q, goal, atol=1e-9)
    np.testing.assert_allclose(qd, 0.0, atol=1e-9)
    np.testing.assert_allclose(qdd, 0.0, atol=1e-8)
    q_start, qd_start, _ = trajectory.at(5.0)
    np.testing.assert_allclose(q_start, start, atol=1e-12)
    np.testing.assert_allclose(qd_start, 0.0, atol=1e-12)
    # Clamped after the end and before the start.
    after, after_vel, _ = trajectory.at(5.0 + duration + 10.0)
    np.testing.assert_allclose(after, goal, atol=1e-9)
    np.testing.assert_allclose(after_vel, 0.0, atol=1e-12)
    np.testing.assert_allclose(trajectory.at(0.0)[0], start, atol=1e-12)


def test_at_accepts_scalars_and_arrays():
    vector = MinJerkTrajectory.plan([0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.2, 1.0], 0.5)
    q, qd, qdd = vector.at(0.25)
    assert q.shape == (2,) and qd.shape == (2,) and qdd.shape == (2,)
    q, _, _ = vector.at(np.linspace(0, 0.5, 7))
    assert q.shape == (7, 2)
    scalar = MinJerkTrajectory.plan(0.0, 0.0, 0.0, 1.0, 0.5)
    assert isinstance(scalar.at(0.25)[0], float)
    assert scalar.at(np.array([0.0, 0.25, 0.5]))[0].shape == (3,)


def test_exact_peak_speed_from_a_moving_start():
    trajectory = MinJerkTrajectory.plan(0.0, 2.0, -5.0, 0.3, 0.6)
    t = np.linspace(0.0, 0.6, 20001)
    _, qd, _ = trajectory.at(t)
    assert trajectory.peak_speed() == pytest.approx(float(np.max(np.abs(qd))), rel=1e-6)


def test_plan_rejects_bad_input():
    with pytest.raises(ValueError, match="duration_s"):
        MinJerkTrajectory.plan(0.0, 0.0, 0.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="finite"):
        MinJerkTrajectory.plan(float("nan"), 0.0, 0.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="shape"):
        MinJerkTrajectory.plan([0.0, 0.0], [0.0], [0.0, 0.0], [1.0, 1.0], 1.0)


# -- the duration law and the cap --------------------------------------------------------------
@pytest.mark.parametrize("amplitude_deg, expected_s", [(0.0, 0.35), (10.0, 0.40), (40.0, 0.55), (60.0, 0.65)])
def test_amplitude_law_defaults(amplitude_deg, expected_s):
    duration = shift_duration_s([0.0, 0.0], [0.0, amplitude_deg * DEG], config=MotionConfig())
    assert duration == pytest.approx(expected_s, abs=1e-12)


def test_at_90_degrees_the_default_cap_binds():
    # The law gives 0.80 s, i.e. a peak of 1.875 * 90 / 0.8 = 211 deg/s > 0.5 * 420.5 deg/s.
    duration = shift_duration_s([0.0, 0.0], [0.0, 90.0 * DEG], config=MotionConfig())
    assert duration == pytest.approx(1.875 * 90.0 * DEG / (0.5 * PEPPER_HEAD_LIMITS.yaw_vel_max_rad_s), rel=1e-12)
    assert duration > 0.80


def test_amplitude_law_uses_the_larger_joint_and_its_constants():
    config = MotionConfig(base_duration_s=0.5, duration_per_deg_s=0.01)
    duration = shift_duration_s([0.0, 0.0], [20.0 * DEG, -5.0 * DEG], config=config)
    assert duration == pytest.approx(0.5 + 0.01 * 20.0, abs=1e-12)


def test_speed_cap_lengthens_fast_moves():
    config = MotionConfig(base_duration_s=0.05, duration_per_deg_s=0.0, speed_fraction=0.5)
    cap = speed_caps_rad_s(config, PEPPER_HEAD_LIMITS)
    amplitude = 100.0 * DEG
    duration = shift_duration_s([0.0, 0.0], [0.0, amplitude], config=config)
    assert duration == pytest.approx(1.875 * amplitude / cap[1], rel=1e-12)
    trajectory = MinJerkTrajectory.plan([0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, amplitude], duration)
    assert trajectory.peak_speed()[1] == pytest.approx(cap[1], rel=1e-9)


def test_speed_cap_from_a_moving_start_is_computed_numerically():
    config = MotionConfig(base_duration_s=0.05, duration_per_deg_s=0.0, speed_fraction=0.2)
    cap = speed_caps_rad_s(config, PEPPER_HEAD_LIMITS)
    start_vel = np.array([0.0, -0.8 * cap[1]])  # moving away from the goal
    duration = shift_duration_s([0.0, 0.0], [0.0, 1.0], config=config, start_vel=start_vel, start_acc=np.zeros(2))
    trajectory = MinJerkTrajectory.plan([0.0, 0.0], start_vel, [0.0, 0.0], [0.0, 1.0], duration)
    assert np.all(trajectory.peak_speed() <= cap * (1 + 1e-9))
    # and the rest-start bound alone would have been too short for this start
    rest = shift_duration_s([0.0, 0.0], [0.0, 1.0], config=config)
    assert duration > rest


# -- sampling ----------------------------------------------------------------------------------
def test_sampling_density_and_state_at_the_ends():
    config = MotionConfig()
    trajectory = MinJerkTrajectory.plan([-0.2, 0.0], [0, 0], [0, 0], [-0.1, 0.5], 0.6, start_s=10.0)
    head = sample_head_trajectory(trajectory, start_s=10.0, rate_hz=config.sample_rate_hz)
    times = np.array([p.time_from_start_s for p in head.points])
    assert head.start_s == 10.0
    assert np.max(np.diff(times)) <= 1.0 / 50.0 + 1e-12
    assert times[-1] == pytest.approx(0.6)
    first, last = head.points[0], head.points[-1]
    assert (first.pitch_rad, first.yaw_rad) == pytest.approx((-0.2, 0.0))
    assert (last.pitch_rad, last.yaw_rad, last.yaw_vel_rad_s, last.yaw_acc_rad_s2) == pytest.approx((-0.1, 0.5, 0.0, 0.0))
    middle = head.points[len(head.points) // 2]
    assert middle.yaw_vel_rad_s > 0.5 and middle.yaw_acc_rad_s2 != 0.0  # the points carry derivatives


def test_plan_head_move_is_safe_and_matches_the_amplitude_law():
    joints = JointStateSample(0.0, -0.2, 0.0)
    head = plan_head_move(HeadPose(-0.2, 40 * DEG), 3.0, joints)
    assert head.start_s == 3.0
    assert head.duration_s == pytest.approx(0.55)
    assert SafetyEnvelope().violations(head) == []
    blind = plan_head_move(HeadPose(-0.2, 40 * DEG), 3.0, None)
    assert len(blind.points) == 1 and blind.points[0].yaw_vel_rad_s == 0.0


# -- configuration -----------------------------------------------------------------------------
def test_config_errors_name_every_bad_key_with_its_range_and_value():
    """The motion keys' ranges are checked once, at load (the record itself checks nothing again)."""
    with pytest.raises(ConfigError) as error:
        load_config(DEFAULT_CONFIG_PATH, {"gazeDeadZone": "25", "gazeTrajectoryRate": "10", "baseInterface": "wheels",
                                          "oscillationMaxReversals": "1.5"})
    message = str(error.value)
    assert "parameter ~gazeDeadZone: key 'gazeDeadZone': 25 is outside [0, 20] degrees" in message
    assert "parameter ~gazeTrajectoryRate: key 'gazeTrajectoryRate': 10 is outside [20, 1000] Hz" in message
    assert "key 'baseInterface': 'wheels' is not one of: moveto, velocity" in message
    assert "key 'oscillationMaxReversals': '1.5' is not a whole number" in message


def test_config_is_frozen():
    with pytest.raises(Exception):
        MotionConfig().dead_zone_deg = 3.0  # type: ignore[misc]


# -- base turns --------------------------------------------------------------------------------
@pytest.mark.parametrize("profile", ["trapezoid", "smooth"])
@pytest.mark.parametrize("angle_deg", [100.0, -20.0, 180.0, 3.0])
def test_base_turn_respects_the_limits_and_ends_on_the_angle(profile, angle_deg):
    plan = BaseTurnPlan(2.0, angle_deg * DEG, profile=profile)
    t = np.linspace(1.5, plan.end_s + 0.5, 4001)
    heading, rate, acc = plan.heading_at(t)
    assert np.max(np.abs(rate)) <= 1.0 + 1e-9
    assert np.max(np.abs(acc)) <= 0.75 + 1e-9
    assert heading[-1] == pytest.approx(angle_deg * DEG, abs=1e-12)
    assert heading[0] == 0.0 and rate[-1] == 0.0
    # rate is the derivative of heading
    np.testing.assert_allclose(np.gradient(heading, t), rate, atol=2e-3)
    assert np.all(np.diff(heading) * np.sign(angle_deg) >= -1e-12)


def test_trapezoid_duration_for_100_degrees():
    plan = BaseTurnPlan(0.0, 100 * DEG)
    # 1.333 s ramp up and down, 0.412 s at 1 rad/s
    assert plan.duration_s == pytest.approx(2 * 1.0 / 0.75 + (100 * DEG - 1.0 / 0.75) / 1.0, rel=1e-12)


def test_base_turn_commands_for_both_interfaces():
    plan = BaseTurnPlan(1.0, -90 * DEG)
    assert plan.displacement_command() == BaseRotation(angle_rad=-90 * DEG)
    stream = plan.velocity_stream(10.0)
    assert stream[-1][1] == BaseRotation(stop=True)
    rates = [cmd.angular_vel_rad_s for _, cmd in stream[:-1]]
    assert all(r is not None and -1.0 - 1e-12 <= r <= 0.0 for r in rates)
    assert min(rates) == pytest.approx(-1.0)
    # consecutive commands differ by at most MaxAccTheta x period
    assert np.max(np.abs(np.diff(rates))) <= 0.75 * 0.1 + 1e-9
    assert plan.velocity_command(plan.end_s + 0.1) == BaseRotation(stop=True)


def test_base_turn_rejects_bad_limits():
    with pytest.raises(ValueError, match="max_vel_rad_s"):
        BaseTurnPlan(0.0, 1.0, max_vel_rad_s=0.0)
    with pytest.raises(ValueError, match="profile"):
        BaseTurnPlan(0.0, 1.0, profile="jerky")
