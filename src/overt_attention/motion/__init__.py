"""Human-like gaze motion: minimum-jerk head moves, online retargeting, head/base realignment.

Why this module exists: the original node sent a fixed 0.5 s single-point goal and then slept a
second, so the head moved stop-go at most 0.67 times a second and the base turned open loop. Here
every head goal is a minimum-jerk quintic planned from the state the head is *already in*
(position, velocity, acceleration), so a new target in the middle of a movement continues without
a jump in commanded velocity or acceleration (C²). The duration grows with the amplitude, the peak
speed is capped, small and oscillating retargets are filtered, and when the target is far to the
side the planner turns the base while the head counter-rotates, so head and base never fight.

Conventions: joint arrays are ordered ``[pitch, yaw]`` (the original node's order); angles in
radians, times in seconds on the caller's clock; ``HeadYaw`` positive left, ``HeadPitch`` positive
down. Nothing here reads a clock: time is an argument (``now_s``).

Public API:

* :class:`MinJerkTrajectory` — one quintic per joint, ``plan(...)`` then ``at(t)``.
* :func:`quintic_coefficients` — the general quintic between two (pos, vel, acc) states.
* :func:`shift_duration_s` — the amplitude law with the speed cap.
* :func:`sample_head_trajectory` — a planned motion as a :class:`~overt_attention.types.HeadTrajectory`.
* :class:`BaseTurnPlan` — a trapezoidal base turn, as one displacement or as a velocity stream.
* :class:`MotionConfig`, :class:`GazeMotionPlanner` — the online planner (its state: a ``TrajectoryPoint``).
* :func:`plan_head_move` — a one-shot rest-to-rest move (the node's shutdown centring).
* :class:`MotionView` — the read-only view the modes get.
"""

from __future__ import annotations

from .base_turn import BaseTurnPlan
from .duration import (clamp_head_states, goal_points, plan_head_move, sample_head_trajectory, shift_duration_s,
                       speed_caps_rad_s)
from .planner import TURN_STARTS_KEPT, BaseState, GazeMotionPlanner, HeadSource, MotionView
from .settings import BASE_INTERFACES, BASE_PROFILES, MotionConfig
from .trajectory import (
    MIN_JERK_PEAK_SPEED_FACTOR, PITCH, YAW, MinJerkTrajectory, evaluate_quintic, quintic_coefficients,
)

__all__ = [
    "BASE_INTERFACES", "BASE_PROFILES", "MIN_JERK_PEAK_SPEED_FACTOR", "PITCH", "TURN_STARTS_KEPT", "YAW",
    "BaseState", "BaseTurnPlan", "GazeMotionPlanner", "HeadSource", "MinJerkTrajectory", "MotionConfig", "MotionView",
    "clamp_head_states", "evaluate_quintic", "goal_points", "plan_head_move", "quintic_coefficients",
    "sample_head_trajectory", "shift_duration_s", "speed_caps_rad_s",
]
