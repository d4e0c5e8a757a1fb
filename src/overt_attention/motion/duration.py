"""The amplitude law of a gaze shift (duration, speed cap) and sampling a planned motion into head goals."""

from __future__ import annotations

import logging
import math
from typing import Optional, Tuple

import numpy as np

from ..control.safety import PEPPER_HEAD_LIMITS, HeadLimits
from ..types import HeadPose, HeadTrajectory, JointStateSample, TrajectoryPoint
from .settings import MotionConfig
from .trajectory import (MIN_JERK_PEAK_SPEED_FACTOR, PITCH, YAW, ArrayLike, MinJerkTrajectory, peak_speed_to_rest,
                         quintic_coefficients)

LOGGER = logging.getLogger(__name__)


def speed_caps_rad_s(config: MotionConfig, limits: HeadLimits) -> np.ndarray:
    """Peak speed allowed per joint ``[pitch, yaw]`` (rad/s)."""
    return config.speed_fraction * np.array([limits.pitch_vel_max_rad_s, limits.yaw_vel_max_rad_s])


def shift_duration_s(
    start_pos: ArrayLike,
    goal_pos: ArrayLike,
    *,
    config: MotionConfig,
    limits: HeadLimits = PEPPER_HEAD_LIMITS,
    start_vel: Optional[ArrayLike] = None,
    start_acc: Optional[ArrayLike] = None,
) -> float:
    """Duration of a head shift ``[pitch, yaw]``: the amplitude law, lengthened by the speed cap.

    T = ``base_duration_s`` + ``duration_per_deg_s`` · max |Δ| in degrees. From rest the quintic's
    peak speed is 1.875·Δ/T, so T ≥ 1.875·Δ / cap. From a moving start the peak is computed
    exactly and T grows by 5 % steps until it fits (a start already faster than the cap can only
    be held to its own speed, which is the bound used then); when no T up to ten times the law's
    fits (a large start acceleration), the T with the lowest peak is used and the safety envelope
    remains the bound on speed.
    """
    start = np.atleast_1d(np.asarray(start_pos, dtype=float))
    goal = np.atleast_1d(np.asarray(goal_pos, dtype=float))
    if start.shape != goal.shape or start.size not in (1, 2):
        raise ValueError(f"`start_pos` and `goal_pos` must both be [pitch, yaw] or both scalars; got {start.shape}, {goal.shape}")
    delta = np.abs(goal - start)
    duration = config.base_duration_s + config.duration_per_deg_s * math.degrees(float(np.max(delta)))
    # A single joint is taken to be yaw, the slower of the two.
    caps = speed_caps_rad_s(config, limits) if start.size == 2 else speed_caps_rad_s(config, limits)[YAW:]
    duration = max(duration, float(np.max(MIN_JERK_PEAK_SPEED_FACTOR * delta / caps)))
    vel = np.zeros_like(start) if start_vel is None else np.atleast_1d(np.asarray(start_vel, dtype=float))
    acc = np.zeros_like(start) if start_acc is None else np.atleast_1d(np.asarray(start_acc, dtype=float))
    if np.all(vel == 0.0) and np.all(acc == 0.0):
        return duration
    bounds = np.maximum(caps, np.abs(vel)).tolist()
    joints = list(zip(start.tolist(), vel.tolist(), acc.tolist(), goal.tolist(), bounds))
    # The peak is not monotonic in T: a longer move lets a start acceleration build more speed.
    # Take the shortest T on a 5 % grid up to 10x that fits, else the T with the lowest peak.
    best_duration, best_excess = duration, math.inf
    for k in range(48):
        candidate = duration * 1.05**k
        excess = max(peak_speed_to_rest(p0, v0, a0, p1, candidate) / bound for p0, v0, a0, p1, bound in joints)
        if excess <= 1.0 + 1e-9:
            return candidate
        if excess < best_excess:
            best_duration, best_excess = candidate, excess
    LOGGER.debug("no duration keeps the peak speed under the cap from this start; using %.2f s (%.0f %% of the cap)",
                 best_duration, 100.0 * best_excess)
    return best_duration


