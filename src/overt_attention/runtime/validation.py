"""Validation of converted inputs before they reach the core: a value either passes or is refused
with a reason, and the shell keeps the last good value.

The checks are on the core's types (radians, seconds, pixels), so every shell shares them; checks
on the wire format itself (an image's ``step``, array lengths) stay in the shell. Each check is
cheap and bounded: nothing here keeps more than the previous accepted value of each input.

A change that may be real but is suspicious (a pose that jumps, an image whose resolution
changes) is refused until ``CONFIRMATIONS`` messages in a row agree with the new value; then it
is accepted, so a relocalisation or a reconfigured camera is followed after a few messages.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Generic, Optional, Tuple, TypeVar

from ..safety import PEPPER_HEAD_LIMITS, HeadLimits
from ..types import CameraFrame, FaceFrame, JointStateSample, RobotPose, SoundDirection

T = TypeVar("T")

#: Measured joint angles may overshoot the commanded range a little; beyond this they are wrong.
JOINT_RANGE_MARGIN_RAD = math.radians(5.0)
#: More faces than this in one message is not a scene Pepper's detector reports.
MAX_FACES = 50
MAX_LABEL_CHARS = 64
#: Face centroids may lie this far outside the image (a box cut by the border).
CENTROID_MARGIN_PX = 2.0
MIN_IMAGE_SIDE_PX = 8
#: The largest frame accepted (Pepper's top camera at its highest resolution: 2560 x 1920).
MAX_IMAGE_PIXELS = 2560 * 1920
#: A pose moving faster than this between two messages is a jump (Pepper drives below 0.6 m/s).
MAX_POSE_SPEED_M_S = 2.0
MAX_POSE_JUMP_FLOOR_M = 0.25
#: Messages in a row that must agree before a suspicious change is accepted.
CONFIRMATIONS = 3
#: A stamp this much older than the previous one is time going backwards (jitter is tolerated).
BACKWARDS_TOLERANCE_S = 1e-3
#: A stamp this far ahead of the shell's clock is wrong (it would make every later one "backwards").
MAX_FUTURE_S = 1.0


@dataclass(frozen=True)
class Checked(Generic[T]):
    """A validated value, or ``None`` and the reason it was refused."""

    value: Optional[T]
    problem: str = ""

    @property
    def ok(self) -> bool:
        return self.value is not None


def refuse(problem: str) -> Checked:
    return Checked(None, problem)


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


class InputValidator:
    """Checks each input against its limits and against the last value accepted.

    ``now_s`` is the shell's clock. When it goes back (a simulator or bag restarted) the memory of
    earlier stamps is dropped, so the inputs of the new run are not refused as "going backwards".
    """

    def __init__(self, head_limits: HeadLimits = PEPPER_HEAD_LIMITS, *,
                 face_image_size: Optional[Tuple[int, int]] = None) -> None:
        self.head_limits = head_limits
        #: The face detector's image size (``faceImageSize``); None: the camera images' size.
        self.face_image_size = face_image_size
        self._last_now_s = -math.inf
        self._joint_stamp_s = -math.inf
        self._pose: Optional[RobotPose] = None
        self._pose_candidate: Tuple[Optional[RobotPose], int] = (None, 0)
        self._image_size: Optional[Tuple[int, int]] = None
        self._size_candidate: Tuple[Optional[Tuple[int, int]], int] = (None, 0)

    def observe_clock(self, now_s: float) -> bool:
        """Note the shell's time; True when it went back (then the memory of stamps is dropped)."""
        went_back = now_s < self._last_now_s - BACKWARDS_TOLERANCE_S
        if went_back:
            self._joint_stamp_s = -math.inf
            self._pose = None
            self._pose_candidate = (None, 0)
        self._last_now_s = now_s
        return went_back

    # -- each input ------------------------------------------------------------------------------
    def joints(self, sample: JointStateSample, now_s: float) -> Checked[JointStateSample]:
        self.observe_clock(now_s)
        values = (sample.stamp_s, sample.pitch_rad, sample.yaw_rad, sample.pitch_vel_rad_s, sample.yaw_vel_rad_s)
        if not _finite(*values):
            return refuse("a joint position, velocity or stamp is not finite")
        limits, margin = self.head_limits, JOINT_RANGE_MARGIN_RAD
        if not limits.yaw_min_rad - margin <= sample.yaw_rad <= limits.yaw_max_rad + margin:
            return refuse(f"HeadYaw {math.degrees(sample.yaw_rad):.1f} deg is outside the joint range")
        if not limits.pitch_min_rad - margin <= sample.pitch_rad <= limits.pitch_max_rad + margin:
            return refuse(f"HeadPitch {math.degrees(sample.pitch_rad):.1f} deg is outside the joint range")
        if sample.stamp_s > now_s + MAX_FUTURE_S:
            return refuse(f"stamp {sample.stamp_s:.3f} s is ahead of the clock ({now_s:.3f} s)")
        if sample.stamp_s < self._joint_stamp_s - BACKWARDS_TOLERANCE_S:
            return refuse(f"stamp {sample.stamp_s:.3f} s is older than the previous {self._joint_stamp_s:.3f} s")
        self._joint_stamp_s = sample.stamp_s
        return Checked(sample)

    def faces(self, frame: FaceFrame, now_s: float) -> Checked[FaceFrame]:
        self.observe_clock(now_s)
        if len(frame.faces) > MAX_FACES:
            return refuse(f"{len(frame.faces)} faces in one message (at most {MAX_FACES})")
        size = self.face_image_size or self._image_size
        for face in frame.faces:
            if not _finite(face.x_px, face.y_px, face.depth_m, face.width_px, face.height_px):
                return refuse(f"face {face.label[:MAX_LABEL_CHARS]!r} has a non-finite value")
            if len(face.label) > MAX_LABEL_CHARS:
                return refuse(f"a face label of {len(face.label)} characters (at most {MAX_LABEL_CHARS})")
            if face.depth_m < 0.0 or face.width_px < 0.0 or face.height_px < 0.0:
                return refuse(f"face {face.label!r} has a negative depth or box size")
            if size is not None and not (
                -CENTROID_MARGIN_PX <= face.x_px <= size[0] + CENTROID_MARGIN_PX
                and -CENTROID_MARGIN_PX <= face.y_px <= size[1] + CENTROID_MARGIN_PX
            ):
                return refuse(f"face {face.label!r} centroid ({face.x_px:.0f}, {face.y_px:.0f}) px is outside "
                              f"the {size[0]}x{size[1]} image")
        return Checked(frame)

    def sound(self, direction: SoundDirection, now_s: float) -> Checked[SoundDirection]:
        self.observe_clock(now_s)
        if not _finite(direction.azimuth_rad, direction.stamp_s):
            return refuse("the sound direction is not finite")
        if abs(direction.azimuth_rad) > math.pi + 1e-9:
            return refuse(f"sound direction {math.degrees(direction.azimuth_rad):.1f} deg is beyond +-180 deg")
        return Checked(direction)

    def pose(self, pose: RobotPose, now_s: float) -> Checked[RobotPose]:
        self.observe_clock(now_s)
        if not _finite(pose.stamp_s, pose.x_m, pose.y_m, pose.theta_rad):
            return refuse("a pose value is not finite")
        if not -math.pi - 1e-9 <= pose.theta_rad < 2.0 * math.pi:
            return refuse(f"theta {math.degrees(pose.theta_rad):.1f} deg is outside [-180, 360) deg")
        last = self._pose
        if last is not None:
            dt = max(pose.stamp_s - last.stamp_s, 0.0)
            jump = math.hypot(pose.x_m - last.x_m, pose.y_m - last.y_m)
            if jump > MAX_POSE_JUMP_FLOOR_M + MAX_POSE_SPEED_M_S * dt and not self._confirm_pose(pose):
                return refuse(f"the pose jumped {jump:.2f} m in {dt:.2f} s")
        self._pose = pose
        self._pose_candidate = (None, 0)
        return Checked(pose)

    def _confirm_pose(self, pose: RobotPose) -> bool:
        candidate, count = self._pose_candidate
        near = candidate is not None and math.hypot(pose.x_m - candidate.x_m, pose.y_m - candidate.y_m) <= (
            MAX_POSE_JUMP_FLOOR_M + MAX_POSE_SPEED_M_S * max(pose.stamp_s - candidate.stamp_s, 0.0))
        count = count + 1 if near else 1
        self._pose_candidate = (pose, count)
        return count >= CONFIRMATIONS

    def image(self, frame: CameraFrame, now_s: float) -> Checked[CameraFrame]:
        self.observe_clock(now_s)
        pixels = frame.pixels
        if pixels.ndim not in (2, 3) or (pixels.ndim == 3 and pixels.shape[2] not in (1, 3)):
            return refuse(f"pixel array of shape {pixels.shape} is neither grey nor RGB")
        width, height = frame.width_px, frame.height_px
        if min(width, height) < MIN_IMAGE_SIDE_PX:
            return refuse(f"image of {width}x{height} px is smaller than {MIN_IMAGE_SIDE_PX} px a side")
        if width * height > MAX_IMAGE_PIXELS:
            return refuse(f"image of {width}x{height} px is larger than {MAX_IMAGE_PIXELS} pixels")
        if not math.isfinite(frame.stamp_s):
            return refuse("the image stamp is not finite")
        size = (width, height)
        if self._image_size is not None and size != self._image_size:
            candidate, count = self._size_candidate
            count = count + 1 if candidate == size else 1
            self._size_candidate = (size, count)
            if count < CONFIRMATIONS:
                old = self._image_size
                return refuse(f"the resolution changed from {old[0]}x{old[1]} to {width}x{height} px "
                              f"(accepted after {CONFIRMATIONS} frames in a row)")
        self._image_size = size
        self._size_candidate = (None, 0)
        return Checked(frame)
