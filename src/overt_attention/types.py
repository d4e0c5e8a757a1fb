"""Plain data types shared by the core, the ROS shell and the simulator.

Conventions, written down once (REP-103):

* Angles are radians unless a name ends in ``_deg``. Times are seconds (``_s``), a float on one clock
  (ROS time in the node, simulation time in the simulator); nothing in the core reads a clock.
* ``HeadYaw`` is positive to the robot's left; ``HeadPitch`` is positive **down** (Pepper's joint
  convention), so "looking up" is a negative pitch.
* Images are ``(row, col)`` arrays. Pixel coordinates (face centroids, saliency winners) are
  continuous ``(x, y)`` = (towards the right, downwards) with ``(0, 0)`` at the top-left *corner* of
  the image: the pixel at (row r, col c) covers ``[c, c+1) x [r, r+1)``, its centre is
  ``(c + 0.5, r + 0.5)``, and the optical centre of an ideal camera is ``(W/2, H/2)``.
* The world frame is the localisation frame: x, y in metres, heading ``theta_rad`` counter-clockwise
  from the world x axis (the wire carries degrees; the conversion happens in the ROS shell only).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import NamedTuple, Optional, Tuple

import numpy as np


@dataclass(frozen=True)
class HeadPose:
    """Head joint angles at one instant."""

    pitch_rad: float
    yaw_rad: float


@dataclass(frozen=True)
class JointStateSample:
    """Measured head joint angles, stamped with the time they were measured."""

    stamp_s: float
    pitch_rad: float
    yaw_rad: float
    pitch_vel_rad_s: float = 0.0
    yaw_vel_rad_s: float = 0.0

    @property
    def pose(self) -> HeadPose:
        return HeadPose(self.pitch_rad, self.yaw_rad)


@dataclass(frozen=True)
class RobotPose:
    """Robot base pose in the world frame."""

    stamp_s: float
    x_m: float
    y_m: float
    theta_rad: float


@dataclass(frozen=True)
class Face:
    """One detected face, as the face detection node reports it.

    ``x_px``/``y_px`` are the box centre in the detector's image; ``depth_m`` is 0.0 when the depth
    is unknown; ``width_px``/``height_px`` the box size (0.0 when not given).
    """

    label: str
    x_px: float
    y_px: float
    depth_m: float
    width_px: float = 0.0
    height_px: float = 0.0
    mutual_gaze: bool = False


@dataclass(frozen=True)
class FaceFrame:
    """All faces of one face-detection message, stamped with the capture time of its image."""

    stamp_s: float
    faces: Tuple[Face, ...]


@dataclass(frozen=True)
class SoundDirection:
    """Direction of a detected voice, relative to the head, positive to the robot's left."""

    stamp_s: float
    azimuth_rad: float


@dataclass(frozen=True)
class CameraFrame:
    """One camera image, ``pixels`` of shape (H, W, 3) uint8 in RGB order, or (H, W) for mono."""

    stamp_s: float
    pixels: np.ndarray = field(repr=False)

    @property
    def width_px(self) -> int:
        return int(self.pixels.shape[1])

    @property
    def height_px(self) -> int:
        return int(self.pixels.shape[0])


@dataclass(frozen=True)
class Percepts:
    """A consistent snapshot of the latest inputs, handed to the core once per control tick.

    ``received_s`` maps an input name (``joints``, ``faces``, ``sound``, ``pose``, ``image``) to the
    time its latest message arrived, so modes can tell a stale input from a missing one.
    """

    joints: Optional[JointStateSample] = None
    faces: Optional[FaceFrame] = None
    sound: Optional[SoundDirection] = None
    pose: Optional[RobotPose] = None
    image: Optional[CameraFrame] = None


class TrajectoryPoint(NamedTuple):
    """One point of a head trajectory, relative to the trajectory's start time.

    The motion planner also uses it for the head's state now (``time_from_start_s`` 0). A named
    tuple rather than a frozen dataclass: every head goal builds a few dozen of them on the path
    from a face message to the goal, and a tuple is built several times faster.
    """

    time_from_start_s: float
    pitch_rad: float
    yaw_rad: float
    pitch_vel_rad_s: float = 0.0
    yaw_vel_rad_s: float = 0.0
    pitch_acc_rad_s2: float = 0.0
    yaw_acc_rad_s2: float = 0.0

    @property
    def pose(self) -> HeadPose:
        return HeadPose(self.pitch_rad, self.yaw_rad)

    @property
    def position(self) -> np.ndarray:
        """``[pitch, yaw]`` (rad)."""
        return np.array([self.pitch_rad, self.yaw_rad])

    @property
    def velocity(self) -> np.ndarray:
        """``[pitch, yaw]`` (rad/s)."""
        return np.array([self.pitch_vel_rad_s, self.yaw_vel_rad_s])

    @property
    def acceleration(self) -> np.ndarray:
        """``[pitch, yaw]`` (rad/s²)."""
        return np.array([self.pitch_acc_rad_s2, self.yaw_acc_rad_s2])


