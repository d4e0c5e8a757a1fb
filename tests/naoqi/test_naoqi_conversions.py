"""NAOqi <-> core conversions: round trips, layouts as NAOqi documents them, and inputs nobody should send."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from overt_attention.perception.geometry import CAMERAS, CameraModel
from overt_attention.naoqi import conversions as conv
from overt_attention.types import (
    BaseRotation, CameraFrame, Face, FaceFrame, HeadPose, HeadTrajectory, RobotPose, SoundDirection, TrajectoryPoint,
)

MODEL = CameraModel.for_camera(CAMERAS["FrontCamera"], 320, 240)
finite = st.floats(-1e3, 1e3, allow_nan=False)
angle = st.floats(-math.pi + 1e-6, math.pi - 1e-6)


def test_face_detected_layout_and_signs():
    """A face left of and above the centre has alpha > 0 (left) and beta < 0 (up) in ShapeInfo."""
    left_up = FaceFrame(100.25, (Face("7", 100.0, 60.0, 1.5, 30.0, 36.0, True),))
    value = conv.face_detected_value(left_up, MODEL)
    stamp, infos, torso, robot, camera = value
    assert stamp == [100, 250000] and camera == 0 and len(torso) == 6 and len(robot) == 6
    shape, extra = infos[0]
    assert shape[0] == 0 and shape[1] > 0.0 and shape[2] < 0.0
    assert extra[0] == 7 and infos[-1] == []  # Time_Filtered_Reco_Info last
    # The angle of the face centre is the camera model's ray angle.
    dyaw, dpitch = MODEL.pixel_to_angles(100.0, 60.0)
    assert shape[1] == pytest.approx(dyaw, abs=1e-12) and shape[2] == pytest.approx(dpitch, abs=1e-12)


@settings(max_examples=200, deadline=None)
@given(x=st.floats(0.0, 319.9), y=st.floats(0.0, 239.9), depth=st.floats(0.3, 8.0),
       w=st.floats(2.0, 120.0), h=st.floats(2.0, 120.0), gaze=st.booleans(), t=st.floats(0.0, 2e9))
def test_faces_round_trip_with_people(x, y, depth, w, h, gaze, t):
    frame = FaceFrame(t, (Face("3", x, y, depth, w, h, gaze),))
    people = conv.person_sightings(frame, MODEL, first_id=16001)
    people = tuple(conv.PersonSighting(p.person_id, p.distance_m, p.pitch_rad, p.yaw_rad, gaze) for p in people)
    back = conv.faces_from_face_detected(conv.face_detected_value(frame, MODEL), MODEL, people=people)
    face = back.faces[0]
    assert back.stamp_s == pytest.approx(t, abs=1e-6)
    assert (face.x_px, face.y_px) == (pytest.approx(x, abs=1e-6), pytest.approx(y, abs=1e-6))
    assert face.depth_m == pytest.approx(depth, rel=1e-9)
    assert (face.width_px, face.height_px) == (pytest.approx(w, rel=1e-9), pytest.approx(h, rel=1e-9))
    assert face.mutual_gaze is gaze and face.label == "3"


def test_a_face_without_a_matching_person_has_unknown_depth_and_no_gaze():
    frame = FaceFrame(5.0, (Face("1", 160.0, 120.0, 2.0, 20, 20, True),))
    far_person = conv.PersonSighting(16001, 2.0, 0.0, math.radians(20.0), True)
    face = conv.faces_from_face_detected(conv.face_detected_value(frame, MODEL), MODEL, people=[far_person]).faces[0]
    assert face.depth_m == 0.0 and face.mutual_gaze is False


def test_two_faces_each_get_their_own_person():
    frame = FaceFrame(5.0, (Face("1", 60.0, 120.0, 1.0, 20, 20, False), Face("2", 260.0, 120.0, 3.0, 20, 20, True)))
    people = list(conv.person_sightings(frame, MODEL))
    people = [conv.PersonSighting(p.person_id, p.distance_m, p.pitch_rad, p.yaw_rad, i == 1) for i, p in enumerate(people)]
    faces = conv.faces_from_face_detected(conv.face_detected_value(frame, MODEL), MODEL, people=people[::-1]).faces
    assert [round(f.depth_m, 6) for f in faces] == [1.0, 3.0] and [f.mutual_gaze for f in faces] == [False, True]


@pytest.mark.parametrize("value", [[], None, [[1, 2]], [[1, 2], []], [[1, 2], [[]]], [["a", 0], [[[0, 1, 2, 3, 4], [1]], []]],
                                   [[1, 0], [[[0, math.nan, 0.0, 0.1, 0.1], [1]], []]], [[1, 0], [[[0, 2.0, 0.0, 0.1, 0.1], [1]], []]]])
def test_empty_or_malformed_face_values_give_none(value):
    assert conv.faces_from_face_detected(value, MODEL) is None


def test_people_detected_layout_and_round_trip():
    people = (conv.PersonSighting(16001, 1.8, -0.05, 0.2), conv.PersonSighting(16002, 3.2, 0.01, -0.4))
    value = conv.people_detected_value(people, 12.5)
    assert value[0] == [12, 500000] and value[1][0] == [16001, 1.8, -0.05, 0.2]
    assert conv.people_from_people_detected(value) == people
    assert conv.people_from_people_detected([]) == ()
    assert conv.looking_at_robot_key(16001) == "PeoplePerception/Person/16001/IsLookingAtRobot"


@settings(max_examples=200, deadline=None)
@given(azimuth=st.floats(-math.pi, math.pi), t=st.floats(0.0, 2e9), confidence=st.floats(0.0, 1.0), offset=finite)
def test_sound_round_trip(azimuth, t, confidence, offset):
    value = conv.sound_located_value(SoundDirection(t, azimuth), confidence=confidence, offset_s=offset)
    assert value[1][2] == confidence and len(value[2]) == 6
    back = conv.sound_from_sound_located(value, offset_s=offset)
    assert back.stamp_s == pytest.approx(t, abs=2e-6)
    assert math.remainder(back.azimuth_rad - azimuth, 2 * math.pi) == pytest.approx(0.0, abs=1e-12)


def test_sound_below_the_confidence_threshold_or_malformed_is_dropped():
    value = conv.sound_located_value(SoundDirection(1.0, 0.3), confidence=0.2)
    assert conv.sound_from_sound_located(value, min_confidence=0.3) is None
    assert conv.sound_from_sound_located(value, min_confidence=0.1).azimuth_rad == pytest.approx(0.3)
    for bad in ([], None, [[1, 0]], [[1, 0], [math.inf, 0.0, 1.0, 0.0]], [[1, 0], ["x", 0, 1, 0]]):
        assert conv.sound_from_sound_located(bad) is None


@given(x=finite, y=finite, theta=angle, t=st.floats(0.0, 1e6))
def test_robot_position_round_trip(x, y, theta, t):
    pose = RobotPose(t, x, y, theta)
    assert conv.pose_from_robot_position(conv.robot_position_from_pose(pose), t) == pose


def test_malformed_positions_and_angles_give_none():
    assert conv.pose_from_robot_position([0.0, 1.0], 0.0) is None
    assert conv.pose_from_robot_position([0.0, math.nan, 1.0], 0.0) is None
    assert conv.joints_from_angles([0.1], 0.0) is None
    assert conv.joints_from_angles([0.1, math.inf], 0.0) is None
    sample = conv.joints_from_angles([-0.2, 0.4], 3.0)
    assert (sample.pitch_rad, sample.yaw_rad, sample.stamp_s) == (-0.2, 0.4, 3.0)
    assert conv.angles_from_joints(sample) == [-0.2, 0.4]


@pytest.mark.parametrize("space", [conv.RGB_COLOUR_SPACE, conv.BGR_COLOUR_SPACE])
def test_image_container_round_trip(space):
    rng = np.random.default_rng(3)
    frame = CameraFrame(1700000000.123456, rng.integers(0, 256, (240, 320, 3), dtype=np.uint8))
    container = conv.image_container(frame, MODEL, colour_space=space)
    assert container[:4] == [320, 240, 3, space] and container[4:6] == [1700000000, 123456]
    assert container[8] == pytest.approx(MODEL.hfov_rad / 2) and container[10] == pytest.approx(-MODEL.hfov_rad / 2)
    back = conv.image_from_container(tuple(container[:6]) + (bytearray(container[6]),) + tuple(container[7:]))
    assert np.array_equal(back.pixels, frame.pixels) and back.stamp_s == pytest.approx(frame.stamp_s, abs=1e-6)
    if space == conv.BGR_COLOUR_SPACE:
        assert container[6][:3] == bytes(frame.pixels[0, 0, ::-1])


def test_image_containers_that_cannot_be_read_say_why():
    with pytest.raises(ValueError, match="no image"):
        conv.image_from_container(None)
    with pytest.raises(ValueError, match="colour space 9"):
        conv.image_from_container([2, 2, 2, 9, 0, 0, b"\0" * 8])
    with pytest.raises(ValueError, match="bytes"):
        conv.image_from_container([2, 2, 3, 11, 0, 0, b"\0" * 5])
    assert conv.resolution_index(320, 240) == 1 and conv.resolution_index(640, 480) == 2
    with pytest.raises(ValueError, match="no 300x200"):
        conv.resolution_index(300, 200)


def _trajectory(start_s: float) -> HeadTrajectory:
    return HeadTrajectory(start_s, tuple(TrajectoryPoint(0.02 * (k + 1), -0.2 + 0.01 * k, 0.03 * k) for k in range(20)))


def test_angle_interpolation_round_trip_from_the_planned_start():
    traj = _trajectory(10.0)
    names, angles, times, absolute = conv.angle_interpolation_args(traj, 10.0)
    assert names == ["HeadPitch", "HeadYaw"] and absolute is True
    assert times[0] == times[1] and all(b > a > 0.0 for a, b in zip(times[0], times[0][1:]))
    back = conv.trajectory_from_angle_interpolation(names, angles, times, absolute, 10.0, HeadPose(-0.2, 0.0))
    got = np.array([(p.time_from_start_s, p.pitch_rad, p.yaw_rad) for p in back.points])
    want = np.array([(p.time_from_start_s, p.pitch_rad, p.yaw_rad) for p in traj.points])
    assert got.shape == want.shape and np.abs(got - want).max() < 1e-12


def test_angle_interpolation_sent_late_drops_the_past_and_keeps_the_timing():
    traj = _trajectory(10.0)
    names, angles, times, _ = conv.angle_interpolation_args(traj, 10.105)
    assert len(times[0]) == 15 and times[0][0] == pytest.approx(0.015)
    assert angles[1][0] == pytest.approx(traj.points[5].yaw_rad)
    assert conv.angle_interpolation_args(traj, 11.0) is None


def test_angle_interpolation_as_users_write_it():
    """Chain name, one joint, relative angles, a single key; what ALMotion refuses is refused."""
    here = HeadPose(-0.1, 0.2)
    chain = conv.trajectory_from_angle_interpolation("Head".split(), [[0.5], [0.1]], [[1.0], [1.0]], True, 0.0, here)
    assert chain.final == HeadPose(0.1, 0.5)
    yaw_only = conv.trajectory_from_angle_interpolation(["HeadYaw"], [0.3], [1.0], False, 0.0, here)
    assert yaw_only.final == HeadPose(-0.1, pytest.approx(0.5))
    for names, angles, times in ((["LShoulderPitch"], [0.1], [1.0]), (["HeadYaw"], [[0.1, 0.2]], [[1.0]]),
                                 (["HeadYaw"], [[0.1, 0.2]], [[1.0, 0.5]]), (["HeadYaw"], [[0.1]], [[0.0]])):
        with pytest.raises(ValueError):
            conv.trajectory_from_angle_interpolation(names, angles, times, True, 0.0, here)


def test_set_angles_round_trip_and_limits():
    names, angles, fraction = conv.set_angles_args(HeadPose(-0.3, 0.7), 0.2)
    assert conv.pose_from_set_angles(names, angles, HeadPose(0.0, 0.0)) == HeadPose(-0.3, 0.7) and fraction == 0.2
    assert conv.pose_from_set_angles("HeadYaw", 0.4, HeadPose(-0.1, 0.0)) == HeadPose(-0.1, 0.4)
    for bad in (0.0, 1.5, math.nan):
        with pytest.raises(ValueError):
            conv.set_angles_args(HeadPose(0.0, 0.0), bad)


@pytest.mark.parametrize("command,call", [
    (BaseRotation(angle_rad=1.2), ("moveTo", (0.0, 0.0, 1.2))),
    (BaseRotation(angular_vel_rad_s=-0.4), ("move", (0.0, 0.0, -0.4))),
    (BaseRotation(stop=True), ("stopMove", ())),
])
def test_base_calls_round_trip(command, call):
    assert conv.base_call(command) == call
    assert conv.base_from_call(*call) == command


def test_base_calls_the_shell_never_sends_are_refused():
    with pytest.raises(ValueError):
        conv.base_call(BaseRotation())
    with pytest.raises(ValueError, match="rotates in place"):
        conv.base_from_call("moveTo", (0.5, 0.0, 0.0))
    assert conv.base_from_call("move", (0.0, 0.0, 0.0)) == BaseRotation(stop=True)


@given(t=st.floats(0.0, 4e9))
def test_time_stamps_round_trip(t):
    seconds, micro = conv.stamp_to_naoqi(t)
    assert 0 <= micro < 1_000_000 and conv.stamp_from_naoqi([seconds, micro]) == pytest.approx(t, abs=1e-6)
