"""Two independent models of Pepper's head agree: the core's geometry and the URDF's forward kinematics."""

import math

import numpy as np

from overt_attention.perception.geometry import CAMERAS, camera_pose_in_base
from overt_attention.control.safety import PEPPER_HEAD_LIMITS
from overt_attention.sim.world import SimWorld
from overt_attention.types import HeadPose, HeadTrajectory, TrajectoryPoint

TOLERANCE_DEG = 0.2


def _angle_deg(a, b):
    cosine = float(np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b)))
    return math.degrees(math.acos(max(-1.0, min(1.0, cosine))))


def test_camera_pose_matches_urdf_forward_kinematics_over_random_head_poses():
    world = SimWorld.from_scenario("empty_room", seed=0)
    try:
        rng = np.random.default_rng(7)
        spec = CAMERAS["FrontCamera"]
        t = 0.0
        worst_axis_deg = worst_ray_deg = worst_rotation_deg = 0.0
        for _ in range(25):
            yaw = rng.uniform(PEPPER_HEAD_LIMITS.yaw_min_rad, PEPPER_HEAD_LIMITS.yaw_max_rad)
            low, high = PEPPER_HEAD_LIMITS.pitch_range_at_yaw(yaw)
            pose = HeadPose(rng.uniform(low, high), yaw)
            world.apply_head_goal(HeadTrajectory(t, (TrajectoryPoint(0.5, pose.pitch_rad, pose.yaw_rad),)))
            t += 0.8
            world.step(t)
            measured = world.joint_state().pose
            assert abs(measured.yaw_rad - pose.yaw_rad) < 1e-6 and abs(measured.pitch_rad - pose.pitch_rad) < 1e-6
            camera = world.camera_pose()  # the robot stands at the world origin, heading 0: world = base
            position, rotation = camera_pose_in_base(measured, spec)
            worst_axis_deg = max(worst_axis_deg, _angle_deg(rotation[:, 0], camera.rotation[:, 0]))
            relative = rotation.T @ camera.rotation
            worst_rotation_deg = max(
                worst_rotation_deg, math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(relative) - 1) / 2))))
            )
            # Where each model sees points 1 to 3 m in front of the camera.
            for _ in range(5):
                ray = rotation @ np.array([1.0, rng.uniform(-0.5, 0.5), rng.uniform(-0.4, 0.4)])
                target = position + rng.uniform(1.0, 3.0) * ray / np.linalg.norm(ray)
                worst_ray_deg = max(worst_ray_deg, _angle_deg(target - position, target - camera.position_m))
        assert worst_rotation_deg <= TOLERANCE_DEG, worst_rotation_deg
        assert worst_axis_deg <= TOLERANCE_DEG, worst_axis_deg
        assert worst_ray_deg <= TOLERANCE_DEG, worst_ray_deg
    finally:
        world.close()


def test_urdf_camera_and_head_joint_positions_at_zero_pose():
    """The numbers behind the comparison, printed in the assertion messages when they drift."""
    world = SimWorld.from_scenario("empty_room", seed=0)
    try:
        world.apply_head_goal(HeadTrajectory(0.0, (TrajectoryPoint(0.5, 0.0, 0.0),)))
        world.step(2.0)
        head_position, _ = world.head_pose_world()
        camera = world.camera_pose()
        position, _ = camera_pose_in_base(HeadPose(0.0, 0.0), CAMERAS["FrontCamera"])
        # Head joint: geometry (-0.038, 0, 0.9899); URDF chain 0.334 + 0.268 + 0.079 + 0.3089 m.
        np.testing.assert_allclose(head_position, [-0.03802, 0.0, 0.9899], atol=1e-4)
        # Top camera: within 1 mm of the core's numbers.
        assert np.linalg.norm(camera.position_m - position) < 1e-3, (camera.position_m, position)
    finally:
        world.close()
