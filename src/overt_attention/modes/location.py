"""Location mode: keep the camera's optical axis on a requested world point."""

from __future__ import annotations

import enum
import logging
import math
from typing import Optional

import numpy as np

from ..explanation.events import ScoredTarget, TargetChoice
from ..perception.geometry import head_joint_in_base_m, point_to_head_angles, world_to_base
from ..perception.resolve import Resolved
from ..types import Decision, GazeRequest, HeadPose, ModeName, ModeStatus, RobotPose
from .base import Mode, ModeRequest

LOGGER = logging.getLogger(__name__)

#: A request that changes less than this from the last one counts as unchanged (the mode is idle).
UNCHANGED_RAD = math.radians(0.05)
#: After a base turn, the measured pose is trusted again once it is stamped this long after the
#: turn's planned end (a pose estimate that lags would otherwise pull the gaze back and forth).
POSE_SETTLE_S = 0.2


class LocationState(str, enum.Enum):
    """The states of :class:`LocationMode` (the value is the name used in logs and tests)."""

    WAIT_POSE = "wait_pose"
    """No robot pose yet."""
    AIMING = "aiming"
    """The point sent as a gaze request every tick."""
    FAILED = "failed"
    """The point cannot be aimed at (e.g. it is the camera's own position); final until the next request."""


class LocationMode(Mode):
    """Points the configured camera's optical axis at a world point, until another request.

    States: ``wait_pose`` (no robot pose yet) → ``aiming``: every tick the point is expressed
    relative to the base and sent as a gaze request; the motion layer sends a shift only when it
    changes where the head goes, turns the base (the head counter-rotating) when the point is
    beyond ``realignmentThreshold`` or behind, and saturates a pitch beyond the head's range at
    the envelope (the original zeroed it). While a turn runs, the point is expressed in the frame
    the base will have at the turn's end, so the camera axis ends on it; afterwards the measured
    pose corrects any difference. The mode is idle when its request stops changing.
    """

    name = ModeName.LOCATION
    #: A world point does not jitter: aim precisely (the camera axis within a fraction of a degree).
    gaze_dead_zone_deg = 0.25

    def __init__(self, context) -> None:
        super().__init__(context)
        self._target_world_m = np.zeros(3)
        self.state = LocationState.WAIT_POSE
        self._last_request: Optional[HeadPose] = None
        self._unchanged = False
        self._turn_end_s = -math.inf
        self._turn_final_theta_rad = 0.0
        self.last_goal: Optional[HeadPose] = None

    def enter(self, now_s: float, request: ModeRequest) -> None:
        self._target_world_m = np.asarray(request.location_m, dtype=float)
        self.state = LocationState.WAIT_POSE
        self._last_request = None
        self._unchanged = False
        self._turn_end_s = -math.inf
        self.last_goal = None
        self.waiting_for = ()
        x, y, z = (float(v) for v in self._target_world_m)
        self.target_choice: Optional[TargetChoice] = None
        """The requested point as the events' target (no score: nothing competes)."""
        self._target_id = f"location ({x:.2f}, {y:.2f}, {z:.2f}) m"

    @property
    def idle(self) -> bool:
        return self.state is LocationState.FAILED or (self.state is LocationState.AIMING and self._unchanged)

    def step(self, seen: Resolved, now_s: float) -> Decision:
        percepts = seen.percepts
        if self.state is LocationState.FAILED:
            return Decision(ModeStatus.DEFAULT)
        if percepts.pose is None:
            self.waiting_for = ("RobotPose",)
            return Decision(ModeStatus.DEFAULT, reason="location: waiting for the robot pose")
        self.waiting_for = ()
        self.state = LocationState.AIMING
        try:
            goal = self._request(percepts.pose, now_s, seen.turn_start_heading_rad)
        except ValueError as error:
            LOGGER.error("location: %s; nothing to do", error)
            self.state = LocationState.FAILED
            return Decision(ModeStatus.DEFAULT, reason=f"location: {error}")
        previous, self._last_request = self._last_request, goal
        self._unchanged = previous is not None and max(
            abs(goal.pitch_rad - previous.pitch_rad), abs(goal.yaw_rad - previous.yaw_rad)) < UNCHANGED_RAD
        safe = self.context.envelope.head.clamp(goal)
        self.last_goal = safe
        saturated = "" if safe == goal else " (saturated at the head's range)"
        self.target_choice = self._choice(percepts.pose)
        return Decision(
            ModeStatus.DEFAULT,
            gaze=GazeRequest(goal, allow_base=True),
            reason=f"location: yaw {math.degrees(goal.yaw_rad):.1f} deg, pitch {math.degrees(goal.pitch_rad):.1f} deg"
                   f"{saturated}",
        )

    def _choice(self, pose: RobotPose) -> TargetChoice:
        offset = self._target_world_m - np.array([pose.x_m, pose.y_m, head_joint_in_base_m()[2]])
        distance = float(np.linalg.norm(offset))
        direction = tuple(float(v) for v in offset / distance) if distance > 0.0 else None
        return TargetChoice(ScoredTarget(self._target_id, math.nan, direction, distance), reason="requested point")

    def _request(self, pose: RobotPose, now_s: float, turn_start_heading_rad: Optional[float]) -> HeadPose:
        """Head angles to the point relative to the base now, for the motion layer.

        ``turn_start_heading_rad`` is the resolved heading at the start of a running base turn.
        """
        motion = self.context.motion
        turn = motion.base_turn(now_s) if motion is not None else None
        if turn is not None:
            if turn.end_s != self._turn_end_s:  # a new turn: where will the base head when it ends?
                start_theta = turn_start_heading_rad
                if start_theta is None:
                    start_theta = pose.theta_rad - turn.heading_at(now_s)[0]
                self._turn_end_s = turn.end_s
                self._turn_final_theta_rad = start_theta + turn.angle_rad
            remaining = turn.angle_rad - turn.heading_at(now_s)[0]
            final = self._angles(RobotPose(pose.stamp_s, pose.x_m, pose.y_m, self._turn_final_theta_rad))
            return HeadPose(final.pitch_rad, final.yaw_rad + remaining)
        if pose.stamp_s < self._turn_end_s + POSE_SETTLE_S:
            return self._angles(RobotPose(pose.stamp_s, pose.x_m, pose.y_m, self._turn_final_theta_rad))
        return self._angles(pose)

    def _angles(self, pose: RobotPose) -> HeadPose:
        return point_to_head_angles(world_to_base(self._target_world_m, pose), self.context.camera)
