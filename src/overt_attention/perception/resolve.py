"""The resolve stage: once per tick, every percept turned into a world-frame direction.

A face, sound or camera image arrives 50-300 ms after it was captured, while the head and the base
may be moving. Each percept is converted here, and nowhere else, with the head pose and the base
heading of its capture time (from the pose history): a face becomes the world gaze that puts it on
the optical axis (its depth measured, else estimated from the box size), a voice the world gaze
toward it, an image the head pose and heading the scanning mode projects its map with. The modes
receive the result (:class:`Resolved`) and turn a world direction into head angles relative to the
base *now* with one function, :func:`head_pose_toward` (``Resolved.head_pose``).

Conventions: a :class:`WorldGaze` is a direction in the world frame written as the gaze that looks
along it (yaw: base heading + head yaw, left positive; pitch: the head's, down positive). Without
localisation the world frame is the base frame (heading 0). The calibration offsets
``xOffsetToHeadYaw``/``yOffsetToHeadPitch`` are taken out of every visual gaze here
(:meth:`Resolved.visual_gaze` for a ray, the faces' gazes) and nowhere else.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from .geometry import (
    CameraModel,
    CameraSpec,
    angles_from_direction,
    camera_pose_in_base,
    direction_from_angles,
    direction_to_head_angles,
    head_rotation,
    point_to_head_angles,
    wrap_angle_rad,
)
from ..attention.memory import base_to_world_rotation
from .pose_history import PoseHistory
from ..types import CameraFrame, Face, FaceFrame, HeadPose, Percepts, SoundDirection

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
class WorldGaze:
    """A world-frame direction as the gaze along it: yaw = base heading + head yaw, pitch the head's."""

    yaw_rad: float
    pitch_rad: float


def head_pose_toward(gaze: WorldGaze, heading_now_rad: float) -> HeadPose:
    """The head angles, relative to the base at ``heading_now_rad``, that look along ``gaze``.

    The one world -> head conversion of the decide step: a base turn since a percept's capture is
    taken out here (a target seen before a left turn lies that much further right now).
    """
    return HeadPose(gaze.pitch_rad, wrap_angle_rad(gaze.yaw_rad - heading_now_rad))


def depth_from_box_m(face: Face, model: CameraModel) -> Optional[float]:
    """Distance along the optical axis estimated from the box width (pinhole: Z = f * W / w)."""
    size_px = face.width_px if face.width_px > 0 else face.height_px
    if size_px <= 0:
        return None
    return model.fx_px * FACE_WIDTH_M / size_px


def face_depth_m(face: Face, model: CameraModel) -> Tuple[float, bool]:
    """(depth, estimated): the measured depth, else the box-size estimate, else a far default."""
    if face.depth_m > 0.0:
        return face.depth_m, False
    estimate = depth_from_box_m(face, model)
    if estimate is not None:
        return estimate, True
    return FAR_TARGET_DEPTH_M, True


def face_distance_m(face: Face, model: CameraModel, angles_rad: Optional[Tuple[float, float]] = None) -> float:
    """Straight-line distance from the camera to ``face``: its depth along the axis over the ray's
    cosine (a face at the image edge is farther than its depth says), from the box size when the
    depth is unknown. ``angles_rad``: the face's (dyaw, dpitch) from the axis, when known."""
    depth, _ = face_depth_m(face, model)
    dyaw, dpitch = model.pixel_to_angles(face.x_px, face.y_px) if angles_rad is None else angles_rad
    forward = math.cos(dpitch) * math.cos(dyaw)
    return depth / max(forward, 1e-6)


@dataclass(frozen=True)
class CapturePose:
    """The head pose and the base heading when a percept was captured.

    ``head`` is None when no joint state is known at all; ``heading_rad`` is the history's, else
    the heading now (no turn since), 0 without localisation.
    """

    stamp_s: float
    head: Optional[HeadPose]
    heading_rad: float


@dataclass(frozen=True)
class RecordedPose:
    """What the pose history holds for ``stamp_s``: the head pose and the heading, each None when out of reach."""

    stamp_s: float
    head: Optional[HeadPose]
    heading_rad: Optional[float]


