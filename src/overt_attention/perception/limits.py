"""What a percept may hold for the core to act on it: the stateless limits every input must keep.

The core applies them itself at the entry of every tick
(:meth:`~overt_attention.control.controller.AttentionController.step`), so that it is safe on its own,
whoever drives it: a value outside them could make work or memory unbounded (a measured head yaw
of 2e5 rad, a finite number, once planned a head move of 10^5 s sampled at 50 Hz, gigabytes of
trajectory points). A percept that breaks a limit is left out of the tick, as if it had not come.
The shells' :class:`~overt_attention.runtime.validation.InputValidator` uses the same checks and
adds the ones that need memory (time going backwards, jumps, a resolution change).

Each check returns ``""`` when the value is admissible, else the reason.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..control.safety import HeadLimits
from ..types import CameraFrame, FaceFrame, JointStateSample, Percepts, RobotPose, SoundDirection

#: Measured joint angles may overshoot the commanded range a little; beyond this they are wrong.
JOINT_RANGE_MARGIN_RAD = math.radians(5.0)
#: A measured joint speed above this multiple of the joint's limit is wrong.
JOINT_SPEED_MARGIN = 2.0
#: More faces than this in one message is not a scene Pepper's detector reports.
MAX_FACES = 50
MAX_LABEL_CHARS = 64
#: Face centroids and box sizes beyond this (pixels) are not from any camera image.
MAX_PIXEL_COORDINATE = 1e5
#: A box size given (not 0) must be at least this (pixels): a depth estimated from it stays finite.
MIN_BOX_SIDE_PX = 1.0
MIN_IMAGE_SIDE_PX = 8
#: The largest frame accepted (Pepper's top camera at its highest resolution: 2560 x 1920).
MAX_IMAGE_PIXELS = 2560 * 1920
#: Positions farther from the map's origin than this (metres) are not a building's.
MAX_POSITION_M = 1e5
#: A stamp this far ahead of the clock is wrong (it would make every later one "backwards").
MAX_FUTURE_S = 1.0


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


def stamp_problem(stamp_s: float, now_s: float) -> str:
    if not math.isfinite(stamp_s):
        return "the stamp is not finite"
    if stamp_s > now_s + MAX_FUTURE_S:
        return f"stamp {stamp_s:.3f} s is ahead of the clock ({now_s:.3f} s)"
    return ""


def joints_problem(sample: JointStateSample, limits: HeadLimits) -> str:
    if not _finite(sample.pitch_rad, sample.yaw_rad, sample.pitch_vel_rad_s, sample.yaw_vel_rad_s):
        return "a joint position or velocity is not finite"
    margin = JOINT_RANGE_MARGIN_RAD
    if not limits.yaw_min_rad - margin <= sample.yaw_rad <= limits.yaw_max_rad + margin:
        return f"HeadYaw {math.degrees(sample.yaw_rad):.1f} deg is outside the joint range"
    if not limits.pitch_min_rad - margin <= sample.pitch_rad <= limits.pitch_max_rad + margin:
        return f"HeadPitch {math.degrees(sample.pitch_rad):.1f} deg is outside the joint range"
    if abs(sample.yaw_vel_rad_s) > JOINT_SPEED_MARGIN * limits.yaw_vel_max_rad_s or \
            abs(sample.pitch_vel_rad_s) > JOINT_SPEED_MARGIN * limits.pitch_vel_max_rad_s:
        return "a joint velocity is beyond twice the joint's speed limit"
    return ""


def faces_problem(frame: FaceFrame) -> str:
    if len(frame.faces) > MAX_FACES:
        return f"{len(frame.faces)} faces in one message (at most {MAX_FACES})"
    for face in frame.faces:
        if len(face.label) > MAX_LABEL_CHARS:
            return f"a face label of {len(face.label)} characters (at most {MAX_LABEL_CHARS})"
        if not _finite(face.x_px, face.y_px, face.depth_m, face.width_px, face.height_px):
            return f"face {face.label!r} has a non-finite value"
        if face.depth_m < 0.0 or face.width_px < 0.0 or face.height_px < 0.0:
            return f"face {face.label!r} has a negative depth or box size"
        if 0.0 < min(face.width_px or MIN_BOX_SIDE_PX, face.height_px or MIN_BOX_SIDE_PX) < MIN_BOX_SIDE_PX:
            return f"a face box is smaller than {MIN_BOX_SIDE_PX:.0f} px (face {face.label!r})"
        if max(abs(face.x_px), abs(face.y_px), face.width_px, face.height_px) > MAX_PIXEL_COORDINATE:
            return f"a face centroid or box size is beyond {MAX_PIXEL_COORDINATE:.0f} px (face {face.label!r})"
    return ""


def sound_problem(direction: SoundDirection) -> str:
    if not math.isfinite(direction.azimuth_rad):
        return "the sound direction is not finite"
    if abs(direction.azimuth_rad) > math.pi + 1e-9:
        return f"sound direction {math.degrees(direction.azimuth_rad):.1f} deg is beyond +-180 deg"
    return ""


def pose_problem(pose: RobotPose) -> str:
    if not _finite(pose.x_m, pose.y_m, pose.theta_rad):
        return "a pose value is not finite"
    if not -math.pi - 1e-9 <= pose.theta_rad < 2.0 * math.pi:
        return f"theta {math.degrees(pose.theta_rad):.1f} deg is outside [-180, 360) deg"
    if max(abs(pose.x_m), abs(pose.y_m)) > MAX_POSITION_M:
        return f"the position is beyond {MAX_POSITION_M:.0f} m of the origin: ({pose.x_m:.3g}, {pose.y_m:.3g}) m"
    return ""


def image_problem(frame: CameraFrame) -> str:
    pixels = frame.pixels
    if not isinstance(pixels, np.ndarray) or pixels.dtype != np.uint8:
        return "the pixels are not an array of uint8"
    if pixels.ndim not in (2, 3) or (pixels.ndim == 3 and pixels.shape[2] not in (1, 3)):
        return f"pixel array of shape {pixels.shape} is neither grey nor RGB"
    width, height = frame.width_px, frame.height_px
    if min(width, height) < MIN_IMAGE_SIDE_PX:
        return f"image of {width}x{height} px is smaller than {MIN_IMAGE_SIDE_PX} px a side"
    if width * height > MAX_IMAGE_PIXELS:
        return f"image of {width}x{height} px is larger than {MAX_IMAGE_PIXELS} pixels"
    return ""


def percept_problems(percepts: Percepts, now_s: float, limits: HeadLimits) -> dict:
    """The inadmissible percepts of a snapshot: field name -> reason (empty when all are admissible)."""
    checks = {"joints": lambda v: joints_problem(v, limits), "faces": faces_problem, "sound": sound_problem,
              "pose": pose_problem, "image": image_problem}
    problems = {}
    for name, check in checks.items():
        value = getattr(percepts, name)
        if value is not None:
            problem = stamp_problem(value.stamp_s, now_s) or check(value)
            if problem:
                problems[name] = problem
    return problems


def admissible(percepts: Percepts, problems: dict) -> Percepts:
    """The snapshot without the percepts named in ``problems``."""
    return replace(percepts, **{name: None for name in problems}) if problems else percepts
