"""One planned gaze motion, optionally bound to a base turn, and the scheduled shift that plans one.

A gaze quintic is planned in the frame of the base at its start; the head is the gaze minus the
base's turn since then, so while the base turns the gaze rests still in the world (the head
counter-rotates). A scheduled shift (seeking's sweep) may instead let the head move with the base
when counter-rotating would leave the head's range.
"""

from __future__ import annotations

import math
from typing import Optional, Tuple

import numpy as np

from ..control.safety import HeadLimits
from ..types import HeadPose, TrajectoryPoint
from .base_turn import BaseTurnPlan
from .duration import _Motion, clamp_head_states, shift_duration_s
from .settings import MotionConfig
from .trajectory import PITCH, YAW, ArrayLike, MinJerkTrajectory

#: Margin kept from the head's yaw limits when a scheduled shift counter-rotates during a base turn.
YAW_MARGIN_RAD = math.radians(2.0)
#: Sample period of the head-range check of a scheduled shift.
CHECK_PERIOD_S = 0.02


class GazePlan(_Motion):
    """A gaze quintic in the frame of the base at ``gaze.start_s``, minus the base's turn since then.

    head(t) = gaze(t) − [0, φ(t) − φ(t0)], with φ the planned base heading: the gaze (base heading
    + head yaw) follows the quintic whatever the base does, and the head ends at the gaze goal
    minus the rest of the turn.
    """

    def __init__(self, gaze: MinJerkTrajectory, base: Optional[BaseTurnPlan], limits: HeadLimits):
        self.gaze = gaze
        self.base = base
        self.limits = limits
        self.start_s = gaze.start_s
        self._phi0 = base.heading_at(gaze.start_s)[0] if base is not None else 0.0
        self.end_s = max(gaze.end_s, base.end_s) if base is not None else gaze.end_s
        self.one_quintic = base is None

    def at(self, t_s: ArrayLike):
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        q, qd, qdd = (np.array(x) for x in self.gaze.at(t))
        if self.base is not None:
            phi, phid, phidd = self.base.heading_at(t)
            q[:, YAW] -= phi - self._phi0
            qd[:, YAW] -= phid
            qdd[:, YAW] -= phidd
        return q, qd, qdd

    def state(self, t_s: float) -> TrajectoryPoint:
        """The head's commanded state at one time: :meth:`at` and :func:`clamp_head_states`, in floats."""
        (pitch, yaw), (pitch_vel, yaw_vel), (pitch_acc, yaw_acc) = self.gaze.state_floats(t_s)
        if self.base is not None:
            phi, phid, phidd = (float(x) for x in self.base.heading_at(float(t_s)))
            yaw, yaw_vel, yaw_acc = yaw - (phi - self._phi0), yaw_vel - phid, yaw_acc - phidd
        safe = self.limits.clamp(HeadPose(pitch, yaw))
        if safe.pitch_rad != pitch:  # a saturated joint rests at the bound
            pitch_vel = pitch_acc = 0.0
        if safe.yaw_rad != yaw:
            yaw_vel = yaw_acc = 0.0
        return TrajectoryPoint(0.0, safe.pitch_rad, safe.yaw_rad, pitch_vel, yaw_vel, pitch_acc, yaw_acc)

    def gaze_goal_now(self, t_s: float) -> np.ndarray:
        """Where the gaze ends, in the frame of the base *at* ``t_s`` ([pitch, yaw])."""
        goal = np.array(self.gaze.goal, dtype=float)
        if self.base is not None:
            goal[YAW] -= self.base.heading_at(t_s)[0] - self._phi0
        return goal


def _inside_range(plan: GazePlan, now_s: float, limits: HeadLimits) -> bool:
    """True when the head stays inside its range (yaw with a margin) over the whole plan."""
    count = max(2, int(math.ceil((plan.end_s - now_s) / CHECK_PERIOD_S)) + 1)
    q, _, _ = plan.at(np.linspace(now_s, plan.end_s, count))
    if np.any(q[:, YAW] > limits.yaw_max_rad - YAW_MARGIN_RAD) or np.any(q[:, YAW] < limits.yaw_min_rad + YAW_MARGIN_RAD):
        return False
    clamped, _, _ = clamp_head_states(q, np.zeros_like(q), np.zeros_like(q), limits)
    return bool(np.allclose(clamped[:, PITCH], q[:, PITCH]))


def plan_scheduled_shift(
    start: TrajectoryPoint, goal: HeadPose, turn: Optional[BaseTurnPlan], now_s: float, *,
    config: MotionConfig, limits: HeadLimits, stabilise: bool,
) -> Tuple[GazePlan, float]:
    """Plan the head to ``goal`` (relative to the base once ``turn`` has ended); return (plan, arrival time).

    While ``turn`` runs and ``stabilise`` is on, the gaze goes to the goal's direction in the world
    and rests there, the head counter-rotating, so the gaze arrives before the turn ends; if that
    would take the head out of its range (or ``stabilise`` is off) the head moves with the base and
    the gaze arrives when the turn has ended.
    """
    q, qd, qdd = start.position, start.velocity, start.acceleration
    if turn is not None and stabilise:
        phi, rate, acc = turn.heading_at(now_s)
        gaze_goal = np.array([goal.pitch_rad, goal.yaw_rad + turn.angle_rad - phi])
        gaze_vel = qd + np.array([0.0, rate])
        gaze_acc = qdd + np.array([0.0, acc])
        duration = shift_duration_s(q, gaze_goal, config=config, limits=limits, start_vel=gaze_vel, start_acc=gaze_acc)
        plan = GazePlan(MinJerkTrajectory.plan(q, gaze_vel, gaze_acc, gaze_goal, duration, start_s=now_s), turn, limits)
        if _inside_range(plan, now_s, limits):
            return plan, plan.gaze.end_s
    target = np.array([goal.pitch_rad, goal.yaw_rad])
    duration = shift_duration_s(q, target, config=config, limits=limits, start_vel=qd, start_acc=qdd)
    plan = GazePlan(MinJerkTrajectory.plan(q, qd, qdd, target, duration, start_s=now_s), None, limits)
    arrive = max(plan.gaze.end_s, turn.end_s) if turn is not None else plan.gaze.end_s
    return plan, arrive
