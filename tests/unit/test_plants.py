"""Simulation plants: the head behind a joint trajectory controller, and the base."""

import math

import numpy as np
import pytest
from hypothesis import given, seed, settings
from hypothesis import strategies as st

from overt_attention.motion import MinJerkTrajectory, sample_head_trajectory
from overt_attention.control.safety import PEPPER_HEAD_LIMITS, BaseLimits
from overt_attention.sim.plants import BasePlant, HeadPlant
from overt_attention.types import BaseRotation, HeadPose, HeadTrajectory, RobotPose, TrajectoryPoint

DEG = math.pi / 180.0


def _single_point(start_s, time_s, pitch, yaw):
    return HeadTrajectory(start_s, (TrajectoryPoint(time_s, pitch, yaw),))


# -- head ----------------------------------------------------------------------------------------
def test_single_point_goal_is_a_linear_ramp_from_the_current_position():
    plant = HeadPlant(initial=HeadPose(-0.2, 0.0))
    plant.step(0.0)
    plant.set_trajectory(_single_point(0.0, 0.5, -0.2, 30 * DEG))
    samples = [plant.step(t) for t in (0.1, 0.25, 0.5, 0.8)]
    assert np.degrees([s.yaw_rad for s in samples]) == pytest.approx([6.0, 15.0, 30.0, 30.0], abs=1e-9)
    assert samples[1].yaw_vel_rad_s == pytest.approx(60 * DEG, rel=1e-9)  # a constant 60 deg/s
    assert not plant.is_active(0.8)


def test_points_with_derivatives_reproduce_the_quintic():
    trajectory = MinJerkTrajectory.plan([-0.2, 0.0], [0, 0], [0, 0], [-0.1, 0.6], 0.6, start_s=1.0)
    plant = HeadPlant()
    plant.step(1.0)
    plant.set_trajectory(sample_head_trajectory(trajectory, start_s=1.0, rate_hz=20.0))
    for t in np.linspace(1.0, 1.6, 37):
        sample = plant.step(float(t))
        q, _, _ = trajectory.at(float(t))
        assert (sample.pitch_rad, sample.yaw_rad) == pytest.approx(tuple(q), abs=1e-9)
    assert plant.is_active(1.5) and not plant.is_active(1.61)


def test_new_goal_preempts_from_its_start_time():
    plant = HeadPlant(initial=HeadPose(0.0, 0.0))
    plant.step(0.0)
    plant.set_trajectory(_single_point(0.0, 1.0, 0.0, 1.0))
    plant.set_trajectory(_single_point(0.5, 0.5, 0.0, 0.0))  # pending until t = 0.5
    assert plant.step(0.5).yaw_rad == pytest.approx(0.5)  # the first goal ran until 0.5
    assert plant.step(0.75).yaw_rad == pytest.approx(0.25)  # then the ramp back from 0.5 to 0
    assert plant.step(1.2).yaw_rad == pytest.approx(0.0)


def _late_replan_errors_deg(start_on_arrival: bool):
    """A goal planned at 1.2 s (the running motion's own continuation) that arrives 60 ms later."""
    running = MinJerkTrajectory.plan([-0.2, 0.0], [0, 0], [0, 0], [-0.2, 0.6], 0.6, start_s=1.0)
    plant = HeadPlant(initial=HeadPose(-0.2, 0.0))
    plant.step(1.0)
    plant.set_trajectory(sample_head_trajectory(running, start_s=1.0, rate_hz=50.0))
    plant.step(1.26)
    replan = sample_head_trajectory(running, start_s=1.2, rate_hz=50.0)
    if start_on_arrival:
        replan = HeadTrajectory(1.26, replan.points)
    plant.set_trajectory(replan)
    times = np.linspace(1.27, 1.7, 44)
    return [abs(plant.step(float(t)).yaw_rad - float(running.at(float(t))[0][1])) / DEG for t in times]


