"""Table-driven tests of every conversion in ``ros/conversions.py``, with hand-written messages.

Policy (stated in the module): a message that cannot be read raises ``InvalidMessage`` naming the
problem (the node warns and keeps the last good value); a valid but empty face message returns
``None`` (nothing new is stored: the last faces age out after ``perceptMaxAge``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import conftest  # noqa: F401  (the generated message types on the path)
from geometry_msgs.msg import Point, Pose2D, Twist
from sensor_msgs.msg import Image, JointState
from std_msgs.msg import Float32

from overt_attention.ros import conversions as conv
from overt_attention.ros.conversions import InvalidMessage
from overt_attention.ros.messages import face_detection_msg_file
from overt_attention.types import (
    BaseRotation, CameraFrame, HeadTrajectory, JointStateSample, ModeName, ModeStatus, RobotPose, SoundDirection,
    TrajectoryPoint,
)

NAN, INF = math.nan, math.inf


@pytest.mark.parametrize("names, positions, velocities, expected", [
    (["HeadPitch", "HeadYaw"], [0.1, 0.2], [0.3, 0.4], (0.1, 0.2, 0.3, 0.4)),
    (["HeadYaw", "HeadPitch"], [0.2, 0.1], [0.4, 0.3], (0.1, 0.2, 0.3, 0.4)),
    (["KneePitch", "HeadYaw", "HipRoll", "HeadPitch"], [9, 0.2, 9, 0.1], [], (0.1, 0.2, 0.0, 0.0)),
    (["HeadYaw"], [0.2], [], "no HeadPitch"),
    ([], [], [], "no HeadPitch or HeadYaw"),
    (["HeadPitch", "HeadYaw"], [0.1], [], "2 joint names but 1 positions"),
    (["HeadPitch", "HeadYaw"], [0.1, 0.2], [0.1], "2 joint names but 1 velocities"),
    (["HeadPitch", "HeadYaw"], [NAN, 0.2], [], "not finite"),
    (["HeadPitch", "HeadYaw"], [0.1, 0.2], [INF, 0.0], "not finite"),
])
def test_joint_state_from_msg(names, positions, velocities, expected):
    msg = JointState(name=names, position=positions, velocity=velocities)
    if isinstance(expected, str):
        with pytest.raises(InvalidMessage, match=expected):
            conv.joint_state_from_msg(msg, 5.0)
        return
    sample = conv.joint_state_from_msg(msg, 5.0)
    assert (sample.pitch_rad, sample.yaw_rad, sample.pitch_vel_rad_s, sample.yaw_vel_rad_s) == expected
    assert sample.stamp_s == 5.0  # stamp zero: the receipt time


def test_joint_state_keeps_its_header_stamp_and_round_trips():
    msg = conv.joint_state_to_msg(JointStateSample(12.5, -0.2, 0.3, 0.1, -0.1))
    assert conv.joint_state_from_msg(msg, 99.0) == JointStateSample(12.5, -0.2, 0.3, 0.1, -0.1)


def face_msg(centroids, **arrays):
    msg = face_detection_msg_file()
    msg.centroids = [Point(*c) for c in centroids]
    for name, values in arrays.items():
        setattr(msg, name, values)
    return msg


@pytest.mark.parametrize("msg, expected", [
    (face_msg([(10, 20, 1.5)], face_label_id=["7"], width=[30.0], height=[40.0], mutualGaze=[True]),
     [("7", 10.0, 20.0, 1.5, 30.0, 40.0, True)]),
    (face_msg([(10, 20, 0.0), (30, 40, NAN)]), [("1", 10.0, 20.0, 0.0, 0.0, 0.0, False),
                                                ("2", 30.0, 40.0, 0.0, 0.0, 0.0, False)]),
    (face_msg([(10, 20, -2.0)]), [("1", 10.0, 20.0, 0.0, 0.0, 0.0, False)]),  # negative depth: unknown
    (face_msg([]), None),  # nobody in view: nothing new stored
    (face_msg([(10, 20, 1.0), (30, 40, 1.0)], face_label_id=["a"]), "2 centroids but 1 entries in face_label_id"),
    (face_msg([(10, 20, 1.0)], width=[1.0, 2.0]), "1 centroids but 2 entries in width"),
    (face_msg([(10, 20, 1.0)], mutualGaze=[True, False]), "entries in mutualGaze"),
    (face_msg([(NAN, 20, 1.0)]), "not finite"),
    (face_msg([(10, INF, 1.0)]), "not finite"),
])
def test_faces_from_msg(msg, expected):
    if isinstance(expected, str):
        with pytest.raises(InvalidMessage, match=expected):
            conv.faces_from_msg(msg, 3.0)
        return
    frame = conv.faces_from_msg(msg, 3.0)
    if expected is None:
        assert frame is None
        return
    assert frame.stamp_s == 3.0
    assert [(f.label, f.x_px, f.y_px, f.depth_m, f.width_px, f.height_px, f.mutual_gaze) for f in frame.faces] == expected


def test_faces_round_trip():
    frame = conv.faces_from_msg(face_msg([(10, 20, 1.5)], face_label_id=["7"], width=[3.0], height=[4.0],
                                         mutualGaze=[True]), 1.0)
    assert conv.faces_from_msg(conv.faces_to_msg(frame), 1.0) == frame


@pytest.mark.parametrize("degrees, sign, expected_deg", [
    (30.0, -1.0, -30.0), (30.0, 1.0, 30.0), (-90.0, -1.0, 90.0), (0.0, -1.0, 0.0),
    (90.5, -1.0, "beyond"), (NAN, -1.0, "not finite"), (INF, -1.0, "not finite"), (-INF, 1.0, "not finite"),
    (400.0, 1.0, "beyond"),
])
def test_sound_from_msg(degrees, sign, expected_deg):
    if isinstance(expected_deg, str):
        with pytest.raises(InvalidMessage, match=expected_deg):
            conv.sound_from_msg(Float32(degrees), 1.0, sign=sign)
        return
    direction = conv.sound_from_msg(Float32(degrees), 1.0, sign=sign)
    assert direction.azimuth_rad == pytest.approx(math.radians(expected_deg))
    assert conv.sound_to_msg(direction, sign=sign).data == pytest.approx(degrees)


@pytest.mark.parametrize("theta_deg, expected", [
    (0.0, 0.0), (90.0, math.pi / 2), (359.0, math.radians(359.0)), (-90.0, -math.pi / 2), (-180.0, -math.pi),
    (360.0, "outside"), (-181.0, "outside"), (NAN, "not finite"), (INF, "not finite"),
])
def test_pose_from_msg_in_degrees(theta_deg, expected):
    msg = Pose2D(1.0, -2.0, theta_deg)
    if isinstance(expected, str):
        with pytest.raises(InvalidMessage, match=expected):
            conv.pose_from_msg(msg, 1.0)
        return
    assert conv.pose_from_msg(msg, 1.0) == RobotPose(1.0, 1.0, -2.0, pytest.approx(expected))


def test_pose_to_msg_wraps_into_0_360():
    assert conv.pose_to_msg(RobotPose(0.0, 1.0, 2.0, -math.pi / 2)).theta == pytest.approx(270.0)


def image_msg(width, height, encoding, step, data):
    return Image(height=height, width=width, encoding=encoding, step=step, data=bytes(data))


@pytest.mark.parametrize("encoding, channels, expected_first", [
    ("rgb8", 3, (1, 2, 3)), ("bgr8", 3, (3, 2, 1)), ("mono8", 1, 1),
])
def test_each_encoding_and_padded_rows(encoding, channels, expected_first):
    width, height, pad = 2, 2, 5
    row = list(range(1, width * channels + 1)) + [255] * pad
    msg = image_msg(width, height, encoding, width * channels + pad, row * height)
    frame = conv.image_from_msg(msg, 4.0)
    first = frame.pixels[0, 0]
    assert (tuple(int(v) for v in first) if channels == 3 else int(first)) == expected_first
    assert frame.pixels.shape == ((height, width, 3) if channels == 3 else (height, width))
    assert 255 not in frame.pixels  # the padding is dropped
    assert frame.stamp_s == 4.0


@pytest.mark.parametrize("width, height, encoding, step, length, problem", [
    (0, 0, "rgb8", 0, 0, "has no pixels"),
    (4, 4, "rgba8", 16, 64, "not supported"),
    (4, 4, "rgb8", 11, 44, "step 11 is shorter than a row"),
    (4, 4, "rgb8", 12, 47, "has 47 bytes; expected 48"),
    (4, 4, "rgb8", 12, 49, "has 49 bytes; expected 48"),
    (3840, 2160, "rgb8", 3840 * 3, 0, "larger than"),
])
def test_invalid_images(width, height, encoding, step, length, problem):
    with pytest.raises(InvalidMessage, match=problem):
        conv.image_from_msg(image_msg(width, height, encoding, step, [0] * length), 1.0)


@pytest.mark.parametrize("encoding", conv.ENCODINGS)
def test_image_round_trip(encoding):
    pixels = np.arange(4 * 3 * 3, dtype=np.uint8).reshape(4, 3, 3)
    if encoding == "mono8":
        pixels = np.repeat(pixels[:, :, :1], 3, axis=2)
    back = conv.image_from_msg(conv.image_to_msg(CameraFrame(2.0, pixels), encoding=encoding), 0.0)
    expected = pixels[:, :, 0] if encoding == "mono8" else pixels
    assert np.array_equal(back.pixels, expected) and back.stamp_s == 2.0


@pytest.mark.parametrize("mode, status, wire", [
    (ModeName.DISABLED, ModeStatus.IDLE, 0), (ModeName.SOCIAL, ModeStatus.DEFAULT, -1),
    (ModeName.SCANNING, ModeStatus.WORKING, 1), (ModeName.SEEKING, ModeStatus.SUCCESS, 2),
    (ModeName.SEEKING, ModeStatus.FAILURE, 3),
])
def test_status(mode, status, wire):
    msg = conv.status_to_msg(mode, status)
    assert (msg.state, msg.value) == (mode.value, wire)
    assert conv.status_from_msg(msg) == (mode, status)


def test_trajectory_goal_stamp_order_and_inverse():
    trajectory = HeadTrajectory(7.25, (TrajectoryPoint(0.5, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6),))
    goal = conv.trajectory_goal_to_msg(trajectory)
    assert goal.trajectory.joint_names == ["HeadPitch", "HeadYaw"]
    assert goal.trajectory.header.stamp.to_sec() == pytest.approx(7.25)
    assert conv.goal_start_s(goal, 0.0) == pytest.approx(7.25)
    unstamped = conv.trajectory_goal_to_msg(trajectory, stamped=False)
    assert unstamped.trajectory.header.stamp.is_zero() and conv.goal_start_s(unstamped, 9.0) == 9.0
    assert conv.trajectory_from_goal_msg(goal, 7.25) == trajectory
    goal.trajectory.joint_names = ["HeadYaw", "HeadPitch"]  # any order back
    assert conv.trajectory_from_goal_msg(goal, 7.25).points[0].pitch_rad == pytest.approx(0.2)
    goal.trajectory.joint_names = ["HeadYaw"]
    with pytest.raises(ValueError, match="must contain HeadPitch and HeadYaw"):
        conv.trajectory_from_goal_msg(goal, 0.0)


def test_a_goal_of_one_quintic_carries_its_two_knots():
    from overt_attention.motion import MinJerkTrajectory, sample_head_trajectory

    shift = sample_head_trajectory(MinJerkTrajectory.plan([-0.2, 0.0], [0.0, 0.5], [0.0, 0.0], [-0.1, 0.4], 0.42,
                                                          start_s=3.0), start_s=3.0)
    goal = conv.trajectory_goal_to_msg(shift)
    assert len(shift.points) == 22 and len(goal.trajectory.points) == 2
    back = conv.trajectory_from_goal_msg(goal, 3.0).points
    assert [tuple(p)[1:] for p in back] == [tuple(p)[1:] for p in (shift.points[0], shift.points[-1])]
    assert [p.time_from_start_s for p in back] == pytest.approx([0.0, shift.duration_s], abs=1e-9)
    # Without its exact knots the goal goes out as the knots that follow its points (here the
    # quintic's two ends as well); a zigzag no few quintics follow goes out whole.
    unmarked = HeadTrajectory(shift.start_s, shift.points)
    assert len(conv.trajectory_goal_to_msg(unmarked).trajectory.points) == 2
    zigzag = HeadTrajectory(0.0, tuple(p._replace(pitch_rad=p.pitch_rad + 0.05 * (-1) ** k)
                                       for k, p in enumerate(shift.points)))
    assert len(conv.trajectory_goal_to_msg(zigzag).trajectory.points) == 22
    # For a controller that interpolates positions only (headGoalPoints all), every point.
    assert len(conv.trajectory_goal_to_msg(shift, knots_only=False).trajectory.points) == 22


@pytest.mark.parametrize("command, z", [
    (BaseRotation(stop=True), 0.0), (BaseRotation(angle_rad=0.5), 0.5), (BaseRotation(angular_vel_rad_s=-0.3), -0.3),
])
def test_base_to_twist_and_back(command, z):
    twist = conv.base_to_twist(command)
    assert (twist.linear.x, twist.linear.y, twist.angular.z) == (0.0, 0.0, z)
    interface = "moveto" if command.angle_rad is not None else "velocity"
    assert conv.twist_to_base(twist, interface=interface) == command
    assert conv.twist_to_base(Twist(), interface="moveto") == BaseRotation(stop=True)



def test_sound_sign_must_be_one_or_minus_one():
    direction = SoundDirection(2.0, math.radians(30.0))
    assert conv.sound_to_msg(direction, sign=1).data == pytest.approx(30.0)
    assert conv.sound_to_msg(direction, sign=-1).data == pytest.approx(-30.0)
    with pytest.raises(ValueError, match="sign"):
        conv.sound_to_msg(direction, sign=0)
    with pytest.raises(ValueError, match="sign"):
        conv.sound_from_msg(Float32(10.0), 1.0, sign=2)
