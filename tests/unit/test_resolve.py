"""The resolve stage: faces with and without depth, capture-time pose, offsets, sound, the heading now."""

import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from overt_attention.settings.config import DEFAULT_CONFIG_PATH, load_config
from overt_attention.control.controller import AttentionController
from overt_attention.perception.geometry import CAMERAS, CameraModel, angles_from_direction, axis_miss_angle_rad, camera_pose_in_base
from overt_attention.perception.resolve import FACE_WIDTH_M, depth_from_box_m
from overt_attention.types import CameraFrame, Face, FaceFrame, HeadPose, JointStateSample, Percepts, SoundDirection

SPEC = CAMERAS["FrontCamera"]


def context(**overrides):
    """The controller's resolve stage (its pose history empty)."""
    config = load_config(DEFAULT_CONFIG_PATH, {k: str(v) for k, v in overrides.items()})
    return AttentionController(config).resolver


def face_target(face, stamp_s, resolver, percepts, *, now_s=None):
    """The head pose now (and what is known of the distance) for ``face`` in a message captured at ``stamp_s``."""
    seen = resolver.resolve(replace(percepts, faces=FaceFrame(stamp_s, (face,))), now_s if now_s is not None else stamp_s)
    person = seen.faces.faces[0]
    if person.gaze is None:
        return None
    return SimpleNamespace(pose=seen.head_pose(person.gaze), depth_m=person.depth_m,
                           depth_estimated=person.depth_estimated, distance_m=person.distance_m)


def pixel_target(x_px, y_px, stamp_s, resolver, percepts, *, now_s=None):
    """The head pose now that centres pixel (x, y) of a 640 x 480 image captured at ``stamp_s`` (far target)."""
    image = CameraFrame(stamp_s, np.zeros((480, 640, 3), np.uint8))
    seen = resolver.resolve(replace(percepts, image=image), now_s if now_s is not None else stamp_s)
    if seen.image.capture.head is None:
        return None
    return SimpleNamespace(pose=seen.head_pose(seen.visual_gaze(seen.image.pixel_ray_world(x_px, y_px))))


def sound_target(azimuth_rad, stamp_s, resolver, percepts, *, now_s=None):
    """The head pose now that turns to a voice heard at ``azimuth_rad`` at ``stamp_s``."""
    seen = resolver.resolve(replace(percepts, sound=SoundDirection(stamp_s, azimuth_rad)),
                            now_s if now_s is not None else stamp_s)
    return seen.head_pose(seen.sound.gaze)


def project(point_base, head: HeadPose, model: CameraModel):
    """Pixel and depth of a base-frame point seen with the head at ``head`` (independent projection)."""
    position, rotation = camera_pose_in_base(head, SPEC)
    local = rotation.T @ (np.asarray(point_base) - position)  # x forward, y left, z up
    x = model.width_px / 2 - model.fx_px * local[1] / local[0]
    y = model.height_px / 2 - model.fy_px * local[2] / local[0]
    return x, y, local[0]


def unproject(x, y, depth, head: HeadPose, model: CameraModel):
    """Base-frame point at pixel (x, y) and depth (along the axis), by the pinhole equations."""
    position, rotation = camera_pose_in_base(head, SPEC)
    local = np.array([depth, -(x - model.width_px / 2) / model.fx_px * depth, -(y - model.height_px / 2) / model.fy_px * depth])
    return position + rotation @ local


@pytest.mark.parametrize("head", [HeadPose(-0.2, 0.0), HeadPose(0.1, 0.6), HeadPose(-0.3, -0.9)])
@pytest.mark.parametrize("pixel_depth", [(320, 240, 2.0), (50, 400, 1.2), (600, 30, 3.5), (200, 300, 0.8)])
def test_face_with_depth_is_put_on_the_optical_axis(head, pixel_depth):
    ctx = context()
    joints = JointStateSample(1.0, head.pitch_rad, head.yaw_rad)
    ctx.history.add_joints(joints)
    model = ctx.camera_model(640, 480)
    x, y, depth = pixel_depth
    point = unproject(x, y, depth, head, model)
    assert project(point, head, model) == pytest.approx((x, y, depth))
    target = face_target(Face("1", x, y, depth), 1.0, ctx, Percepts(joints=joints))
    assert not target.depth_estimated
    assert math.degrees(axis_miss_angle_rad(target.pose, SPEC, point)) < 0.01


