"""Camera models and head kinematics: known points, round trips, location IK against FK."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from overt_attention.perception.geometry import (
    CAMERAS,
    CameraModel,
    axis_miss_angle_rad,
    base_to_world,
    camera_pose_in_base,
    head_joint_in_base_m,
    point_to_head_angles,
    world_to_base,
    wrap_angle_rad,
)
from overt_attention.types import HeadPose, RobotPose


def test_linear_model_is_the_designs_equations_with_the_horizontal_fov_for_yaw():
    camera = CameraModel.from_fov(640, 480, 69.5, 42.5, projection="linear")
    dyaw, dpitch = camera.pixel_to_angles(480, 240)
    # Equation (1) with the horizontal FOV: -(160/640)*69.5 deg (the original used 42.5: D1).
    assert dyaw == pytest.approx(math.radians(-17.375))
    assert dpitch == pytest.approx(0.0)
    _, dpitch = camera.pixel_to_angles(320, 420)
    assert dpitch == pytest.approx(math.radians(15.9375))


def test_centre_pixel_is_the_optical_axis_in_both_models():
    for projection in ("pinhole", "linear"):
        camera = CameraModel.from_fov(320, 240, 56.3, 43.7, projection=projection)
        assert camera.pixel_to_angles(160, 120) == (pytest.approx(0.0), pytest.approx(0.0))


def test_image_edges_are_half_the_field_of_view_in_both_models():
    for projection in ("pinhole", "linear"):
        camera = CameraModel.from_fov(640, 480, 56.3, 43.7, projection=projection)
        dyaw, _ = camera.pixel_to_angles(0, 240)
        _, dpitch = camera.pixel_to_angles(320, 480)
        assert dyaw == pytest.approx(math.radians(56.3 / 2))  # left edge: positive yaw
        assert dpitch == pytest.approx(math.radians(43.7 / 2))  # bottom edge: positive (down)


def test_pinhole_and_linear_differ_most_between_centre_and_edge():
    pinhole = CameraModel.from_fov(640, 480, 56.3, 43.7)
    linear = CameraModel.from_fov(640, 480, 56.3, 43.7, projection="linear")
    xs = np.arange(0, 641, 4.0)
    diff_deg = np.degrees(np.abs(pinhole.pixel_to_angles(xs, 240)[0] - linear.pixel_to_angles(xs, 240)[0]))
    assert 0.8 < diff_deg.max() < 1.0  # 0.92 deg for the top camera (anchors §4.3)


@settings(max_examples=200, deadline=None)
@given(
    x=st.floats(0, 640), y=st.floats(0, 480),
    projection=st.sampled_from(["pinhole", "linear"]),
    hfov=st.floats(30, 100), vfov=st.floats(20, 70),
)
def test_pixel_angle_round_trip(x, y, projection, hfov, vfov):
    camera = CameraModel.from_fov(640, 480, hfov, vfov, projection=projection)
    back = camera.angles_to_pixel(*camera.pixel_to_angles(x, y))
    assert back[0] == pytest.approx(x, abs=1e-6) and back[1] == pytest.approx(y, abs=1e-6)


def test_pinhole_ray_hits_the_pixel_it_came_from():
    camera = CameraModel.from_fov(640, 480, 56.3, 43.7)
    for x, y in [(10, 10), (600, 50), (320, 470), (100, 300)]:
        dyaw, dpitch = camera.pixel_to_angles(x, y)
        direction = np.array([math.cos(dpitch) * math.cos(dyaw), math.cos(dpitch) * math.sin(dyaw), -math.sin(dpitch)])
        # project with the pinhole equations directly: u = -f * left / forward, v = -f * up / forward
        u = -camera.fx_px * direction[1] / direction[0] + 320
        v = -camera.fy_px * direction[2] / direction[0] + 240
        assert (u, v) == (pytest.approx(x), pytest.approx(y))


@pytest.mark.parametrize("bad", [dict(hfov_deg=0.0), dict(vfov_deg=180.0), dict(projection="fisheye")])
def test_camera_model_validates(bad):
    params = dict(width_px=640, height_px=480, hfov_deg=56.3, vfov_deg=43.7)
    params.update(bad)
    with pytest.raises(ValueError, match=list(bad)[0]):
        CameraModel.from_fov(**params)


def test_zero_pose_camera_height_matches_the_urdf_chain():
    position, rotation = camera_pose_in_base(HeadPose(0.0, 0.0), CAMERAS["FrontCamera"])
    assert position == pytest.approx([-0.038 + 0.0868, 0.0, 0.820 + 0.1699 + 0.1631])
    assert rotation == pytest.approx(np.eye(3))
    assert head_joint_in_base_m()[2] == pytest.approx(0.9899)


def test_positive_pitch_looks_down_and_positive_yaw_left():
    _, rotation = camera_pose_in_base(HeadPose(0.3, 0.0), CAMERAS["FrontCamera"])
    assert rotation[2, 0] < 0  # the optical axis points below the horizon
    _, rotation = camera_pose_in_base(HeadPose(0.0, 0.5), CAMERAS["FrontCamera"])
    assert rotation[1, 0] > 0  # the optical axis points to the left


TARGETS = {
    "front": (3.0, 0.0, 1.2),
    "side": (0.5, 2.0, 1.0),
    "high": (1.0, -0.3, 2.2),
    "low": (2.0, 0.5, 0.3),
    "far": (8.0, -3.0, 1.5),
}


@pytest.mark.parametrize("camera", sorted(CAMERAS))
@pytest.mark.parametrize("name", sorted(TARGETS))
def test_location_ik_puts_the_target_on_the_optical_axis(camera, name):
    point = np.array(TARGETS[name])
    pose = point_to_head_angles(point, CAMERAS[camera])
    assert math.degrees(axis_miss_angle_rad(pose, CAMERAS[camera], point)) < 1e-6


@settings(max_examples=300, deadline=None)
@given(
    x=st.floats(-6, 6), y=st.floats(-6, 6), z=st.floats(0.0, 2.5),
    camera=st.sampled_from(sorted(CAMERAS)),
)
def test_location_ik_against_forward_kinematics_random_points(x, y, z, camera):
    point = np.array([x, y, z])
    if np.linalg.norm(point - head_joint_in_base_m()) < 0.4:
        return  # inside the robot's own head: not a place to look at
    pose = point_to_head_angles(point, CAMERAS[camera])
    assert math.degrees(axis_miss_angle_rad(pose, CAMERAS[camera], point)) < 1e-6


def test_original_examples_have_the_same_yaw():
    # original-node.md §3.5: (3, 3, 1) -> yaw 0.7791 (the yaw does not depend on the camera mount)
    pose = point_to_head_angles(np.array([3.0, 3.0, 1.0]), CAMERAS["RealSenseCamera"])
    assert pose.yaw_rad == pytest.approx(0.7791, abs=1e-4)


def test_point_inside_the_head_is_refused():
    with pytest.raises(ValueError, match="too close"):
        point_to_head_angles(head_joint_in_base_m() + np.array([0.0, 0.0, 0.01]), CAMERAS["FrontCamera"])


@settings(max_examples=100, deadline=None)
@given(x=st.floats(-10, 10), y=st.floats(-10, 10), theta=st.floats(-7, 7),
       px=st.floats(-10, 10), py=st.floats(-10, 10))
def test_world_base_round_trip(x, y, theta, px, py):
    robot = RobotPose(0.0, x, y, theta)
    back = base_to_world(world_to_base(np.array([px, py, 1.0]), robot), robot)
    assert back == pytest.approx([px, py, 1.0], abs=1e-9)


def test_world_to_base_known_pose():
    robot = RobotPose(0.0, 1.0, 1.0, math.pi / 2)  # at (1, 1) facing +y
    assert world_to_base(np.array([1.0, 3.0, 0.5]), robot) == pytest.approx([2.0, 0.0, 0.5])
    assert world_to_base(np.array([0.0, 1.0, 0.5]), robot) == pytest.approx([0.0, 1.0, 0.5])


@pytest.mark.parametrize("angle, wrapped", [(0.0, 0.0), (math.pi, math.pi), (-math.pi, math.pi),
                                            (3 * math.pi / 2, -math.pi / 2), (-7.0, -7.0 + 2 * math.pi)])
def test_wrap_angle(angle, wrapped):
    assert wrap_angle_rad(angle) == pytest.approx(wrapped)


@pytest.mark.parametrize("projection", ["pinhole", "linear"])
def test_one_pixels_angles_in_floats_equal_the_arrays(projection):
    """A face's pixel goes through the float path, a saliency map's through the array path: the
    same ray either way."""
    model = CameraModel.from_fov(640, 480, 56.3, 43.7, projection=projection)
    rng = np.random.default_rng(3)
    xs, ys = rng.uniform(-100, 740, 500), rng.uniform(-100, 580, 500)
    dyaws, dpitches = model.pixel_to_angles(xs, ys)
    for x, y, dyaw, dpitch in zip(xs.tolist(), ys.tolist(), dyaws, dpitches):
        one = model.pixel_to_angles(x, y)
        assert all(isinstance(a, float) for a in one)
        assert one == pytest.approx((float(dyaw), float(dpitch)), rel=1e-14, abs=1e-15)