@dataclass(frozen=True)
class HeadTrajectory:
    """A head goal: points sampled from a planned motion, to start at ``start_s``.

    ``quintic_knots``: the indices of the points from which a controller that joins consecutive
    points by the quintic of their positions, velocities and accelerations reproduces every point
    (the motion layer sets it where its motion is one quintic: a shift without a base turn that
    the envelope leaves as it is); empty otherwise, when a shell that sends knots asks
    :func:`overt_attention.motion.goal_points` for them.
    """

    start_s: float
    points: Tuple[TrajectoryPoint, ...]
    quintic_knots: Tuple[int, ...] = ()

    def knot_points(self) -> Tuple[TrajectoryPoint, ...]:
        """The points a quintic-interpolating controller needs: those of :attr:`quintic_knots`, else all."""
        if not self.quintic_knots:
            return self.points
        return tuple(self.points[i] for i in self.quintic_knots)

    @property
    def duration_s(self) -> float:
        return self.points[-1].time_from_start_s if self.points else 0.0

    @property
    def final(self) -> HeadPose:
        last = self.points[-1]
        return HeadPose(last.pitch_rad, last.yaw_rad)


@dataclass(frozen=True)
class BaseRotation:
    """A base rotation command.

    ``angle_rad`` is a relative rotation (counter-clockwise positive) to be done as a displacement;
    ``angular_vel_rad_s`` is a velocity command. Exactly one is set; ``stop`` asks for zero motion.
    """

    angle_rad: Optional[float] = None
    angular_vel_rad_s: Optional[float] = None
    stop: bool = False


class ModeName(str, enum.Enum):
    """The attention modes; the value is the wire string of the service and the status topic."""

    DISABLED = "disabled"
    SOCIAL = "social"
    SCANNING = "scanning"
    SEEKING = "seeking"
    LOCATION = "location"


class ModeStatus(enum.Enum):
    """What a mode reports about its progress; the wire integers live in the conversions only."""

    IDLE = "idle"
    """Disabled: the head is centred and still (wire 0)."""
    DEFAULT = "default"
    """Social or location working, nothing to report (wire -1)."""
    WORKING = "working"
    """Scanning or seeking in progress (wire 1)."""
    SUCCESS = "success"
    """A visitor found or mutual gaze established (wire 2)."""
    FAILURE = "failure"
    """Seeking covered the full circle without mutual gaze (wire 3)."""


@dataclass(frozen=True)
class GazeRequest:
    """Where a mode wants the head to point; the motion layer decides how to get there.

    ``pose`` is the head's joint angles relative to the base at the time of the decision.
    ``allow_base``: the motion layer may turn the base when the yaw is beyond the realignment
    threshold (the head counter-rotating so the gaze stays on the target). ``duration_s``
    overrides the amplitude law for this shift (e.g. a slow, calm centring).

    A *scheduled* request (``scheduled=True``, seeking's sweep) is executed as given: no dead
    zone, no oscillation guard, no realignment of the motion layer's own. Its ``pose`` is relative
    to the base once the running (or requested) base turn has ended. ``base_turn_rad`` starts a
    base turn by that angle now; ``stop_base`` sends one stop to the base first (any request); ``stabilise`` lets the head counter-rotate during a turn so the
    gaze arrives before the turn ends (if the head stays in its range), else the head moves with
    the base. When the gaze arrives is reported back through ``MotionView.arrival_s``.
    """

    pose: HeadPose
    allow_base: bool = True
    duration_s: Optional[float] = None
    scheduled: bool = False
    base_turn_rad: Optional[float] = None
    stop_base: bool = False
    stabilise: bool = True


@dataclass(frozen=True)
class Decision:
    """What a mode decides this tick, and why: where to look, never how to move.

    ``status`` the mode's status; ``gaze`` a new gaze target for the motion layer (``None``: keep
    going where it goes); ``cancel_head`` stop the running motion without a new one; ``reason`` a
    human-readable explanation. The head goal and the base command are the motion layer's: the
    controller hands them to the shell in an :class:`Action`.
    """

    status: ModeStatus
    gaze: Optional[GazeRequest] = None
    cancel_head: bool = False
    reason: str = ""


@dataclass(frozen=True)
class Action:
    """What the controller hands the shell for one tick: the mode's decision, moved and made safe.

    ``head`` is the head goal to send (the motion layer's trajectory, inside the envelope),
    ``base`` this tick's base command, ``cancel_head`` whether to cancel the running head goal
    (when no new one is sent). ``status``, ``gaze`` and ``reason`` are the mode's (the reason with
    the motion layer's words added).
    """

    status: ModeStatus
    gaze: Optional[GazeRequest] = None
    head: Optional[HeadTrajectory] = None
    cancel_head: bool = False
    base: Optional[BaseRotation] = None
    reason: str = ""