def test_capture_time_pose_is_used_not_the_latest():
    ctx = context()
    then, now = HeadPose(-0.2, 0.0), HeadPose(-0.2, 0.5)
    ctx.history.add_joints(JointStateSample(1.0, then.pitch_rad, then.yaw_rad))
    ctx.history.add_joints(JointStateSample(1.2, now.pitch_rad, now.yaw_rad))
    model = ctx.camera_model(640, 480)
    point = (2.5, 0.6, 1.2)
    x, y, depth = project(point, then, model)  # the image was taken at t = 1.0
    percepts = Percepts(joints=JointStateSample(1.2, now.pitch_rad, now.yaw_rad))
    target = face_target(Face("1", x, y, depth), 1.0, ctx, percepts)
    assert math.degrees(axis_miss_angle_rad(target.pose, SPEC, np.array(point))) < 0.01
    wrong = face_target(Face("1", x, y, depth), 1.2, ctx, percepts)  # with the pose at arrival
    assert math.degrees(axis_miss_angle_rad(wrong.pose, SPEC, np.array(point))) > 20


def test_unknown_depth_is_estimated_from_the_box_size():
    model = CameraModel.from_fov(640, 480, 56.3, 43.7)
    width_px = model.fx_px * FACE_WIDTH_M / 1.5
    assert depth_from_box_m(Face("1", 0, 0, 0.0, width_px, width_px), model) == pytest.approx(1.5)
    assert depth_from_box_m(Face("1", 0, 0, 0.0), model) is None
    ctx = context()
    joints = JointStateSample(0.0, -0.2, 0.0)
    target = face_target(Face("1", 320, 200, 0.0, width_px, width_px), 0.0, ctx, Percepts(joints=joints))
    assert target.depth_estimated and target.depth_m == pytest.approx(1.5)


def test_offsets_are_subtracted_in_degrees():
    plain, shifted = context(), context(xOffsetToHeadYaw=5, yOffsetToHeadPitch=-3)
    joints = JointStateSample(0.0, -0.2, 0.1)
    for ctx in (plain, shifted):
        ctx.history.add_joints(joints)
    a = pixel_target(400, 100, 0.0, plain, Percepts(joints=joints))
    b = pixel_target(400, 100, 0.0, shifted, Percepts(joints=joints))
    assert math.degrees(a.pose.yaw_rad - b.pose.yaw_rad) == pytest.approx(5.0)
    assert math.degrees(a.pose.pitch_rad - b.pose.pitch_rad) == pytest.approx(-3.0)


def test_far_pixel_at_the_centre_keeps_the_head_where_it_is():
    ctx = context()
    joints = JointStateSample(0.0, 0.15, -0.4)
    target = pixel_target(320, 240, 0.0, ctx, Percepts(joints=joints))
    assert target.pose.yaw_rad == pytest.approx(-0.4) and target.pose.pitch_rad == pytest.approx(0.15)


def test_unknown_head_pose_gives_no_target():
    assert pixel_target(10, 10, 0.0, context(), Percepts()) is None


def test_sound_is_relative_to_the_head_at_capture_time():
    ctx = context()
    ctx.history.add_joints(JointStateSample(0.0, -0.2, 0.3))
    ctx.history.add_joints(JointStateSample(0.5, -0.2, 0.8))
    pose = sound_target(math.radians(20), 0.0, ctx, Percepts(joints=JointStateSample(0.5, -0.2, 0.8)), now_s=0.5)
    assert pose.yaw_rad == pytest.approx(0.3 + math.radians(20)) and pose.pitch_rad == -0.2  # the head's pitch then


def test_face_image_size_key_sets_the_face_pixels_frame():
    image = CameraFrame(0.0, np.zeros((240, 320, 3), np.uint8))
    assert context().face_model(Percepts(image=image)).width_px == 320
    fixed = context(faceImageSize="640x480").face_model(Percepts(image=image))
    assert (fixed.width_px, fixed.height_px) == (640, 480)