@dataclass(frozen=True)
class ResolvedFace:
    """One face of a message: the world gaze that centres it, and what is known about its distance.

    ``gaze`` has the calibration offsets taken out; ``ray_world`` is the camera ray through the box
    centre (world frame, offsets not applied), for projecting the face into another image. Both are
    None when the head pose at the capture is unknown. ``depth_m`` is along the optical axis,
    ``distance_m`` the straight line from the camera (what engagement radii are about).
    """

    face: Face
    gaze: Optional[WorldGaze]
    ray_world: Optional[np.ndarray]
    depth_m: float
    depth_estimated: bool
    distance_m: float

    def engaged(self, radius_m: float) -> bool:
        """A face that looks at the robot from within ``radius_m`` (the engagement test of every mode)."""
        return self.face.mutual_gaze and self.distance_m <= radius_m


@dataclass(frozen=True)
class ResolvedFaces:
    """A face message resolved: ``frame`` as received, ``head_gaze`` the head's own world gaze then."""

    frame: FaceFrame
    capture: CapturePose
    model: CameraModel
    faces: Tuple[ResolvedFace, ...]
    head_gaze: Optional[WorldGaze]

    @property
    def stamp_s(self) -> float:
        return self.frame.stamp_s


@dataclass(frozen=True)
class ResolvedSound:
    """A voice direction: ``gaze`` toward it in the world (the head's pitch then), None without a head pose."""

    sound: SoundDirection
    gaze: Optional[WorldGaze]

    @property
    def stamp_s(self) -> float:
        return self.sound.stamp_s


@dataclass(frozen=True)
class ResolvedImage:
    """A camera image with the pose of its capture, for projecting map pixels into the world.

    ``previous`` is the pose history's answer, now, for the previous image's capture time (to tell
    whether the camera moved between the two); None for the first image.
    """

    frame: CameraFrame
    capture: CapturePose
    model: CameraModel
    previous: Optional[RecordedPose]

    @property
    def stamp_s(self) -> float:
        return self.frame.stamp_s

    @property
    def to_world(self) -> np.ndarray:
        """Rotation from the camera's axes (x forward, y left, z up) to the world frame at the capture."""
        head = self.capture.head if self.capture.head is not None else HeadPose(0.0, 0.0)
        return base_to_world_rotation(self.capture.heading_rad) @ head_rotation(head)

    def pixel_ray_world(self, x_px: float, y_px: float) -> np.ndarray:
        """The world direction of the ray through pixel (x, y) of this image."""
        return self.to_world @ direction_from_angles(*self.model.pixel_to_angles(x_px, y_px))


@dataclass(frozen=True)
class Resolved:
    """A tick's percepts resolved: what every mode decides on.

    ``percepts`` is the snapshot as received (joint states, pose, image pixels); ``head_now`` the
    head pose at the tick (None before any joint state); ``heading_now_rad`` the base heading at
    the tick (the latest pose carried on at its rate), None without localisation.
    """

    percepts: Percepts
    now_s: float
    head_now: Optional[HeadPose]
    heading_now_rad: Optional[float]
    face_model: CameraModel
    faces: Optional[ResolvedFaces]
    sound: Optional[ResolvedSound]
    image: Optional[ResolvedImage]
    offsets_rad: Tuple[float, float]
    turn_start_heading_rad: Optional[float] = None

    def head_pose(self, gaze: WorldGaze) -> HeadPose:
        """The head angles relative to the base now that look along ``gaze`` (:func:`head_pose_toward`)."""
        return head_pose_toward(gaze, 0.0 if self.heading_now_rad is None else self.heading_now_rad)

    def visual_gaze(self, ray_world: np.ndarray) -> WorldGaze:
        """The gaze that centres a far target seen along ``ray_world``: its angles, offsets taken out."""
        yaw, pitch = angles_from_direction(ray_world)
        pitch_offset, yaw_offset = self.offsets_rad
        return WorldGaze(yaw - yaw_offset, pitch - pitch_offset)


def calibration_offsets_rad(config) -> Tuple[float, float]:
    """(pitch, yaw) to subtract from the head pose aimed at a target: the calibration offsets, in radians."""
    return config.pitch_offset_rad, config.yaw_offset_rad