def test_a_goal_stamped_before_its_arrival_joins_the_running_motion_without_a_step():
    # Points before the arrival are dropped and the head goes on from where the running goal has
    # it: the late goal's path is the running one to within a hundredth of a degree.
    assert max(_late_replan_errors_deg(start_on_arrival=False)) < 0.01
    # Started on its arrival instead, the same goal replays the 60 ms it missed: the head falls
    # back by that much of its motion (about 6 degrees here, near the peak speed).
    assert max(_late_replan_errors_deg(start_on_arrival=True)) > 5.0


def test_cancel_holds_where_the_head_is():
    plant = HeadPlant(initial=HeadPose(0.0, 0.0))
    plant.step(0.0)
    plant.set_trajectory(_single_point(0.0, 1.0, 0.0, 1.0))
    plant.cancel(0.4)
    assert not plant.is_active(0.4)
    assert plant.step(2.0).yaw_rad == pytest.approx(0.4)


@seed(31)
@settings(max_examples=40, deadline=None, derandomize=True)
@given(
    pitch=st.floats(-1.5, 1.5), yaw=st.floats(-3.0, 3.0), time_s=st.floats(0.01, 1.0), dt=st.floats(0.001, 0.05))
def test_head_obeys_speed_limits_and_the_envelope(pitch, yaw, time_s, dt):
    plant = HeadPlant()
    plant.step(0.0)
    plant.set_trajectory(_single_point(0.0, time_s, pitch, yaw))
    previous = plant.step(0.0)
    t = 0.0
    while t < time_s + 1.5:
        t += dt
        sample = plant.step(t)
        assert PEPPER_HEAD_LIMITS.contains(sample.pose, tolerance_rad=1e-9)
        assert abs(sample.yaw_rad - previous.yaw_rad) <= PEPPER_HEAD_LIMITS.yaw_vel_max_rad_s * dt + 1e-9
        assert abs(sample.pitch_rad - previous.pitch_rad) <= PEPPER_HEAD_LIMITS.pitch_vel_max_rad_s * dt + 1e-9
        previous = sample
    target = PEPPER_HEAD_LIMITS.clamp(HeadPose(pitch, yaw))
    # It ends on the goal, saturated into the envelope (after at most 239 deg at 420 deg/s).
    assert previous.yaw_rad == pytest.approx(target.yaw_rad, abs=1e-6)


def test_head_rejects_an_initial_pose_outside_the_envelope():
    with pytest.raises(ValueError, match="initial"):
        HeadPlant(initial=HeadPose(1.0, 0.0))


# -- base ----------------------------------------------------------------------------------------
def _rates(plant, t_end, dt=0.01, start=0.0):
    times = np.arange(start, t_end, dt)
    headings = []
    for t in times:
        plant.step(float(t))
        headings.append(plant.heading_unwrapped_rad)
    return times, np.array(headings)


@pytest.mark.parametrize("angle_deg", [90.0, -30.0, 5.0])
def test_displacement_is_a_trapezoid_inside_the_limits(angle_deg):
    plant = BasePlant()
    plant.command(BaseRotation(angle_rad=angle_deg * DEG), 0.0)
    times, headings = _rates(plant, 5.0)
    rates = np.diff(headings) / 0.01
    assert np.max(np.abs(rates)) <= 1.0 + 1e-9
    assert np.max(np.abs(np.diff(rates) / 0.01)) <= 0.75 + 1e-6
    assert headings[-1] == pytest.approx(angle_deg * DEG, abs=1e-9)
    if abs(angle_deg) >= 90.0:
        assert np.max(np.abs(rates)) == pytest.approx(1.0, abs=1e-3)  # cruises at MaxVelTheta
    # 90 deg: 1.333 s up, 1.333 s down, 0.237 s cruise -> done by 2.90 s
    if angle_deg == 90.0:
        done = times[1:][np.argmax(np.abs(headings[1:] - angle_deg * DEG) < 1e-6)]
        assert done == pytest.approx(2 * 1.0 / 0.75 + (math.pi / 2 - 1.0 / 0.75), abs=0.02)


