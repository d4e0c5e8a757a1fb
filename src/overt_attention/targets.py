"""From percepts to gaze targets: where to point the head to look at a face, a sound or a pixel.

Every percept is converted with the head pose at its capture time (from the pose history), so a
head in motion does not add its own movement to the target. Faces with a known depth become 3-D
points (exact, the camera's offset from the head axes included); faces without one get a depth
estimated from their box size; pixels (saliency winners) are treated as far targets.

The calibration offsets ``xOffsetToHeadYaw``/``yOffsetToHeadPitch`` (degrees) are subtracted from
every visual target here and nowhere else.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

from .geometry import (
    CameraModel,
    camera_pose_in_base,
    direction_from_angles,
    direction_to_head_angles,
    point_to_head_angles,
    wrap_angle_rad,
)
from .modes.base import ModeContext
from .types import Face, HeadPose, Percepts

#: Typical width of a human face (the box a face detector draws), for depth from box size.
FACE_WIDTH_M = 0.16
#: Depth assumed for a face (or a far target) when neither a measured depth nor a box size is known,
#: in every mode. 3 m, not 2 m: beyond the default engagementRadius (2 m), so a face of unknown
#: depth is never taken for a visitor at conversational distance (the original counted it as
#: within 2 m, defect D31), and at 3 m the camera's offset from the head axes moves the aim by
#: under a degree, so the far-target assumption is safe for aiming too.
FAR_TARGET_DEPTH_M = 3.0
#: Longest extrapolation of the base heading past the latest pose (a pose stream that stops is
#: not a turn that goes on).
MAX_HEADING_EXTRAPOLATION_S = 0.1
#: Interval before the latest pose over which the base's turn rate is measured for the extrapolation.
HEADING_RATE_INTERVAL_S = 0.05


@dataclass(frozen=True)
class VisualTarget:
    """A gaze target: the head pose that looks at it, and what is known about its distance.

    ``depth_m`` is measured along the optical axis (what a depth camera reports); ``distance_m`` is
    the straight-line distance from the camera, the one engagement radii are about.
    """

    pose: HeadPose
    depth_m: float
    depth_estimated: bool
    distance_m: float = math.inf


def image_camera_model(context: ModeContext, percepts: Percepts) -> CameraModel:
    """The camera model of the images faces and saliency refer to: the received size, else nominal."""
    if percepts.image is not None:
        return context.camera_model(percepts.image.width_px, percepts.image.height_px)
    return context.camera_model(context.camera.nominal_width_px, context.camera.nominal_height_px)


def face_camera_model(context: ModeContext, percepts: Percepts) -> CameraModel:
    """The camera model of the face detector's images: ``faceImageSize``, or the camera images' size."""
    size = context.config.face_image_size
    if size is None:
        return image_camera_model(context, percepts)
    return context.camera_model(*size)


def heading_now_rad(context: ModeContext, percepts: Percepts, now_s: Optional[float] = None) -> Optional[float]:
    """The base heading (rad) at ``now_s``: the latest pose, carried on at the rate of its last interval.

    A pose message is dated at its arrival and comes at 20 Hz, so during a base turn the latest
    one is up to 50 ms old (about 2 deg at 40 deg/s). With ``now_s`` the heading is extrapolated
    from the last two recorded poses, by at most :data:`MAX_HEADING_EXTRAPOLATION_S`; without it
    (or with a single pose) it is the latest pose's. None without localisation.
    """
    pose = percepts.pose
    if pose is None:
        return None
    if now_s is None:
        return pose.theta_rad
    ahead_s = min(now_s - pose.stamp_s, MAX_HEADING_EXTRAPOLATION_S)
    span = context.history.base_span_s
    if ahead_s <= 0.0 or span is None or span[1] - span[0] <= 0.0:
        return pose.theta_rad
    back_s = min(HEADING_RATE_INTERVAL_S, span[1] - span[0])
    before = context.history.heading_at(pose.stamp_s - back_s)
    if before is None or before.clamped:
        return pose.theta_rad
    rate_rad_s = wrap_angle_rad(pose.theta_rad - before.theta_rad) / back_s
    return wrap_angle_rad(pose.theta_rad + rate_rad_s * ahead_s)


def base_turn_since(stamp_s: float, context: ModeContext, percepts: Percepts, now_s: Optional[float] = None) -> float:
    """How far the base has turned (rad, counter-clockwise) from ``stamp_s`` to now.

    Now is the latest pose, or with ``now_s`` the heading extrapolated to ``now_s``
    (:func:`heading_now_rad`). A target seen at ``stamp_s`` lies that much further clockwise
    relative to the base now; 0 without localisation.
    """
    now = heading_now_rad(context, percepts, now_s)
    if now is None:
        return 0.0
    then = context.history.heading_at(stamp_s)
    if then is None:
        return 0.0
    return wrap_angle_rad(now - then.theta_rad)


def _now_relative(pose: HeadPose, stamp_s: float, context: ModeContext, percepts: Percepts,
                  now_s: Optional[float]) -> HeadPose:
    return HeadPose(pose.pitch_rad, pose.yaw_rad - base_turn_since(stamp_s, context, percepts, now_s))


def depth_from_box_m(face: Face, model: CameraModel) -> Optional[float]:
    """Distance along the optical axis estimated from the box width (pinhole: Z = f * W / w)."""
    size_px = face.width_px if face.width_px > 0 else face.height_px
    if size_px <= 0:
        return None
    return model.fx_px * FACE_WIDTH_M / size_px


def face_depth_m(face: Face, model: CameraModel) -> tuple:
    """(depth, estimated): the measured depth, else the box-size estimate, else a far default."""
    if face.depth_m > 0.0:
        return face.depth_m, False
    estimate = depth_from_box_m(face, model)
    if estimate is not None:
        return estimate, True
    return FAR_TARGET_DEPTH_M, True


def face_distance_m(face: Face, model: CameraModel) -> float:
    """Straight-line distance from the camera to ``face``: its depth along the axis over the ray's
    cosine (a face at the image edge is farther than its depth says), from the box size when the
    depth is unknown."""
    depth, _ = face_depth_m(face, model)
    dyaw, dpitch = model.pixel_to_angles(face.x_px, face.y_px)
    forward = math.cos(dpitch) * math.cos(dyaw)
    return depth / max(forward, 1e-6)


def is_engaged_visitor(face: Face, model: CameraModel, radius_m: float) -> bool:
    """A face that looks at the robot from within ``radius_m`` (the engagement test of every mode)."""
    return face.mutual_gaze and face_distance_m(face, model) <= radius_m


def calibration_offsets_rad(config) -> Tuple[float, float]:
    """(pitch, yaw) to subtract from the head pose aimed at a target: the calibration offsets, in radians.

    The one reading of ``yOffsetToHeadPitch`` / ``xOffsetToHeadYaw`` for every mode.
    """
    return math.radians(config.y_offset_to_head_pitch_deg), math.radians(config.x_offset_to_head_yaw_deg)


def _apply_offsets(pose: HeadPose, context: ModeContext) -> HeadPose:
    pitch_offset, yaw_offset = calibration_offsets_rad(context.config)
    return HeadPose(pitch_rad=pose.pitch_rad - pitch_offset, yaw_rad=pose.yaw_rad - yaw_offset)


def pixel_target(
    x_px: float, y_px: float, stamp_s: float, context: ModeContext, percepts: Percepts,
    *, depth_m: Optional[float] = None, model: Optional[CameraModel] = None, now_s: Optional[float] = None,
) -> Optional[VisualTarget]:
    """The head pose that centres pixel (x, y) of an image captured at ``stamp_s``.

    The pose is relative to the base as it is now (a base turn since the capture is taken out).
    ``depth_m`` (along the optical axis) makes it exact for a near target; ``None`` treats the pixel
    as far away (only its direction counts). ``now_s`` dates "now" for the base turn
    (:func:`base_turn_since`). Returns None when the head pose is unknown.
    """
    head = context.head_pose_at(stamp_s, percepts)
    if head is None:
        return None
    model = model or image_camera_model(context, percepts)
    dyaw, dpitch = model.pixel_to_angles(x_px, y_px)
    position, rotation = camera_pose_in_base(head, context.camera)
    ray_base = rotation @ direction_from_angles(dyaw, dpitch)
    if depth_m is None:
        pose = _now_relative(direction_to_head_angles(ray_base), stamp_s, context, percepts, now_s)
        return VisualTarget(_apply_offsets(pose, context), FAR_TARGET_DEPTH_M, True)
    forward = float(direction_from_angles(dyaw, dpitch)[0])
    point = position + ray_base * (depth_m / max(forward, 1e-6))
    try:
        pose = point_to_head_angles(point, context.camera)
    except ValueError:
        pose = direction_to_head_angles(ray_base)
    pose = _now_relative(pose, stamp_s, context, percepts, now_s)
    return VisualTarget(_apply_offsets(pose, context), depth_m, False)


def face_target(face: Face, stamp_s: float, context: ModeContext, percepts: Percepts,
                *, now_s: Optional[float] = None) -> Optional[VisualTarget]:
    """The head pose that looks at ``face`` (from a face message captured at ``stamp_s``)."""
    model = face_camera_model(context, percepts)
    depth, estimated = face_depth_m(face, model)
    target = pixel_target(face.x_px, face.y_px, stamp_s, context, percepts, depth_m=depth, model=model, now_s=now_s)
    if target is None:
        return None
    return VisualTarget(target.pose, depth, estimated, face_distance_m(face, model))


def sound_target(azimuth_rad: float, stamp_s: float, context: ModeContext, percepts: Percepts,
                 *, pitch_rad: float, now_s: Optional[float] = None) -> Optional[HeadPose]:
    """The head pose that turns to a voice heard at ``azimuth_rad`` from the head (positive left).

    The sound's direction is relative to the head at its capture time (the result is relative to
    the base as it is now); the pitch is chosen by the caller (a voice carries no elevation).
    """
    head = context.head_pose_at(stamp_s, percepts)
    if head is None:
        return None
    yaw = head.yaw_rad + azimuth_rad - base_turn_since(stamp_s, context, percepts, now_s)
    return HeadPose(pitch_rad=pitch_rad, yaw_rad=yaw)

