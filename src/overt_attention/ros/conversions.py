"""Every conversion between ROS messages and the core's types, as pure functions.

Unit and sign conventions change here and nowhere else: the pose's theta and the sound azimuth
arrive in degrees, the core works in radians; the sound sign is a parameter; the status integers
exist only in this module.
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np
from geometry_msgs.msg import Point, Pose2D, Twist
from sensor_msgs.msg import Image, JointState
from std_msgs.msg import Float32
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

import rospy

from ..motion import goal_points
from ..runtime.status_wire import STATUS_FROM_WIRE, STATUS_WIRE_VALUES
from ..types import (
    BaseRotation,
    CameraFrame,
    Face,
    FaceFrame,
    HeadTrajectory,
    JointStateSample,
    ModeName,
    ModeStatus,
    RobotPose,
    SoundDirection,
    TrajectoryPoint,
)
from .messages import FollowJointTrajectoryGoal, Status, face_detection_msg_file

#: Joint order of head goals (the original node's order; the controller accepts any order).
HEAD_JOINT_NAMES = ("HeadPitch", "HeadYaw")

# -- inputs ----------------------------------------------------------------------------------------
#
# Policy for every input conversion: a message that cannot be read (a missing head joint, arrays of
# different lengths, a non-finite number, a value beyond its range, an image whose size, step and
# data do not agree) raises :class:`InvalidMessage` naming the problem; the node then warns
# (throttled) and keeps the last good value. A valid message that carries nothing (an empty face
# list: nobody in view) returns ``None``: nothing new is stored, so the last faces age out after
# ``perceptMaxAge`` and are not acted on after that.


class InvalidMessage(ValueError):
    """A message that cannot be converted; the text says what is wrong with it."""


def _finite(*values: float) -> bool:
    return all(math.isfinite(float(v)) for v in values)


def joint_state_from_msg(msg: JointState, stamp_s: float) -> JointStateSample:
    """Head joints from a JointState (names in any order); velocities optional, stamp zero = ``stamp_s``."""
    names = list(msg.name)
    missing = [joint for joint in ("HeadPitch", "HeadYaw") if joint not in names]
    if missing:
        raise InvalidMessage(f"no {' or '.join(missing)} among the joint names")
    if len(msg.position) != len(names):
        raise InvalidMessage(f"{len(names)} joint names but {len(msg.position)} positions")
    pitch_index, yaw_index = names.index("HeadPitch"), names.index("HeadYaw")
    pitch, yaw = float(msg.position[pitch_index]), float(msg.position[yaw_index])
    velocities = list(msg.velocity)
    if velocities and len(velocities) != len(names):
        raise InvalidMessage(f"{len(names)} joint names but {len(velocities)} velocities")
    pitch_vel = float(velocities[pitch_index]) if velocities else 0.0
    yaw_vel = float(velocities[yaw_index]) if velocities else 0.0
    if not _finite(pitch, yaw, pitch_vel, yaw_vel):
        raise InvalidMessage("a head joint position or velocity is not finite")
    stamp = msg.header.stamp.to_sec() if msg.header.stamp and not msg.header.stamp.is_zero() else stamp_s
    return JointStateSample(stamp, pitch, yaw, pitch_vel, yaw_vel)


def joint_state_to_msg(sample: JointStateSample) -> JointState:
    msg = JointState()
    msg.header.stamp = rospy.Time.from_sec(sample.stamp_s)
    msg.name = list(HEAD_JOINT_NAMES)
    msg.position = [sample.pitch_rad, sample.yaw_rad]
    msg.velocity = [sample.pitch_vel_rad_s, sample.yaw_vel_rad_s]
    msg.effort = []
    return msg


def faces_from_msg(msg: face_detection_msg_file, stamp_s: float) -> Optional[FaceFrame]:
    """Faces from the face detection message; ``None`` for an empty one (nobody in view).

    The message has no header, so ``stamp_s`` (its receipt time) stands for the capture time. The
    ``width``, ``height``, ``face_label_id`` and ``mutualGaze`` arrays are optional (empty), but one
    that is given must have one entry per centroid. A depth that is not positive means unknown (0).
    """
    count = len(msg.centroids)
    if count == 0:
        return None
    for name in ("face_label_id", "width", "height", "mutualGaze"):
        length = len(getattr(msg, name))
        if length not in (0, count):
            raise InvalidMessage(f"{count} centroids but {length} entries in {name}")
    faces = []
    for i, centroid in enumerate(msg.centroids):
        x, y, depth = float(centroid.x), float(centroid.y), float(centroid.z)
        width = float(msg.width[i]) if msg.width else 0.0
        height = float(msg.height[i]) if msg.height else 0.0
        if not _finite(x, y, width, height):
            raise InvalidMessage(f"face {i + 1}: a centroid or box value is not finite")
        faces.append(
            Face(
                label=str(msg.face_label_id[i]) if msg.face_label_id else str(i + 1),
                x_px=x,
                y_px=y,
                depth_m=depth if math.isfinite(depth) and depth > 0.0 else 0.0,
                width_px=width,
                height_px=height,
                mutual_gaze=bool(msg.mutualGaze[i]) if msg.mutualGaze else False,
            )
        )
    return FaceFrame(stamp_s, tuple(faces))


def faces_to_msg(frame: FaceFrame) -> face_detection_msg_file:
    msg = face_detection_msg_file()
    msg.face_label_id = [f.label for f in frame.faces]
    msg.centroids = [Point(f.x_px, f.y_px, f.depth_m) for f in frame.faces]
    msg.width = [f.width_px for f in frame.faces]
    msg.height = [f.height_px for f in frame.faces]
    msg.mutualGaze = [f.mutual_gaze for f in frame.faces]
    return msg


def sound_from_msg(msg: Float32, stamp_s: float, *, sign: float = -1.0) -> SoundDirection:
    """Sound direction from degrees on the wire to radians, positive to the robot's left.

    ``sign`` is +1 when a positive wire value means the left, −1 when it means the right (the
    sound node's GCC-PHAT convention, the default). The sound node reports ±90°: a non-finite
    value or one beyond ±90° is invalid (the original accepted ±inf).
    """
    _check_sound_sign(sign)
    degrees = float(msg.data)
    if not math.isfinite(degrees):
        raise InvalidMessage(f"sound direction {degrees} is not finite")
    if abs(degrees) > 90.0:
        raise InvalidMessage(f"sound direction {degrees:.1f} deg is beyond +-90 deg")
    return SoundDirection(stamp_s, math.radians(sign * degrees))


def sound_to_msg(direction: SoundDirection, *, sign: float = -1.0) -> Float32:
    """The wire value (degrees, ``sign`` as in :func:`sound_from_msg`) of a sound direction; its inverse."""
    _check_sound_sign(sign)
    return Float32(math.degrees(direction.azimuth_rad) * sign)


def _check_sound_sign(sign: float) -> None:
    if sign not in (1, -1):
        raise ValueError(f"`sign` must be 1 or -1; got {sign!r}")


def pose_from_msg(msg: Pose2D, stamp_s: float) -> RobotPose:
    """Robot pose; theta arrives in degrees, in [0, 360) or [−180, 180), and becomes radians."""
    if not _finite(msg.x, msg.y, msg.theta):
        raise InvalidMessage("a pose value is not finite")
    if not -180.0 <= float(msg.theta) < 360.0:
        raise InvalidMessage(f"theta {float(msg.theta):.1f} deg is outside [-180, 360) deg")
    return RobotPose(stamp_s, float(msg.x), float(msg.y), math.radians(float(msg.theta)))


def pose_to_msg(pose: RobotPose) -> Pose2D:
    return Pose2D(pose.x_m, pose.y_m, math.degrees(pose.theta_rad) % 360.0)


ENCODINGS = ("rgb8", "bgr8", "mono8")
#: The largest image read (Pepper's top camera at its highest resolution); larger ones are refused
#: before their pixels are touched.
MAX_IMAGE_PIXELS = 2560 * 1920


def image_from_msg(msg: Image, stamp_s: float) -> CameraFrame:
    """An RGB (or grey) array from an Image; rows may be padded (``step`` beyond width x channels).

    Raises :class:`InvalidMessage` for an unsupported encoding, a zero or oversized image, a
    ``step`` shorter than a row, or data whose length is not ``step`` x ``height``.
    """
    if msg.encoding not in ENCODINGS:
        raise InvalidMessage(f"image encoding {msg.encoding!r} is not supported; expected one of {', '.join(ENCODINGS)}")
    width, height, step = int(msg.width), int(msg.height), int(msg.step)
    if width <= 0 or height <= 0:
        raise InvalidMessage(f"image of {width}x{height} px has no pixels")
    if width * height > MAX_IMAGE_PIXELS:
        raise InvalidMessage(f"image of {width}x{height} px is larger than {MAX_IMAGE_PIXELS} pixels")
    channels = 1 if msg.encoding == "mono8" else 3
    row = width * channels
    if step < row:
        raise InvalidMessage(f"image step {step} is shorter than a row of {width} {msg.encoding} pixels ({row} bytes)")
    if len(msg.data) != step * height:
        raise InvalidMessage(f"image of {width}x{height} {msg.encoding}, step {step}, has {len(msg.data)} bytes; "
                             f"expected {step * height}")
    data = msg.data if isinstance(msg.data, (bytes, bytearray)) else bytes(msg.data)
    buffer = np.frombuffer(data, dtype=np.uint8)
    pixels = buffer.reshape(height, step)[:, :row]
    pixels = pixels.reshape(height, width, channels) if channels == 3 else pixels.reshape(height, width)
    if msg.encoding == "bgr8":
        pixels = pixels[:, :, ::-1]
    stamp = msg.header.stamp.to_sec() if not msg.header.stamp.is_zero() else stamp_s
    return CameraFrame(stamp, np.ascontiguousarray(pixels))


def image_to_msg(frame: CameraFrame, *, encoding: str = "rgb8") -> Image:
    if encoding not in ENCODINGS:
        raise ValueError(f"`encoding` must be one of {', '.join(ENCODINGS)}; got {encoding!r}")
    pixels = frame.pixels
    if encoding == "bgr8":
        pixels = pixels[:, :, ::-1]
    elif encoding == "mono8" and pixels.ndim == 3:
        pixels = pixels.mean(axis=2).astype(np.uint8)
    msg = Image()
    msg.header.stamp = rospy.Time.from_sec(frame.stamp_s)
    msg.height, msg.width = int(pixels.shape[0]), int(pixels.shape[1])
    msg.encoding = encoding
    msg.step = msg.width * (1 if encoding == "mono8" else 3)
    msg.data = np.ascontiguousarray(pixels, dtype=np.uint8).tobytes()
    return msg


# -- outputs ---------------------------------------------------------------------------------------


def status_to_msg(mode: ModeName, status: ModeStatus) -> Status:
    return Status(state=mode.value, value=STATUS_WIRE_VALUES[status])


def status_from_msg(msg: Status) -> tuple:
    return ModeName(msg.state), STATUS_FROM_WIRE[int(msg.value)]


def trajectory_goal_to_msg(trajectory: HeadTrajectory, *, stamped: bool = True, knots_only: bool = True) -> FollowJointTrajectoryGoal:
    """A FollowJointTrajectory goal that starts at ``trajectory.start_s`` (its header stamp).

    A trajectory controller starts a goal at its stamp, taking up a stamp in the past from where
    the running goal is then, so a goal that took a few milliseconds to arrive still joins the
    motion it replaces without a step. ``stamped=False`` sends stamp zero: "start on arrival".

    The controller joins consecutive points by the quintic of their positions, velocities and
    accelerations, so only the points :func:`~overt_attention.motion.goal_points` keeps are sent:
    for a shift that is one quintic its first and last point, which reproduce the other 20
    exactly, otherwise the knots whose quintics pass every point within 0.01 deg.
    ``knots_only=False`` (``headGoalPoints all``) sends every point, for a controller that
    interpolates positions only.
    """
    goal = FollowJointTrajectoryGoal()
    goal.trajectory = JointTrajectory()
    if stamped and trajectory.start_s > 0.0:
        goal.trajectory.header.stamp = rospy.Time.from_sec(trajectory.start_s)
    goal.trajectory.joint_names = list(HEAD_JOINT_NAMES)
    for point in (goal_points(trajectory) if knots_only else trajectory.points):
        msg_point = JointTrajectoryPoint()
        msg_point.positions = [point.pitch_rad, point.yaw_rad]
        msg_point.velocities = [point.pitch_vel_rad_s, point.yaw_vel_rad_s]
        msg_point.accelerations = [point.pitch_acc_rad_s2, point.yaw_acc_rad_s2]
        msg_point.time_from_start = rospy.Duration.from_sec(point.time_from_start_s)
        goal.trajectory.points.append(msg_point)
    return goal


def goal_start_s(goal: FollowJointTrajectoryGoal, now_s: float) -> float:
    """When a goal starts: its header stamp, or ``now_s`` for stamp zero ("start on arrival")."""
    stamp_s = goal.trajectory.header.stamp.to_sec()
    return stamp_s if stamp_s > 0.0 else now_s


def trajectory_from_goal_msg(goal: FollowJointTrajectoryGoal, start_s: float) -> HeadTrajectory:
    """The inverse of :func:`trajectory_goal_to_msg`, accepting any joint order.

    Raises ValueError when HeadPitch or HeadYaw is missing (the controller answers INVALID_JOINTS).
    """
    names = list(goal.trajectory.joint_names)
    try:
        pitch_i, yaw_i = names.index("HeadPitch"), names.index("HeadYaw")
    except ValueError:
        raise ValueError(f"joint_names must contain HeadPitch and HeadYaw; got {names}") from None
    points = []
    for p in goal.trajectory.points:
        def pick(values, index):
            return float(values[index]) if len(values) > max(pitch_i, yaw_i) else 0.0

        if len(p.positions) <= max(pitch_i, yaw_i):
            raise ValueError("a trajectory point has fewer positions than joint names")
        points.append(
            TrajectoryPoint(
                time_from_start_s=p.time_from_start.to_sec(),
                pitch_rad=float(p.positions[pitch_i]),
                yaw_rad=float(p.positions[yaw_i]),
                pitch_vel_rad_s=pick(p.velocities, pitch_i),
                yaw_vel_rad_s=pick(p.velocities, yaw_i),
                pitch_acc_rad_s2=pick(p.accelerations, pitch_i),
                yaw_acc_rad_s2=pick(p.accelerations, yaw_i),
            )
        )
    return HeadTrajectory(start_s, tuple(points))


def base_to_twist(command: BaseRotation) -> Twist:
    """A Twist for the Wheels topic: angular.z is an angle (moveto) or a rate (velocity); stop is 0."""
    twist = Twist()
    if command.stop:
        return twist
    twist.angular.z = float(command.angle_rad if command.angle_rad is not None else command.angular_vel_rad_s)
    return twist


def twist_to_base(twist: Twist, *, interface: str) -> BaseRotation:
    """The inverse of :func:`base_to_twist` for a robot that knows which interface it serves."""
    value = float(twist.angular.z)
    if value == 0.0:
        return BaseRotation(stop=True)
    if interface == "moveto":
        return BaseRotation(angle_rad=value)
    return BaseRotation(angular_vel_rad_s=value)