def test_velocity_command_ramps_and_the_watchdog_stops_it():
    plant = BasePlant(watchdog_s=0.5)
    plant.command(BaseRotation(angular_vel_rad_s=2.0), 0.0)  # more than MaxVelTheta
    plant.step(0.5)
    assert plant.angular_vel_rad_s == pytest.approx(0.375)  # 0.75 rad/s² for 0.5 s
    for k in range(1, 15):  # keep commanding at 10 Hz until 1.9 s
        plant.command(BaseRotation(angular_vel_rad_s=2.0), 0.5 + 0.1 * k)
    assert plant.angular_vel_rad_s == pytest.approx(1.0)  # clamped to MaxVelTheta
    plant.step(2.3)
    assert plant.angular_vel_rad_s == pytest.approx(1.0)  # watchdog not yet (0.4 s since the last)
    plant.step(2.5)
    assert plant.angular_vel_rad_s < 1.0  # braking after 0.5 s of silence
    plant.step(5.0)
    assert plant.angular_vel_rad_s == 0.0 and not plant.is_moving()


def test_stop_brakes_within_max_acc():
    plant = BasePlant()
    for k in range(30):
        plant.command(BaseRotation(angular_vel_rad_s=-1.0), 0.1 * k)
    assert plant.angular_vel_rad_s == pytest.approx(-1.0)
    plant.command(BaseRotation(stop=True), 3.0)
    before = plant.heading_unwrapped_rad
    plant.step(3.5)
    assert plant.angular_vel_rad_s == pytest.approx(-1.0 + 0.375)
    plant.step(10.0)
    assert plant.angular_vel_rad_s == 0.0
    # braking from 1 rad/s at 0.75 rad/s² covers 1/1.5 rad
    assert plant.heading_unwrapped_rad - before == pytest.approx(-1.0 / 1.5, abs=1e-3)


def test_base_pose_is_wrapped_and_custom_limits_apply():
    plant = BasePlant(BaseLimits(max_vel_rad_s=0.5, max_acc_rad_s2=0.5), pose=RobotPose(0.0, 1.0, 2.0, 3.0))
    plant.command(BaseRotation(angle_rad=1.0), 0.0)
    times, headings = _rates(plant, 6.0)
    assert np.max(np.abs(np.diff(headings) / 0.01)) <= 0.5 + 1e-9
    pose = plant.step(6.0)
    assert pose.theta_rad == pytest.approx(4.0 - 2 * math.pi)
    assert (pose.x_m, pose.y_m) == (1.0, 2.0)
    with pytest.raises(ValueError, match="watchdog_s"):
        BasePlant(watchdog_s=0.0)


@pytest.mark.parametrize("speed_rad_s, angle_deg", [(-1.0, 30.0), (1.0, 10.0), (0.6, 90.0)])
def test_displacement_while_turning_brakes_within_limits_and_lands_on_the_angle(speed_rad_s, angle_deg):
    plant = BasePlant()
    for k in range(30):
        plant.command(BaseRotation(angular_vel_rad_s=speed_rad_s), 0.1 * k)
    plant.step(3.0)
    start = plant.heading_unwrapped_rad
    plant.command(BaseRotation(angle_rad=angle_deg * DEG), 3.0)
    times, headings = _rates(plant, 12.0, start=3.0)
    rates = np.diff(np.concatenate([[start - speed_rad_s * 0.01], headings])) / 0.01
    assert np.max(np.abs(rates)) <= 1.0 + 1e-6
    assert np.max(np.abs(np.diff(rates) / 0.01)) <= 0.75 + 1e-6
    assert headings[-1] - start == pytest.approx(angle_deg * DEG, abs=1e-9)