class _Motion:
    """Anything with ``at(t) -> (q, qd, qdd)`` over ``[pitch, yaw]`` and an ``end_s``."""

    start_s: float
    end_s: float
    #: True when the motion is one quintic from ``start_s`` to ``end_s`` (no base turn in it).
    one_quintic: bool = False

    def at(self, t_s: ArrayLike) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:  # pragma: no cover - protocol
        raise NotImplementedError


def clamp_head_states(
    q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, limits: HeadLimits
) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Saturate states (m, 2) into the head envelope the way :class:`SafetyEnvelope` does.

    A saturated joint rests at the bound (velocity and acceleration zero). The planner plans inside
    the envelope; this only bites where a curved path grazes the yaw-dependent pitch limits.
    """
    q, qd, qdd = np.array(q, dtype=float), np.array(qd, dtype=float), np.array(qdd, dtype=float)
    pitch, yaw = limits.clamp_arrays(q[:, PITCH], q[:, YAW])  # HeadLimits.clamp's floats, all poses at once
    for j, value in ((PITCH, pitch), (YAW, yaw)):
        saturated = value != q[:, j]
        q[:, j] = value
        qd[saturated, j] = 0.0
        qdd[saturated, j] = 0.0
    return q, qd, qdd


def sample_head_trajectory(
    motion: _Motion,
    *,
    start_s: float,
    rate_hz: float = 50.0,
    limits: HeadLimits = PEPPER_HEAD_LIMITS,
    end_s: Optional[float] = None,
) -> HeadTrajectory:
    """Sample ``motion`` from ``start_s`` to its end into a :class:`HeadTrajectory`.

    Points are evenly spaced, at most ``1 / rate_hz`` apart, the first at ``start_s`` (the state
    the head is in) and the last at the end (at rest), each with positions, velocities and
    accelerations so the joint controller interpolates quintically between them. When the
    sampled stretch is one quintic and the envelope clamps none of it, the first and last point
    reproduce it exactly under quintic interpolation: they are the trajectory's ``quintic_knots``.
    """
    end = motion.end_s if end_s is None else end_s
    duration = max(end - start_s, 0.0)
    count = max(1, int(math.ceil(duration * rate_hz - 1e-9)))
    times = np.linspace(0.0, duration, count + 1)
    planned = motion.at(start_s + times)
    q, qd, qdd = clamp_head_states(*planned, limits)
    columns = (times, q[:, PITCH], q[:, YAW], qd[:, PITCH], qd[:, YAW], qdd[:, PITCH], qdd[:, YAW])
    points = tuple(TrajectoryPoint(*row) for row in zip(*(column.tolist() for column in columns)))
    one_quintic = (motion.one_quintic and motion.start_s <= start_s and end <= motion.end_s and duration > 0.0
                   and np.array_equal(q, planned[0]))
    return HeadTrajectory(start_s=float(start_s), points=points, quintic_knots=(0, count) if one_quintic else ())


def goal_points(trajectory: HeadTrajectory) -> Tuple[TrajectoryPoint, ...]:
    """The points a quintic-interpolating controller needs to follow ``trajectory``: its exact
    ``quintic_knots`` when it is one quintic, else the :func:`subsampled_knots` of its points.

    Asked by a shell that sends knots (the ROS head goal), when it sends one: the core and the
    shells that send every point do not pay for the choice.
    """
    if trajectory.quintic_knots or len(trajectory.points) < 3:
        return trajectory.knot_points()
    points = trajectory.points
    table = np.array(points, dtype=float)  # rows of (time, pitch, yaw, their velocities, their accelerations)
    knots = subsampled_knots(table[:, 0], table[:, 1:3], table[:, 3:5], table[:, 5:7])
    return tuple(points[i] for i in knots) if knots else points


#: Strides (in sampled points) of the knots of a goal that is not one quintic, coarsest first:
#: 0.5, 0.1 s and every point at 50 Hz; a stretch the coarser knots do not follow gets the finer.
KNOT_STRIDES = (25, 5, 1)
#: How far the quintics between kept knots may pass from a sampled point (rad, rad/s): a
#: hundredth of a degree, far below the face detector's jitter of a degree or two.
KNOT_POSITION_TOLERANCE_RAD = math.radians(0.01)
KNOT_VELOCITY_TOLERANCE_RAD_S = math.radians(0.1)


def subsampled_knots(times: np.ndarray, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> Tuple[int, ...]:
    """The points a quintic-interpolating controller needs to pass every sampled point within the
    tolerances: every 25th, and in each stretch those do not follow, every 5th, then every one;
    () when that is all of them.

    A goal during a base turn (the head counter-rotating along the turn's profile) or one the
    envelope clamps is no single quintic, but a few quintics follow most of it closely: its 50 Hz
    points, up to a few hundred, were most of what the node built, serialised and sent per goal.
    """
    count = len(times) - 1
    knots = np.unique(np.append(np.arange(0, count, KNOT_STRIDES[0]), count))
    for finer in KNOT_STRIDES[1:]:
        failing = _failing_segments(knots, times, q, qd, qdd)
        if not failing.size:
            break
        added = [np.arange(knots[i], knots[i + 1], finer) for i in failing]
        knots = np.unique(np.concatenate([knots] + added))
    return () if len(knots) == count + 1 else tuple(int(k) for k in knots)


def _failing_segments(knots: np.ndarray, times: np.ndarray, q: np.ndarray, qd: np.ndarray,
                      qdd: np.ndarray) -> np.ndarray:
    """Indices of the segments between consecutive ``knots`` whose quintic (from the knots' positions,
    velocities and accelerations) misses a sampled point by more than the tolerances."""
    count = len(times) - 1
    segment = np.minimum(np.searchsorted(knots, np.arange(count + 1), side="right") - 1, len(knots) - 2)
    a, b = knots[segment], knots[segment + 1]
    span = (times[b] - times[a])[:, None]
    tau = (times - times[a])[:, None] / span
    c = quintic_coefficients(q[a], qd[a], qdd[a], q[b], qd[b], qdd[b], span)  # each sample's segment
    position = c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5]))))
    velocity = (c[1] + tau * (2.0 * c[2] + tau * (3.0 * c[3] + tau * (4.0 * c[4] + tau * 5.0 * c[5])))) / span
    missed = ((np.abs(position - q) > KNOT_POSITION_TOLERANCE_RAD).any(axis=1)
              | (np.abs(velocity - qd) > KNOT_VELOCITY_TOLERANCE_RAD_S).any(axis=1))
    return np.unique(segment[missed])


def plan_head_move(
    goal: HeadPose,
    now_s: float,
    joints: Optional[JointStateSample],
    *,
    config: MotionConfig = MotionConfig(),
    limits: HeadLimits = PEPPER_HEAD_LIMITS,
) -> HeadTrajectory:
    """A one-shot minimum-jerk move from the measured joints to ``goal`` (no dead zone, no memory).

    For a caller outside the control loop, such as the node centring the head at shut-down. The
    goal is clamped into the envelope first. Without a measurement the head's position is unknown,
    so a single position-only point at the amplitude law's largest duration is sent and the joint
    controller ramps to it.
    """
    safe = limits.clamp(goal)
    target = np.array([safe.pitch_rad, safe.yaw_rad])
    if joints is None:
        # Unknown start: allow for the largest shift the yaw range permits.
        largest_deg = math.degrees(limits.yaw_max_rad - limits.yaw_min_rad)
        duration = config.base_duration_s + config.duration_per_deg_s * largest_deg
        return HeadTrajectory(float(now_s), (TrajectoryPoint(duration, safe.pitch_rad, safe.yaw_rad),))
    start = np.array([joints.pitch_rad, joints.yaw_rad])
    duration = shift_duration_s(start, target, config=config, limits=limits)
    trajectory = MinJerkTrajectory.plan(start, np.zeros(2), np.zeros(2), target, duration, start_s=now_s)
    return sample_head_trajectory(trajectory, start_s=now_s, rate_hz=config.sample_rate_hz, limits=limits)
