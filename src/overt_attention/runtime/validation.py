"""Validation of converted inputs before they reach the core: a value either passes or is refused
with a reason, and the shell keeps the last good value.

The checks are on the core's types (radians, seconds, pixels), so every shell shares them; checks
on the wire format itself (an image's ``step``, array lengths) stay in the shell. The stateless
limits are the core's own (:mod:`overt_attention.perception.limits`, applied again at every tick);
this adds what needs memory. Each check is cheap and bounded: nothing here keeps more than the
previous accepted value of each input.

A change that may be real but is suspicious (a pose that jumps, an image whose resolution
changes) is refused until ``CONFIRMATIONS`` messages in a row agree with the new value; then it
is accepted, so a relocalisation or a reconfigured camera is followed after a few messages.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Generic, Optional, Tuple, TypeVar

from ..perception import limits as limits_of
from ..perception.limits import (  # noqa: F401  (the limits, named here as the shells know them)
    JOINT_RANGE_MARGIN_RAD, MAX_FACES, MAX_FUTURE_S, MAX_IMAGE_PIXELS, MAX_LABEL_CHARS, MIN_IMAGE_SIDE_PX,
)
from ..control.safety import PEPPER_HEAD_LIMITS, HeadLimits
from ..types import CameraFrame, FaceFrame, JointStateSample, RobotPose, SoundDirection

T = TypeVar("T")

#: A pose moving faster than this between two messages is a jump (Pepper drives below 0.6 m/s).
MAX_POSE_SPEED_M_S = 2.0
MAX_POSE_JUMP_FLOOR_M = 0.25
#: Face centroids may lie this far outside the image (a box cut by the border).
CENTROID_MARGIN_PX = 2.0
#: Messages in a row that must agree before a suspicious change is accepted.
CONFIRMATIONS = 3
#: A stamp this much older than the previous one is time going backwards (jitter is tolerated).
BACKWARDS_TOLERANCE_S = 1e-3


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
        problem = limits_of.stamp_problem(sample.stamp_s, now_s) or limits_of.joints_problem(sample, self.head_limits)
        if problem:
            return refuse(problem)
        if sample.stamp_s < self._joint_stamp_s - BACKWARDS_TOLERANCE_S:
            return refuse(f"stamp {sample.stamp_s:.3f} s is older than the previous {self._joint_stamp_s:.3f} s")
        self._joint_stamp_s = sample.stamp_s
        return Checked(sample)

    def faces(self, frame: FaceFrame, now_s: float) -> Checked[FaceFrame]:
        self.observe_clock(now_s)
        problem = limits_of.faces_problem(frame)
        if problem:
            return refuse(problem)
        size = self.face_image_size or self._image_size
        for face in frame.faces:
            if size is not None and not (
                -CENTROID_MARGIN_PX <= face.x_px <= size[0] + CENTROID_MARGIN_PX
                and -CENTROID_MARGIN_PX <= face.y_px <= size[1] + CENTROID_MARGIN_PX
            ):
                return refuse(f"face {face.label!r} centroid ({face.x_px:.0f}, {face.y_px:.0f}) px is outside "
                              f"the {size[0]}x{size[1]} image")
        return Checked(frame)

    def sound(self, direction: SoundDirection, now_s: float) -> Checked[SoundDirection]:
        self.observe_clock(now_s)
        problem = ("the sound stamp is not finite" if not math.isfinite(direction.stamp_s)
                   else limits_of.sound_problem(direction))
        if problem:
            return refuse(problem)
        return Checked(direction)

    def pose(self, pose: RobotPose, now_s: float) -> Checked[RobotPose]:
        self.observe_clock(now_s)
        problem = "the pose stamp is not finite" if not math.isfinite(pose.stamp_s) else limits_of.pose_problem(pose)
        if problem:
            return refuse(problem)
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
        problem = limits_of.image_problem(frame)
        if not problem and not math.isfinite(frame.stamp_s):
            problem = "the image stamp is not finite"
        if problem:
            return refuse(problem)
        width, height = frame.width_px, frame.height_px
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
