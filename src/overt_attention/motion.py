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
* :class:`MotionConfig`, :class:`HeadState`, :class:`GazeMotionPlanner` — the online planner.
* :func:`plan_head_move` — a one-shot rest-to-rest move (the node's shutdown centring).
* :func:`motion_config_from` — the :class:`MotionConfig` of a loaded configuration.
* :class:`MotionView` — the read-only view the modes get.
"""

from __future__ import annotations

import logging
import math
from collections import deque
from dataclasses import dataclass, field, replace
from typing import Deque, List, Optional, Sequence, Tuple, Union

import numpy as np

from .geometry import wrap_angle_rad as _wrap
from .safety import PEPPER_BASE_LIMITS, PEPPER_HEAD_LIMITS, BaseLimits, HeadLimits
from .types import BaseRotation, HeadPose, HeadTrajectory, JointStateSample, TrajectoryPoint

LOGGER = logging.getLogger(__name__)

#: How many base-turn start times the planner keeps (for tests and the log; bounded in a long run).
TURN_STARTS_KEPT = 64

#: Index of each joint in the ``[pitch, yaw]`` arrays of this module.
PITCH = 0
YAW = 1

#: Peak speed of a rest-to-rest minimum-jerk move, in units of amplitude / duration.
MIN_JERK_PEAK_SPEED_FACTOR = 1.875

#: The base interfaces: ``moveto`` sends one displacement (ALMotion.moveTo), ``velocity`` streams
#: angular velocities and then a stop (``/cmd_vel``). Same names as the ``baseInterface`` key.
BASE_INTERFACES = ("moveto", "velocity")

#: Velocity profiles of a base turn: ``trapezoid`` (constant acceleration ramps, what the robot's
#: own ``moveTo`` and the base plant do) and ``smooth`` (minimum-jerk velocity ramps: the
#: acceleration is continuous and peaks at MaxAccTheta, so the head's counter-rotation is C² too;
#: ramps are 1.875 times longer).
BASE_PROFILES = ("trapezoid", "smooth")

ArrayLike = Union[float, Sequence[float], np.ndarray]


# ----------------------------------------------------------------------------------------------
# Quintic primitives
# ----------------------------------------------------------------------------------------------


def quintic_coefficients(
    p0: ArrayLike, v0: ArrayLike, a0: ArrayLike, p1: ArrayLike, v1: ArrayLike, a1: ArrayLike, duration_s: float
) -> np.ndarray:
    """Coefficients of the quintic joining state (p0, v0, a0) to (p1, v1, a1) in ``duration_s``.

    Returned in *normalised* time τ = t / duration_s (better conditioned than powers of t):
    ``q(τ) = Σ c[k] τ^k``, an ndarray of shape (6, n) for n joints (n = 1 for scalars). With
    v1 = a1 = 0 and v0 = a0 = 0 this is the minimum-jerk profile 10τ³ − 15τ⁴ + 6τ⁵.
    """
    if not duration_s > 0.0:
        raise ValueError(f"`duration_s` must be > 0; got {duration_s!r}")
    p0, v0, a0, p1, v1, a1 = (np.atleast_1d(np.asarray(x, dtype=float)) for x in (p0, v0, a0, p1, v1, a1))
    h = p1 - p0
    vs, ve = v0 * duration_s, v1 * duration_s
    as_, ae = a0 * duration_s**2, a1 * duration_s**2
    return np.stack(
        [
            p0,
            vs,
            0.5 * as_,
            10.0 * h - 6.0 * vs - 4.0 * ve - 1.5 * as_ + 0.5 * ae,
            -15.0 * h + 8.0 * vs + 7.0 * ve + 1.5 * as_ - ae,
            6.0 * h - 3.0 * vs - 3.0 * ve - 0.5 * as_ + 0.5 * ae,
        ]
    )


def evaluate_quintic(coefficients: np.ndarray, duration_s: float, tau: np.ndarray) -> Tuple[np.ndarray, ...]:
    """(q, qd, qdd) of normalised quintic ``coefficients`` (6, n) at normalised times ``tau`` (m,).

    Each result has shape (m, n); derivatives are with respect to real time (rad/s, rad/s²).
    """
    c = coefficients
    tau = np.asarray(tau, dtype=float)[:, None]
    q = c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5]))))
    dq = c[1] + tau * (2 * c[2] + tau * (3 * c[3] + tau * (4 * c[4] + tau * 5 * c[5])))
    ddq = 2 * c[2] + tau * (6 * c[3] + tau * (12 * c[4] + tau * 20 * c[5]))
    return q, dq / duration_s, ddq / duration_s**2


def _peak_abs_velocity(coefficients: np.ndarray, duration_s: float) -> np.ndarray:
    """Exact max |q'(t)| over the segment, per joint: velocity extrema sit at the ends or where q'' = 0."""
    peaks = np.zeros(coefficients.shape[1])
    for j in range(coefficients.shape[1]):
        c = coefficients[:, j]
        # q''(τ) = 2c2 + 6c3 τ + 12c4 τ² + 20c5 τ³ (np.roots wants the highest power first).
        acc_poly = [20.0 * c[5], 12.0 * c[4], 6.0 * c[3], 2.0 * c[2]]
        candidates = [0.0, 1.0]
        if any(abs(x) > 0.0 for x in acc_poly):
            roots = np.roots(np.trim_zeros(np.asarray(acc_poly), "f"))
            candidates += [float(r.real) for r in roots if abs(r.imag) < 1e-9 and 0.0 <= r.real <= 1.0]
        tau = np.asarray(candidates)
        vel = c[1] + tau * (2 * c[2] + tau * (3 * c[3] + tau * (4 * c[4] + tau * 5 * c[5])))
        peaks[j] = float(np.max(np.abs(vel))) / duration_s
    return peaks


class MinJerkTrajectory:
    """A quintic per joint from an arbitrary (pos, vel, acc) state to rest at a goal.

    Plan once, sample by time (ruckig's ``at_time``): ``plan`` solves the boundary conditions,
    ``at(t)`` gives (q, qd, qdd) for a scalar or an array of times. Because the start may carry
    velocity and acceleration, a trajectory re-planned from the state of the previous one at the
    retarget instant joins it without a jump in velocity or acceleration.

    Times given to :meth:`at` are on the same clock as ``start_s`` (0 by default, so ``at(t)`` is
    then time since the start); they are clamped to [start_s, end_s]: before the start the start
    state is returned, after the end the goal at rest.
    """

    def __init__(self, coefficients: np.ndarray, duration_s: float, *, start_s: float = 0.0, scalar: bool = False):
        self._c = np.asarray(coefficients, dtype=float)
        self.duration_s = float(duration_s)
        self.start_s = float(start_s)
        self._scalar = scalar

    @classmethod
    def plan(
        cls,
        start_pos: ArrayLike,
        start_vel: ArrayLike,
        start_acc: ArrayLike,
        goal_pos: ArrayLike,
        duration_s: float,
        *,
        start_s: float = 0.0,
    ) -> "MinJerkTrajectory":
        """Solve the quintic from (start_pos, start_vel, start_acc) to rest at ``goal_pos``.

        Args:
            start_pos, start_vel, start_acc: start state per joint (rad, rad/s, rad/s²), scalars
                or arrays of equal shape (n,).
            goal_pos: goal per joint (rad); velocity and acceleration there are zero.
            duration_s: duration of the move, > 0.
            start_s: clock time at which the move starts.
        """
        values = [np.asarray(x, dtype=float) for x in (start_pos, start_vel, start_acc, goal_pos)]
        if not all(np.all(np.isfinite(v)) for v in values):
            raise ValueError(f"start and goal must be finite; got {[v.tolist() for v in values]}")
        if not (math.isfinite(duration_s) and duration_s > 0.0):
            raise ValueError(f"`duration_s` must be a finite number > 0; got {duration_s!r}")
        scalar = all(v.ndim == 0 for v in values)
        shapes = {np.atleast_1d(v).shape for v in values}
        if len(shapes) != 1 or len(next(iter(shapes))) != 1:
            raise ValueError(f"start and goal must be scalars or arrays of one shape (n,); got shapes {sorted(shapes)}")
        zeros = np.zeros_like(np.atleast_1d(values[3]))
        coefficients = quintic_coefficients(values[0], values[1], values[2], values[3], zeros, zeros, duration_s)
        return cls(coefficients, duration_s, start_s=start_s, scalar=scalar)

    @property
    def end_s(self) -> float:
        return self.start_s + self.duration_s

    @property
    def goal(self):
        """Goal position per joint (ndarray (n,), or a float for a scalar plan)."""
        goal = self._c.sum(axis=0)
        return float(goal[0]) if self._scalar else goal

    def at(self, t_s: ArrayLike):
        """(q, qd, qdd) at time(s) ``t_s``: shape (n,) for a scalar time, (m, n) for m times.

        A trajectory planned from scalars drops the joint axis (a float, or shape (m,)).
        """
        t = np.asarray(t_s, dtype=float)
        tau = np.clip((np.atleast_1d(t) - self.start_s) / self.duration_s, 0.0, 1.0)
        q, qd, qdd = evaluate_quintic(self._c, self.duration_s, tau)
        if self._scalar:
            q, qd, qdd = q[:, 0], qd[:, 0], qdd[:, 0]
        if t.ndim == 0:
            q, qd, qdd = q[0], qd[0], qdd[0]
            if self._scalar:
                return float(q), float(qd), float(qdd)
        return q, qd, qdd

    def peak_speed(self):
        """Exact peak |velocity| per joint over the move (rad/s)."""
        peaks = _peak_abs_velocity(self._c, self.duration_s)
        return float(peaks[0]) if self._scalar else peaks


# ----------------------------------------------------------------------------------------------
# Configuration
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class MotionConfig:
    """Every constant of the motion layer, with its default and why.

    Attributes:
        base_duration_s: duration of a vanishing shift (amplitude law T = base + per_deg · Δ°);
            0.35 s is the anchors' proposal M2, between iCub's eyes (0.25 s) and neck (0.75 s).
        duration_per_deg_s: extra duration per degree of the larger joint change (5 ms/°: 10° →
            0.40 s, 40° → 0.55 s, 90° → 0.80 s).
        speed_fraction: peak joint speed as a fraction of the URDF limits (0.5 → 210 °/s yaw).
        sample_rate_hz: points per second of produced trajectories (≥ 20 so a 10–15 Hz bridge
            never sees steps; 50 Hz is ALMotion's own cycle).
        dead_zone_deg: a goal closer than this (largest joint difference) to where the head is
            already going sends nothing (iKinGazeCtrl's neck activation angle is 2.5°).
        oscillation_window_s: window in which direction reversals are counted (anchors M6: 2 s).
        oscillation_max_reversals: reversals per joint allowed in the window before damping.
        oscillation_step_gain: each reversal beyond the allowance shortens the step toward the
            new goal by this factor (0.5 → half, a quarter, ...); once the shortened step falls
            inside the dead zone the head holds. The guard is per joint and counts the direction
            of every request outside the dead zone, held ones included, so a target that keeps
            oscillating keeps the head still until the reversals age out of the window.
        oscillation_min_step_deg: only steps at least this large count as a direction; smaller
            retargets are tracking a person (a detector's jitter of a degree or two), not
            switching between targets, and must not make the guard damp the next real shift.
        realignment_enabled: allow base turns at all (location or scanning may want head only).
        realignment_threshold_deg: a goal yaw beyond this (relative to the base) turns the base
            (the design's ``realignmentThreshold``, 50° by default).
        realignment_cooldown_s: minimum time from the end of one base turn to the start of the
            next, so the base does not twitch (anchors F3: ≥ 3 s).
        base_vel_fraction, base_acc_fraction: fraction of MaxVelTheta / MaxAccTheta a turn uses.
        base_interface: ``moveto`` (one displacement) or ``velocity`` (a stream, then a stop).
            ``moveto`` by default, the real robot's ``naoqi_dcm_driver`` interface.
        base_velocity_profile: the profile streamed on the ``velocity`` interface: ``smooth``
            (acceleration continuous, so the head's counter-rotation is C² as well) or
            ``trapezoid``. A ``moveto`` turn is always modelled as the robot's trapezoid, so the
            head's acceleration then steps by up to MaxAccTheta at the four corners of the turn.
        base_command_lookahead_s: a velocity command asks for the planned speed this far ahead:
            the base ramps toward it during the next command period, so it should equal that
            period (0.1 s at a 10 Hz tick) for the heading to follow the plan without lag.
        resync_tolerance_deg: when the planned move has ended and the measured head differs from
            its goal by more than this, the next move starts from the measurement.
    """

    base_duration_s: float = 0.35
    duration_per_deg_s: float = 0.005
    speed_fraction: float = 0.5
    sample_rate_hz: float = 50.0
    dead_zone_deg: float = 2.0
    oscillation_window_s: float = 2.0
    oscillation_max_reversals: int = 2
    oscillation_step_gain: float = 0.5
    oscillation_min_step_deg: float = 5.0
    realignment_enabled: bool = True
    realignment_threshold_deg: float = 50.0
    realignment_cooldown_s: float = 3.0
    base_vel_fraction: float = 1.0
    base_acc_fraction: float = 1.0
    base_interface: str = "moveto"
    base_velocity_profile: str = "smooth"
    base_command_lookahead_s: float = 0.1
    resync_tolerance_deg: float = 3.0

    def __post_init__(self) -> None:
        problems = []

        def check(name: str, low: float, high: float, *, low_open: bool = False, high_open: bool = False) -> None:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                problems.append(f"`{name}` must be a finite number; got {value!r}")
                return
            ok_low = value > low if low_open else value >= low
            ok_high = value < high if high_open else value <= high
            if not (ok_low and ok_high):
                problems.append(
                    f"`{name}` must be in {'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}; got {value!r}"
                )

        check("base_duration_s", 0.0, 5.0, low_open=True)
        check("duration_per_deg_s", 0.0, 0.1)
        check("speed_fraction", 0.0, 1.0, low_open=True)
        check("sample_rate_hz", 20.0, 1000.0)
        check("dead_zone_deg", 0.0, 20.0)
        check("oscillation_window_s", 0.0, 60.0, low_open=True)
        if isinstance(self.oscillation_max_reversals, bool) or not isinstance(self.oscillation_max_reversals, int) \
                or not 0 <= self.oscillation_max_reversals <= 100:
            problems.append(f"`oscillation_max_reversals` must be an integer in [0, 100]; got {self.oscillation_max_reversals!r}")
        check("oscillation_step_gain", 0.0, 1.0)
        check("oscillation_min_step_deg", 0.0, 90.0)
        if not isinstance(self.realignment_enabled, bool):
            problems.append(f"`realignment_enabled` must be True or False; got {self.realignment_enabled!r}")
        check("realignment_threshold_deg", 0.0, 180.0, low_open=True)
        check("realignment_cooldown_s", 0.0, 600.0)
        check("base_vel_fraction", 0.0, 1.0, low_open=True)
        check("base_acc_fraction", 0.0, 1.0, low_open=True)
        if self.base_interface not in BASE_INTERFACES:
            problems.append(f"`base_interface` must be one of {', '.join(BASE_INTERFACES)}; got {self.base_interface!r}")
        if self.base_velocity_profile not in BASE_PROFILES:
            problems.append(f"`base_velocity_profile` must be one of {', '.join(BASE_PROFILES)}; got {self.base_velocity_profile!r}")
        check("base_command_lookahead_s", 0.0, 1.0)
        check("resync_tolerance_deg", 0.0, 90.0)
        if problems:
            raise ValueError("invalid MotionConfig: " + "; ".join(problems))

    @property
    def dead_zone_rad(self) -> float:
        return math.radians(self.dead_zone_deg)

    @property
    def realignment_threshold_rad(self) -> float:
        return math.radians(self.realignment_threshold_deg)


def motion_config_from(config, *, command_period_s: Optional[float] = None) -> MotionConfig:
    """The :class:`MotionConfig` of a loaded configuration (motion keys, ``realignmentThreshold``, ``baseInterface``).

    ``command_period_s`` (default: one control tick, ``1 / controlRate``) is how far ahead a
    velocity command asks for the planned rate.
    """
    from .config_keys.motion import MOTION_FIELDS

    values = {fieldname: config.value(key) for key, fieldname in MOTION_FIELDS.items()}
    values["oscillation_max_reversals"] = int(values["oscillation_max_reversals"])
    period = 1.0 / float(config.control_rate_hz) if command_period_s is None else float(command_period_s)
    return MotionConfig(base_command_lookahead_s=period, **values)


# ----------------------------------------------------------------------------------------------
# Duration law and sampling
# ----------------------------------------------------------------------------------------------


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
    bound = np.maximum(caps, np.abs(vel))
    # The peak is not monotonic in T: a longer move lets a start acceleration build more speed.
    # Take the shortest T on a 5 % grid up to 10x that fits, else the T with the lowest peak.
    best_duration, best_excess = duration, math.inf
    for k in range(48):
        candidate = duration * 1.05**k
        peak = MinJerkTrajectory.plan(start, vel, acc, goal, candidate).peak_speed()
        excess = float(np.max(peak / bound))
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
    for i in range(q.shape[0]):
        pose = limits.clamp(HeadPose(float(q[i, PITCH]), float(q[i, YAW])))
        for j, value in ((PITCH, pose.pitch_rad), (YAW, pose.yaw_rad)):
            if value != q[i, j]:
                q[i, j] = value
                qd[i, j] = 0.0
                qdd[i, j] = 0.0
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
    accelerations so the joint controller interpolates quintically between them.
    """
    end = motion.end_s if end_s is None else end_s
    duration = max(end - start_s, 0.0)
    count = max(1, int(math.ceil(duration * rate_hz - 1e-9)))
    times = np.linspace(0.0, duration, count + 1)
    q, qd, qdd = clamp_head_states(*motion.at(start_s + times), limits)
    points = tuple(
        TrajectoryPoint(
            time_from_start_s=float(times[i]),
            pitch_rad=float(q[i, PITCH]),
            yaw_rad=float(q[i, YAW]),
            pitch_vel_rad_s=float(qd[i, PITCH]),
            yaw_vel_rad_s=float(qd[i, YAW]),
            pitch_acc_rad_s2=float(qdd[i, PITCH]),
            yaw_acc_rad_s2=float(qdd[i, YAW]),
        )
        for i in range(times.size)
    )
    return HeadTrajectory(start_s=float(start_s), points=points)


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


# ----------------------------------------------------------------------------------------------
# Base turns
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BaseTurnPlan:
    """A base rotation by ``angle_rad`` starting at ``start_s``, within a speed and acceleration bound.

    One plan, two interfaces: :meth:`displacement_command` is the single ``moveto`` displacement
    (the robot runs its own trapezoidal profile within the same MaxVelTheta/MaxAccTheta), and
    :meth:`velocity_command` is the ``cmd_vel`` stream, sampled each tick, ending with a stop.
    :meth:`heading_at` is the heading profile the head counter-rotation is computed from.

    The profile ramps the speed up over ``ramp_s``, cruises, and ramps down symmetrically; a short
    turn never reaches ``max_vel_rad_s`` (triangular profile).
    """

    start_s: float
    angle_rad: float
    max_vel_rad_s: float = PEPPER_BASE_LIMITS.max_vel_rad_s
    max_acc_rad_s2: float = PEPPER_BASE_LIMITS.max_acc_rad_s2
    profile: str = "trapezoid"
    _ramp_s: float = field(init=False, repr=False)
    _cruise_s: float = field(init=False, repr=False)
    _peak_vel_rad_s: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for name in ("start_s", "angle_rad"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"`{name}` must be finite; got {getattr(self, name)!r}")
        for name in ("max_vel_rad_s", "max_acc_rad_s2"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"`{name}` must be a finite number > 0; got {value!r}")
        if self.profile not in BASE_PROFILES:
            raise ValueError(f"`profile` must be one of {', '.join(BASE_PROFILES)}; got {self.profile!r}")
        k = 1.0 if self.profile == "trapezoid" else MIN_JERK_PEAK_SPEED_FACTOR  # ramp time = k·v/a
        distance = abs(self.angle_rad)
        peak = self.max_vel_rad_s
        if distance < k * peak**2 / self.max_acc_rad_s2:  # the two ramps alone would overshoot
            peak = math.sqrt(distance * self.max_acc_rad_s2 / k)
        ramp = k * peak / self.max_acc_rad_s2
        cruise = (distance - peak * ramp) / peak if peak > 0.0 else 0.0
        object.__setattr__(self, "_ramp_s", ramp)
        object.__setattr__(self, "_cruise_s", max(cruise, 0.0))
        object.__setattr__(self, "_peak_vel_rad_s", peak)

    @classmethod
    def within(cls, start_s: float, angle_rad: float, limits: BaseLimits, config: MotionConfig) -> "BaseTurnPlan":
        """A turn inside ``limits`` scaled by the config's base fractions, with the interface's profile."""
        profile = "trapezoid" if config.base_interface == "moveto" else config.base_velocity_profile
        return cls(start_s, angle_rad, limits.max_vel_rad_s * config.base_vel_fraction,
                   limits.max_acc_rad_s2 * config.base_acc_fraction, profile)

    @property
    def duration_s(self) -> float:
        return 2.0 * self._ramp_s + self._cruise_s

    @property
    def end_s(self) -> float:
        return self.start_s + self.duration_s

    @property
    def peak_vel_rad_s(self) -> float:
        return self._peak_vel_rad_s

    def _shape(self, tau: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Ramp shape: (distance / (v·ramp), speed / v, acceleration / (v / ramp)) at ramp fraction τ."""
        if self.profile == "trapezoid":
            return 0.5 * tau**2, tau, np.ones_like(tau)
        return (2.5 * tau**4 - 3.0 * tau**5 + tau**6, 10.0 * tau**3 - 15.0 * tau**4 + 6.0 * tau**5,
                30.0 * tau**2 - 60.0 * tau**3 + 30.0 * tau**4)

    def heading_at(self, t_s: ArrayLike):
        """(heading, rate, acceleration) relative to the heading at ``start_s``, for scalar or array t.

        Before the start the turn has not begun (0, 0, 0); after the end it rests at ``angle_rad``.
        """
        t = np.asarray(t_s, dtype=float)
        raw = np.atleast_1d(t) - self.start_s
        tt = np.clip(raw, 0.0, self.duration_s)
        sign = 1.0 if self.angle_rad >= 0.0 else -1.0
        ramp, cruise, peak = self._ramp_s, self._cruise_s, self._peak_vel_rad_s
        if ramp <= 0.0:  # a zero turn
            zeros = np.zeros_like(tt)
            result = (zeros, zeros, zeros)
        else:
            up = np.clip(tt / ramp, 0.0, 1.0)
            down = np.clip((self.duration_s - tt) / ramp, 0.0, 1.0)
            s_up, v_up, a_up = self._shape(up)
            s_dn, v_dn, a_dn = self._shape(down)
            in_up = tt <= ramp
            in_down = tt >= ramp + cruise
            pos = np.where(in_up, peak * ramp * s_up,
                           np.where(in_down, abs(self.angle_rad) - peak * ramp * s_dn, peak * ramp * 0.5 + peak * (tt - ramp)))
            vel = np.where(in_up, peak * v_up, np.where(in_down, peak * v_dn, peak))
            acc = np.where(in_up, peak / ramp * a_up, np.where(in_down, -peak / ramp * a_dn, 0.0))
            acc = np.where((raw < 0.0) | (raw >= self.duration_s), 0.0, acc)
            result = (sign * pos, sign * vel, sign * acc)
        if t.ndim == 0:
            return tuple(float(x[0]) for x in result)
        return result

    def displacement_command(self) -> BaseRotation:
        """The whole turn as one ``moveto`` displacement."""
        return BaseRotation(angle_rad=self.angle_rad)

    def velocity_command(self, now_s: float, *, lookahead_s: float = 0.0) -> BaseRotation:
        """The ``cmd_vel`` command for this tick: the planned rate ``lookahead_s`` ahead, a stop at the end."""
        if now_s >= self.end_s:
            return BaseRotation(stop=True)
        _, rate, _ = self.heading_at(min(now_s + lookahead_s, self.end_s))
        return BaseRotation(angular_vel_rad_s=float(rate))

    def velocity_stream(self, rate_hz: float, *, lookahead_s: Optional[float] = None) -> List[Tuple[float, BaseRotation]]:
        """The whole ``cmd_vel`` stream at ``rate_hz``: (time, command) pairs, the last one a stop."""
        if not rate_hz > 0.0:
            raise ValueError(f"`rate_hz` must be > 0; got {rate_hz!r}")
        period = 1.0 / rate_hz
        ahead = period if lookahead_s is None else lookahead_s
        count = int(math.ceil(self.duration_s * rate_hz - 1e-9))
        stream = [(self.start_s + k * period, self.velocity_command(self.start_s + k * period, lookahead_s=ahead))
                  for k in range(count)]
        stream.append((self.end_s, BaseRotation(stop=True)))
        return stream


# ----------------------------------------------------------------------------------------------
# The online planner
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class HeadState:
    """Commanded (or measured) head state at ``stamp_s``: position, velocity, acceleration."""

    stamp_s: float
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
        return np.array([self.pitch_rad, self.yaw_rad])

    @property
    def velocity(self) -> np.ndarray:
        return np.array([self.pitch_vel_rad_s, self.yaw_vel_rad_s])

    @property
    def acceleration(self) -> np.ndarray:
        return np.array([self.pitch_acc_rad_s2, self.yaw_acc_rad_s2])


class _GazePlan(_Motion):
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

    def at(self, t_s: ArrayLike):
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        q, qd, qdd = (np.array(x) for x in self.gaze.at(t))
        if self.base is not None:
            phi, phid, phidd = self.base.heading_at(t)
            q[:, YAW] -= phi - self._phi0
            qd[:, YAW] -= phid
            qdd[:, YAW] -= phidd
        return q, qd, qdd

    def state(self, t_s: float) -> HeadState:
        q, qd, qdd = clamp_head_states(*self.at(t_s), self.limits)
        return HeadState(float(t_s), float(q[0, PITCH]), float(q[0, YAW]), float(qd[0, PITCH]), float(qd[0, YAW]),
                         float(qdd[0, PITCH]), float(qdd[0, YAW]))

    def base_rate(self, t_s: float) -> Tuple[float, float]:
        """Planned base (rate, acceleration) at ``t_s``."""
        if self.base is None:
            return 0.0, 0.0
        _, rate, acc = self.base.heading_at(t_s)
        return rate, acc

    def gaze_goal_now(self, t_s: float) -> np.ndarray:
        """Where the gaze ends, in the frame of the base *at* ``t_s`` ([pitch, yaw])."""
        goal = np.array(self.gaze.goal, dtype=float)
        if self.base is not None:
            goal[YAW] -= self.base.heading_at(t_s)[0] - self._phi0
        return goal

    def remaining_turn_rad(self, t_s: float) -> float:
        if self.base is None:
            return 0.0
        return self.base.angle_rad - self.base.heading_at(t_s)[0]


class GazeMotionPlanner:
    """The online gaze planner: one object owns head and base motion, so they cannot fight.

    Each tick a mode may call :meth:`retarget` with where it wants to look (head angles relative to
    the base now). The planner continues from the state of its own plan at ``now_s`` (or from the
    last measured joint state when nothing is planned or after :meth:`cancel`), filters the goal
    (dead zone, oscillation guard), decides whether the base must turn, and returns the head goal
    to send — or ``None`` when nothing should be sent. Base commands for the tick come from
    :meth:`base_command`.
    """

    def __init__(
        self,
        config: MotionConfig = MotionConfig(),
        *,
        head_limits: HeadLimits = PEPPER_HEAD_LIMITS,
        base_limits: BaseLimits = PEPPER_BASE_LIMITS,
    ) -> None:
        if not isinstance(config, MotionConfig):
            raise TypeError(f"`config` must be a MotionConfig; got {type(config).__name__}")
        self.config = config
        self.head_limits = head_limits
        self.base_limits = base_limits
        self._reset()

    # -- state ---------------------------------------------------------------------------------
    def _reset(self) -> None:
        self._plan: Optional[_GazePlan] = None
        self._hold: Optional[HeadState] = None
        self._measured: Optional[JointStateSample] = None
        self._cancelled_at_s: Optional[float] = None
        self._last_now_s: Optional[float] = None
        self._last_turn_end_s = -math.inf
        self._base_plan: Optional[BaseTurnPlan] = None
        self._base_sent = False
        self._base_stop_pending = False
        self._moves: Deque[Tuple[float, int, int]] = deque(maxlen=64)
        self.turn_starts_s: Deque[float] = deque(maxlen=TURN_STARTS_KEPT)
        """When the latest base turns started (the last ``TURN_STARTS_KEPT``; memory stays bounded)."""
        """Start time of every base turn planned (for tests and the verbose log)."""
        self.last_reason = ""
        """Why the last :meth:`retarget` did what it did."""

    def _check_time(self, now_s: float) -> None:
        if not math.isfinite(now_s):
            raise ValueError(f"`now_s` must be finite; got {now_s!r}")
        if self._last_now_s is not None and now_s < self._last_now_s - 1e-9:
            LOGGER.warning("time went backwards (%.3f s -> %.3f s); forgetting the planned motion", self._last_now_s, now_s)
            self._reset()
        self._last_now_s = now_s

    def observe_joints(self, sample: JointStateSample) -> None:
        """Record the latest measured head joint state (used when nothing is planned)."""
        if self._measured is not None and sample.stamp_s < self._measured.stamp_s - 1e-9:
            LOGGER.warning("joint state time went backwards (%.3f s -> %.3f s)", self._measured.stamp_s, sample.stamp_s)
        self._measured = sample

    @property
    def base_plan(self) -> Optional[BaseTurnPlan]:
        """The base turn in force (or last planned), ``None`` when none was planned or it was cancelled."""
        return self._base_plan

    def base_active(self, now_s: float) -> bool:
        return self._base_plan is not None and now_s < self._base_plan.end_s

    def planned_end_s(self) -> Optional[float]:
        return self._plan.end_s if self._plan is not None else None

    def state_at(self, now_s: float) -> Optional[HeadState]:
        """Commanded head state at ``now_s``: from the plan, else the hold or the measurement."""
        if self._plan is not None:
            return self._plan.state(now_s)
        if self._measured is not None:
            m = self._measured
            moving = self._cancelled_at_s is None or m.stamp_s >= self._cancelled_at_s
            vel = (m.pitch_vel_rad_s, m.yaw_vel_rad_s) if moving else (0.0, 0.0)
            return HeadState(float(now_s), m.pitch_rad, m.yaw_rad, vel[0], vel[1])
        if self._hold is not None:
            return HeadState(float(now_s), self._hold.pitch_rad, self._hold.yaw_rad)
        return None

    def cancel(self, now_s: float, *, keep_cooldown: bool = True) -> None:
        """Stop: the head holds where it is, a base turn in progress is stopped (see :meth:`base_command`).

        ``keep_cooldown=False`` (a new mode request, a deliberate command) lets the next goal turn
        the base at once; the cooldown only keeps one mode's own tracking from twitching the base.
        """
        self._check_time(now_s)
        state = self.state_at(now_s)
        self._hold = HeadState(float(now_s), state.pitch_rad, state.yaw_rad) if state is not None else None
        self._plan = None
        self._cancelled_at_s = float(now_s)
        if self.base_active(now_s):
            self._last_turn_end_s = float(now_s)
            self._base_stop_pending = True
        elif self._base_plan is not None and self._base_sent and self.config.base_interface == "velocity":
            self._base_stop_pending = True  # the stream ended but its stop was not sent yet
        self._base_plan = None
        if not keep_cooldown:
            self._last_turn_end_s = -math.inf
        self.last_reason = "cancelled"

    def release_head(self, now_s: float) -> None:
        """Someone else moves the head now (an explicit head goal): forget the head plan.

        The next :meth:`retarget` starts from the measured joint state. A base turn in progress
        keeps running.
        """
        self._check_time(now_s)
        self._plan = None
        self._hold = None
        self._cancelled_at_s = None
        self.last_reason = "head released to an explicit goal; planning from the joints"

    def release_base(self, now_s: float) -> bool:
        """Someone else commands the base now (an explicit base command): forget the base plan.

        No stop is sent for a planned turn (the explicit command replaces it) and the cooldown
        counts from now. A head plan counter-rotating against that turn is dropped too (the head
        holds); returns True then, so the caller pre-empts the running head goal.
        """
        self._check_time(now_s)
        dropped_head = False
        if self.base_active(now_s):
            self._last_turn_end_s = float(now_s)
            if self._plan is not None and self._plan.base is not None:
                state = self._plan.state(now_s)
                self._plan = None
                self._hold = HeadState(float(now_s), state.pitch_rad, state.yaw_rad)
                self._cancelled_at_s = float(now_s)
                dropped_head = True
        self._base_plan = None
        self._base_sent = False
        self._base_stop_pending = False
        return dropped_head

    def active(self, now_s: float) -> bool:
        """True while something is planned or still to be sent: a head move, a base turn or a stop."""
        if self._base_stop_pending or self.base_active(now_s):
            return True
        if self._base_plan is not None and self._base_sent and self.config.base_interface == "velocity":
            return True  # the stop at the end of the stream is still to come
        return self._plan is not None and now_s < self._plan.end_s

    # -- base ----------------------------------------------------------------------------------
    def base_command(self, now_s: float) -> Optional[BaseRotation]:
        """What to send to the base this tick, or ``None``.

        ``moveto``: the displacement once, when a turn starts. ``velocity``: the planned rate every
        tick during the turn, then one stop. After :meth:`cancel` during a turn: one stop.
        """
        if self._base_stop_pending:
            self._base_stop_pending = False
            return BaseRotation(stop=True)
        plan = self._base_plan
        if plan is None or now_s < plan.start_s:
            return None
        if self.config.base_interface == "moveto":
            if self._base_sent:
                return None
            self._base_sent = True
            return plan.displacement_command()
        if now_s < plan.end_s:
            self._base_sent = True
            return plan.velocity_command(now_s, lookahead_s=self.config.base_command_lookahead_s)
        if self._base_sent:
            self._base_sent = False
            self._base_plan = None
            return BaseRotation(stop=True)
        return None

    # -- retarget ------------------------------------------------------------------------------
    def retarget(
        self,
        goal: HeadPose,
        now_s: float,
        *,
        allow_base: bool = True,
        duration_s: Optional[float] = None,
        dead_zone_deg: Optional[float] = None,
    ) -> Optional[HeadTrajectory]:
        """Aim the gaze at ``goal`` (head angles relative to the base at ``now_s``).

        Returns the head goal to send (starting at ``now_s``, C²-continuous with the previous one),
        or ``None`` when nothing should be sent: the goal lies in the dead zone, the oscillation
        guard holds it, or the head's state is unknown. ``last_reason`` says which.

        Args:
            allow_base: the base may turn (a goal beyond the threshold or behind the robot);
                otherwise the goal is clamped into the head's range.
            duration_s: the shift's duration instead of the amplitude law (the speed cap still
                lengthens it when needed).
            dead_zone_deg: this request's dead zone instead of the configured one (a static,
                precise target such as a world point can use a smaller one).
        """
        self._check_time(now_s)
        if duration_s is not None and not (math.isfinite(duration_s) and 0.0 < duration_s <= 5.0):
            raise ValueError(f"`duration_s` must be in (0, 5] s or None; got {duration_s!r}")
        if dead_zone_deg is not None and not (math.isfinite(dead_zone_deg) and 0.0 <= dead_zone_deg <= 20.0):
            raise ValueError(f"`dead_zone_deg` must be in [0, 20] degrees or None; got {dead_zone_deg!r}")
        if not (math.isfinite(goal.pitch_rad) and math.isfinite(goal.yaw_rad)):
            self.last_reason = f"rejected a non-finite goal {goal}"
            LOGGER.error(self.last_reason)
            return None
        self._maybe_resync(now_s)
        start = self.state_at(now_s)
        if start is None:
            self.last_reason = "no joint state yet: the head's position is unknown"
            LOGGER.warning(self.last_reason)
            return None
        cfg = self.config
        if duration_s is not None:
            cfg = replace(cfg, base_duration_s=float(duration_s), duration_per_deg_s=0.0)
        if dead_zone_deg is not None:
            cfg = replace(cfg, dead_zone_deg=float(dead_zone_deg))
        goal_yaw = _wrap(goal.yaw_rad)
        if allow_base and self.wants_realignment(goal_yaw, now_s):
            return self._realign(HeadPose(goal.pitch_rad, goal_yaw), start, now_s, cfg)

        going = self._plan.gaze_goal_now(now_s) if self._plan is not None else start.position
        remaining = self._plan.remaining_turn_rad(now_s) if self._plan is not None else 0.0
        # The head ends at gaze goal − rest of the turn: clamp that into the envelope.
        head_final = self.head_limits.clamp(HeadPose(goal.pitch_rad, goal_yaw - remaining))
        target = np.array([head_final.pitch_rad, head_final.yaw_rad + remaining])
        step = target - going
        if float(np.max(np.abs(step))) < cfg.dead_zone_rad:
            self.last_reason = f"in the dead zone ({math.degrees(float(np.max(np.abs(step)))):.2f} deg < {cfg.dead_zone_deg:g} deg)"
            return None
        requested = step
        step, damped = self._guard(step, now_s, cfg)
        self._record_request(requested, now_s, cfg)  # held requests count too: an oscillating target stays held
        if float(np.max(np.abs(step))) < cfg.dead_zone_rad:
            self.last_reason = "oscillation guard: holding (repeated reversals)"
            LOGGER.debug(self.last_reason)
            return None
        target = going + step
        rate, acc = self._plan.base_rate(now_s) if self._plan is not None else (0.0, 0.0)
        base = self._plan.base if self._plan is not None and self.base_active(now_s) else None
        gaze_vel = start.velocity + np.array([0.0, rate])
        gaze_acc = start.acceleration + np.array([0.0, acc])
        duration = shift_duration_s(start.position, target, config=cfg, limits=self.head_limits,
                                    start_vel=gaze_vel, start_acc=gaze_acc)
        gaze = MinJerkTrajectory.plan(start.position, gaze_vel, gaze_acc, target, duration, start_s=now_s)
        self._plan = _GazePlan(gaze, base, self.head_limits)
        self._cancelled_at_s = None
        self.last_reason = (
            f"shift to ({math.degrees(target[PITCH]):.1f}, {math.degrees(target[YAW]):.1f}) deg in {duration:.2f} s"
            + (" (damped by the oscillation guard)" if damped else "")
        )
        return sample_head_trajectory(self._plan, start_s=now_s, rate_hz=cfg.sample_rate_hz, limits=self.head_limits)

    def wants_realignment(self, goal_yaw_rad: float, now_s: float) -> bool:
        """True when a goal at this yaw (relative to the base now) would start a base turn now.

        The base turns for a goal beyond the realignment threshold or behind the robot (beyond
        90°), when realignment is enabled, no turn is running and the cooldown since the last
        turn's end has passed.
        """
        cfg = self.config
        yaw = abs(_wrap(goal_yaw_rad))
        far = yaw > cfg.realignment_threshold_rad or yaw > math.pi / 2
        return (cfg.realignment_enabled and far and not self.base_active(now_s)
                and now_s >= self._last_turn_end_s + cfg.realignment_cooldown_s)

    def _realign(self, goal: HeadPose, start: HeadState, now_s: float, cfg: MotionConfig) -> HeadTrajectory:
        """Turn the base by the goal yaw while the gaze goes straight to the goal and stays there."""
        angle = float(np.clip(goal.yaw_rad, -self.base_limits.max_angle_per_command_rad,
                              self.base_limits.max_angle_per_command_rad))
        turn = BaseTurnPlan.within(now_s, angle, self.base_limits, cfg)
        final_head = self.head_limits.clamp(HeadPose(goal.pitch_rad, goal.yaw_rad - angle))
        target = np.array([final_head.pitch_rad, final_head.yaw_rad + angle])
        duration = shift_duration_s(start.position, target, config=cfg, limits=self.head_limits,
                                    start_vel=start.velocity, start_acc=start.acceleration)
        gaze = MinJerkTrajectory.plan(start.position, start.velocity, start.acceleration, target, duration, start_s=now_s)
        self._plan = _GazePlan(gaze, turn, self.head_limits)
        self._base_plan = turn
        self._base_sent = False
        self._base_stop_pending = False
        self._last_turn_end_s = turn.end_s
        self._cancelled_at_s = None
        self._moves.clear()
        self.turn_starts_s.append(float(now_s))
        self.last_reason = (
            f"realignment: goal yaw {math.degrees(goal.yaw_rad):.1f} deg beyond {cfg.realignment_threshold_deg:g} deg; "
            f"base turns {math.degrees(angle):.1f} deg in {turn.duration_s:.2f} s while the head counter-rotates"
        )
        LOGGER.debug(self.last_reason)
        return sample_head_trajectory(self._plan, start_s=now_s, rate_hz=cfg.sample_rate_hz, limits=self.head_limits)

    def _maybe_resync(self, now_s: float) -> None:
        """Drop a finished plan when the measured head is elsewhere (moved by someone else, or stalled)."""
        plan, measured = self._plan, self._measured
        if plan is None or measured is None or now_s < plan.end_s or measured.stamp_s < plan.end_s:
            return
        final = plan.state(now_s)
        error = max(abs(measured.pitch_rad - final.pitch_rad), abs(measured.yaw_rad - final.yaw_rad))
        if error > math.radians(self.config.resync_tolerance_deg):
            LOGGER.info("the head is %.1f deg from the planned goal; planning from the measurement", math.degrees(error))
            self._plan = None
            self._cancelled_at_s = None

    # -- oscillation guard ---------------------------------------------------------------------
    def _reversals(self, joint: int, now_s: float) -> Tuple[int, int]:
        """(reversals in the window, last direction) for one joint."""
        window_start = now_s - self.config.oscillation_window_s
        signs = [move[1 + joint] for move in self._moves if move[0] >= window_start and move[1 + joint] != 0]
        last = next((move[1 + joint] for move in reversed(self._moves) if move[1 + joint] != 0), 0)
        return sum(1 for a, b in zip(signs, signs[1:]) if a != b), last

    def _guard(self, step: np.ndarray, now_s: float, cfg: MotionConfig) -> Tuple[np.ndarray, bool]:
        """Shorten a step that reverses a joint's direction once too often in the window."""
        step = step.copy()
        damped = False
        for joint in (PITCH, YAW):
            sign = _sign(step[joint], self._guard_step_rad(cfg))
            if sign == 0:
                continue
            reversals, last = self._reversals(joint, now_s)
            if last != 0 and sign != last and reversals >= cfg.oscillation_max_reversals:
                excess = reversals - cfg.oscillation_max_reversals + 1
                step[joint] *= cfg.oscillation_step_gain**excess
                damped = True
        return step, damped

    def _record_request(self, step: np.ndarray, now_s: float, cfg: MotionConfig) -> None:
        smallest = self._guard_step_rad(cfg)
        self._moves.append((float(now_s), _sign(step[PITCH], smallest), _sign(step[YAW], smallest)))

    @staticmethod
    def _guard_step_rad(cfg: MotionConfig) -> float:
        """The smallest step that counts as a direction for the oscillation guard."""
        return max(cfg.dead_zone_rad, math.radians(cfg.oscillation_min_step_deg))


def _sign(value: float, dead_zone_rad: float) -> int:
    """Direction of a step, 0 when it is too small to count as a move of that joint."""
    if abs(value) < max(dead_zone_rad, 1e-9):
        return 0
    return 1 if value > 0 else -1


class MotionView:
    """What a mode may know about the motion layer, read-only: the base turn and the planned gaze.

    Why: a mode that aims at a world point (location) re-expresses it in the frame the base will
    be in when the turn ends; it must not drive the planner itself (that is the controller's job).
    """

    def __init__(self, planner: GazeMotionPlanner) -> None:
        self._planner = planner

    def base_turn(self, now_s: float) -> Optional[BaseTurnPlan]:
        """The base turn running at ``now_s`` (planned by the motion layer), else ``None``."""
        return self._planner.base_plan if self._planner.base_active(now_s) else None

    def active(self, now_s: float) -> bool:
        """True while a head move or a base turn is under way (or a stop is still to be sent)."""
        return self._planner.active(now_s)

    def planned_end_s(self) -> Optional[float]:
        """When the planned head motion ends (``None`` when nothing is planned)."""
        return self._planner.planned_end_s()
