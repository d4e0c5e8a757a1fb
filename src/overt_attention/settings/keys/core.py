"""Core keys: the original node's keys plus the shell's rates and interfaces.

Their values land in :class:`~overt_attention.settings.config.Config` itself, except three listed here but
defined with the group that uses them: ``realignmentThreshold`` and ``baseInterface`` (motion,
``config.motion``) and ``socialAttentionMode`` (social, ``config.social``).
"""

from __future__ import annotations

from typing import Optional, Tuple

from ...perception.geometry import CAMERAS, PROJECTIONS
from .motion import BASE_INTERFACE_KEY, REALIGNMENT_THRESHOLD_KEY
from .social import STRATEGY_KEY
from .spec import KeySpec, KeyWord, boolean, choice, file_name, number, radians


def image_size(value: str) -> Optional[Tuple[int, int]]:
    """``camera`` (None: the camera images' size) or a size ``WxH`` in pixels (e.g. ``640x480``), parsed once."""
    if value == "camera":
        return None
    parts = value.lower().split("x")
    if len(parts) == 2 and all(p.isdigit() and 0 < int(p) <= 8192 for p in parts):
        return int(parts[0]), int(parts[1])
    raise ValueError(f"'{value}' is neither 'camera' nor a size WxH in pixels (e.g. 640x480)")


class HeadGoalPoints(KeyWord):
    """Which points of a planned head motion a goal carries (``headGoalPoints``)."""

    KNOTS = "knots"
    ALL = "all"


class HeadGoalStart(KeyWord):
    """When a head goal starts (``headGoalStart``): at its plan's time (its stamp) or on arrival."""

    PLANNED = "planned"
    ARRIVAL = "arrival"


KEYS: Tuple[KeySpec, ...] = (
    KeySpec("platform", "platform", choice(("robot", "simulator"), lower=True), "robot",
            "robot, simulator", "which topic file to use: robotTopics or simulatorTopics"),
    KeySpec("camera", "camera", choice(tuple(sorted(CAMERAS))), None,
            ", ".join(sorted(CAMERAS)), "the RGB camera to use; also its key in the topic file"),
    REALIGNMENT_THRESHOLD_KEY,
    KeySpec("xOffsetToHeadYaw", "yaw_offset_rad", number(-30.0, 30.0, unit="degrees"), "0",
            "[-30, 30] degrees", "calibration offset subtracted from every yaw target", to_core=radians),
    KeySpec("yOffsetToHeadPitch", "pitch_offset_rad", number(-30.0, 30.0, unit="degrees"), "0",
            "[-30, 30] degrees", "calibration offset subtracted from every pitch target", to_core=radians),
    KeySpec("robotTopics", "robot_topics", file_name, None, "a file name",
            "topic file for the physical robot"),
    KeySpec("simulatorTopics", "simulator_topics", file_name, None, "a file name",
            "topic file for the simulator"),
    STRATEGY_KEY,
    KeySpec("verboseMode", "verbose", boolean, "false", "true, false",
            "log every decision and the per-shift motion metrics"),
    KeySpec("cameraProjection", "camera_projection", choice(PROJECTIONS), "pinhole",
            ", ".join(PROJECTIONS), "pixel-to-angle model: pinhole (exact) or linear (the design's equations 1, 2)"),
    KeySpec("faceImageSize", "face_image_size", image_size, "camera", "camera, or WxH in pixels",
            "size of the images the face detector's centroids refer to: the received camera images, "
            "or a fixed size when the face node uses another resolution"),
    KeySpec("faceDetectionLatency", "face_detection_latency_s", number(0.0, 2.0, unit="s"), "0.1", "[0, 2] s",
            "time from a camera frame's capture to its face message (the message has no time stamp): "
            "faces are converted with the head pose that long before their arrival; measure it on the robot"),
    KeySpec("soundDetectionLatency", "sound_detection_latency_s", number(0.0, 2.0, unit="s"), "0.05", "[0, 2] s",
            "time from a voice's capture to its direction message (no time stamp either); measure it on the robot"),
    BASE_INTERFACE_KEY,
    KeySpec("headGoalStart", "head_goal_start", choice(tuple(w.value for w in HeadGoalStart)), "planned", "planned, arrival",
            "when a head goal starts: at the time it was planned (its header stamp, as a joint trajectory "
            "controller on the node's clock honours it) or on its arrival (stamp zero, for a controller "
            "whose clock is not the node's)", to_core=HeadGoalStart),
    KeySpec("headGoalPoints", "head_goal_points", choice(tuple(w.value for w in HeadGoalPoints)), "knots", "knots, all",
            "which points of a planned head motion a goal carries: knots (a shift that is one quintic as its "
            "first and last point, which a joint trajectory controller joins by their positions, velocities "
            "and accelerations) or all (every point at gazeTrajectoryRate, for a controller that "
            "interpolates positions only)", to_core=HeadGoalPoints),
    KeySpec("statusRate", "status_rate_hz", number(1.0, 100.0, unit="Hz"), "10", "[1, 100] Hz",
            "rate of /overtAttention/mode"),
    KeySpec("controlRate", "control_rate_hz", number(5.0, 200.0, unit="Hz"), "50", "[5, 200] Hz",
            "rate of the control loop"),
)
