"""Location mode: look at a requested world point, turning the base first when the head cannot."""

from __future__ import annotations

import logging
import math
from typing import Optional

import numpy as np

from ..geometry import point_to_head_angles, world_to_base, wrap_angle_rad
from ..types import BaseRotation, Decision, HeadPose, ModeName, ModeStatus, Percepts, RobotPose
from .base import Mode, ModeRequest

LOGGER = logging.getLogger(__name__)

#: Heading error at which a base turn counts as done.
TURN_DONE_TOLERANCE_RAD = math.radians(3.0)
#: Extra time allowed beyond the planned turn duration before aiming anyway.
TURN_TIMEOUT_MARGIN_S = 2.0


def base_turn_duration_s(angle_rad: float, max_vel_rad_s: float, max_acc_rad_s2: float) -> float:
    """Duration of a rest-to-rest turn with a trapezoidal (or triangular) velocity profile."""
    angle = abs(angle_rad)
    if angle * max_acc_rad_s2 < max_vel_rad_s**2:
        return 2.0 * math.sqrt(angle / max_acc_rad_s2)
    return angle / max_vel_rad_s + max_vel_rad_s / max_acc_rad_s2


def base_turn_velocity_rad_s(angle_rad: float, elapsed_s: float, max_vel_rad_s: float, max_acc_rad_s2: float) -> float:
    """Commanded angular velocity at ``elapsed_s`` into the rest-to-rest turn by ``angle_rad``."""
    total = base_turn_duration_s(angle_rad, max_vel_rad_s, max_acc_rad_s2)
    if elapsed_s <= 0.0 or elapsed_s >= total:
        return 0.0
    peak = min(max_vel_rad_s, math.sqrt(abs(angle_rad) * max_acc_rad_s2))
    speed = min(peak, max_acc_rad_s2 * elapsed_s, max_acc_rad_s2 * (total - elapsed_s))
    return math.copysign(speed, angle_rad)


class LocationMode(Mode):
    """Points the configured camera's optical axis at a world point, once per request.

    States: ``wait_pose`` (no robot pose yet) → [``turning`` while the base turns, when the target
    yaw is beyond ``realignmentThreshold`` or behind the robot] → ``aim`` (one minimum-jerk head goal
    computed from the pose measured then) → ``holding`` (idle until the next request).
    A pitch beyond the head's range saturates at the envelope (the original zeroed it).
    """

    name = ModeName.LOCATION

    def __init__(self, context) -> None:
        super().__init__(context)
        self._target_world_m = np.zeros(3)
        self._state = "wait_pose"
        self._turn_angle_rad = 0.0
        self._turn_start_s = 0.0
        self._turn_heading_goal_rad = 0.0
        self.last_goal: Optional[HeadPose] = None

    def enter(self, now_s: float, request: ModeRequest) -> None:
        self._target_world_m = np.asarray(request.location_m, dtype=float)
        self._state = "wait_pose"
        self.last_goal = None
        self.waiting_for = ()

    @property
    def idle(self) -> bool:
        return self._state == "holding"

    def _head_goal(self, pose: RobotPose) -> HeadPose:
        point_base = world_to_base(self._target_world_m, pose)
        return point_to_head_angles(point_base, self.context.camera)

    def step(self, percepts: Percepts, now_s: float) -> Decision:
        if self._state == "holding":
            return Decision(ModeStatus.DEFAULT)
        if percepts.pose is None:
            self.waiting_for = ("RobotPose",)
            return Decision(ModeStatus.DEFAULT, reason="location: waiting for the robot pose")
        self.waiting_for = ()
        if self._state == "wait_pose":
            return self._plan(percepts, now_s)
        if self._state == "turning":
            return self._turn(percepts, now_s)
        return Decision(ModeStatus.DEFAULT)

    def _plan(self, percepts: Percepts, now_s: float) -> Decision:
        try:
            goal = self._head_goal(percepts.pose)
        except ValueError as error:
            LOGGER.error("location: %s; nothing to do", error)
            self._state = "holding"
            return Decision(ModeStatus.DEFAULT, reason=f"location: {error}")
        threshold = math.radians(self.context.config.realignment_threshold_deg)
        if abs(goal.yaw_rad) > threshold or abs(goal.yaw_rad) > math.pi / 2:
            self._turn_angle_rad = wrap_angle_rad(goal.yaw_rad)
            self._turn_start_s = now_s
            self._turn_heading_goal_rad = percepts.pose.theta_rad + self._turn_angle_rad
            self._state = "turning"
            reason = f"location: target at yaw {math.degrees(goal.yaw_rad):.1f} deg; turning the base"
            if self.context.config.base_interface == "moveto":
                return Decision(ModeStatus.DEFAULT, base=BaseRotation(angle_rad=self._turn_angle_rad), reason=reason)
            return Decision(ModeStatus.DEFAULT, base=BaseRotation(angular_vel_rad_s=0.0), reason=reason)
        return self._aim(goal, percepts, now_s)

    def _turn(self, percepts: Percepts, now_s: float) -> Decision:
        limits = self.context.envelope.base
        elapsed = now_s - self._turn_start_s
        duration = base_turn_duration_s(self._turn_angle_rad, limits.max_vel_rad_s, limits.max_acc_rad_s2)
        heading_error = wrap_angle_rad(self._turn_heading_goal_rad - percepts.pose.theta_rad)
        finished = (elapsed >= duration and abs(heading_error) < TURN_DONE_TOLERANCE_RAD) or (
            elapsed >= duration + TURN_TIMEOUT_MARGIN_S
        )
        if finished:
            goal = self._head_goal(percepts.pose)
            decision = self._aim(goal, percepts, now_s)
            if self.context.config.base_interface == "velocity":
                return Decision(decision.status, head=decision.head, base=BaseRotation(stop=True), reason=decision.reason)
            return decision
        if self.context.config.base_interface == "velocity":
            speed = base_turn_velocity_rad_s(self._turn_angle_rad, elapsed, limits.max_vel_rad_s, limits.max_acc_rad_s2)
            return Decision(ModeStatus.DEFAULT, base=BaseRotation(angular_vel_rad_s=speed))
        return Decision(ModeStatus.DEFAULT)

    def _aim(self, goal: HeadPose, percepts: Percepts, now_s: float) -> Decision:
        safe_goal = self.context.envelope.head.clamp(goal)
        self.last_goal = safe_goal
        self._state = "holding"
        trajectory = self.context.plan_move(safe_goal, now_s, percepts.joints)
        saturated = "" if safe_goal == goal else " (saturated at the head's range)"
        return Decision(
            ModeStatus.DEFAULT,
            head=trajectory,
            reason=(
                f"location: yaw {math.degrees(safe_goal.yaw_rad):.1f} deg, pitch "
                f"{math.degrees(safe_goal.pitch_rad):.1f} deg{saturated}"
            ),
        )