class Resolver:
    """The resolve stage of the controller: the pose history and the camera, applied to each tick's percepts.

    The controller records every tick's joint states and pose in ``history`` before it calls
    :meth:`resolve`. ``motion`` (a :class:`~overt_attention.motion.MotionView`, optional) lets the
    heading at the start of a running base turn be resolved too.
    """

    def __init__(self, config, camera: CameraSpec, history: Optional[PoseHistory] = None, motion=None) -> None:
        self.config = config
        self.camera = camera
        self.history = history if history is not None else PoseHistory()
        self.motion = motion
        self.offsets_rad = calibration_offsets_rad(config)
        self._image_stamps: Tuple[Optional[float], Optional[float]] = (None, None)  # previous, latest
        self._faces: Optional[ResolvedFaces] = None  # the latest face message, resolved when first seen
        #: The size of the last camera image seen: faces sized by the camera keep it when the shell
        #: receives no images (it needs them only now and then to check the size).
        self._image_size_px: Optional[Tuple[int, int]] = None

    def camera_model(self, width_px: int, height_px: int) -> CameraModel:
        """The configured camera at the resolution actually received, with the configured projection."""
        return CameraModel.for_camera(self.camera, width_px, height_px, projection=self.config.camera_projection)

    def image_model(self, percepts: Percepts) -> CameraModel:
        """The camera model of the images faces and saliency refer to: the received size, else the
        last one received, else nominal."""
        if percepts.image is not None:
            self._image_size_px = (percepts.image.width_px, percepts.image.height_px)
        size = self._image_size_px or (self.camera.nominal_width_px, self.camera.nominal_height_px)
        return self.camera_model(*size)

    def face_model(self, percepts: Percepts) -> CameraModel:
        """The camera model of the face detector's images: ``faceImageSize``, or the camera images' size."""
        size = self.config.face_image_size
        return self.image_model(percepts) if size is None else self.camera_model(*size)

    def resolve(self, percepts: Percepts, now_s: float) -> Resolved:
        """Every percept of the tick with the pose of its capture time (the history already holds this tick's)."""
        heading_now = self.heading_now_rad(percepts, now_s)
        face_model = self.face_model(percepts)
        return Resolved(
            percepts=percepts,
            now_s=now_s,
            head_now=self.capture(now_s, percepts, heading_now).head,
            heading_now_rad=heading_now,
            face_model=face_model,
            faces=None if percepts.faces is None else self._resolved_faces(percepts, face_model, heading_now),
            sound=None if percepts.sound is None else self._sound(percepts.sound, percepts, heading_now),
            image=None if percepts.image is None else self._image(percepts.image, percepts, heading_now),
            offsets_rad=self.offsets_rad,
            turn_start_heading_rad=self._turn_start_heading(now_s),
        )

    def heading_now_rad(self, percepts: Percepts, now_s: Optional[float] = None) -> Optional[float]:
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
        span = self.history.base_span_s
        if ahead_s <= 0.0 or span is None or span[1] - span[0] <= 0.0:
            return pose.theta_rad
        back_s = min(HEADING_RATE_INTERVAL_S, span[1] - span[0])
        before = self.history.heading_at(pose.stamp_s - back_s)
        if before is None or before.clamped:
            return pose.theta_rad
        rate_rad_s = wrap_angle_rad(pose.theta_rad - before.theta_rad) / back_s
        return wrap_angle_rad(pose.theta_rad + rate_rad_s * ahead_s)

    def capture(self, stamp_s: float, percepts: Percepts, heading_now_rad: Optional[float]) -> CapturePose:
        """The head pose (history, else the latest measurement) and heading at ``stamp_s``.

        The heading is the history's, else ``heading_now_rad`` (no turn since); 0 when that is None.
        """
        lookup = self.history.head_at(stamp_s)
        if lookup is not None:
            head: Optional[HeadPose] = lookup.pose
        else:
            head = percepts.joints.pose if percepts.joints is not None else None
        if heading_now_rad is None:
            return CapturePose(stamp_s, head, 0.0)
        then = self.history.heading_at(stamp_s)
        return CapturePose(stamp_s, head, then.theta_rad if then is not None else heading_now_rad)

    def _resolved_faces(self, percepts: Percepts, model: CameraModel, heading_now: Optional[float]) -> ResolvedFaces:
        """The face message resolved once, on the first tick that holds it (the same message on the
        following ticks keeps its world directions: they do not change with the pose now)."""
        known = self._faces
        if known is None or known.frame is not percepts.faces or known.model != model:
            self._faces = known = self._faces_of(percepts.faces, percepts, model, heading_now)
        return known

    def _faces_of(self, frame: FaceFrame, percepts: Percepts, model: CameraModel,
                  heading_now: Optional[float]) -> ResolvedFaces:
        capture = self.capture(frame.stamp_s, percepts, heading_now)
        head_gaze = None
        if capture.head is not None:
            head_gaze = WorldGaze(capture.head.yaw_rad + capture.heading_rad, capture.head.pitch_rad)
        # The camera's pose and the base's rotation are the capture's, the same for every face.
        camera = camera_pose_in_base(capture.head, self.camera) if capture.head is not None else None
        base_to_world = base_to_world_rotation(capture.heading_rad)
        faces = tuple(self._face(face, capture, model, camera, base_to_world) for face in frame.faces)
        return ResolvedFaces(frame, capture, model, faces, head_gaze)

    def _face(self, face: Face, capture: CapturePose, model: CameraModel,
              camera: Optional[Tuple[np.ndarray, np.ndarray]], base_to_world: np.ndarray) -> ResolvedFace:
        """The gaze that puts ``face`` on the optical axis: exact at its depth (the camera's offset from
        the head axes included), along its ray when the point is too close for that."""
        depth, estimated = face_depth_m(face, model)
        finite = math.isfinite(face.x_px) and math.isfinite(face.y_px)
        angles = model.pixel_to_angles(face.x_px, face.y_px) if finite else None
        distance = face_distance_m(face, model, angles)
        if camera is None or angles is None:
            return ResolvedFace(face, None, None, depth, estimated, distance)
        ray_camera = direction_from_angles(*angles)
        position, rotation = camera
        ray_base = rotation @ ray_camera
        point = position + ray_base * (depth / max(float(ray_camera[0]), 1e-6))
        try:
            aim = point_to_head_angles(point, self.camera)
        except ValueError:
            aim = direction_to_head_angles(ray_base)
        pitch_offset, yaw_offset = self.offsets_rad
        gaze = WorldGaze(aim.yaw_rad - yaw_offset + capture.heading_rad, aim.pitch_rad - pitch_offset)
        ray_world = base_to_world @ ray_base
        return ResolvedFace(face, gaze, ray_world, depth, estimated, distance)

    def _sound(self, sound: SoundDirection, percepts: Percepts, heading_now: Optional[float]) -> ResolvedSound:
        """A voice heard at ``azimuth_rad`` from the head (positive left); a voice carries no elevation,
        so its pitch is the head's at the capture."""
        capture = self.capture(sound.stamp_s, percepts, heading_now)
        if capture.head is None:
            return ResolvedSound(sound, None)
        yaw = capture.head.yaw_rad + sound.azimuth_rad + capture.heading_rad
        return ResolvedSound(sound, WorldGaze(yaw, capture.head.pitch_rad))

    def _image(self, frame: CameraFrame, percepts: Percepts, heading_now: Optional[float]) -> ResolvedImage:
        previous_s, latest_s = self._image_stamps
        if frame.stamp_s != latest_s:
            previous_s, latest_s = latest_s, frame.stamp_s
            self._image_stamps = (previous_s, latest_s)
        previous = None
        if previous_s is not None:
            head, heading = self.history.head_at(previous_s), self.history.heading_at(previous_s)
            previous = RecordedPose(previous_s, None if head is None else head.pose,
                                    None if heading is None else heading.theta_rad)
        return ResolvedImage(frame, self.capture(frame.stamp_s, percepts, heading_now),
                             self.camera_model(frame.width_px, frame.height_px), previous)

    def _turn_start_heading(self, now_s: float) -> Optional[float]:
        motion = self.motion
        turn = motion.base_turn(now_s) if motion is not None else None
        if turn is None:
            return None
        start = self.history.heading_at(turn.start_s)
        return start.theta_rad if start is not None else None