def test_faces_sized_by_the_camera_keep_the_last_image_size_without_an_image():
    # The shell receives the camera only now and then when the mode reads faces and no images.
    resolver = context()
    assert resolver.face_model(Percepts()).width_px == SPEC.nominal_width_px  # none seen yet: nominal
    assert resolver.face_model(Percepts(image=CameraFrame(0.0, np.zeros((240, 320, 3), np.uint8)))).width_px == 320
    kept = resolver.face_model(Percepts())
    assert (kept.width_px, kept.height_px) == (320, 240)
    assert resolver.face_model(Percepts(image=CameraFrame(1.0, np.zeros((480, 640, 3), np.uint8)))).width_px == 640
    assert resolver.face_model(Percepts()).width_px == 640  # the size follows the camera


def test_a_base_turn_since_the_capture_is_taken_out():
    from overt_attention.types import RobotPose

    ctx = context()
    ctx.history.add_joints(JointStateSample(1.0, -0.2, 0.0))
    ctx.history.add_pose(RobotPose(1.0, 0.0, 0.0, 0.0))
    ctx.history.add_pose(RobotPose(1.5, 0.0, 0.0, 0.4))  # the base turned 0.4 rad left since
    percepts = Percepts(joints=JointStateSample(1.5, -0.2, 0.0), pose=RobotPose(1.5, 0.0, 0.0, 0.4))
    seen = pixel_target(320, 240, 1.0, ctx, percepts, now_s=1.5)
    assert seen.pose.yaw_rad == pytest.approx(-0.4)  # straight ahead then is 0.4 rad to the right now
    heard = sound_target(0.3, 1.0, ctx, percepts, now_s=1.5)
    assert heard.yaw_rad == pytest.approx(0.3 - 0.4)


def test_engagement_uses_the_straight_line_distance():
    from overt_attention.perception.resolve import ResolvedFace, face_depth_m, face_distance_m

    def is_engaged_visitor(face, model, radius_m):
        depth, estimated = face_depth_m(face, model)
        return ResolvedFace(face, None, None, depth, estimated, face_distance_m(face, model)).engaged(radius_m)

    model = CameraModel.from_fov(640, 480, 56.3, 43.7)
    centre = Face("1", 320, 240, 1.9, mutual_gaze=True)
    edge = Face("2", 5, 240, 1.9, mutual_gaze=True)  # near the left edge: 28 deg off the axis
    assert face_distance_m(centre, model) == pytest.approx(1.9)
    assert face_distance_m(edge, model) == pytest.approx(1.9 / math.cos(model.pixel_to_angles(5, 240)[0]))
    assert is_engaged_visitor(centre, model, 2.0) and not is_engaged_visitor(edge, model, 2.0)
    assert not is_engaged_visitor(Face("3", 320, 240, 1.0, mutual_gaze=False), model, 2.0)
    no_depth_no_box = Face("4", 320, 240, 0.0, mutual_gaze=True)
    assert not is_engaged_visitor(no_depth_no_box, model, 2.0)  # unknown is not "close" (the original's D31)


