"""SimWorld: time, plants, latency, determinism and the missing-model message."""

import math

import pytest

from overt_attention.sim.world import SimModelMissingError, SimWorld
from overt_attention.types import BaseRotation, HeadTrajectory, TrajectoryPoint


def _faces(world, t_end_s, dt_s=0.02):
    out = []
    for k in range(1, int(round(t_end_s / dt_s)) + 1):
        world.step(k * dt_s)
        out += [(k * dt_s, frame) for frame in world.poll_faces(k * dt_s)]
    return out


def test_face_frames_are_stamped_at_capture_and_delivered_after_the_latency():
    with SimWorld.from_scenario("one_person", seed=0) as world:
        delivered = _faces(world, 2.0)
        latency = world.scenario.face_detector.latency_s
        period = world.camera_period_s
        assert len(delivered) >= int(1.9 / period)
        for received_s, frame in delivered:
            assert frame.faces and frame.faces[0].label == "1" and frame.faces[0].mutual_gaze
            assert received_s - frame.stamp_s >= latency - 1e-9
            assert received_s - frame.stamp_s < latency + 0.02 + 1e-9
            assert frame.stamp_s / period == pytest.approx(round(frame.stamp_s / period), abs=1e-6)


def test_same_seed_same_percepts_other_seed_other_noise():
    def run(seed):
        with SimWorld.from_scenario("group_of_three", seed=seed) as world:
            return [(f.stamp_s, tuple((x.label, x.x_px, x.y_px) for x in f.faces)) for _, f in _faces(world, 1.0)]

    assert run(3) == run(3)
    assert run(3) != run(4)


def test_head_goal_and_base_command_move_the_camera():
    with SimWorld.from_scenario("empty_room", seed=0) as world:
        start = world.camera_pose().axis
        world.apply_head_goal(HeadTrajectory(0.0, (TrajectoryPoint(1.0, 0.0, 0.5),)))
        world.step(0.5)
        assert world.head_active(0.5)
        world.step(1.5)
        assert world.joint_state().yaw_rad == pytest.approx(0.5, abs=1e-6)
        world.apply_base_command(BaseRotation(angle_rad=math.pi / 2), 1.5)
        world.step(6.0)
        assert world.robot_pose().theta_rad == pytest.approx(math.pi / 2, abs=1e-3)
        axis = world.camera_pose().axis
        heading = math.atan2(axis[1], axis[0])
        assert heading == pytest.approx(math.pi / 2 + 0.5, abs=1e-3)
        assert math.atan2(start[1], start[0]) == pytest.approx(0.0, abs=1e-6)
        truth = world.ground_truth(6.0)
        assert truth.robot.theta_rad == pytest.approx(math.pi / 2, abs=1e-3) and truth.people == ()


def test_cancel_holds_the_head_where_it_is():
    with SimWorld.from_scenario("empty_room", seed=0) as world:
        world.apply_head_goal(HeadTrajectory(0.0, (TrajectoryPoint(2.0, -0.2, 1.0),)))
        world.cancel_head(1.0)
        held = world.joint_state().yaw_rad
        world.step(3.0)
        assert 0.0 < held < 1.0 and world.joint_state().yaw_rad == pytest.approx(held)


def test_time_cannot_go_backwards():
    with SimWorld.from_scenario("empty_room", seed=0) as world:
        world.step(1.0)
        with pytest.raises(ValueError, match="cannot go backwards"):
            world.step(0.5)


def test_ground_truth_knows_who_the_camera_centre_is_on_and_who_speaks():
    with SimWorld.from_scenario("one_person", seed=0) as world:
        truth = world.ground_truth(3.0)
        amara = truth.person("amara")
        assert truth.speakers == ("amara",) and amara.speaking and amara.looking_at_robot
        assert truth.centre_person is None  # the head looks straight ahead, past her
        # Aim the camera at her face with the core's own geometry, then ask again.
        from overt_attention.perception.geometry import CAMERAS, point_to_head_angles, world_to_base
        import numpy as np

        goal = point_to_head_angles(world_to_base(np.array(amara.face_centre_m), truth.robot), CAMERAS["FrontCamera"])
        world.apply_head_goal(HeadTrajectory(3.0, (TrajectoryPoint(0.5, goal.pitch_rad, goal.yaw_rad),)))
        truth = world.ground_truth(4.0)
        assert truth.centre_person == "amara"
        assert math.degrees(truth.person("amara").angle_from_axis_rad) < 0.2
        x, y = truth.person("amara").face_px
        assert abs(x - 160.0) < 2.0 and abs(y - 120.0) < 2.0
        assert truth.speakers == ("amara",)
        truth = world.ground_truth(6.0)
        assert truth.speakers == ()


def test_missing_model_fails_with_make_setup(tmp_path):
    with pytest.raises(SimModelMissingError, match="make setup"):
        SimWorld.from_scenario("empty_room", model_path=tmp_path / "none.urdf")


def test_images_at_the_camera_rate_when_asked():
    with SimWorld.from_scenario("one_person", seed=0, render_images=True) as world:
        world.step(1.0)
        frames = world.poll_images(1.0)
        assert len(frames) == 16  # 15 Hz from t = 0 to t = 1 inclusive
        assert frames[1].stamp_s == pytest.approx(1 / 15)
        assert frames[0].pixels.shape == (240, 320, 3) and frames[0].pixels.std() > 10.0