def test_the_heading_now_is_the_latest_pose_carried_on_at_its_rate():
    from overt_attention.perception.resolve import MAX_HEADING_EXTRAPOLATION_S
    from overt_attention.types import RobotPose

    def heading_now_rad(resolver, percepts, now_s=None):
        return resolver.heading_now_rad(percepts, now_s)

    def base_turn_since(stamp_s, resolver, percepts, now_s):
        seen = resolver.resolve(replace(percepts, sound=SoundDirection(stamp_s, 0.0)), now_s)
        return -seen.head_pose(seen.sound.gaze).yaw_rad  # the head's yaw then was 0

    ctx = context()
    ctx.history.add_joints(JointStateSample(1.0, -0.2, 0.0))
    ctx.history.add_pose(RobotPose(1.00, 0.0, 0.0, 0.00))
    ctx.history.add_pose(RobotPose(1.05, 0.0, 0.0, 0.04))  # turning at 0.8 rad/s
    percepts = Percepts(joints=JointStateSample(1.05, -0.2, 0.0), pose=RobotPose(1.05, 0.0, 0.0, 0.04))
    assert heading_now_rad(ctx, percepts) == pytest.approx(0.04)  # no time: the latest pose
    assert heading_now_rad(ctx, percepts, 1.08) == pytest.approx(0.04 + 0.8 * 0.03)
    far = heading_now_rad(ctx, percepts, 2.0)  # a pose stream that stopped is not a turn going on
    assert far == pytest.approx(0.04 + 0.8 * MAX_HEADING_EXTRAPOLATION_S)
    assert base_turn_since(1.0, ctx, percepts, 1.08) == pytest.approx(0.064)
    seen = pixel_target(320, 240, 1.0, ctx, percepts, now_s=1.08)
    assert seen.pose.yaw_rad == pytest.approx(-0.064)
    # A base at rest is not extrapolated, and without localisation there is no heading.
    still = context()
    still.history.add_pose(RobotPose(1.00, 0.0, 0.0, 0.3))
    still.history.add_pose(RobotPose(1.05, 0.0, 0.0, 0.3))
    assert heading_now_rad(still, Percepts(pose=RobotPose(1.05, 0.0, 0.0, 0.3)), 1.1) == pytest.approx(0.3)
    assert heading_now_rad(still, Percepts(), 1.1) is None


def test_a_world_gaze_is_turned_by_the_heading_now_the_short_way():
    from overt_attention.perception.resolve import WorldGaze, head_pose_toward

    assert head_pose_toward(WorldGaze(0.5, -0.1), 0.2) == HeadPose(-0.1, pytest.approx(0.3))
    across = head_pose_toward(WorldGaze(math.radians(170.0), 0.0), math.radians(-30.0))
    assert math.degrees(across.yaw_rad) == pytest.approx(-160.0)  # wrapped: never more than half a turn


def test_the_previous_image_is_answered_from_the_history_now():
    from overt_attention.types import RobotPose

    ctx = context()
    for t, yaw in ((0.0, 0.0), (0.1, 0.1), (0.2, 0.2)):
        ctx.history.add_joints(JointStateSample(t, -0.2, yaw))
        ctx.history.add_pose(RobotPose(t, 0.0, 0.0, 0.0))
    first = ctx.resolve(Percepts(image=CameraFrame(0.1, np.zeros((48, 64, 3), np.uint8))), 0.2)
    assert first.image.previous is None and first.image.capture.head.yaw_rad == pytest.approx(0.1)
    again = ctx.resolve(Percepts(image=CameraFrame(0.1, np.zeros((48, 64, 3), np.uint8))), 0.2)
    assert again.image.previous is None  # the same image: no previous one yet
    second = ctx.resolve(Percepts(image=CameraFrame(0.2, np.zeros((48, 64, 3), np.uint8))), 0.2)
    previous = second.image.previous
    assert previous.stamp_s == 0.1 and previous.head.yaw_rad == pytest.approx(0.1) and previous.heading_rad == 0.0
    # the image's own ray: the centre pixel looks along the head's axis, in the world frame
    yaw, pitch = angles_from_direction(second.image.pixel_ray_world(32, 24))
    assert (yaw, pitch) == (pytest.approx(0.2), pytest.approx(-0.2))


def test_a_face_seen_before_a_base_turn_is_as_far_right_now_as_the_base_turned_left():
    from overt_attention.types import RobotPose

    ctx = context()
    ctx.history.add_joints(JointStateSample(1.0, -0.2, 0.0))
    ctx.history.add_pose(RobotPose(1.0, 0.0, 0.0, 0.0))
    ctx.history.add_pose(RobotPose(1.5, 0.0, 0.0, 0.3))
    percepts = Percepts(joints=JointStateSample(1.5, -0.2, 0.0), pose=RobotPose(1.5, 0.0, 0.0, 0.3))
    before = face_target(Face("1", 320, 240, 60.0), 1.0, ctx, percepts, now_s=1.5)
    plain = face_target(Face("1", 320, 240, 60.0), 1.0, context(), Percepts(joints=JointStateSample(1.0, -0.2, 0.0)))
    assert before.pose.yaw_rad == pytest.approx(plain.pose.yaw_rad - 0.3)  # taken out once, not twice
